"""One pseudo-arclength step: predict, correct, and check that the corrector stayed on the
branch (Keller's method with the endpoint arclength condition of
:mod:`rodbvp.continuation.arclength`).

The predictor is the tangent step u + ds W^-1 t, its states y(t) + ds X(t) W^-1 t from the
variational solution X recorded at the point.  The corrector solves the collocation equations
with the arclength condition (W t).(W (u - u_ref)) = ds to round-off (``solve(...,
roundoff=True)``): solve_bvp stops Newton at residuals ~ tol, and near a branch point a
corrector stopped at residual r lies ~ r / sigma off the branch along the bifurcation mode; at
a transcritical point that moves the BP test at first order, enough to flip its sign at a point
0.006 from the root (problem (c) at alpha = pi/64, where every singular value is small).  A
corrector that converges may still have left the branch: near a branch point another branch
passes close by, and a long step can land on it. :func:`step_offset` measures how far a
corrected point lies from the tangent line it was predicted on, in the branch's scaled
coordinates; on a smooth branch that offset is the branch's curvature times ds^2 / 2, so the
secant turns from the tangent by about half the tangent's own turn, and an offset above ds
tan(max_turn) is a jump.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.optimize import root_scalar

from rodbvp.bvp.problem import T_END, T_START, TRIVIAL_MESSAGE, BoundaryValueProblem, TrivialState
from rodbvp.bvp.schemes import halving_growth
from rodbvp.bvp.solve import Solution, solution_from_states, solve
from rodbvp.continuation.arclength import ArclengthProblem, point_vector
from rodbvp.continuation.points import BranchScales, Point

#: A corrector may grow the mesh by at most this factor before the step is rejected: one
#: that needs many more nodes than its predictor has gone astray (the step was too long).  Not
#: the first step of a switched branch (:func:`correct`): the bifurcation mode it follows was
#: never resolved on the parent's mesh, and from a helix's or a straight rod's (exact on a few
#: nodes) the step was halved 4-11 times and the branch crawled, or ended at ds_min.
MESH_GROWTH_LIMIT = 2
#: The fraction of the tolerance the coarsened residual may reach.
COARSENING_SAFETY = 0.5
#: Nodes of the mesh that carries a state exact on every mesh (:func:`step_mesh`): its two
#: ends and the middle.  One interval would do for the equations; three nodes is the smallest
#: mesh the test suite starts the straight elastica from and switches off it
#: (tests/test_accuracy.py).  On the straight elastica's branch the correctors, their checks
#: and the segments' correctors at the BPs cost a third less than on the start's 101 nodes
#: (benchmarks/bench_auto.py at collocation order 4: 73 against 58-60 ms for P 0 -> 100).
EXACT_STATE_NODES = 3


def coarsened_mesh(solution: Solution, tol: float, base_nodes: int) -> np.ndarray:
    """The solution's mesh with nodes removed where the residual leaves room.

    solve_bvp only ever adds nodes; after a hard stretch of branch the mesh would stay
    dense for the rest of it.  Merging two neighbouring intervals doubles the local
    step, which multiplies their collocation residual by about 2^3 (2^5 at collocation order
    6: :data:`~rodbvp.bvp.schemes.RESIDUAL_ORDERS`); the node between two intervals is
    dropped when both their residuals stay below COARSENING_SAFETY x tol after that growth.
    Every other node at most is dropped, so the mesh at most halves per step, and never below
    ``base_nodes``.
    """
    t = solution.t
    residuals = solution.rms_residuals
    if residuals is None or t.size <= base_nodes:
        return t
    gain = halving_growth(solution.problem.collocation_order)
    room = residuals * gain < COARSENING_SAFETY * tol
    keep = np.ones(t.size, dtype=bool)
    mergeable = np.flatnonzero(room[:-1] & room[1:]) + 1  # interior nodes between two roomy intervals
    # in each run of consecutive candidates drop every other node, from the run's first
    run_start = np.maximum.accumulate(np.where(np.diff(mergeable, prepend=-2) != 1, mergeable, 0))
    mergeable = mergeable[(mergeable - run_start) % 2 == 0]
    keep[mergeable[:t.size - base_nodes]] = False
    return t[keep]


def exact_state_mesh(t: np.ndarray) -> np.ndarray:
    """The mesh a state exact on every mesh is carried on: EXACT_STATE_NODES nodes of t, its ends
    and its middle node."""
    if t.size <= EXACT_STATE_NODES:
        return t
    return t[np.linspace(0, t.size - 1, EXACT_STATE_NODES).round().astype(int)]


def step_mesh(origin: Point, tol: float, base_nodes: int, bounded_growth: bool = True) -> np.ndarray:
    """The mesh a step from ``origin`` is predicted on.

    * A symmetric state (:attr:`~rodbvp.continuation.points.Point.symmetric`: the straight rod,
      the helix in its frame) solves the collocation equations exactly on any mesh, and its
      branch stays such a state up to its branch points, where the step continues along it:
      :func:`exact_state_mesh`.  Its test functions come from the matrix exponential,
      independent of the mesh.
    * Otherwise the origin's mesh, coarsened where the residual leaves room
      (:func:`coarsened_mesh`, never below ``base_nodes``).
    * The first step of a switched branch (not ``bounded_growth``) starts on at least
      ``base_nodes`` uniform nodes, as it did from the symmetric state's own mesh before that
      was cut to three nodes: its predictor carries the bifurcation mode, of which three nodes
      keep three samples.
    """
    t = origin.solution.t
    if origin.symmetric and bounded_growth:
        mesh = exact_state_mesh(t)
    else:
        mesh = coarsened_mesh(origin.solution, tol, base_nodes)
    if not bounded_growth and mesh.size < base_nodes:
        mesh = np.linspace(t[0], t[-1], base_nodes)
    return mesh


def predict(point: Point, direction: np.ndarray, ds: float, scales: BranchScales,
            mesh: np.ndarray, previous: Point | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, y, p) on ``mesh`` of the step ds along the unit scaled ``direction`` from ``point``.

    The tangent predictor u + ds W^-1 direction, its states from the variational solution
    recorded at ``point``; with the ``previous`` point of the branch, plus the quadratic term
    that makes the prediction pass through it too (u(-h) = u_previous, h its arclength behind
    along the direction): the error drops from O(ds^2) to O(ds^3).  On a trivial branch that is
    a polynomial of degree two in its parameter (a helix in its Frenet frame) the prediction
    is exact, and near a branch point, where another branch passes within ~ds, a corrector
    started that close stays on the branch it follows.
    """
    sol = point.solution
    step = direction / scales.weights
    states, along = sol(mesh), point.linearization.perturbation(step, mesh)
    y = states + ds * along
    p = sol.p + ds * step[sol.y.shape[0]:]
    if previous is not None:
        behind = -float(direction @ scales.scaled(previous.u - point.u))
        if behind > 0.0:
            # u(-h) = u + (-h) t + h^2 a  =>  a = (u_previous - u + h t) / h^2
            back = previous.solution(mesh) - states + behind * along
            y = y + (ds / behind) ** 2 * back
            p = p + (ds / behind) ** 2 * (previous.solution.p - sol.p + behind * step[sol.y.shape[0]:])
    return mesh, y, p


def correct(extended: BoundaryValueProblem, origin: Point, direction: np.ndarray, ds: float,
            scales: BranchScales, tol: float, max_nodes: int,
            guess: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
            previous: Point | None = None, trivial: bool = False, bounded_growth: bool = True) -> Solution:
    """The corrector from ``origin`` along the unit scaled ``direction`` at arclength ``ds``,
    solved to round-off.

    Without a ``guess`` the predictor of :func:`predict` (quadratic through ``previous`` when
    given) on the mesh of :func:`step_mesh`, which may grow by MESH_GROWTH_LIMIT (without
    ``bounded_growth`` up to ``max_nodes``: the first step of a switched branch, whose predictor
    carries a mode the parent branch's mesh was never refined for); with one (t, y, p) the
    collocation equations are solved on its mesh as it is (the fixed-mesh correctors of
    special-point location).  With ``trivial`` (a branch held to the trivial branch) the
    :func:`trivial_corrector` on that mesh, where it has one.
    """
    fixed = guess is not None
    if trivial:
        exact = trivial_corrector(extended, origin, direction, ds, scales, tol,
                                  origin.solution.t if guess is None else guess[0])
        if exact is not None:
            return exact
    if guess is None:
        guess = predict(origin, direction, ds, scales, step_mesh(origin, tol, scales.base_nodes, bounded_growth),
                        previous)
    problem = ArclengthProblem(extended, origin.u, scales.weights * direction, ds)
    nodes = min(max_nodes, MESH_GROWTH_LIMIT * guess[0].size) if bounded_growth else max_nodes
    solution = solve(problem, guess, tol=tol, max_nodes=nodes, fixed_mesh=fixed, roundoff=True)
    solution.problem = extended
    return solution


#: Points of the uniform grid along the rod on which a corrector's offsets are measured
#: (:func:`step_offset`, :func:`trivial_offset`): a jump to another branch, or off the trivial
#: one, is a change of shape along the whole rod, not within one mesh interval.
OFFSET_POINTS = 200
_OFFSET_GRID = np.linspace(T_START, T_END, OFFSET_POINTS)


def step_offset(origin: Point, new: Point, direction: np.ndarray, ds: float,
                scales: BranchScales) -> float:
    """How far ``new`` lies from the line u_origin + s W^-1 direction, relative to ``ds``:
    the larger of the offset of u = (y(-1/2), p) and that of the states along the rod
    (max over a grid, so that a jump with the same end values is seen too).  ``direction``
    may also be a matrix of orthonormal columns (scaled): the offset is then from the plane
    (or space) through u_origin that they span."""
    n = origin.solution.y.shape[0]
    basis = direction.reshape(direction.shape[0], -1)
    secant = scales.scaled(new.u - origin.u)
    along = basis @ (basis.T @ secant)  # the secant's part in the line or plane
    offset_u = np.linalg.norm(secant - along)
    t = _OFFSET_GRID
    predicted = origin.solution(t) + origin.linearization.perturbation(along / scales.weights, t)
    weights = scales.weights[:n, None]
    offset_y = np.abs(weights * (new.solution(t) - predicted)).max()
    return float(max(offset_u, offset_y) / abs(ds))


def trivial_offset(solution: Solution, scales: BranchScales) -> float:
    """Distance of ``solution`` from the problem's trivial solution at its parameters, in the
    branch's scaled coordinates (max over the states along the rod and the unknowns)."""
    problem = solution.problem
    trivial = problem.trivial(solution.parameters)
    t = _OFFSET_GRID
    n = solution.y.shape[0]
    offset = np.abs(scales.weights[:n, None] * (solution(t) - trivial.states(t))).max()
    for i, name in enumerate(problem.unknowns):
        if name in trivial.unknowns:
            offset = max(offset, scales.weights[n + i] * abs(solution.p[i] - trivial.unknowns[name]))
    return float(offset)


#: Relative step of the central difference of the trivial solution in the parameter
#: (:func:`trivial_tangent`): its error ~ step^2, round-off ~ eps / step, both ~1e-10; also the
#: secant's second start in :func:`trivial_corrector`.
TRIVIAL_TANGENT_STEP = 1e-5
#: The secant's tolerance in the parameter (relative) in :func:`trivial_corrector`: round-off.
TRIVIAL_XTOL = 4 * np.finfo(float).eps
#: Its iterations at most: the condition is linear in the parameter on a straight rod and smooth
#: on a helix, where two to four reach round-off.
TRIVIAL_ITERATIONS = 10
#: A trivial solution is the corrector only where every check of it (ODE and end-condition
#: residuals, first-integral drifts, |q| = 1) is below this, two orders inside the accuracy
#: policy's 1e-8, whatever the corrector tolerance would let pass (at 1e-6: 1e-3).  The exact
#: helices meet it with room (2.7e-13 at alpha = pi/4, 2.3e-13 at pi/128, 7.6e-12 at pi/1024,
#: over problems (a)-(c) and s3 up to 8); a straight rod under a tension 1e-6 off does not (its
#: end condition misses by 5e-6).
TRIVIAL_RESIDUAL = 1e-10
#: How far (in the branch's scaled parameter, in units of |ds|) the trivial corrector's
#: parameter may lie from the origin's: a step of scaled length ds moves it by at most about ds
#: (by ds / cos(turn) along a secant that turns from the tangent); a root farther off belongs
#: to no step of this length.
TRIVIAL_REACH = 2.0


def trivial_tangent(solution: Solution, scales: BranchScales) -> np.ndarray | None:
    """The unit tangent, in the branch's scaled coordinates, of the problem's trivial branch at
    the parameters of ``solution`` (a solution of the extended problem, whose last unknown is
    the continuation parameter), by a central difference in the parameter; None where the
    trivial solution does not give every unknown or is undefined next to these parameters."""
    problem, parameters = solution.problem, solution.parameters
    value = parameters[problem.unknowns[-1]]
    step = TRIVIAL_TANGENT_STEP * max(1.0, abs(value))
    try:
        difference = scales.scaled(_trivial_u(problem, parameters, value + step)
                                   - _trivial_u(problem, parameters, value - step))
    except (KeyError, ValueError, ArithmeticError):
        return None
    norm = np.linalg.norm(difference)
    return difference / norm if np.isfinite(norm) and norm > 0 else None


def _trivial_unknowns(problem: BoundaryValueProblem, parameters: Mapping[str, float],
                      value: float) -> tuple[TrivialState, np.ndarray]:
    """The trivial solution of the extended ``problem`` at ``parameters`` with its continuation
    parameter (the last unknown) at ``value``, and its unknowns p; KeyError where it does not
    give every unknown."""
    trivial = problem.trivial({**parameters, problem.unknowns[-1]: value})
    return trivial, np.array([trivial.unknowns[other] for other in problem.unknowns[:-1]] + [value])


def _trivial_u(problem: BoundaryValueProblem, parameters: Mapping[str, float], value: float) -> np.ndarray:
    """u = (y(-1/2), p) of the trivial solution at ``value`` of the continuation parameter."""
    trivial, p = _trivial_unknowns(problem, parameters, value)
    return point_vector(trivial.states(np.array([T_START])), p)


def trivial_corrector(extended: BoundaryValueProblem, origin: Point, direction: np.ndarray, ds: float,
                      scales: BranchScales, tol: float, mesh: np.ndarray) -> Solution | None:
    """The corrector on a branch held to the problem's trivial branch (``stay_on_trivial``): the
    trivial solution at the parameter where the arclength condition (W direction).(u - u_origin)
    = ds holds (secant iterations from the tangent's prediction, to round-off), its states on
    ``mesh``, checked like every corrector (:func:`~rodbvp.bvp.solve.solution_from_states`).

    The trivial states are exact on any mesh in the frame where they are constant (SPEC section
    4), so the point is exact to round-off, where Newton's would carry its round-off amplified
    along the bifurcation mode near a branch point (1e-9 of the helix at alpha = pi/64 next to
    its critical twists); and it costs a few evaluations of a closed form.  None (Newton then
    corrects) where the trivial solution does not give every unknown, the condition has no root
    within TRIVIAL_REACH |ds| of the origin in the scaled parameter, or the states miss
    TRIVIAL_RESIDUAL in any check -- a wrong closed form, or a right one in a frame where it is
    not constant, whose cubic interpolant between the nodes is not exact (the twisted straight
    rod in the material frame, its quaternion turning at kappa3: ODE residual 3e-11 at twist
    0.5, 4e-8 at 3 and 2e-6 at 8 on 101 nodes, so that only its first stretch is taken)."""
    condition = ArclengthProblem(extended, origin.u, scales.weights * direction, ds).condition
    parameters = origin.solution.parameters
    predicted = origin.parameter + ds * direction[-1] / scales.weights[-1]
    try:
        root = root_scalar(lambda value: condition(_trivial_u(extended, parameters, value)), method="secant",
                           x0=predicted, x1=predicted + TRIVIAL_TANGENT_STEP * max(1.0, abs(predicted)),
                           xtol=TRIVIAL_XTOL * max(1.0, abs(predicted)), maxiter=TRIVIAL_ITERATIONS)
        reach = TRIVIAL_REACH * abs(ds) / scales.weights[-1]
        if not (root.converged and np.isfinite(root.root) and abs(root.root - origin.parameter) <= reach):
            return None
        trivial, p = _trivial_unknowns(extended, parameters, root.root)
        solution = solution_from_states(extended, mesh, trivial.states(mesh), p, tol)
    except (KeyError, ValueError, ArithmeticError):
        return None
    if not (solution.converged and max(solution.diagnostics.values()) <= TRIVIAL_RESIDUAL):
        return None
    solution.message, solution.closed_form = TRIVIAL_MESSAGE, True
    return solution
