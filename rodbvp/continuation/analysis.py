"""The analysis of a point on a branch: its tangent and test functions.

At a solution of the extended problem (the continuation parameter an unknown, one condition
short) the shooting matrix M (c x (c+1), :func:`~rodbvp.bvp.linearized.linearize`) is taken in
the branch's scaled coordinates v = W u.  Then

* the tangent is the null vector of M (its last right singular vector), oriented along
  the previous tangent (or by the requested sense of the parameter at a start).  A start on a
  branch point has a kernel plane (a second singular value vanishes): there the tangent is the
  direction of the plane in which the parameter moves fastest (:func:`start_tangent`);
* the fold test is the tangent's parameter component (it changes sign at an LP);
* the branch-point test is sign(det A) sigma_min(A) for the bordered matrix A = [M; tangent],
  which is regular at folds and singular at branch points, where its sign changes (a simple
  BP); a symmetry-induced double kernel leaves the sign unchanged and shows as a V-shaped
  minimum of sigma_min(A);
* the singular values of A are kept whole: a located branch point is confirmed, and its
  kernel dimension counted, by comparing each of them with its values at the neighbouring
  points (:mod:`rodbvp.continuation.events`), a scale every problem carries with it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from rodbvp.bvp.linearized import linearize
from rodbvp.bvp.locate import gap_dimension
from rodbvp.bvp.solve import Solution
from rodbvp.continuation.points import BranchScales, Point


def oriented(vector: np.ndarray, previous: np.ndarray | None, orientation: float = 1.0) -> np.ndarray:
    """``vector`` with the sign that continues ``previous`` (or, without one, that makes its
    parameter component have the sign of ``orientation``)."""
    if previous is not None:
        return vector * np.sign(vector @ previous or 1.0)
    return vector * orientation * np.sign(vector[-1] or 1.0)


def kernel_plane(singular_values: np.ndarray) -> bool:
    """Whether the scaled shooting matrix (c x (c + 1), singular values largest first) has a
    kernel of dimension two: its smallest singular value lies a gap of CONFIRM_RATIO below the
    next (:func:`~rodbvp.bvp.locate.gap_dimension`) -- a branch point."""
    return gap_dimension(singular_values, largest=1) > 0


def start_tangent(singular_values: np.ndarray, right_vectors: np.ndarray, orientation: float) -> np.ndarray:
    """The tangent at a start, where no previous tangent orients it: the null vector of the
    scaled shooting matrix, its parameter component of the sign of ``orientation``; on a kernel
    plane (a start on a branch point, :func:`kernel_plane`) the unit vector of the plane along
    which the parameter moves fastest, the projection of the parameter's axis onto it: at a
    symmetry-breaking bifurcation from a trivial branch (a helix, a straight rod) the trivial
    branch's tangent, the bifurcation mode leaving the parameter unchanged.  Without this the
    null vector would be any unit vector of the plane, set by the round-off and the
    Runge-Kutta error of the shooting matrix (problem (c) at alpha = pi/4 started at its double
    root s3 = 2 tau0 turned by 0.6 rad in its first step, ``docs/ERRATA.md`` E13)."""
    if not kernel_plane(singular_values):
        return oriented(right_vectors[-1], None, orientation)
    plane = right_vectors[-2:]
    along = plane.T @ plane[:, -1]
    norm = np.linalg.norm(along)
    if norm == 0.0:  # the parameter is fixed along the whole plane: no direction is preferred
        return oriented(right_vectors[-1], None, orientation)
    return oriented(along / norm, None, orientation)


def analyse(solution: Solution, scales: BranchScales, variational_steps: int,
            previous_tangent: np.ndarray | None = None, orientation: float = 1.0,
            events: Mapping[str, Callable[[Solution], float]] | None = None, record: bool = True) -> Point:
    """The :class:`Point` of a solution of the extended problem: tangent (oriented along
    ``previous_tangent``, or by ``orientation`` without one: :func:`start_tangent`), test
    functions, events, and (with
    ``record``) the recorded variational solution (the predictor's perturbation; the trials
    that locate a special point need only the test functions)."""
    lin = linearize(solution, steps=variational_steps, record=record)
    scaled = lin.matrix / scales.weights
    _, singular_values, vt = np.linalg.svd(scaled)
    if previous_tangent is None:
        tangent = start_tangent(singular_values, vt, orientation)
    else:
        tangent = oriented(vt[-1], previous_tangent, orientation)
    bordered = np.vstack([scaled, tangent])
    sign, log_det = np.linalg.slogdet(bordered)
    sigma = np.linalg.svd(bordered, compute_uv=False)
    values = {name: float(fn(solution)) for name, fn in (events or {}).items()}
    return Point(solution, tangent, float(sign * sigma[-1]), sigma, float(log_det), events=values,
                 linearization=lin)


def null_space(point: Point, scales: BranchScales, dimension: int) -> np.ndarray:
    """The ``dimension`` + 1 right singular vectors of the scaled shooting matrix with the
    smallest singular values (columns): at a BP of kernel dimension k they span the branch
    tangent and the k bifurcation directions."""
    _, _, vt = np.linalg.svd(point.linearization.matrix / scales.weights)
    return vt[-(1 + dimension):].T
