"""The accuracy policy: continue at the corrector tolerance that gives the loads the accuracy
asked for (``ContinuationSettings.accuracy``, with ``adapt_tol``, the default).

solve_bvp controls a residual (the collocation residual relative to the states, per mesh
interval), a number a user cannot read off the mechanics; what a user asks for is an error in
the loads and in the twist.  With ``adapt_tol``, every accepted point carries an **estimate
of its error**, and the tolerance of the next corrector is chosen from it:

* **the estimate** (Richardson): the same corrector -- the same arclength condition -- is
  solved again on the point's mesh with every other node removed, with Newton to round-off;
  where the mesh is not the bisection of that coarser one (after the refinement added an odd
  number of nodes somewhere, or a coarsening merged a lone pair of intervals), also with the
  other nodes removed, and the larger difference counts (:func:`coarse_meshes`).  On such a
  mesh the intervals pair up differently in the two, and one pairing alone can miss the error:
  at collocation order 6, on a 51-node mesh grown from a start on 3 nodes (the buckled elastica
  at P = 21.51), every other node gave 8.9e-10 where the point was 2.65e-8 from the exact
  branch, the other nodes 2.67e-8.
  solve_bvp's collocation (Lobatto IIIA, three stages) is of order 4 at the mesh nodes (a
  problem's ``collocation_order``, 6 for MIRK6), and the parameters are global unknowns of the
  same system, so halving a mesh in the asymptotic range multiplies their error by 2^4.
  solve_bvp's meshes are graded and not always in that range: on the buckled elastica (exact:
  elliptic integrals) the estimate with 2^4 - 1 came out up to 2.2 times below the distance of
  the points from the exact branch.  The error of the point is therefore taken as the
  difference of the two over 2^q - 1 with q = 3, the residual's order, the safe side of that
  range (:func:`estimate_order`; at collocation order 6, q = 5).  What is compared is u =
  (y(-L/2), p) and y(L/2): the loads at both ends (the internal force and moment, through the
  curvatures), the states at the second end (its position and rotation, which the branch tables
  report) and every unknown parameter, the continuation parameter among them, each relative to
  its size (at least the branch's scale of it,
  :class:`~rodbvp.continuation.points.BranchScales`).  With u alone, the end height of the
  buckled Greenhill rod came out 1.1e-8 from AUTO-07p's at an accuracy of 1e-8
  (benchmarks/bench_auto.py);
* **the tolerance**: the residual is O(h^3) where the error is O(h^4), so the error goes as
  tol^(4/3), and the next tolerance is tol (target / error)^(3/4) (at collocation order 6,
  O(h^5) and O(h^6): the power 5/6) with the target a
  ACCURACY_SAFETY-th of ``accuracy``, moved by at most TOL_CHANGE per point and kept between
  TIGHTEST_TOL and ``tol`` (the first corrector's tolerance is the loosest).  A point whose
  estimate exceeds ``accuracy`` is corrected again at the tighter tolerance (ACCURACY_RETRIES
  times at most; then it is kept, with a branch warning).

On a branch that the discretisation represents exactly (a helix or a straight rod in their
frames) the estimate is round-off and the tolerance stays at ``tol``: the accepted points are
solved to round-off anyway (:func:`~rodbvp.continuation.step.correct`).  Looser
than that would buy nothing there and costs near branch points: measured on the helix of
alpha = 0.04 (problem (a)), correctors at 1e-4 converged off the helix next to its family III
BP and the located BP moved by 3e-8.  The special points are located by correctors at the
tightest tolerance of the points around them
(:meth:`~rodbvp.continuation.settings.ContinuationSettings.location_tol`); locating at
``accuracy`` instead gave the same points to 3.5e-10 on the anisotropic run
(continuation_runs/anisotropic_helix.toml) and took 3.5 times as long (128 s against 36 s).
"""

from __future__ import annotations

import numpy as np

from rodbvp.bvp.collocation import MeshNewtonResult, newton_on_mesh
from rodbvp.bvp.problem import DEFAULT_COLLOCATION_ORDER
from rodbvp.bvp.schemes import RESIDUAL_ORDERS, halving_growth
from rodbvp.bvp.solve import Solution, solve
from rodbvp.continuation.arclength import ArclengthProblem, point_vector
from rodbvp.continuation.points import BranchScales


def estimate_order(collocation_order: int) -> int:
    """The order the error estimate assumes between a mesh and its halving (module docstring):
    the residual's (:data:`rodbvp.bvp.schemes.RESIDUAL_ORDERS`: 3 for solve_bvp's collocation of
    order 4, 5 at order 6), one below the collocation's, on the safe side of graded meshes."""
    return RESIDUAL_ORDERS[collocation_order]


#: The tolerance aims at accuracy / ACCURACY_SAFETY, so that the next point, a little
#: further along, still meets ``accuracy``.
ACCURACY_SAFETY = 4.0
#: The factor by which the tolerance may change from one point to the next.
TOL_CHANGE = 10.0
#: The tightest tolerance the policy chooses: solve_bvp's meshes grow as tol^(-1/3), so 1e-10
#: already takes ~20x the nodes of 1e-6 (at order 6 as tol^(-1/5): ~6x); the loosest is the
#: settings' tol.
TIGHTEST_TOL = 1e-10
#: Corrections of one point at tighter tolerances before it is kept above ``accuracy``.
ACCURACY_RETRIES = 3
#: A mesh bisects another where each of its added nodes lies within this fraction of the
#: coarse interval from its middle (:func:`bisects`; linspace meshes and their midpoint
#: refinements meet it to round-off).
BISECTION_RTOL = 1e-9


def coarse_mesh(t: np.ndarray) -> np.ndarray:
    """Every other node of ``t``, both ends kept."""
    coarse = t[::2]
    return coarse if coarse[-1] == t[-1] else np.append(coarse, t[-1])


def bisects(t: np.ndarray, coarse: np.ndarray) -> bool:
    """Whether the mesh ``t`` is ``coarse`` with every interval cut in half (each of its other
    nodes within BISECTION_RTOL of the interval's middle)."""
    if t.size != 2 * coarse.size - 1:
        return False
    middles = 0.5 * (coarse[1:] + coarse[:-1])
    return bool(np.all(np.abs(t[1::2] - middles) <= BISECTION_RTOL * np.diff(coarse)))


def coarse_meshes(t: np.ndarray) -> list[np.ndarray]:
    """The meshes the estimate compares with (module docstring): every other node of ``t``
    (:func:`coarse_mesh`), and where ``t`` is not its bisection, the other nodes too (both
    ends added): on a mesh refined here and there the intervals pair up differently in the two."""
    even = coarse_mesh(t)
    if bisects(t, even):
        return [even]
    odd = np.concatenate([t[:1], t[1:-1:2], t[-1:]])
    return [even, odd]


def error_estimate(problem: ArclengthProblem, solution: Solution, scales: BranchScales, tol: float) -> float:
    """The estimated relative error of ``solution`` (a corrector of ``problem`` at ``tol``) in
    (y(-L/2), p) and y(L/2): its largest difference from the correctors on the
    :func:`coarse_meshes` over 2^q - 1, q = :func:`estimate_order` (inf when neither Newton nor
    solve_bvp converges on one of them)."""
    n = solution.y.shape[0]
    fine = np.concatenate([point_vector(solution.y, solution.p), solution.y[:, -1]])
    size = np.maximum(np.abs(fine), 1.0 / np.concatenate([scales.weights, scales.weights[:n]]))
    difference = 0.0
    for mesh in coarse_meshes(solution.t):
        coarse = _coarse_corrector(problem, solution, mesh, tol)
        if coarse is None:
            return np.inf
        approximate = np.concatenate([point_vector(coarse.y, coarse.p), coarse.y[:, -1]])
        difference = max(difference, float(np.max(np.abs(fine - approximate) / size)))
    return difference / (2 ** estimate_order(problem.collocation_order) - 1)


def _coarse_corrector(problem: ArclengthProblem, solution: Solution, mesh: np.ndarray,
                      tol: float) -> MeshNewtonResult | Solution | None:
    """The collocation solution of ``problem`` on ``mesh`` from ``solution``, to round-off (the
    Newton result or a Solution), or None where it does not converge.  Whether that mesh is fine
    enough for tol is not the question: a mesh too coarse gives a large estimate, as it should."""
    guess = (mesh, solution(mesh), solution.p)
    coarse = newton_on_mesh(problem, *guess)
    if not coarse.singular and coarse.at_roundoff:
        return coarse
    # the checked solve, whose fallback is solve_bvp's damped Newton (a failure there is no
    # estimate); rare: it retries this Newton first
    coarse = solve(problem, guess, tol=tol * halving_growth(problem.collocation_order), fixed_mesh=True,
                   roundoff=True)
    return coarse if coarse.converged else None


def next_tolerance(tol: float, error: float, accuracy: float, loosest: float,
                   collocation_order: int = DEFAULT_COLLOCATION_ORDER) -> float:
    """The corrector tolerance after a point of estimated ``error`` corrected at ``tol``, in
    [TIGHTEST_TOL, ``loosest``] (the error goes as tol^(collocation order / residual order))."""
    target = accuracy / ACCURACY_SAFETY
    if not error >= 0.0:  # nan: no estimate
        error = np.inf
    exponent = RESIDUAL_ORDERS[collocation_order] / collocation_order
    factor = TOL_CHANGE if error == 0.0 else (target / error) ** exponent
    factor = float(np.clip(factor, 1.0 / TOL_CHANGE, TOL_CHANGE))
    return float(np.clip(tol * factor, TIGHTEST_TOL, max(loosest, TIGHTEST_TOL)))


def meet_accuracy(problem: ArclengthProblem, solution: Solution, tol: float, scales: BranchScales,
                  accuracy: float, max_nodes: int) -> tuple[Solution, float, float]:
    """(the solution, the tolerance it was corrected at, its estimated error): ``solution``
    (a corrector of ``problem`` at ``tol``) itself when its error is within ``accuracy``, else
    corrected again from it at tighter tolerances (ACCURACY_RETRIES at most, adaptive mesh)."""
    error = error_estimate(problem, solution, scales, tol)
    for _ in range(ACCURACY_RETRIES):
        if error <= accuracy or tol <= TIGHTEST_TOL:
            break
        tighter = max(min(next_tolerance(tol, error, accuracy, tol, problem.collocation_order), tol / ACCURACY_SAFETY),
                      TIGHTEST_TOL)
        refined = solve(problem, solution, tol=tighter, max_nodes=max_nodes, roundoff=True)
        if not refined.converged:
            break
        solution, tol = refined, tighter
        error = error_estimate(problem, solution, scales, tol)
    return solution, tol, error
