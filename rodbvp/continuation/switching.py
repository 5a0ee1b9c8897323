"""Branch switching at a branch point.

The kernel of the shooting matrix at a BP contains the branch tangent; its part transverse to
the tangent is the direction of the new branch.  For a double kernel (rotational symmetry)
the transverse part is two-dimensional and both directions are copies of each other under
the symmetry: we switch along the first.  Each sense starts one new branch at the BP, with
the parent's coordinate scales and amplitude reference.

A new branch may be continued in another formulation of the same states and parameters --
one whose phase condition fixes a symmetry that makes every point of the bifurcated branch
singular (e.g. :func:`~rodbvp.problems.straight_rod.greenhill` with ``fix_rotation``); the
direction is then taken from its kernel at the BP.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rodbvp.bvp.linearized import sign_fixed
from rodbvp.bvp.locate import gap_dimension
from rodbvp.bvp.problem import BoundaryValueProblem
from rodbvp.bvp.solve import Solution
from rodbvp.continuation.analysis import null_space
from rodbvp.continuation.points import Branch, BranchScales, Point
from rodbvp.continuation.settings import ContinuationSettings


def branch_tangent(branch: Branch, point: Point) -> np.ndarray:
    """The parent branch's unit direction at ``point`` (the secant of its neighbours), scaled."""
    index = branch.index_of(point)
    around = branch.points[max(index - 1, 0):index + 2]
    if len(around) < 2:
        return point.tangent
    # the neighbours' secant; at an end of the branch (a BP that ended it) the last step's
    secant = branch.scales.scaled(around[-1].u - around[0].u)
    return secant / np.linalg.norm(secant)


def bifurcation_direction(bp: Point, tangent: np.ndarray, scales: BranchScales, dimension: int) -> np.ndarray:
    """The unit direction of the kernel at ``bp`` most transverse to ``tangent``, oriented so
    that its largest component (in the branch's scaled coordinates) is positive.

    A singular vector's sign is arbitrary, and LAPACK's flips with the last bits of the matrix:
    without an orientation, sense +1 of one run was sense -1 of another whose arithmetic
    differed by round-off (the two bifurcated branches of continuation_runs/pinned_helix.toml
    and helix_family_II.toml swapped numbers) (:func:`~rodbvp.bvp.linearized.sign_fixed`)."""
    kernel = null_space(bp, scales, max(dimension, 1))
    transverse = kernel - np.outer(tangent, tangent @ kernel)
    u, _, _ = np.linalg.svd(transverse, full_matrices=False)
    return sign_fixed(u[:, 0])


def switch(engine, branch: Branch, point: Point, senses: Sequence[float] = (1.0, -1.0),
           problem: BoundaryValueProblem | None = None,
           settings: ContinuationSettings | None = None) -> list[Branch]:
    """Continue the bifurcated branches at the BP ``point`` of ``branch``, one per sense.

    Parameters
    ----------
    engine : Continuation
        The engine ``branch`` was computed with.
    branch, point : Branch, Point
        The parent branch and one of its BPs.
    senses : sequence of float
        +1 and/or -1: the two ways along the bifurcation direction.
    problem : BoundaryValueProblem, optional
        Another formulation to continue the new branches in (a phase condition).
    settings : ContinuationSettings, optional
        Settings of the new branches (default: the engine's).

    Returns
    -------
    list of Branch
        The new branches (a sense whose first step never converges gives none).
    """
    from rodbvp.continuation.engine import Continuation

    settings = engine.settings if settings is None else settings
    other = Continuation(problem if problem is not None else engine.problem, engine.parameter, settings,
                         engine.writer, ids=engine.ids, observers=engine.observers)
    start = Solution(other.extended, point.solution.t, point.solution.y, point.solution.p,
                     diagnostics=point.solution.diagnostics)
    scales = branch.scales
    if problem is None:
        bp, dimension = point, point.kernel_dimension
    else:
        # the kernel in the other formulation (a phase condition may have made it simple)
        bp = other.analyse(start, point.tangent, scales)
        _, sigma, _ = np.linalg.svd(bp.linearization.matrix / scales.weights)
        dimension = max(gap_dimension(sigma), 1)
    direction = bifurcation_direction(bp, branch_tangent(branch, point), scales, dimension)
    branches = []
    for sense in senses:
        new = other.run(start, initial_tangent=sense * direction, origin=(branch.id, point.label), parent=branch)
        if len(new.points) == 1:
            other.warn(new, f"no step away from the BP at {point.parameter:.10g} converged ({new.stop_reason})")
        branches.append(new)
    return branches
