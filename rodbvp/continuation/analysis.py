"""The analysis of a point on a branch: its tangent and test functions.

At a solution of the extended problem (the continuation parameter an unknown, one condition
short) the shooting matrix M (c x (c+1), :func:`~rodbvp.bvp.linearized.linearize`) is taken in
the branch's scaled coordinates v = W u.  Then

* the tangent is the null vector of M (its last right singular vector), oriented along
  the previous tangent (or by the requested sense of the parameter at a start).  On a branch
  point M has a kernel plane (a second singular value vanishes, :func:`kernel_dimension`):
  there the tangent is the direction of the plane nearest the previous tangent, or at a start
  the one nearest the trivial branch's tangent, or in which the parameter moves fastest
  (:func:`kernel_tangent`);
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

from rodbvp.bvp.linearized import Linearization, linearize
from rodbvp.bvp.solve import Solution
from rodbvp.continuation.points import BranchScales, Point

#: A singular value of the scaled shooting matrix within this factor of the matrix's error
#: estimate (before extrapolation; at least round-off) is zero (:func:`kernel_dimension`).
KERNEL_NOISE = 10.0


def oriented(vector: np.ndarray, previous: np.ndarray | None, orientation: float = 1.0) -> np.ndarray:
    """``vector`` with the sign that continues ``previous`` (or, without one, that makes its
    parameter component have the sign of ``orientation``)."""
    if previous is not None:
        return vector * np.sign(vector @ previous or 1.0)
    return vector * orientation * np.sign(vector[-1] or 1.0)


def kernel_dimension(linearization: Linearization, scales: BranchScales,
                     singular_values: np.ndarray | None = None) -> int:
    """How many singular values of the scaled shooting matrix (c x (c + 1), whose null vector
    is the tangent) are indistinguishable from zero: within KERNEL_NOISE times the matrix's error
    estimate (:attr:`~rodbvp.bvp.linearized.Linearization.truncation`, at least round-off).  0 at
    a regular point, however near a branch point (there the smallest singular value is
    ~ distance x slope, far above that noise); 1 on a branch point (a kernel plane), 2 on a
    double kernel.  ``singular_values``: the scaled matrix's, where the caller has them."""
    sigma = (np.linalg.svd(linearization.matrix / scales.weights, compute_uv=False)
             if singular_values is None else singular_values)
    roundoff = np.finfo(float).eps * sigma[0]
    truncation = linearization.truncation
    if truncation is None:
        return int(np.count_nonzero(sigma <= KERNEL_NOISE * roundoff))
    scaled = truncation / scales.weights
    # the Frobenius norm bounds the spectral one from above: where the smallest singular value
    # clears KERNEL_NOISE times it (every regular point), it clears the noise, and the spectral
    # norm, an SVD of its own, is not needed
    if sigma[-1] > KERNEL_NOISE * max(np.linalg.norm(scaled), roundoff):
        return 0
    noise = KERNEL_NOISE * max(np.linalg.norm(scaled, 2), roundoff)
    return int(np.count_nonzero(sigma <= noise))


def kernel_tangent(right_vectors: np.ndarray, dimension: int, reference: np.ndarray) -> np.ndarray:
    """The tangent on a kernel of ``dimension`` + 1 (the last right singular vectors, rows): the
    projection of ``reference`` onto it, normalised and oriented along it.  On a kernel the null
    vector is any unit vector of it, set by round-off and the Runge-Kutta error; the projection
    of the previous tangent is the direction of the kernel nearest it.  At a start the engine
    gives the trivial branch's tangent where the start lies on it
    (:func:`~rodbvp.continuation.step.trivial_tangent`), which lies in the kernel, else the
    parameter's axis, whose projection is the direction along which the parameter moves fastest:
    not the trivial branch's tangent where the bifurcation mode leans on it (0.22 rad off at
    problem (c)'s double root s3 = 2 tau0 at alpha = pi/4, docs/ERRATA.md E13).  With the null
    vector alone the first step there turned by 0.6 rad and the branch ended at ds_min."""
    kernel = right_vectors[-(dimension + 1):]
    along = kernel.T @ (kernel @ reference)
    norm = np.linalg.norm(along)
    if norm <= np.finfo(float).eps * np.linalg.norm(reference):  # the reference is normal to the kernel
        return oriented(right_vectors[-1], reference)
    return along / norm


def analyse(solution: Solution, scales: BranchScales, variational_steps: int,
            previous_tangent: np.ndarray | None = None, orientation: float = 1.0,
            events: Mapping[str, Callable[[Solution], float]] | None = None, record: bool = True) -> Point:
    """The :class:`Point` of a solution of the extended problem: tangent (oriented along
    ``previous_tangent``, or by ``orientation`` without one; on a kernel, :func:`kernel_tangent`),
    test functions, events, and (with
    ``record``) the recorded variational solution (the predictor's perturbation; the trials
    that locate a special point need only the test functions)."""
    lin = linearize(solution, steps=variational_steps, record=record)
    scaled = lin.matrix / scales.weights
    _, singular_values, vt = np.linalg.svd(scaled)
    dimension = kernel_dimension(lin, scales, singular_values)
    if dimension:
        reference = previous_tangent
        if reference is None:
            reference = np.zeros(vt.shape[0])
            reference[-1] = orientation
        tangent = kernel_tangent(vt, dimension, reference)
    else:
        tangent = oriented(vt[-1], previous_tangent, orientation)
    sign, log_det, sigma = bordered_tests(scaled, tangent)
    values = {name: float(fn(solution)) for name, fn in (events or {}).items()}
    return Point(solution, tangent, float(sign * sigma[-1]), sigma, float(log_det), events=values,
                 linearization=lin)


def bordered_tests(scaled: np.ndarray, tangent: np.ndarray) -> tuple[float, float, np.ndarray]:
    """sign(det A), log |det A| and the singular values of the bordered matrix A = [scaled;
    tangent] (module docstring): the BP test is sign(det A) sigma_min(A)."""
    bordered = np.empty((scaled.shape[0] + 1, scaled.shape[1]))
    bordered[:-1], bordered[-1] = scaled, tangent
    sign, log_det = np.linalg.slogdet(bordered)
    return sign, log_det, np.linalg.svd(bordered, compute_uv=False)


def null_space(point: Point, scales: BranchScales, dimension: int | None = None) -> np.ndarray:
    """The ``dimension`` + 1 right singular vectors of the scaled shooting matrix with the
    smallest singular values (columns): at a BP of kernel dimension k they span the branch
    tangent and the k bifurcation directions.  Without ``dimension``, the point's own
    :func:`kernel_dimension` (at least 1), from the same SVD."""
    _, sigma, vt = np.linalg.svd(point.linearization.matrix / scales.weights)
    if dimension is None:
        dimension = max(kernel_dimension(point.linearization, scales, sigma), 1)
    return vt[-(1 + dimension):].T
