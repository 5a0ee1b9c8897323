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

import numpy as np

from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem
from rodbvp.bvp.solve import CHECK_POINTS, Solution, solve
from rodbvp.continuation.arclength import ArclengthProblem
from rodbvp.continuation.points import BranchScales, Point

#: A corrector may grow the mesh by at most this factor before the step is rejected: one
#: that needs many more nodes than its predictor has gone astray (the step was too long).
MESH_GROWTH_LIMIT = 2
#: Growth of the collocation residual when the mesh is halved (third order), and the
#: fraction of the tolerance the coarsened residual may reach.
COARSENING_GAIN = 8.0
COARSENING_SAFETY = 0.5


def coarsened_mesh(solution: Solution, tol: float, base_nodes: int) -> np.ndarray:
    """The solution's mesh with nodes removed where the residual leaves room.

    solve_bvp only ever adds nodes; after a hard stretch of branch the mesh would stay
    dense for the rest of it.  Merging two neighbouring intervals doubles the local
    step, which multiplies their collocation residual by about 2^3; the node between
    two intervals is dropped when both their residuals stay below COARSENING_SAFETY
    x tol after that growth.  Every other node at most is dropped, so the mesh at most
    halves per step, and never below ``base_nodes``.
    """
    t = solution.t
    residuals = solution.interval_residuals
    if residuals is None or t.size <= base_nodes:
        return t
    room = residuals * COARSENING_GAIN < COARSENING_SAFETY * tol
    keep = np.ones(t.size, dtype=bool)
    mergeable = np.flatnonzero(room[:-1] & room[1:]) + 1  # interior nodes between two roomy intervals
    # in each run of consecutive candidates drop every other node, from the run's first
    run_start = np.maximum.accumulate(np.where(np.diff(mergeable, prepend=-2) != 1, mergeable, 0))
    mergeable = mergeable[(mergeable - run_start) % 2 == 0]
    keep[mergeable[:t.size - base_nodes]] = False
    return t[keep]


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
    y = sol(mesh) + ds * point.linearization.perturbation(step, mesh)
    p = sol.p + ds * step[sol.y.shape[0]:]
    if previous is not None:
        behind = -float(direction @ scales.scaled(previous.u - point.u))
        if behind > 0.0:
            # u(-h) = u + (-h) t + h^2 a  =>  a = (u_previous - u + h t) / h^2
            back = (previous.solution(mesh) - sol(mesh) + behind * point.linearization.perturbation(step, mesh))
            y = y + (ds / behind) ** 2 * back
            p = p + (ds / behind) ** 2 * (previous.solution.p - sol.p + behind * step[sol.y.shape[0]:])
    return mesh, y, p


def correct(extended: BoundaryValueProblem, origin: Point, direction: np.ndarray, ds: float,
            scales: BranchScales, tol: float, max_nodes: int,
            guess: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
            previous: Point | None = None) -> Solution:
    """The corrector from ``origin`` along the unit scaled ``direction`` at arclength ``ds``,
    solved to round-off.

    Without a ``guess`` the predictor of :func:`predict` (quadratic through ``previous`` when
    given) on the origin's mesh, coarsened where the residual leaves room, which may grow by
    MESH_GROWTH_LIMIT; with one (t, y, p) the collocation equations are solved on its mesh as
    it is (the fixed-mesh correctors of special-point location).
    """
    fixed = guess is not None
    if guess is None:
        mesh = coarsened_mesh(origin.solution, tol, scales.base_nodes)
        guess = predict(origin, direction, ds, scales, mesh, previous)
    problem = ArclengthProblem(extended, origin.u, scales.weights * direction, ds)
    nodes = min(max_nodes, MESH_GROWTH_LIMIT * guess[0].size)
    solution = solve(problem, guess, tol=tol, max_nodes=nodes, fixed_mesh=fixed, roundoff=True)
    solution.problem = extended
    return solution


def step_offset(origin: Point, new: Point, direction: np.ndarray, ds: float,
                scales: BranchScales) -> float:
    """How far ``new`` lies from the line u_origin + s W^-1 direction, relative to ``ds``:
    the larger of the offset of u = (y(-1/2), p) and that of the states along the rod
    (max over a grid, so that a jump with the same end values is seen too)."""
    n = origin.solution.y.shape[0]
    secant = scales.scaled(new.u - origin.u)
    offset_u = np.linalg.norm(secant - (secant @ direction) * direction)
    t = np.linspace(T_START, T_END, CHECK_POINTS // 10)
    along = float(secant @ direction)
    predicted = origin.solution(t) + along * origin.linearization.perturbation(direction / scales.weights, t)
    weights = scales.weights[:n, None]
    offset_y = np.abs(weights * (new.solution(t) - predicted)).max()
    return float(max(offset_u, offset_y) / abs(ds))


def trivial_offset(solution: Solution, scales: BranchScales) -> float:
    """Distance of ``solution`` from the problem's trivial solution at its parameters, in the
    branch's scaled coordinates (max over the states along the rod and the unknowns)."""
    problem = solution.problem
    trivial = problem.trivial(solution.parameters)
    t = np.linspace(T_START, T_END, CHECK_POINTS // 10)
    n = solution.y.shape[0]
    offset = np.abs(scales.weights[:n, None] * (solution(t) - trivial.states(t))).max()
    for i, name in enumerate(problem.unknowns):
        if name in trivial.unknowns:
            offset = max(offset, scales.weights[n + i] * abs(solution.p[i] - trivial.unknowns[name]))
    return float(offset)


#: Relative step of the central difference of the trivial solution in the parameter
#: (:func:`trivial_tangent`): its error ~ step^2, round-off ~ eps / step, both ~1e-10.
TRIVIAL_TANGENT_STEP = 1e-5


def trivial_tangent(solution: Solution, scales: BranchScales) -> np.ndarray | None:
    """The unit tangent, in the branch's scaled coordinates, of the problem's trivial branch at
    the parameters of ``solution`` (a solution of the extended problem, whose last unknown is
    the continuation parameter), by a central difference in the parameter; None where the
    trivial solution does not give every unknown or is undefined next to these parameters."""
    problem = solution.problem
    parameters = solution.parameters
    name = problem.unknowns[-1]
    value = parameters[name]
    step = TRIVIAL_TANGENT_STEP * max(1.0, abs(value))

    def u(at: float) -> np.ndarray:
        trivial = problem.trivial({**parameters, name: at})
        unknowns = [trivial.unknowns[other] for other in problem.unknowns[:-1]]
        return np.concatenate([trivial.states(np.array([T_START]))[:, 0], unknowns, [at]])

    try:
        difference = scales.scaled(u(value + step) - u(value - step))
    except (KeyError, ValueError, ArithmeticError):
        return None
    norm = np.linalg.norm(difference)
    return difference / norm if np.isfinite(norm) and norm > 0 else None
