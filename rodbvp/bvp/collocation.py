"""Newton's method on a fixed mesh for the collocation equations of :mod:`rodbvp.bvp.schemes`
(solve_bvp's, or the sixth-order MIRK6 of a problem of ``collocation_order`` 6).

At order 4 :func:`newton_on_mesh` solves exactly solve_bvp's equations, so its solution is
solve_bvp's on the same mesh; what differs is how Newton ends.  solve_bvp stops when the
collocation residual is 1.5 orders below its tolerance; asked for round-off (the polishing
passes of the continuation, which remove the r / sigma offset of a corrector near a branch
point) that test is out of reach, and it spends its whole budget of four factorisations and
eight iterations, with a line search at every step that cannot decrease a residual at
round-off.  Here:

* the Jacobian is factorised once and reused (a chord iteration) while each correction is at
  most CHORD_RATE times the previous one; it is refactorised where the contraction is slower,
  and where a correction would not be smaller than the last (a stale Jacobian);
* Newton ends at the round-off floor: once it has applied a correction within FLOOR_MARGIN of
  the correction that round-off in the residual alone causes (:func:`_roundoff_correction`,
  one more back substitution per factorisation) -- the next would be round-off itself, and
  a slow contraction there is noise, not a stale Jacobian -- or when a correction no longer
  decreases and the last one was within that margin.  A correction no larger than the
  round-off correction itself is not applied: the iterate is the solution to round-off (a
  predictor on a symmetric state often is), and the equations need not be evaluated again.
  Corrections are measured as max |dy| / (1 + |y|) over the states and the unknown
  parameters, solve_bvp's own relative scale.  A correction that grows right after a
  factorisation above that level ends the iteration short of the floor, and the result says so.

The mesh is refined as solve_bvp refines it (:func:`refined_mesh`), from the RMS residual of the
scheme's continuous solution on each interval.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit

from rodbvp.bvp.block_elimination import BlockLU, SingularJacobianError
from rodbvp.bvp.hermite import HermiteInterpolant
from rodbvp.bvp.problem import BoundaryValueProblem
from rodbvp.bvp.schemes import CollocationJacobian, CollocationState, CollocationSystem, continuous_solution

#: A chord iteration keeps its factorisation while every correction is at most this fraction
#: of the one before (linear convergence at rate 1/2 or better, the usual bound of a
#: simplified Newton method); a slower contraction refactorises at the current iterate.
CHORD_RATE = 0.5
#: Newton iterations at most (factorisations and chord steps together; solve_bvp allows 8).
NEWTON_MAX_ITERATIONS = 8
#: The unit round-off, the relative error of one rounding.
ROUNDOFF = float(np.finfo(float).eps)
#: Corrections within this factor of the round-off correction (:func:`_roundoff_correction`)
#: count as round-off.  That estimate came out up to 17 times below the corrections at which
#: Newton stagnated with a fresh Jacobian (the helix of problem (a) at alpha = 0.04, 21-39
#: nodes: 9.5e-14 and 1.1e-13 against 9.2e-14 and 6.7e-15), while the stagnations of Newton
#: outside its basin came at corrections of 1e-4 and more, 1e9 times the estimate.
FLOOR_MARGIN = 100.0
#: Seed of the pseudo-random signs of the round-off residual (:func:`_roundoff_residual`).
NOISE_SEED = 0
#: solve_bvp adds two nodes, not one, to an interval whose RMS residual is this many times tol.
REFINE_TWICE = 100.0
@dataclass
class MeshNewtonResult:
    """The outcome of :func:`newton_on_mesh`: the last iterate, its residuals, and the effort."""

    system: CollocationSystem
    y: np.ndarray
    p: np.ndarray
    state: CollocationState
    iterations: int
    factorizations: int
    last_correction: float
    singular: bool
    #: whether Newton ended at the round-off floor (else it ran out of iterations or diverged)
    at_roundoff: bool

    @cached_property
    def node_jacobians(self) -> tuple[np.ndarray, np.ndarray]:
        """(df/dy, df/dp) at the nodes of the last iterate (the quintic continuous solution's
        curvatures and a linearisation's constancy test both read them)."""
        return self.system.problem.fun_jac(self.system.t, self.y, self.p)

    @cached_property
    def continuous(self) -> HermiteInterpolant:
        """The continuous solution through the last iterate (:func:`continuous_solution`)."""
        return continuous_solution(self.system.problem, self.system.t, self.y, self.p, self.state.f,
                                   lambda: self.node_jacobians)

    @cached_property
    def rms_residuals(self) -> np.ndarray:
        """solve_bvp's RMS relative residual on each interval (:meth:`CollocationSystem.rms_residuals`;
        computed when first asked for)."""
        return self.system.rms_residuals(self.y, self.p, self.state, self.continuous)


def _relative_size(step: np.ndarray, y: np.ndarray, p: np.ndarray) -> float:
    """max |step| / (1 + |(y, p)|) over the unknowns (y node by node, then p); NaN where any
    ratio is NaN (a NaN in the step, y or p, or inf / inf)."""
    if step.size != y.size + p.size:
        raise ValueError(f"a step of {step.size} unknowns for {y.size} states and {p.size} parameters")
    return float(_relative_size_kernel(step, np.ascontiguousarray(y), p))


@njit(cache=True, error_model="numpy")
def _relative_size_kernel(step, y, p):
    n, m = y.shape
    size = 0.0
    for j in range(m):
        for r in range(n):
            ratio = abs(step[j * n + r]) / (1.0 + abs(y[r, j]))
            if ratio != ratio:
                return ratio
            size = max(size, ratio)
    for c in range(p.size):
        ratio = abs(step[n * m + c]) / (1.0 + abs(p[c]))
        if ratio != ratio:
            return ratio
        size = max(size, ratio)
    return size


@njit(cache=True)
def _roundoff_residual(D0, D1, P, Ba, Bb, Bp, y, p, seed):
    """eps (|J| |x|)_i with a pseudo-random sign per row: the residual that round-off alone
    leaves, at the componentwise scale of its terms (J by its blocks, x = (y, p)).  The signs
    come from the linear congruential generator x -> (1664525 x + 1013904223) mod 2^32
    (Numerical Recipes' constants) started at ``seed``, so that every solve is reproducible."""
    intervals, n, k = P.shape
    out = np.zeros(intervals * n + n + k)
    for i in range(intervals):
        for r in range(n):
            total = 0.0
            for c in range(n):
                total += abs(D0[i, r, c]) * abs(y[c, i]) + abs(D1[i, r, c]) * abs(y[c, i + 1])
            for c in range(k):
                total += abs(P[i, r, c]) * abs(p[c])
            out[i * n + r] = total
    for r in range(n + k):
        total = 0.0
        for c in range(n):
            total += abs(Ba[r, c]) * abs(y[c, 0]) + abs(Bb[r, c]) * abs(y[c, intervals])
        for c in range(k):
            total += abs(Bp[r, c]) * abs(p[c])
        out[intervals * n + r] = total
    state = np.uint64(seed)
    for row in range(out.size):
        state = (np.uint64(1664525) * state + np.uint64(1013904223)) % np.uint64(2 ** 32)
        sign = 1.0 if state >= np.uint64(2 ** 31) else -1.0
        out[row] *= sign * ROUNDOFF
    return out


def _roundoff_correction(lu: BlockLU, jac: CollocationJacobian, y: np.ndarray, p: np.ndarray) -> float:
    """The relative size of the Newton correction that round-off in the residual alone causes:
    J^-1 applied to eps |J| |x| (the componentwise scale of the residual's terms, as in Oettli
    and Prager's backward error) with pseudo-random signs (:func:`_roundoff_residual`)."""
    # contiguous whatever the iterate's order (an updated iterate is Fortran-ordered): one
    # compiled specialisation, not two at every cold start
    noise = _roundoff_residual(*jac.blocks, np.ascontiguousarray(y), p, NOISE_SEED)
    return _relative_size(lu.solve(noise), y, p)


def newton_on_mesh(problem: BoundaryValueProblem, t: np.ndarray, y: np.ndarray, p: np.ndarray,
                   max_iterations: int = NEWTON_MAX_ITERATIONS) -> MeshNewtonResult:
    """Solve the collocation equations of ``problem`` on the mesh ``t`` from (y, p) with a chord
    Newton iteration to the round-off floor (module docstring).  ``at_roundoff`` says whether
    it got there; whether the result solves the problem is for the caller's checks to say."""
    system = CollocationSystem(problem, t)
    y, p = np.array(y, dtype=float), np.array(p, dtype=float)
    n, m = y.shape
    state = system.evaluate(y, p)
    lu, fresh, singular, floor = None, False, False, 0.0
    previous = np.inf  # the size of the last correction applied
    iterations = factorizations = 0
    while iterations < max_iterations:
        if lu is None:
            jac = system.jacobian(y, p, state)
            try:
                lu = jac.factorized()
            except SingularJacobianError:
                singular = True
                break
            factorizations += 1
            fresh = True
            floor = _roundoff_correction(lu, jac, y, p)
        step = -lu.solve(state.residual)
        iterations += 1
        size = _relative_size(step, y, p)
        if not np.isfinite(size):
            singular = True
            break
        if size >= previous:  # no contraction: the floor, a stale Jacobian, or divergence
            if fresh or previous <= FLOOR_MARGIN * floor:
                break
            lu = None
            continue
        if size <= floor or size <= ROUNDOFF:
            # no larger than the correction round-off alone causes: noise, not a correction
            # (a predictor that is the solution, as on a symmetric state); the iterate and its
            # evaluation stand
            previous = size
            break
        y = y + step[:n * m].reshape((n, m), order="F")
        p = p + step[n * m:]
        state = system.evaluate(y, p)
        slow = size > CHORD_RATE * previous
        previous, fresh = size, False
        if size <= FLOOR_MARGIN * floor:  # at the floor: what follows is round-off
            break
        if slow:
            lu = None
    return MeshNewtonResult(system, y, p, state, iterations, factorizations,
                            previous, singular, not singular and previous <= FLOOR_MARGIN * floor)


def refined_mesh(t: np.ndarray, rms_residuals: np.ndarray, tol: float) -> np.ndarray:
    """solve_bvp's refinement of the mesh t: one node in the middle of every interval whose
    RMS residual exceeds tol, two (at its thirds) where it exceeds REFINE_TWICE x tol."""
    h = np.diff(t)
    once = np.flatnonzero((rms_residuals > tol) & (rms_residuals < REFINE_TWICE * tol))
    twice = np.flatnonzero(rms_residuals >= REFINE_TWICE * tol)
    added = [t[once] + 0.5 * h[once], t[twice] + h[twice] / 3.0, t[twice] + 2.0 * h[twice] / 3.0]
    return np.sort(np.concatenate([t, *added]))


def interpolated(result: MeshNewtonResult, mesh: np.ndarray) -> np.ndarray:
    """The states of ``result`` on another mesh, by its continuous solution
    (:func:`continuous_solution`: the collocation solution itself)."""
    return result.continuous(mesh)
