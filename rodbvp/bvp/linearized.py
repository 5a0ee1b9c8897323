"""The linearised boundary-value problem about a solution.

Along a solution y(t) the variational equations X' = A(t) X + B(t), with
A = df/dy and B = df/dp (unknown parameters), are integrated from t = -1/2 with
X(-1/2) = [I | 0] by a compiled classical Runge-Kutta scheme on a fixed uniform grid
(fixed so that the result is a smooth function of the problem's parameters, which
root finding on it needs), with N steps and with N/2 on every other sample of the same
Jacobians, and the two are combined by Richardson's extrapolation,
X = X_N + (X_N - X_{N/2}) / (2^4 - 1): the scheme's h^4 error cancels, and what is left is
O(h^5) (the scheme is not symmetric).  Measured against 12000-step integrations
(max-norm, relative), N = 500 extrapolated is as accurate as 1500 plain steps or better at
moderate frequencies -- straight elastica at P L^2/B = 97: 2.1e-10 against 3.2e-10; buckled
elastica at 70: 7.5e-8 against 4.4e-7; buckled Greenhill rod: 6.2e-11 against 9.8e-11;
helices at alpha = pi/4, pi/64, 1.3 and s3 = 1.2: 1.1e-13, 4.8e-12, 3.9e-12 against 2.9e-13,
4.8e-12, 4.0e-12 -- with the Jacobians at a third of the points and half the Runge-Kutta
steps, but not at high ones (the helix at pi/64 and s3 = 3.6: 1.2e-8 against 3.7e-9), which
is why the continuation's defaults extrapolate 1000 (ContinuationSettings.variational_steps).
Where the Jacobians are constant along the solution -- the straight rod and the helix in the
frames in which they are constant (SPEC section 4), whose positions grow linearly but do not
enter A; not the twisted ring, nor the twisted rod in the material frame, whose Jacobians turn
along them -- the variational solution is the matrix exponential,
[Phi | Psi](t) = the top rows of expm(Z (t + 1/2)) with Z = [[A, B], [0, 0]], exact to round-off
(scipy's scaling and squaring) at the cost of one 14 x 14 exponential instead of two Runge-Kutta
runs over 2N + 1 Jacobians (:func:`constant_jacobians` decides which).
The shooting (bordered) matrix

    M = [ B_a + B_b Phi(1/2) ,  B_b Psi(1/2) + B_p ]

(B_a, B_b, B_p the Jacobians of the end conditions) maps perturbations of the initial
state and of the unknown parameters to the change of the end conditions: it is
singular exactly where the linearised BVP has a nontrivial solution -- at folds and
branch points.  Its singular values and null vectors drive the detection of critical
twists, the test functions of continuation and branch switching.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from numba import njit
from scipy.linalg import expm

from rodbvp.bvp.problem import T_END, T_START
from rodbvp.bvp.solve import Solution

#: Runge-Kutta steps of the variational integration, extrapolated with half as many (module
#: docstring; error ~ (L h |A|)^5), closer to converged than the 4000 plain steps it replaces
#: at half their Jacobian points (against 16000 extrapolated steps: straight elastica at P L^2/B
#: = 97.7 2.2e-13 against 6.2e-12; helices at alpha = pi/4 and pi/64, s3 = 3.6, 7.3e-13 and
#: 1.1e-11 against 6.2e-12 and 7.3e-11; 1000 extrapolated steps fall short on the last, 3.6e-10).
DEFAULT_STEPS = 2000
#: Richardson's divisor for the classical Runge-Kutta scheme (order 4) between N and N/2 steps.
RICHARDSON_DIVISOR = 2.0 ** 4 - 1.0
#: The Jacobians along a solution are constant when no entry of A = df/dy and B = df/dp differs
#: from the first sample's by more than this times their largest entry.  Exact symmetric states
#: differ by 4e-16 (helix at alpha = pi/4) to 5e-14 (pi/64, the round-off of their rotations);
#: a solution that wanders further keeps the Runge-Kutta integration, and the tolerance sits far
#: below that integration's own error at the continuation's steps (1e-13 to 1e-8), so that a
#: test function does not jump where a branch passes from one to the other.
CONSTANT_COEFFICIENTS_RTOL = 1e-12
#: Components of a vector this close (relative) to its largest in size are as large
#: (:func:`sign_fixed`): far above the round-off that separates the equal components of a
#: symmetric mode (1e-15 to 1e-9 after the variational solution's interpolation), far below
#: the differences between its distinct ones.
SIGN_TIE_RTOL = 1e-6
#: Units in the last place of the largest state that a state's deviation from its line may
#: reach however small its own size (:func:`_affine`).
ROUNDOFF_ULPS = 16
#: Mesh nodes compared first, before the full comparison (most solutions are not constant, and
#: a few nodes tell; the ends and three between).
CONSTANCY_PROBES = 5


@njit(cache=True, error_model="numpy", inline="always")
def _stage(A, B, idx, X, scale, K, out):
    """out = A[:, :, idx] (X + scale K) + [0 | B[:, :, idx]] (one Runge-Kutta stage; K is not
    ``out``).  Row by row, each row's sum over l in order: the arithmetic of a column-by-column
    sweep, 16 % faster on the planar elastica's five states and 2-4 % slower on Greenhill's twelve."""
    n, cols = X.shape
    for i in range(n):
        for j in range(n):
            out[i, j] = 0.0
        for j in range(n, cols):
            out[i, j] = B[i, j - n, idx]
        for l in range(n):
            a = A[i, l, idx]
            if a != 0.0:
                for j in range(cols):
                    out[i, j] += a * (X[l, j] + scale * K[l, j])


@njit(cache=True, error_model="numpy", inline="always")
def _store(history, step, X):
    """history[step] = X, element by element: the slice assignment compiles Numba's
    shape-mismatch error formatting, about 3 s of every cold start."""
    for i in range(X.shape[0]):
        for j in range(X.shape[1]):
            history[step, i, j] = X[i, j]


@njit(cache=True, error_model="numpy")
def _rk4_linear(A, B, h, record, stride):
    """Integrate X' = A X + B on a uniform grid of step h; A (n, n, 2 N stride + 1) and B (n, k,
    2 N stride + 1) are sampled at the nodes and midpoints of the grid of step h / stride, and
    every ``stride``-th sample is used (N steps); X(0) = [I | 0].  Returns X(end) (n, n + k)
    and, with ``record``, X at every node (N+1, n, n + k) (else an empty array).  The stages
    are written out (no temporaries, and the zeros of A -- the frame and position rows are
    sparse -- skipped)."""
    n = A.shape[0]
    k = B.shape[1]
    steps = (A.shape[2] - 1) // (2 * stride)
    history = np.zeros((steps + 1 if record else 0, n, n + k))
    X = np.zeros((n, n + k))
    for i in range(n):
        X[i, i] = 1.0
    k1, k2, k3, k4 = np.empty((n, n + k)), np.empty((n, n + k)), np.empty((n, n + k)), np.empty((n, n + k))
    for step in range(steps):
        if record:
            _store(history, step, X)
        node = 2 * stride * step
        _stage(A, B, node, X, 0.0, X, k1)
        _stage(A, B, node + stride, X, 0.5 * h, k1, k2)
        _stage(A, B, node + stride, X, 0.5 * h, k2, k3)
        _stage(A, B, node + 2 * stride, X, h, k3, k4)
        for i in range(n):
            for j in range(n + k):
                X[i, j] += (h / 6.0) * (k1[i, j] + 2.0 * k2[i, j] + 2.0 * k3[i, j] + k4[i, j])
    if record:
        _store(history, steps, X)
    return X, history


@njit(cache=True, error_model="numpy")
def _trajectory(propagator, start, steps):
    """w_i = propagator^i start for i = 0..steps ((steps + 1, len(start))): a perturbation of a
    constant-coefficient problem on the uniform grid of the propagator's step."""
    size = start.size
    out = np.empty((steps + 1, size))
    # element by element: a row assigned from an array is shape-checked, and Numba compiles the
    # formatting of that check's error message with the kernel, 1.9 of its 2.2 s at a cold start
    for i in range(size):
        out[0, i] = start[i]
    for step in range(steps):
        for i in range(size):
            total = 0.0
            for j in range(size):
                total += propagator[i, j] * out[step, j]
            out[step + 1, i] = total
    return out


@njit(cache=True, error_model="numpy")
def _local_cubic(history, direction, start, step, t):
    """(history @ direction) at the points t (n, len(t)), with history given on the uniform
    grid start + step i: the cubic through the four grid points around each t (Lagrange),
    error ~ step^4 like a cubic spline's, without its global solve (and with only the four
    products history[i] @ direction that each point needs)."""
    points, n, cols = history.shape
    out = np.zeros((n, t.size))
    weights = np.empty(4)
    for col in range(t.size):
        x = (t[col] - start) / step
        first = min(max(int(np.floor(x)) - 1, 0), points - 4)
        u = x - first
        weights[0] = -(u - 1.0) * (u - 2.0) * (u - 3.0) / 6.0
        weights[1] = u * (u - 2.0) * (u - 3.0) / 2.0
        weights[2] = -u * (u - 1.0) * (u - 3.0) / 2.0
        weights[3] = u * (u - 1.0) * (u - 2.0) / 6.0
        for q in range(4):
            w = weights[q]
            for i in range(n):
                total = 0.0
                for j in range(cols):
                    total += history[first + q, i, j] * direction[j]
                out[i, col] += w * total
    return out


def sign_fixed(vector: np.ndarray) -> np.ndarray:
    """``vector`` (any shape) with the sign that makes its largest component positive -- the
    first, in order, of the components within SIGN_TIE_RTOL of the largest in size.

    A null vector's sign is arbitrary, and LAPACK's flips with the last bits of the matrix; the
    largest component is the convention of scikit-learn's ``svd_flip``.  A mode symmetric or
    antisymmetric about the rod's middle has its largest components in pairs, equal but for
    round-off, and of opposite signs where it is antisymmetric: there the largest alone flipped
    the families' first-order shapes between regenerations (family III n = 1 at alpha = pi/4:
    0.90966901 twice)."""
    flat = np.asarray(vector).ravel()
    size = np.abs(flat)
    decisive = flat[np.argmax(size >= (1.0 - SIGN_TIE_RTOL) * size.max())] if flat.size else 1.0
    return vector if decisive >= 0 else -vector


class StepsError(ValueError):
    """A number of Runge-Kutta steps the extrapolated integration cannot take."""


#: The fewest variational steps: the recorded solution is interpolated by the cubic through
#: four grid points (:meth:`Linearization.perturbation`).
MIN_STEPS = 4


def check_steps(steps: int) -> None:
    """Refuse a number of variational steps that is not even and >= MIN_STEPS (:class:`StepsError`)."""
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < MIN_STEPS or steps % 2:
        raise StepsError(f"the variational integration takes an even number of Runge-Kutta steps >= {MIN_STEPS} "
                         f"(it is extrapolated with half as many, and its recorded solution interpolated by "
                         f"cubics), got {steps!r}")


@dataclass(frozen=True)
class Linearization:
    """The shooting matrix of the linearised BVP and its SVD (computed when first asked for: a
    continuation analyses the matrix in its branch's scaled coordinates instead)."""

    matrix: np.ndarray
    n_states: int
    #: Mesh t of the variational solution and X(t) (len(t), n, n + k), when recorded.
    t: np.ndarray | None = None
    history: np.ndarray | None = None
    #: The error estimate of the matrix before extrapolation (the N- and N/2-step difference
    #: over 2^4 - 1, through the end conditions): a bound, orders above the extrapolated
    #: matrix's own error, below which a singular value is indistinguishable from zero; with
    #: constant coefficients the exponential's round-off, eps |Z| X through the end conditions.
    truncation: np.ndarray | None = None
    #: With constant coefficients, expm(Z h) on the grid t (in place of the history, which it
    #: gives one perturbation at a time: :meth:`perturbation`), when recorded.
    propagator: np.ndarray | None = None
    #: Whether the Jacobians are constant along the solution and its interpolant affine
    #: (:func:`constant_jacobians`): then the solution is exact on its mesh as well.  The
    #: collocation equations hold for an affine y(t) with y' = f(y(t)) constant -- the
    #: Hermite midpoint is the line's and Simpson's rule integrates a constant exactly -- so
    #: on every mesh the collocation solution is that state itself, and its discretisation
    #: error is round-off.
    constant_coefficients: bool = False

    @cached_property
    def _svd(self) -> tuple[np.ndarray, np.ndarray]:
        _, sigma, vt = np.linalg.svd(self.matrix)
        return sigma, vt

    @property
    def singular_values(self) -> np.ndarray:
        """The shooting matrix's singular values, largest first."""
        return self._svd[0]

    @property
    def right_vectors(self) -> np.ndarray:
        """Its right singular vectors (rows), the smallest singular value's last."""
        return self._svd[1]

    @property
    def recorded(self) -> bool:
        """Whether :meth:`perturbation` can be evaluated (``linearize(..., record=True)``)."""
        return self.history is not None or self.propagator is not None

    def perturbation(self, direction: np.ndarray, t: np.ndarray) -> np.ndarray:
        """delta y(t) = X(t) direction of the linearised solution for an initial
        perturbation ``direction`` = (delta y(-1/2), delta p), on mesh t (n, len(t))."""
        if not self.recorded:
            raise ValueError("linearize(..., record=True) is needed for perturbation()")
        direction = np.ascontiguousarray(direction, dtype=float)
        history = self.history
        if history is None:  # constant coefficients: this direction's exact grid values
            history = np.ascontiguousarray(_trajectory(self.propagator, direction, self.t.size - 1)
                                           [:, :self.n_states, None])
            direction = np.ones(1)
        # cubic interpolation errs like the Runge-Kutta solution it interpolates (~h^4 |X''''|,
        # h^4 = 6e-14 at DEFAULT_STEPS, 1.6e-11 at the continuation's 500 detection steps);
        # linear interpolation (~h^2) would add more than either
        step = (self.t[-1] - self.t[0]) / (self.t.size - 1)
        return _local_cubic(history, direction, float(self.t[0]), step, np.ascontiguousarray(t, dtype=float))

    @property
    def smallest(self) -> float:
        return float(self.singular_values[-1])

    def null_vectors(self, count: int = 1) -> np.ndarray:
        """The ``count`` right singular vectors of the smallest singular values (columns):
        perturbations (delta y(-1/2), delta p) of the nearest-to-singular directions."""
        return self.right_vectors[-count:][::-1].T

    @property
    def determinant_sign(self) -> float:
        """Sign of det M (for square M): changes at simple zeros of the smallest singular value."""
        sign, _ = np.linalg.slogdet(self.matrix)
        return float(sign)

    @property
    def signed_smallest(self) -> float:
        """sign(det M) x sigma_min: a test function that changes sign at simple singular points."""
        return self.determinant_sign * self.smallest


def linearize(solution: Solution, steps: int = DEFAULT_STEPS, record: bool = False) -> Linearization:
    """Shooting matrix of the linearised BVP about ``solution``.

    Parameters
    ----------
    solution : Solution
    steps : int
        Runge-Kutta steps on [-1/2, 1/2] (even; fixed, so that the result is smooth in the
        solution's parameters), extrapolated with steps / 2 (module docstring).
    record : bool
        Also keep the variational solution X(t) at every step (predictors along null
        directions, :meth:`Linearization.perturbation`).

    Returns
    -------
    Linearization
        The shooting matrix M (conditions x (states + unknowns)) and its SVD.

    Raises
    ------
    ValueError
        When the linearised problem is not finite along the solution.

    Examples
    --------
    >>> from rodbvp.exact.helix import Helix
    >>> from rodbvp.problems.helix_problems import force_axis_problem
    >>> from rodbvp.bvp.solve import solution_from_states
    >>> problem, (t, y, p) = force_axis_problem(Helix(alpha=0.7854, s3=1.2), "a")
    >>> lin = linearize(solution_from_states(problem, t, y, p))
    >>> lin.matrix.shape, bool(lin.smallest > 1e-3)
    ((9, 9), True)
    """
    check_steps(steps)
    problem = solution.problem
    n = problem.equations.layout.n
    full = problem.full_parameters(solution.p)
    on_mesh = solution.t[0] == T_START and solution.t[-1] == T_END  # the interpolant's nodal values
    ends = solution.y[:, [0, -1]] if on_mesh else solution(np.array([T_START, T_END]))
    _, ja, jb, jp = problem.evaluate_bc(ends[:, 0], ends[:, 1], full)
    bp = jp[:, problem.unknown_index]
    constant = constant_jacobians(solution)
    history = propagator = None
    if constant is not None:
        jac_y, jac_p, spread = constant
        generator = np.zeros((n + jac_p.shape[1],) * 2)
        generator[:n, :n], generator[:n, n:] = jac_y, jac_p
        X = expm((T_END - T_START) * generator)[:n]
        # scaling and squaring is backward stable: its forward error is about eps times the
        # condition of the exponential, ~ |Z|; the Jacobians' own spread along the solution
        # (what constant_jacobians tolerated) perturbs Z by about spread |Z|
        size = np.abs(generator).sum(axis=0).max()  # |Z|_1, the largest column sum
        correction = (np.finfo(float).eps * max(1.0, size) + spread * size) * np.abs(X)
        if record:
            t = uniform_grid(steps + 1)
            propagator = expm((T_END - T_START) / steps * generator)
    else:
        t = uniform_grid(2 * steps + 1)
        jac_y, jac_p = problem.fun_jac(t, solution(t), solution.p)
        jac_y, jac_p = np.ascontiguousarray(jac_y), np.ascontiguousarray(jac_p)
        h = (T_END - T_START) / steps
        X, history = _rk4_linear(jac_y, jac_p, h, record, 1)
        X_half, _ = _rk4_linear(jac_y, jac_p, 2.0 * h, False, 2)
        correction = (X - X_half) / RICHARDSON_DIVISOR
        X = X + correction
        t = t[::2]
    matrix = np.concatenate((ja + jb @ X[:, :n], jb @ X[:, n:] + bp), axis=1)
    if not np.isfinite(matrix).all():
        raise ValueError(f"{problem.name}: the linearised problem is not finite along this solution (the "
                         "equations are singular on it, e.g. |F| = 0 in the cylindrical formulation, where "
                         "the force axis is undefined)")
    truncation = np.abs(jb) @ np.abs(correction)
    exact = constant is not None
    if record:
        return Linearization(matrix, n, t, history, truncation, propagator, exact)
    return Linearization(matrix, n, truncation=truncation, constant_coefficients=exact)


#: Sizes of the variational grids kept (:func:`uniform_grid`): a run uses one or two step counts.
GRID_CACHE_SIZES = 16


@lru_cache(maxsize=GRID_CACHE_SIZES)
def uniform_grid(points: int) -> np.ndarray:
    """The ``points`` uniform points of [T_START, T_END], read-only, made once per size (np.linspace
    cost a tenth of a constant-coefficient linearisation)."""
    grid = np.linspace(T_START, T_END, points)
    grid.flags.writeable = False
    return grid


def constant_jacobians(solution: Solution) -> tuple[np.ndarray, np.ndarray, float] | None:
    """(A, B, spread) where A = df/dy and B = df/dp are constant along ``solution`` (``spread``:
    their largest deviation from the first node's, relative to their largest entry), else None.

    They are compared at CONSTANCY_PROBES mesh nodes first (a solution that is not constant is
    told from a few) unless the solution's node Jacobians are known already
    (:attr:`~rodbvp.bvp.solve.Solution.jacobians`, as the quintic continuous solution's
    curvatures leave them), then at every node (to CONSTANT_COEFFICIENTS_RTOL), and the interpolant
    between the nodes must be affine in t (every state constant, or growing at one rate, as
    positions and turning angles do): then the states between nodes lie on the line sampled at
    them.  Between nodes the Jacobians are not compared: at alpha = pi/64 their largest entry
    (2.5e3) moves by 1.5e-12 of itself for a change of one unit in the last place of kappa3,
    which the interpolation alone makes.  The first node's Jacobians are returned."""
    problem, mesh, y = solution.problem, solution.t, solution.y
    if mesh.size > CONSTANCY_PROBES and solution.jacobians is None:
        # distinct nodes: on a mesh of more than CONSTANCY_PROBES their spacing is at least one
        probes = np.linspace(0, mesh.size - 1, CONSTANCY_PROBES).round().astype(int)
        if not _spread(*problem.fun_jac(mesh[probes], y[:, probes], solution.p)) <= CONSTANT_COEFFICIENTS_RTOL:
            return None
    jac_y, jac_p = solution.node_jacobians()
    spread = _spread(jac_y, jac_p)
    if not (spread <= CONSTANT_COEFFICIENTS_RTOL and _affine(solution, jac_y[:, :, 0])):
        return None
    return np.array(jac_y[:, :, 0]), np.array(jac_p[:, :, 0]), spread


def _affine(solution: Solution, jacobian: np.ndarray) -> bool:
    """Whether the solution's interpolant is affine in t: every state's slope the same at every
    node, and its values on the line of that slope (the cubic Hermite interpolant of affine data
    is that line), to CONSTANT_COEFFICIENTS_RTOL of the state's size.  A slope is a sum of terms
    of the size of |A| |y| (``jacobian``: A at a node), whose round-off it carries: the shear
    rate dS2 of a helix is 0 from terms of order one, and comes out 4e-14.  A state that is 0
    carries the round-off of the arithmetic it came from, which mixes it with the others (q0 of
    a nearly straight helix in the frame layout: 2e-16 against a row size that shrinks with
    alpha): ROUNDOFF_ULPS units of the largest state's last place at least."""
    return bool(_affine_kernel(solution.t, np.ascontiguousarray(solution.y), np.ascontiguousarray(solution.slopes),
                               np.ascontiguousarray(jacobian), CONSTANT_COEFFICIENTS_RTOL,
                               ROUNDOFF_ULPS * np.finfo(float).eps))


@njit(cache=True, error_model="numpy")
def _affine_kernel(t, y, slopes, jacobian, rtol, roundoff):
    """:func:`_affine` on the nodes t, states y (n, m), their slopes and A at a node: each row
    within rtol x its size (the largest of |y|, |slope| and (|A| |y|) along it) plus roundoff x
    the largest |y| of its line y_0 + slope_0 (t - t_0), and of slope_0.  False on a NaN."""
    n, m = y.shape
    largest = 0.0
    for r in range(n):
        for j in range(m):
            largest = max(largest, abs(y[r, j]))
    for r in range(n):
        size = 0.0
        for j in range(m):
            terms = 0.0
            for c in range(n):
                terms += abs(jacobian[r, c]) * abs(y[c, j])
            size = max(size, abs(y[r, j]), abs(slopes[r, j]), terms)
        tolerance = rtol * size + roundoff * largest
        for j in range(m):
            if not (abs(slopes[r, j] - slopes[r, 0]) <= tolerance
                    and abs(y[r, j] - (y[r, 0] + slopes[r, 0] * (t[j] - t[0]))) <= tolerance):
                return False
    return True


def _spread(jac_y: np.ndarray, jac_p: np.ndarray) -> float:
    """The largest deviation of any sample (last axis) of the generator Z = [[A, B], [0, 0]] from
    the first, relative to its largest entry (one scale for both: a parameter that enters only
    the end conditions has a column of B at round-off, 1e-31 on Greenhill's rod, whose variation
    relative to itself is of order one); NaN where they are not finite."""
    return float(_spread_kernel(np.ascontiguousarray(jac_y), np.ascontiguousarray(jac_p)))


@njit(cache=True, error_model="numpy")
def _spread_kernel(jac_y, jac_p):
    """:func:`_spread` of the samples jac_y (n, n, m) and jac_p (n, k, m)."""
    scale, deviation = 0.0, 0.0
    for jac in (jac_y, jac_p):
        rows, cols, samples = jac.shape
        for r in range(rows):
            for c in range(cols):
                first = jac[r, c, 0] if samples else 0.0
                for s in range(samples):
                    value = jac[r, c, s]
                    if not np.isfinite(value):
                        return np.nan
                    scale = max(scale, abs(value))
                    deviation = max(deviation, abs(value - first))
    return deviation / scale if scale > 0 else deviation
