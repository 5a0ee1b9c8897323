"""Newton's method on a fixed mesh for solve_bvp's own collocation equations.

``scipy.integrate.solve_bvp`` discretises y' = f(t, y, p) by the three-stage Lobatto IIIA
collocation of Kierzenka & Shampine (ACM TOMS 27, 2001): on every mesh interval
[t_i, t_i+1] of length h_i the cubic Hermite interpolant of the nodal values and slopes meets
the equations at the midpoint,

    y_i+1/2 = (y_i + y_i+1) / 2 - h_i (f_i+1 - f_i) / 8,
    0 = y_i+1 - y_i - h_i (f_i + 4 f_i+1/2 + f_i+1) / 6,

with the end conditions bc(y_0, y_m-1, p) = 0 closing the system.  :func:`newton_on_mesh`
solves exactly these equations, so its solution is solve_bvp's on the same mesh; what differs
is how Newton ends.  solve_bvp stops when the collocation residual is 1.5 orders below its
tolerance; asked for round-off (the polishing passes of the continuation, which remove the
r / sigma offset of a corrector near a branch point) that test is out of reach, and it spends
its whole budget of four factorisations and eight iterations, with a line search at every
step that cannot decrease a residual at round-off.  Here:

* the Jacobian is factorised once and reused (a chord iteration) while each correction is at
  most CHORD_RATE times the previous one; it is refactorised where the contraction is slower,
  and where a correction would not be smaller than the last (a stale Jacobian);
* Newton ends at the round-off floor: once it has applied a correction within FLOOR_MARGIN of
  the correction that round-off in the residual alone causes (:func:`_roundoff_correction`,
  one more back substitution per factorisation) -- the next would be round-off itself, and
  a slow contraction there is noise, not a stale Jacobian -- or when a correction no longer
  decreases and the last one was within that margin.
  Corrections are measured as max |dy| / (1 + |y|) over the states and the unknown
  parameters, solve_bvp's own relative scale.  A correction that grows right after a
  factorisation above that level ends the iteration short of the floor, and the result says so.

The Jacobian of the collocation system (the bordered almost-block-diagonal matrix of the
reference's p. 306) is assembled in compiled code by its blocks and factorised by the
structured elimination of :mod:`rodbvp.bvp.block_elimination`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit
from scipy.sparse import csc_matrix

from rodbvp.bvp.block_elimination import BlockLU, SingularJacobianError, block_lu
from rodbvp.bvp.hermite import HermiteInterpolant
from rodbvp.bvp.problem import BoundaryValueProblem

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
#: Lobatto points of the RMS residual estimate: the midpoint +- h sqrt(3/7) / 2, with the
#: weights 32/45 (midpoint) and 49/90 (each side) of the five-point Lobatto rule on [-1, 1],
#: halved for the mean over the interval (solve_bvp's estimate, reproduced).
LOBATTO_OFFSET = 0.5 * np.sqrt(3.0 / 7.0)
LOBATTO_WEIGHTS = (32.0 / 45.0, 49.0 / 90.0)


@njit(cache=True, error_model="numpy")
def _midpoint_states(y, f, h):
    """y_i+1/2 = (y_i + y_i+1) / 2 - h_i (f_i+1 - f_i) / 8 (n, m - 1)."""
    n, m = y.shape
    out = np.empty((n, m - 1))
    for r in range(n):
        for i in range(m - 1):
            out[r, i] = 0.5 * (y[r, i] + y[r, i + 1]) - 0.125 * h[i] * (f[r, i + 1] - f[r, i])
    return out


@njit(cache=True, error_model="numpy")
def _residual(y, f, f_mid, h, bc):
    """(the residual vector: the intervals' y_i+1 - y_i - h_i (f_i + 4 f_i+1/2 + f_i+1) / 6 node
    by node, then the end conditions bc; those interval residuals as (n, m - 1))."""
    n, m = y.shape
    col_res = np.empty((n, m - 1))
    residual = np.empty(n * (m - 1) + bc.size)
    for i in range(m - 1):
        for r in range(n):
            value = y[r, i + 1] - y[r, i] - h[i] / 6.0 * (f[r, i] + f[r, i + 1] + 4.0 * f_mid[r, i])
            col_res[r, i] = value
            residual[i * n + r] = value
    for c in range(bc.size):
        residual[n * (m - 1) + c] = bc[c]
    return residual, col_res


@njit(cache=True)
def _jacobian_blocks(h, df_dy, df_dy_mid, df_dp, df_dp_mid):
    """The interval blocks of the collocation system's Jacobian: D0[i] = d res_i / d y_i,
    D1[i] = d res_i / d y_i+1 and P[i] = d res_i / d p (Kierzenka & Shampine, p. 306, with
    y_i+1/2 differentiated through its f_i, f_i+1 terms):
    D0 = -I - h/6 (A_i + 2 M_i) - h^2/12 M_i A_i, D1 = I - h/6 (A_i+1 + 2 M_i)
    + h^2/12 M_i A_i+1, P = -h/6 (B_i + B_i+1 + 4 (C_i + h/8 M_i (B_i - B_i+1))), with A, B
    df/dy, df/dp at the nodes and M, C at the midpoints.
    """
    n, _, m = df_dy.shape
    k = df_dp.shape[1]
    D0 = np.empty((m - 1, n, n))
    D1 = np.empty((m - 1, n, n))
    P = np.empty((m - 1, n, k))
    # the node and midpoint Jacobians of one interval, contiguous (the inputs are strided by m)
    A0, A1, M = np.empty((n, n)), np.empty((n, n)), np.empty((n, n))
    for i in range(m - 1):
        hi = h[i]
        for r in range(n):
            for c in range(n):
                A0[r, c] = df_dy[r, c, i]
                A1[r, c] = df_dy[r, c, i + 1]
                M[r, c] = df_dy_mid[r, c, i]
        for r in range(n):
            for c in range(n):
                D0[i, r, c] = -hi / 6.0 * (A0[r, c] + 2.0 * M[r, c])
                D1[i, r, c] = -hi / 6.0 * (A1[r, c] + 2.0 * M[r, c])
            for s in range(n):  # + h^2/12 M A, over the nonzeros of M (the frame rows are sparse)
                weight = hi * hi / 12.0 * M[r, s]
                if weight != 0.0:
                    for c in range(n):
                        D0[i, r, c] -= weight * A0[s, c]
                        D1[i, r, c] += weight * A1[s, c]
            D0[i, r, r] -= 1.0
            D1[i, r, r] += 1.0
            for c in range(k):
                coupled = 0.0
                for s in range(n):
                    coupled += M[r, s] * (df_dp[s, c, i] - df_dp[s, c, i + 1])
                P[i, r, c] = -hi / 6.0 * (df_dp[r, c, i] + df_dp[r, c, i + 1]
                                          + 4.0 * (df_dp_mid[r, c, i] + 0.125 * hi * coupled))
    return D0, D1, P


@njit(cache=True)
def _csc(D0, D1, P, Ba, Bb, Bp):
    """(data, indices, indptr) of the Jacobian with these blocks in compressed columns.

    Unknowns are ordered node by node (y_0, ..., y_m-1) and then p; rows are the m - 1
    interval residuals and then the n + k end conditions (:mod:`rodbvp.bvp.block_elimination`).
    """
    intervals, n, k = P.shape
    m = intervals + 1
    rows_bc = n + k
    bc_row0 = (m - 1) * n
    nnz = 2 * (m - 1) * n * n + 2 * rows_bc * n + ((m - 1) * n + rows_bc) * k
    data = np.empty(nnz)
    indices = np.empty(nnz, dtype=np.int32)
    indptr = np.empty(m * n + k + 1, dtype=np.int32)
    pos = 0
    col = 0
    for j in range(m):
        for c in range(n):
            indptr[col] = pos
            if j >= 1:  # residual of interval j - 1 (y_j is its right end)
                for r in range(n):
                    indices[pos] = (j - 1) * n + r
                    data[pos] = D1[j - 1, r, c]
                    pos += 1
            if j <= m - 2:  # residual of interval j (y_j is its left end)
                for r in range(n):
                    indices[pos] = j * n + r
                    data[pos] = D0[j, r, c]
                    pos += 1
            if j == 0 or j == m - 1:
                for r in range(rows_bc):
                    indices[pos] = bc_row0 + r
                    data[pos] = Ba[r, c] if j == 0 else Bb[r, c]
                    pos += 1
            col += 1
    for c in range(k):
        indptr[col] = pos
        for i in range(m - 1):
            for r in range(n):
                indices[pos] = i * n + r
                data[pos] = P[i, r, c]
                pos += 1
        for r in range(rows_bc):
            indices[pos] = bc_row0 + r
            data[pos] = Bp[r, c]
            pos += 1
        col += 1
    indptr[col] = pos
    return data, indices, indptr


@dataclass
class CollocationJacobian:
    """The Jacobian of the collocation system by its blocks (the interval blocks D0, D1, P and
    the end conditions' Ba, Bb, Bp; :mod:`rodbvp.bvp.block_elimination`)."""

    D0: np.ndarray
    D1: np.ndarray
    P: np.ndarray
    Ba: np.ndarray
    Bb: np.ndarray
    Bp: np.ndarray

    @property
    def blocks(self) -> tuple[np.ndarray, ...]:
        return self.D0, self.D1, self.P, self.Ba, self.Bb, self.Bp

    def factorized(self) -> BlockLU:
        """Its LU factors (:func:`rodbvp.bvp.block_elimination.block_lu`)."""
        return block_lu(*self.blocks)

    def tocsc(self) -> csc_matrix:
        """The whole matrix, sparse."""
        intervals, n, k = self.P.shape
        size = (intervals + 1) * n + k
        return csc_matrix(_csc(*self.blocks), shape=(size, size))


@dataclass
class CollocationState:
    """The collocation equations evaluated at (y, p): residual vector (intervals node by node,
    then the end conditions), the midpoint states and the right-hand sides."""

    residual: np.ndarray
    y_mid: np.ndarray
    f: np.ndarray
    f_mid: np.ndarray
    col_res: np.ndarray


class CollocationSystem:
    """solve_bvp's collocation equations of ``problem`` on the fixed mesh ``t``."""

    def __init__(self, problem: BoundaryValueProblem, t: np.ndarray) -> None:
        self.problem = problem
        self.t = np.asarray(t, dtype=float)
        self.h = np.diff(self.t)
        self.t_mid = self.t[:-1] + 0.5 * self.h

    def evaluate(self, y: np.ndarray, p: np.ndarray) -> CollocationState:
        fun, h = self.problem.fun, self.h
        y = np.ascontiguousarray(y)
        f = fun(self.t, y, p)
        y_mid = _midpoint_states(y, f, h)
        f_mid = fun(self.t_mid, y_mid, p)
        bc = self.problem.bc(y[:, 0], y[:, -1], p)
        residual, col_res = _residual(y, f, f_mid, h, np.asarray(bc, dtype=float))
        return CollocationState(residual, y_mid, f, f_mid, col_res)

    def jacobian(self, y: np.ndarray, p: np.ndarray, state: CollocationState) -> CollocationJacobian:
        df_dy, df_dp = self.problem.fun_jac(self.t, y, p)
        df_dy_mid, df_dp_mid = self.problem.fun_jac(self.t_mid, state.y_mid, p)
        dbc_dya, dbc_dyb, dbc_dp = self.problem.bc_jac(y[:, 0], y[:, -1], p)
        n, m = y.shape
        if p.size == 0:
            df_dp, df_dp_mid = np.zeros((n, 0, m)), np.zeros((n, 0, m - 1))
            dbc_dp = np.zeros((n, 0))
        contiguous = np.ascontiguousarray
        blocks = _jacobian_blocks(self.h, contiguous(df_dy), contiguous(df_dy_mid), contiguous(df_dp),
                                  contiguous(df_dp_mid))
        return CollocationJacobian(*blocks, contiguous(dbc_dya), contiguous(dbc_dyb), contiguous(dbc_dp))

    def rms_residuals(self, y: np.ndarray, p: np.ndarray, state: CollocationState) -> np.ndarray:
        """solve_bvp's RMS relative residual of the cubic Hermite solution on each interval
        (five-point Lobatto quadrature of |y' - f|^2 / (1 + |f|)^2; the midpoint residual is
        1.5 col_res / h)."""
        spline = HermiteInterpolant(self.t, y, state.f)
        offset = LOBATTO_OFFSET * self.h
        middle = 1.5 * state.col_res / self.h / (1.0 + np.abs(state.f_mid))
        total = LOBATTO_WEIGHTS[0] * np.sum(middle ** 2, axis=0)
        for side in (offset, -offset):
            ts = self.t_mid + side
            ys, slopes = spline.with_derivatives(ts)
            fs = self.problem.fun(ts, ys, p)
            r = (slopes - fs) / (1.0 + np.abs(fs))
            total += LOBATTO_WEIGHTS[1] * np.sum(r ** 2, axis=0)
        return np.sqrt(0.5 * total)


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
    def rms_residuals(self) -> np.ndarray:
        """solve_bvp's RMS relative residual on each interval (:meth:`CollocationSystem.rms_residuals`;
        computed when first asked for)."""
        return self.system.rms_residuals(self.y, self.p, self.state)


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
        y = y + step[:n * m].reshape((n, m), order="F")
        p = p + step[n * m:]
        state = system.evaluate(y, p)
        slow = size > CHORD_RATE * previous
        previous, fresh = size, False
        if size <= FLOOR_MARGIN * floor or size <= ROUNDOFF:  # at the floor: what follows is round-off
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


def interpolated(t: np.ndarray, result: MeshNewtonResult, mesh: np.ndarray) -> np.ndarray:
    """The states of ``result`` (on the mesh t) on another mesh, by its cubic Hermite
    interpolant (the collocation solution itself)."""
    return HermiteInterpolant(t, result.y, result.state.f)(mesh)
