"""A checked wrapper around ``scipy.integrate.solve_bvp``.

:func:`solve` passes the analytic ``fun_jac`` and ``bc_jac``, warm-starts from a
previous :class:`Solution` (mesh, values, parameters) or from explicit arrays, and
checks the result instead of trusting it: the ODE residual at Gauss points of every mesh
interval (:func:`check_grid_on`), the drift of the first integrals F^2 and F.S along s, the
quaternion norm (|e3| = 1), and the end conditions.  A result that fails a check is
reported as not converged, with the check that failed and what to try.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numba import njit

from rodbvp.bvp.collocation import interpolated, newton_on_mesh, refined_mesh
from rodbvp.bvp.hermite import HermiteInterpolant
from rodbvp.bvp.problem import SOLVE_BVP_ORDER, BoundaryValueProblem
from rodbvp.bvp.schemes import continuous_solution
from rodbvp.equations.layout import PARAMETER_NAMES

#: Default collocation tolerance handed to solve_bvp (its relative residual).
DEFAULT_TOL = 1e-9
#: Default limit on mesh nodes.
DEFAULT_MAX_NODES = 20000
#: Gauss-Legendre points per mesh interval at which a solution is checked and its loads are
#: integrated (:func:`check_grid_on`).  Five see 0.96-1.00 of the largest ODE residual over the
#: mesh (against 200 points per interval; the buckled elastica at P = 20, 50, 90 solved at tol
#: 1e-6, 1e-7, 1e-8, orders 4 and 6), three 0.79-0.84 at order 4 and down to 0.45 at order 6
#: (their middle point is a collocation point of order 4, where the residual vanishes); the
#: rule integrates polynomials of degree 9 exactly on each interval.  A grid of fixed size
#: would leave the intervals of a mesh finer than it unchecked, and cost the same on a mesh of
#: three nodes.
CHECK_POINTS_PER_INTERVAL = 5
#: The Gauss-Legendre rule on [-1, 1] (points, weights).
_GAUSS_POINTS, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(CHECK_POINTS_PER_INTERVAL)
#: Units in the last place, of 1 + |y| at an interval's ends, that the interpolant's derivative
#: inside an interval of width h carries per unit of 1 / h: the Hermite value terms weigh the
#: end states by at most 30 u^2 (1 - u)^2 / h <= 1.875 / h each (quintic; cubic 1.5 / h), and the
#: states are known to their round-off only.  An exact helix sampled on intervals of 1e-9 had
#: ODE residuals of 0.6 (order 4) and 2.3 (order 6) ulps of its largest state per unit of 1 / h
#: (:func:`check` subtracts this floor: on a mesh refined to intervals below ~1e-7 it is above
#: CHECK_FACTOR x tol at tol = 1e-10).
DERIVATIVE_ROUNDOFF_ULPS = 16
#: A check passes when its measure is below CHECK_FACTOR x tol: solve_bvp controls an
#: RMS residual per interval, the checks look at maxima on a finer grid.
CHECK_FACTOR = 1e3
#: solve_bvp's status when it would need more than max_nodes nodes, and when its iterations
#: end without meeting the end-condition tolerance.
MAX_NODES_STATUS = 1
BC_TOL_STATUS = 3
#: J = F.S / |F| carries the round-off of F (eps times the scale of the terms F is a sum of)
#: amplified by |S| / |F|: it is reported where that leaves at least half the digits,
#: |F| > sqrt(eps) x that scale, and is NaN below (on a straight twisted rod under no force,
#: F = 1e-31..1e-15 and F.S / |F| came out anywhere between 0 and +-the twist).
FORCE_ROUNDOFF = float(np.sqrt(np.finfo(float).eps))
#: solve_bvp's Newton tolerance where round-off is asked for and Newton on the mesh did not get
#: there (100 eps is the smallest solve_bvp accepts).
SOLVE_BVP_ROUNDOFF_TOL = 100 * np.finfo(float).eps


#: Meshes whose check grids are kept (:func:`check_grid_on`): a branch's correctors share a few
#: meshes (a segment's frozen one, a symmetric state's three nodes), and the grid was 3 % of the
#: straight elastica's branch (benchmarks/bench_auto.py), made again for every solution.  Eight
#: keep those; on meshes of DEFAULT_MAX_NODES they hold 17 MB at most (2 x 0.96 MB of grid and
#: weights and the 0.16 MB key each).
CHECK_GRID_CACHE_MESHES = 8


def check_grid_on(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The grid on which a solution on the mesh ``t`` is checked and its loads are integrated, and
    the weights of the quadrature on it over [-1/2, 1/2]: the nodes, and between each two the
    CHECK_POINTS_PER_INTERVAL points of the Gauss-Legendre rule on their interval, in order (the
    nodes at every (CHECK_POINTS_PER_INTERVAL + 1)-th place, with weight 0).  Kept for the last
    CHECK_GRID_CACHE_MESHES meshes, read-only."""
    t = np.ascontiguousarray(t, dtype=float)
    return _check_grid(t.tobytes())


@lru_cache(maxsize=CHECK_GRID_CACHE_MESHES)
def _check_grid(mesh: bytes) -> tuple[np.ndarray, np.ndarray]:
    """:func:`check_grid_on` of the mesh with these bytes, made read-only."""
    t = np.frombuffer(mesh)
    half = 0.5 * np.diff(t)[:, None]
    grid = _on_check_grid(0.5 * (t[:-1] + t[1:])[:, None] + half * _GAUSS_POINTS)
    grid[::CHECK_POINTS_PER_INTERVAL + 1] = t
    weights = _on_check_grid(half * _GAUSS_WEIGHTS)
    grid.flags.writeable = weights.flags.writeable = False
    return grid, weights


def _on_check_grid(inner: np.ndarray) -> np.ndarray:
    """Values at the interior points of every interval (..., intervals, CHECK_POINTS_PER_INTERVAL,
    or 1 for one value per interval) laid out in the order of the check grid
    (:func:`check_grid_on`), with 0 at the nodes."""
    *lead, intervals, _ = inner.shape
    out = np.zeros((*lead, intervals, CHECK_POINTS_PER_INTERVAL + 1))
    out[..., 1:] = inner
    return np.concatenate([out.reshape(*lead, -1), np.zeros((*lead, 1))], axis=-1)


class ConvergenceError(RuntimeError):
    """solve_bvp failed, or its result failed a check; the message says which and what to try."""

    def __init__(self, message: str, solution: Solution | None = None) -> None:
        super().__init__(message)
        self.solution = solution


@dataclass
class Solution:
    """A (checked) solution: mesh t in [-1/2, 1/2], states, parameters and diagnostics."""

    problem: BoundaryValueProblem
    t: np.ndarray
    y: np.ndarray
    p: np.ndarray
    status: int = 0
    message: str = "exact"
    niter: int = 0
    diagnostics: dict = field(default_factory=dict)
    converged: bool = True
    failure: str = ""
    #: solve_bvp's RMS relative residual on each mesh interval (None for unsolved states), or
    #: the function that computes it when first asked for (:attr:`rms_residuals`): most
    #: correctors on a frozen mesh are never asked
    interval_residuals: np.ndarray | Callable[[], np.ndarray] | None = None
    #: states given in closed form (the problem's trivial solution), exact on their mesh
    closed_form: bool = False
    #: the continuous solution through (t, y, p), where the solver built it (else built here)
    continuous: HermiteInterpolant | None = field(default=None, repr=False, compare=False)
    #: (df/dy, df/dp) at the mesh nodes where they have been evaluated (by the solver, for the
    #: quintic continuous solution's curvatures, or by :meth:`node_jacobians`), else None
    jacobians: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._check_grid: tuple[np.ndarray, np.ndarray] | None = None
        self._check_states: tuple[np.ndarray, np.ndarray] | None = None
        self._check_observables: dict[str, np.ndarray] | None = None
        self._loads: dict[str, float] | None = None
        # the collocation's continuous solution with the ODE's own slopes: the cubic Hermite
        # interpolant (solve_bvp's sol is the same), or at collocation order 6 the quintic one
        if self.continuous is None:
            dydt = self.problem.fun(self.t, self.y, self.p)
        else:
            quintic = self.continuous.curvatures is not None
            sixth = self.problem.collocation_order != SOLVE_BVP_ORDER
            if self.continuous.y.shape != np.shape(self.y) or quintic != sixth:
                raise ValueError(f"{self.problem.name}: the continuous solution given (states "
                                 f"{self.continuous.y.shape}, {'quintic' if quintic else 'cubic'}) is not one of "
                                 f"these states {np.shape(self.y)} at collocation order "
                                 f"{self.problem.collocation_order}")
            dydt = self.continuous.slopes
        if not (np.isfinite(dydt).all() and np.isfinite(self.y).all()):
            self.converged = False
            self.failure = (f"{self.problem.name}: the states left the domain of the equations "
                            "(non-finite values, e.g. |F| = 0 in the cylindrical formulation)")
            self._interpolant = HermiteInterpolant(self.t, self.y, np.nan_to_num(dydt))
        elif self.continuous is not None:
            self._interpolant = self.continuous
        else:
            self._interpolant = continuous_solution(self.problem, self.t, self.y, self.p, dydt, self.node_jacobians)

    @property
    def rms_residuals(self) -> np.ndarray | None:
        """The RMS relative collocation residual on each mesh interval (None for unsolved
        states), computed on first use where the solver left the function that does."""
        if callable(self.interval_residuals):
            self.interval_residuals = self.interval_residuals()
        return self.interval_residuals

    def node_jacobians(self) -> tuple[np.ndarray, np.ndarray]:
        """(df/dy (n, n, m), df/dp (n, k, m)) at the mesh nodes, evaluated once (the quintic
        interpolant's curvatures and the linearisation's constancy test read the same ones)."""
        if self.jacobians is None:
            self.jacobians = self.problem.fun_jac(self.t, self.y, self.p)
        return self.jacobians

    # -- evaluation ------------------------------------------------------------
    def __call__(self, t: np.ndarray) -> np.ndarray:
        """States at t in [-1/2, 1/2] (the solution as a callable)."""
        return self._interpolant(t)

    @property
    def slopes(self) -> np.ndarray:
        """dy/dt at the mesh nodes: the ODE's right-hand side there, the interpolant's slopes."""
        return self._interpolant.slopes

    def with_derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(states, their t-derivatives) at t (the interpolant's, not the right-hand side's)."""
        return self._interpolant.with_derivatives(t)

    def at_arclength(self, s: np.ndarray) -> np.ndarray:
        """States at arclength s in [-L/2, L/2]."""
        return self(np.asarray(s, dtype=float) / self.length)

    @property
    def parameters(self) -> dict[str, float]:
        """Every parameter (held and solved), by name."""
        full = self.problem.full_parameters(self.p)
        return dict(zip(self.problem.parameter_names, full))

    @property
    def nu(self) -> float:
        return self.problem.full_parameters(self.p)[PARAMETER_NAMES.index("nu")]

    @property
    def length(self) -> float:
        return self.problem.full_parameters(self.p)[PARAMETER_NAMES.index("L")]

    @property
    def check_grid(self) -> tuple[np.ndarray, np.ndarray]:
        """(points, quadrature weights) of the grid on which the solution is checked and its
        loads are integrated (:func:`check_grid_on` of its mesh), made once."""
        if self._check_grid is None:
            self._check_grid = check_grid_on(self.t)
        return self._check_grid

    def check_grid_states(self) -> np.ndarray:
        """The states on the :attr:`check_grid`, evaluated once (a Solution's states do not
        change)."""
        return self.check_grid_states_and_derivatives()[0]

    def check_grid_states_and_derivatives(self) -> tuple[np.ndarray, np.ndarray]:
        """(states, their t-derivatives) on the :attr:`check_grid` (the interpolant's), evaluated
        once."""
        if self._check_states is None:
            self._check_states = self.with_derivatives(self.check_grid[0])
        return self._check_states

    def check_grid_observables(self) -> dict[str, np.ndarray]:
        """The observables on the :attr:`check_grid`, evaluated once (for the checks and the
        loads)."""
        if self._check_observables is None:
            self._check_observables = self.problem.observables(self.check_grid_states(), self.p)
        return self._check_observables

    @property
    def force(self) -> float:
        """|F| / k (conserved; mean over the check grid)."""
        return self.loads()["f"]

    @property
    def axial_torque(self) -> float:
        """J = F.S / |F| (conserved); NaN where the force vanishes to round-off (J is undefined)."""
        return self.loads()["j"]

    @property
    def s3(self) -> float:
        """Scaled axial intrinsic torque S_3 / k at the first end."""
        return self.loads()["s3"]

    @property
    def energy(self) -> float:
        """Elastic energy int F ds (the check grid's Gauss-Legendre quadrature)."""
        return self.loads()["energy"]

    def loads(self) -> dict[str, float]:
        """f = |F|, j = J (their means along the rod; J NaN where F = 0 to round-off,
        FORCE_ROUNDOFF), nu, energy, s3 (at the first end) and L: the columns of a branch table,
        computed once from :meth:`check_grid_observables`, the means and the energy by the
        quadrature of the :attr:`check_grid`."""
        if self._loads is None:
            obs = self.check_grid_observables()
            weights = self.check_grid[1]
            force = np.sqrt(obs["F_squared"])
            mean_force = float(weights @ force)
            # the terms F is a sum of (eq:vecF: S', kappa_3 S, kappa S_3, kappa.S - F - nu)
            scale = (obs["S1"] ** 2 + obs["S2"] ** 2 + obs["S3"] ** 2 + abs(self.nu)
                     + np.abs(obs["kappa_dot_S"]) + np.abs(obs["energy_density"])).max()
            if mean_force > FORCE_ROUNDOFF * scale:
                j = float(weights @ (obs["F_dot_S"] / force))
            else:
                j = float("nan")  # F = 0 to round-off: its direction, and J with it, is noise
            self._loads = {"f": mean_force, "j": j, "nu": self.nu,
                           "energy": float(weights @ obs["energy_density"] * self.length),
                           "s3": float(obs["S3"][0]), "L": self.length}
        return dict(self._loads)


def check(solution: Solution, tol: float) -> dict[str, float]:
    """Measures of a solution's quality on its :attr:`~Solution.check_grid` (all should be ~tol
    or below)."""
    problem = solution.problem
    y, dy = solution.check_grid_states_and_derivatives()
    f = problem.fun(solution.check_grid[0], y, solution.p)
    obs = solution.check_grid_observables()
    F2, FS = obs["F_squared"], obs["F_dot_S"]
    full = problem.full_parameters(solution.p)
    bc = problem.evaluate_bc(solution.y[:, 0], solution.y[:, -1], full)[0]
    # states that diverged (a Newton iteration that left its basin) carry infinite slopes and
    # first integrals: their measures come out NaN, which the verdict refuses, without a warning
    with np.errstate(invalid="ignore"):
        drifts = [float(np.abs(G - G[0]).max() / max(1.0, np.abs(G).max())) for G in (F2, FS)]
    out = {
        "ode_residual": float(_ode_residual(solution.t, *map(np.ascontiguousarray, (solution.y, dy, f)),
                                            DERIVATIVE_ROUNDOFF_ULPS * np.finfo(float).eps)),
        "force_squared_drift": drifts[0],
        "force_dot_torque_drift": drifts[1],
        "bc_residual": float(np.abs(bc).max()) if bc.size else 0.0,
    }
    layout = problem.equations.layout
    if layout.frame:
        q = solution.check_grid_states()[layout.rows("q0", "q1", "q2", "q3")]
        out["tangent_norm_error"] = float(np.abs((q ** 2).sum(axis=0) - 1.0).max())
    return out


@njit(cache=True, error_model="numpy")
def _ode_residual(t, y, dy, f, ulps):
    """The largest ODE residual on the check grid of the mesh t (:func:`check_grid_on`'s
    order): max(|dy - f| - round-off, 0) / (1 + |f|), dy the interpolant's derivatives and f
    the right-hand sides there, y the node states.  The round-off of the interpolant's
    derivative is ``ulps`` x (1 + |y|, the larger at the interval's two ends) / h inside each
    interval, 0 at the nodes (where the derivative is the right-hand side itself); NaN where
    any residual is (states that diverged)."""
    n, points = f.shape
    stride = CHECK_POINTS_PER_INTERVAL + 1
    largest = 0.0
    for g in range(points):
        interval, place = g // stride, g % stride
        for r in range(n):
            roundoff = 0.0
            if place:
                size = 1.0 + max(abs(y[r, interval]), abs(y[r, interval + 1]))
                roundoff = ulps * size / (t[interval + 1] - t[interval])
            excess = abs(dy[r, g] - f[r, g]) - roundoff
            value = (excess if excess > 0.0 else 0.0) / (1.0 + abs(f[r, g]))
            if excess != excess or value != value:
                return np.nan
            largest = max(largest, value)
    return largest


_ADVICE = {
    "ode_residual": "tighten tol or raise max_nodes",
    "force_squared_drift": "tighten tol (the first integral F^2 drifts: the mesh is too coarse)",
    "force_dot_torque_drift": "tighten tol (the first integral F.S drifts)",
    "bc_residual": "the end conditions are not met: give a better initial guess",
    "tangent_norm_error": "the frame lost orthonormality: tighten tol or fix |q| = 1 at an end",
}


def _verdict(diagnostics: dict[str, float], tol: float) -> str:
    failed = [k for k, v in diagnostics.items() if not math.isfinite(v) or v > CHECK_FACTOR * tol]
    return "; ".join(f"{k} = {diagnostics[k]:.2e} > {CHECK_FACTOR * tol:.1e} ({_ADVICE[k]})" for k in failed)


def solve(problem: BoundaryValueProblem, guess, tol: float = DEFAULT_TOL,
          max_nodes: int = DEFAULT_MAX_NODES, raise_on_failure: bool = False,
          verbose: int = 0, fixed_mesh: bool = False, roundoff: bool = False) -> Solution:
    """Solve ``problem`` from ``guess``.

    Parameters
    ----------
    problem : BoundaryValueProblem
    guess : Solution or (t, y, p)
        A previous solution (warm start: mesh, values, unknown parameters) or arrays: the
        mesh t (m,) in [-1/2, 1/2], states y (n, m), unknowns p (k,).
    tol : float
        solve_bvp's tolerance (relative collocation residual); the checks allow
        ``CHECK_FACTOR`` x tol on the :func:`check_grid_on`.
    max_nodes : int
        Limit of the adaptive mesh.
    raise_on_failure : bool
        Raise :class:`ConvergenceError` instead of returning an unconverged solution.
    verbose : int
        solve_bvp's verbosity (nothing is printed by default).
    fixed_mesh : bool
        Keep the guess's mesh: solve the collocation equations on it without refining (the
        correctors that locate special points use one mesh, so that the test functions are
        smooth functions of the parameter); the checks decide whether it is fine enough.
    roundoff : bool
        Solve the collocation equations to round-off (tol still sets the mesh and the checks).
        Near a branch point the Jacobian is nearly singular and a Newton iterate stopped at
        residual r sits ~ r / sigma off the solution along the bifurcation mode; the
        continuation's correctors stop at round-off instead.  Newton
        (:func:`rodbvp.bvp.collocation.newton_on_mesh`) runs on the guess's mesh, refined as
        solve_bvp would refine it (unless ``fixed_mesh``) until every interval's RMS residual
        is within tol; the result stands when Newton gets to round-off on every mesh and it
        passes the checks.  Otherwise solve_bvp solves (and refines), and its result is
        brought to round-off on its final mesh.  A problem of ``collocation_order`` 6 is always
        solved so, in its own equations: by Newton from the guess, refined in its own residual,
        and where that fails from solve_bvp's result (of order 4), which is then judged only by
        what Newton makes of it on its mesh.

    Returns
    -------
    Solution
        ``converged`` says whether the solve succeeded and every check passed, ``failure``
        says why not.

    Examples
    --------
    >>> from rodbvp.exact.helix import Helix
    >>> from rodbvp.problems.helix_problems import force_axis_problem
    >>> problem, guess = force_axis_problem(Helix(alpha=0.7, s3=1.2), "a")
    >>> solution = solve(problem, guess)
    >>> solution.converged, bool(abs(solution.nu - Helix(alpha=0.7, s3=1.2).tension) < 1e-10)
    (True, True)
    """
    if isinstance(guess, Solution):
        t, y, p = guess.t, guess.y, guess.p
    else:
        t, y, p = guess
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    p = np.asarray(p, dtype=float)
    if y.shape != (problem.equations.layout.n, t.size):
        raise ValueError(f"guess has shape {y.shape}, the problem needs ({problem.equations.layout.n}, {t.size})")
    own = problem.collocation_order != SOLVE_BVP_ORDER  # equations solve_bvp does not solve
    if roundoff or own:
        direct = _solve_on_mesh(problem, t, y, p, tol, None if fixed_mesh else tol, max_nodes)
        if direct is not None:
            return direct
    solution = _solve_bvp(problem, t, y, p, tol, max_nodes, verbose, fixed_mesh, roundoff)
    # solve_bvp's solution of its own equations starts Newton on the problem's; at order 6 it
    # is judged in those, whatever the order-4 checks said
    usable = np.isfinite(solution.y).all() and np.isfinite(solution.p).all()
    if (roundoff and not fixed_mesh and solution.converged) or (own and usable):
        polished = _solve_on_mesh(problem, solution.t, solution.y, solution.p, tol)
        if polished is not None:
            polished.niter = solution.niter  # the step control reads the refinement's effort
            solution = polished
        elif own:
            solution.converged = False
            solution.failure = (f"{problem.name}: not converged: solve_bvp's solution (order {SOLVE_BVP_ORDER}) does "
                                f"not lead Newton to the order-{problem.collocation_order} collocation on its mesh "
                                f"of {solution.t.size} nodes ({solution.failure or 'it passed its checks'}). Try a "
                                f"better guess, a smaller continuation step or collocation_order {SOLVE_BVP_ORDER}.")
    if raise_on_failure and not solution.converged:
        raise ConvergenceError(solution.failure, solution)
    return solution


def _solve_bvp(problem: BoundaryValueProblem, t: np.ndarray, y: np.ndarray, p: np.ndarray, tol: float,
               max_nodes: int, verbose: int, fixed_mesh: bool, roundoff: bool) -> Solution:
    """solve_bvp from (t, y, p), checked (on a fixed mesh asked for round-off: Newton to
    SOLVE_BVP_ROUNDOFF_TOL, the fallback where :func:`newton_on_mesh` does not get there)."""
    # imported here: scipy.integrate costs about 0.3 s of every run's start, and at collocation
    # order 6 Newton on the collocation equations leaves solve_bvp to the rare fallback
    from scipy.integrate import solve_bvp

    newton = SOLVE_BVP_ROUNDOFF_TOL if roundoff and fixed_mesh else tol
    fun, bc, fun_jac, bc_jac = _callbacks(problem, p.size)
    result = solve_bvp(fun, bc, t, y, p if p.size else None, tol=newton,
                       max_nodes=t.size if fixed_mesh else max_nodes, fun_jac=fun_jac,
                       bc_jac=bc_jac, verbose=verbose, bc_tol=newton)
    p_out = result.p if result.p is not None else np.zeros(0)
    solution = Solution(problem, result.x, result.y, p_out, result.status, result.message, result.niter,
                        interval_residuals=result.rms_residuals)
    solution.diagnostics = check(solution, tol)
    # on a fixed mesh, "the maximum number of mesh nodes is exceeded" only says that
    # solve_bvp would refine, and with a Newton tolerance at round-off its iterations may end
    # short of it: the solution on the mesh stands if it passes the checks
    refused = (MAX_NODES_STATUS, BC_TOL_STATUS) if newton != tol else (MAX_NODES_STATUS,)
    refinement_refused = fixed_mesh and result.status in refused
    failure = "" if result.success or refinement_refused else f"solve_bvp: {result.message}"
    if solution.failure:
        failure = f"{failure}; {solution.failure}" if failure else solution.failure
    verdict = _verdict(solution.diagnostics, tol)
    if verdict:
        failure = f"{failure}; {verdict}" if failure else verdict
    if failure:
        solution.converged = False
        solution.failure = (f"{problem.name}: not converged: {failure}. Try a better guess (a nearby "
                            "solution), a smaller continuation step, a looser tol or more nodes.")
    return solution


def _callbacks(problem: BoundaryValueProblem, unknowns: int):
    """solve_bvp's fun, bc, fun_jac and bc_jac for ``problem``: its own, or, for a problem
    without unknown parameters, without p (solve_bvp then calls them so, and takes no
    p-Jacobians)."""
    if unknowns:
        return problem.fun, problem.bc, problem.fun_jac, problem.bc_jac
    none = np.zeros(0)
    return (lambda x, y: problem.fun(x, y, none), lambda ya, yb: problem.bc(ya, yb, none),
            lambda x, y: problem.fun_jac(x, y, none)[0], lambda ya, yb: problem.bc_jac(ya, yb, none)[:2])


def _solve_on_mesh(problem: BoundaryValueProblem, t: np.ndarray, y: np.ndarray, p: np.ndarray,
                   tol: float, residual_tol: float | None = None, max_nodes: int = DEFAULT_MAX_NODES
                   ) -> Solution | None:
    """solve_bvp's collocation equations solved by Newton to round-off
    (:func:`rodbvp.bvp.collocation.newton_on_mesh`) and checked at ``tol``: on the mesh t, or,
    with ``residual_tol``, refined as solve_bvp refines (:func:`refined_mesh`) until every
    interval's RMS residual is within it.  None when Newton does not reach round-off, the mesh
    would need more than ``max_nodes``, or the result fails a check."""
    rounds = 0
    while True:
        result = newton_on_mesh(problem, t, y, p)
        rounds += 1
        if result.singular or not result.at_roundoff:
            return None
        if residual_tol is None or np.max(result.rms_residuals) <= residual_tol:
            break
        mesh = refined_mesh(t, result.rms_residuals, residual_tol)
        if mesh.size > max_nodes:
            return None
        t, y, p = mesh, interpolated(result, mesh), result.p
    message = (f"Newton to round-off in {rounds} round(s) of solve_bvp's refinement, {result.iterations} "
               f"iterations and {result.factorizations} factorisations in the last")
    solution = Solution(problem, t, result.y, result.p, 0, message, rounds,
                        interval_residuals=lambda: result.rms_residuals, continuous=result.continuous,
                        jacobians=None if problem.collocation_order == SOLVE_BVP_ORDER else result.node_jacobians)
    solution.diagnostics = check(solution, tol)
    return None if _verdict(solution.diagnostics, tol) or not solution.converged else solution


def solution_from_states(problem: BoundaryValueProblem, t: np.ndarray, y: np.ndarray,
                         p: np.ndarray, tol: float = DEFAULT_TOL) -> Solution:
    """Wrap known states (e.g. an exact helix) as a checked :class:`Solution`, unsolved."""
    solution = Solution(problem, np.asarray(t, float), np.asarray(y, float), np.asarray(p, float))
    solution.diagnostics = check(solution, tol)
    verdict = _verdict(solution.diagnostics, tol)
    if verdict:
        solution.converged = False
        solution.failure = f"{problem.name}: the given states are no solution: {verdict}"
    return solution
