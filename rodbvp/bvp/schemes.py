"""The collocation schemes a problem's solutions are computed in, on a fixed mesh: their
equations, the blocks of their Jacobians and their continuous solutions
(``BoundaryValueProblem.collocation_order``; :mod:`rodbvp.bvp.collocation` solves them).

**Order 4**, solve_bvp's: ``scipy.integrate.solve_bvp`` discretises y' = f(t, y, p) by the
three-stage Lobatto IIIA collocation of Kierzenka & Shampine (ACM TOMS 27, 2001): on every mesh
interval [t_i, t_i+1] of length h_i the cubic Hermite interpolant of the nodal values and slopes
meets the equations at the midpoint,

    y_i+1/2 = (y_i + y_i+1) / 2 - h_i (f_i+1 - f_i) / 8,
    0 = y_i+1 - y_i - h_i (f_i + 4 f_i+1/2 + f_i+1) / 6,

with the end conditions bc(y_0, y_m-1, p) = 0 closing the system; that cubic interpolant is its
continuous solution.

**Order 6**: the five-stage mono-implicit Runge-Kutta scheme of order 6 (MIRK6: J. R. Cash and
A. Singhal, IMA J. Numer. Anal. 2 (1982) 211-227, the sixth-order scheme of Enright and Muir's
MIRKDC), whose stages are explicit in the two nodal values of an interval,

    Y_r = (1 - v_r) y_i + v_r y_i+1 + h_i sum_s<r X_rs f(Y_s)   at t_i + c_r h_i,
    0 = y_i+1 - y_i - h_i sum_r b_r f(Y_r),

c = (0, 1, 1/4, 3/4, 1/2), v = (0, 1, 5/32, 27/32, 1/2), b = (7, 7, 32, 32, 12) / 90 (Boole's
rule).  Its continuous solution is the quintic Hermite interpolant of the nodal values, slopes f
and second derivatives (df/dy) f (:class:`~rodbvp.bvp.hermite.HermiteInterpolant`), of order 6
like the nodal values: on the buckled elastica at P = 70, 2.4e-10 at 161 nodes where solve_bvp's
scheme errs by 6.8e-7 (``python benchmarks/bench_order.py``).  Symmetric states (affine in t,
f constant along them) solve both schemes exactly on any mesh.

Both Jacobians have the same structure, the bordered almost-block-diagonal matrix of the
reference's p. 306: the interval blocks D0 = d res_i / d y_i, D1 = d res_i / d y_i+1,
P = d res_i / d p and the end conditions' rows, assembled in compiled code
(:func:`_jacobian_blocks`; MIRK6's through the chain rule of its stages,
:func:`_mirk6_jacobian_blocks`) and factorised by the structured elimination of
:mod:`rodbvp.bvp.block_elimination`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.sparse import csc_matrix

from rodbvp.bvp.block_elimination import BlockLU, block_lu
from rodbvp.bvp.hermite import HermiteInterpolant
from rodbvp.bvp.problem import SOLVE_BVP_ORDER, BoundaryValueProblem, unknown_jacobian
from rodbvp.equations.kernels import evaluate_system

#: Lobatto points of the RMS residual estimate: the midpoint +- h sqrt(3/7) / 2, with the
#: weights 32/45 (midpoint) and 49/90 (each side) of the five-point Lobatto rule on [-1, 1],
#: halved for the mean over the interval (solve_bvp's estimate, reproduced).  Kept as solve_bvp's
#: own literals: :func:`_lobatto_interior` (5) gives the same rule to the last bit or two, and the
#: order-4 residuals are solve_bvp's to round-off (tests/test_collocation.py).
LOBATTO_OFFSET = 0.5 * np.sqrt(3.0 / 7.0)
LOBATTO_WEIGHTS = (32.0 / 45.0, 49.0 / 90.0)


def _lobatto_interior(points: int) -> tuple[np.ndarray, np.ndarray]:
    """The interior nodes (on [-1, 1]: the roots of P'_(points-1)) and weights 2 / (N (N - 1)
    P_(N-1)(x)^2), N = ``points``, of the Gauss-Lobatto rule; the ends, where a collocation
    residual vanishes, are left out."""
    legendre = np.polynomial.legendre.Legendre.basis(points - 1)
    nodes = np.sort(legendre.deriv().roots().real)
    return nodes, 2.0 / (points * (points - 1) * legendre(nodes) ** 2)


#: The seven-point Lobatto rule of the order-6 RMS residual (exact to degree 11; the quintic's
#: residual is of higher degree than the cubic's).  Against a 60-point Gauss rule on the buckled
#: elastica at P = 70 its RMS residual is at least 0.59, 0.50 and 0.81 of the mean at 41, 81 and
#: 161 uniform nodes, where the five-point rule of order 4 gives 0.40, 0.29 and 0.82 (more points
#: gain little: 13 give 0.53, 0.73, 0.80); solve_bvp's own estimate of its cubic is as loose on
#: coarse meshes (0.39 at 21 nodes).
SIXTH_ORDER_RULE = _lobatto_interior(7)
#: MIRK6 (module docstring): weights v of the second node in the stages, step weights b and the
#: stage coefficients X (lower triangular; stages 0 and 1 are the nodes).  Its abscissae c enter
#: no evaluation: the rod's equations are autonomous.
MIRK6_V = np.array([0.0, 1.0, 5.0 / 32.0, 27.0 / 32.0, 0.5])
MIRK6_B = np.array([7.0, 7.0, 32.0, 32.0, 12.0]) / 90.0
MIRK6_X = np.array([[0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0],
                    [9.0 / 64.0, -3.0 / 64.0, 0.0, 0.0, 0.0], [3.0 / 64.0, -9.0 / 64.0, 0.0, 0.0, 0.0],
                    [-5.0 / 24.0, 5.0 / 24.0, 2.0 / 3.0, -2.0 / 3.0, 0.0]])


#: The order of each scheme's continuous solution's residual y' - f: the cubic's is O(h^3), the
#: quintic's O(h^5) (one below the interpolant's); solve_bvp's tolerance bounds that residual.
RESIDUAL_ORDERS = {4: 3, 6: 5}


def halving_growth(collocation_order: int) -> float:
    """The factor by which the residual grows where a mesh interval doubles, 2^RESIDUAL_ORDERS
    (the coarsening of a mesh and the error estimate's coarse solve read it)."""
    return 2.0 ** RESIDUAL_ORDERS[collocation_order]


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
    for i in range(m - 1):
        for r in range(n):
            col_res[r, i] = y[r, i + 1] - y[r, i] - h[i] / 6.0 * (f[r, i] + f[r, i + 1] + 4.0 * f_mid[r, i])
    return _stacked(col_res, bc), col_res


@njit(cache=True)
def _stacked(col_res, bc):
    """The residual vector: the interval residuals (n, m - 1) node by node, then bc."""
    n, intervals = col_res.shape
    residual = np.empty(n * intervals + bc.size)
    for i in range(intervals):
        for r in range(n):
            residual[i * n + r] = col_res[r, i]
    for c in range(bc.size):
        residual[n * intervals + c] = bc[c]
    return residual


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


@njit(cache=True, error_model="numpy")
def _mirk6_stage(y, f, f_stages, h, r, X, V, out):
    """The states of MIRK6's stage ``r`` >= 2 on every interval into ``out`` (n, m - 1), from the
    nodal values y, their f and the f of the interior stages before it (``f_stages[s - 2]``)."""
    n, m = y.shape
    for row in range(n):
        for i in range(m - 1):
            value = (1.0 - V[r]) * y[row, i] + V[r] * y[row, i + 1]
            total = X[r, 0] * f[row, i] + X[r, 1] * f[row, i + 1]
            for s in range(2, r):
                total += X[r, s] * f_stages[s - 2, row, i]
            out[row, i] = value + h[i] * total


@njit(cache=True, error_model="numpy")
def _mirk6_residual(y, f, f_stages, h, bc, B):
    """:func:`_residual` of MIRK6: y_i+1 - y_i - h_i sum_r b_r f(Y_r) node by node, then bc."""
    n, m = y.shape
    col_res = np.empty((n, m - 1))
    for i in range(m - 1):
        for r in range(n):
            total = B[0] * f[r, i] + B[1] * f[r, i + 1]
            for s in range(2, B.size):
                total += B[s] * f_stages[s - 2, r, i]
            col_res[r, i] = y[r, i + 1] - y[r, i] - h[i] * total
    return _stacked(col_res, bc), col_res


@njit(cache=True)
def _mirk6_jacobian_blocks(h, df_dy, df_dy_stages, df_dp, df_dp_stages, X, V, B):
    """D0, D1, P of MIRK6 (:func:`_jacobian_blocks`'s layout), through the stages: with A_r, B_r
    df/dy, df/dp at stage r (the nodes for r = 0, 1), dY_r/dy_i = (1 - v_r) I + h sum_s X_rs A_s
    dY_s/dy_i (and alike for y_i+1, with v_r; for p, h sum_s X_rs (A_s dY_s/dp + B_s)), and
    D0 = -I - h sum_r b_r A_r dY_r/dy_i, D1 = I - h sum_r b_r A_r dY_r/dy_i+1,
    P = -h sum_r b_r (A_r dY_r/dp + B_r).

    At the nodes dY_0 = [I | 0 | 0] and dY_1 = [0 | I | 0], so A_s dY_s is A_s in the columns of its
    node and zero elsewhere: those stages add to the interior ones in n columns, not 2n + k.  The
    sums keep the order of the full products and drop only terms that are zero (products with the
    zeros of dY_0, dY_1 and of A), so every block carries the same bits as with the full products,
    in about 0.8 of the time (the elastica's 101 nodes: 127 against 98 us; Greenhill's: 486
    against 402 us)."""
    n, _, m = df_dy.shape
    k = df_dp.shape[1]
    stages = B.size
    width = 2 * n + k  # the columns of dY: y_i, y_i+1, p
    D0 = np.empty((m - 1, n, n))
    D1 = np.empty((m - 1, n, n))
    P = np.empty((m - 1, n, k))
    A = np.empty((stages, n, n))
    Bs = np.empty((stages, n, k))
    dY = np.zeros((stages, n, width))
    AdY = np.zeros((stages, n, width))
    for i in range(m - 1):
        hi = h[i]
        for r in range(n):
            for c in range(n):
                A[0, r, c] = df_dy[r, c, i]
                A[1, r, c] = df_dy[r, c, i + 1]
                for s in range(2, stages):
                    A[s, r, c] = df_dy_stages[s - 2, r, c, i]
            for c in range(k):
                Bs[0, r, c] = df_dp[r, c, i]
                Bs[1, r, c] = df_dp[r, c, i + 1]
                for s in range(2, stages):
                    Bs[s, r, c] = df_dp_stages[s - 2, r, c, i]
        for st in range(2, stages):
            for r in range(n):
                for c in range(width):
                    dY[st, r, c] = 0.0
                dY[st, r, r] = 1.0 - V[st]
                dY[st, r, n + r] = V[st]
                for s in range(st):
                    weight = hi * X[st, s]
                    if weight == 0.0:
                        continue
                    if s < 2:  # A_s dY_s: A_s in the columns of node s
                        for c in range(n):
                            dY[st, r, s * n + c] += weight * A[s, r, c]
                    else:
                        for c in range(width):
                            dY[st, r, c] += weight * AdY[s, r, c]
                    for c in range(k):
                        dY[st, r, 2 * n + c] += weight * Bs[s, r, c]
            # A_st dY_st, over the nonzeros of A (the frame rows are sparse)
            for r in range(n):
                for c in range(width):
                    AdY[st, r, c] = 0.0
                for q in range(n):
                    a = A[st, r, q]
                    if a != 0.0:
                        for c in range(width):
                            AdY[st, r, c] += a * dY[st, q, c]
        for r in range(n):
            for c in range(n):
                total0, total1 = B[0] * A[0, r, c], B[1] * A[1, r, c]
                for st in range(2, stages):
                    total0 += B[st] * AdY[st, r, c]
                    total1 += B[st] * AdY[st, r, n + c]
                D0[i, r, c] = -hi * total0
                D1[i, r, c] = -hi * total1
            D0[i, r, r] -= 1.0
            D1[i, r, r] += 1.0
            for c in range(k):
                total = B[0] * Bs[0, r, c] + B[1] * Bs[1, r, c]
                for st in range(2, stages):
                    total += B[st] * (AdY[st, r, 2 * n + c] + Bs[st, r, c])
                P[i, r, c] = -hi * total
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


@njit(cache=True, error_model="numpy")
def _quadrature(slopes, fs, weights, total):
    """total + sum_q w_q sum_rows r^2 per interval, r = (slope - f) / (1 + |f|) at the rule's
    points (the columns: point by point, interval by interval within each), in the order of
    NumPy's sums over the rows."""
    n = slopes.shape[0]
    intervals = total.size
    out = total.copy()
    for q in range(weights.size):
        for i in range(intervals):
            column = q * intervals + i
            squares = 0.0
            for r in range(n):
                value = (slopes[r, column] - fs[r, column]) / (1.0 + abs(fs[r, column]))
                squares += value * value
            out[i] += weights[q] * squares
    return out


@njit(cache=True, error_model="numpy")
def _copy_into(source, out):
    """out[...] = source (2-D), element by element: a slice assignment compiles Numba's
    shape-mismatch error formatting, seconds of every cold start."""
    rows, cols = source.shape
    for r in range(rows):
        for c in range(cols):
            out[r, c] = source[r, c]


@njit(cache=True, error_model="numpy")
def _lobatto_equations(y, h, bc, rhs):
    """solve_bvp's collocation equations at the nodal states y with the end conditions' residual
    bc, the right-hand sides from the compiled equations at their arguments ``rhs``: (residual,
    f at the nodes, midpoint states, f there, interval residuals)."""
    f = evaluate_system(y, *rhs, None)[0]
    y_mid = _midpoint_states(y, f, h)
    f_mid = evaluate_system(y_mid, *rhs, None)[0]
    residual, col_res = _residual(y, f, f_mid, h, bc)
    return residual, f, y_mid, f_mid, col_res


@njit(cache=True, error_model="numpy")
def _mirk6_equations(y, h, bc, rhs, X, V, B):
    """MIRK6's collocation equations, as :func:`_lobatto_equations`: the interior stages 2, 3, 4
    (``y_stages[r - 2]``) in order, each reading the right-hand sides of the stages before it."""
    f = evaluate_system(y, *rhs, None)[0]
    n, m = y.shape
    y_stages = np.empty((B.size - 2, n, m - 1))
    f_stages = np.empty_like(y_stages)
    for r in range(2, B.size):
        _mirk6_stage(y, f, f_stages, h, r, X, V, y_stages[r - 2])
        _copy_into(evaluate_system(y_stages[r - 2], *rhs, None)[0], f_stages[r - 2])
    residual, col_res = _mirk6_residual(y, f, f_stages, h, bc, B)
    return residual, f, y_stages, f_stages, col_res


@njit(cache=True)
def _lobatto_jacobian(y, y_mid, h, columns, rhs):
    """The interval blocks of solve_bvp's collocation (:func:`_jacobian_blocks`) at the nodal
    states y and midpoint states y_mid, df/dy and df/dp of the unknowns (``columns``,
    :func:`~rodbvp.bvp.problem.unknown_jacobian`) from the compiled equations at ``rhs``."""
    _, df_dy, df_nl = evaluate_system(y, *rhs, True)
    _, mid_y, mid_nl = evaluate_system(y_mid, *rhs, True)
    return _jacobian_blocks(h, df_dy, mid_y, unknown_jacobian(df_nl, columns), unknown_jacobian(mid_nl, columns))


@njit(cache=True)
def _mirk6_jacobian(y, y_stages, h, columns, rhs, X, V, B):
    """The interval blocks of MIRK6 (:func:`_mirk6_jacobian_blocks`) at the nodal states y and
    the interior stages' states, as :func:`_lobatto_jacobian`."""
    _, df_dy, df_nl = evaluate_system(y, *rhs, True)
    stages, n, intervals = y_stages.shape
    stage_y = np.empty((stages, n, n, intervals))
    stage_p = np.empty((stages, n, columns.size, intervals))
    for s in range(stages):
        _, jac_y, jac_nl = evaluate_system(y_stages[s], *rhs, True)
        jac_p = unknown_jacobian(jac_nl, columns)
        for r in range(n):
            _copy_into(jac_y[r], stage_y[s, r])
            _copy_into(jac_p[r], stage_p[s, r])
    return _mirk6_jacobian_blocks(h, df_dy, stage_y, unknown_jacobian(df_nl, columns), stage_p, X, V, B)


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
    then the end conditions), the right-hand sides at the nodes, the interior stages' states
    and right-hand sides (stage, n, m - 1; order 4: the midpoint alone) and the interval
    residuals (n, m - 1)."""

    residual: np.ndarray
    f: np.ndarray
    y_stages: np.ndarray
    f_stages: np.ndarray
    col_res: np.ndarray


def curvatures(problem: BoundaryValueProblem, t: np.ndarray, y: np.ndarray, p: np.ndarray,
               slopes: np.ndarray, df_dy: np.ndarray | None = None) -> np.ndarray:
    """y'' = (df/dy) f at the nodes (n, m): the second derivatives of the quintic interpolant
    (the rod's equations are autonomous: f depends on s only through y); ``df_dy``: the
    Jacobians at the nodes, where the caller has them."""
    df_dy = problem.fun_jac(t, y, p)[0] if df_dy is None else df_dy
    return np.einsum("rcm,cm->rm", df_dy, slopes)


def continuous_solution(problem: BoundaryValueProblem, t: np.ndarray, y: np.ndarray, p: np.ndarray,
                        slopes: np.ndarray | None = None,
                        jacobians: Callable[[], tuple[np.ndarray, np.ndarray]] | None = None) -> HermiteInterpolant:
    """The continuous solution of the collocation of ``problem``'s order through the nodal
    values y (slopes f(y) unless given): the cubic Hermite interpolant (order 4, solve_bvp's
    ``sol``) or the quintic one with the second derivatives (df/dy) f (order 6; its df/dy from
    ``jacobians()``, the caller's (df/dy, df/dp) at the nodes, where it keeps them)."""
    slopes = problem.fun(t, y, p) if slopes is None else slopes
    if problem.collocation_order == SOLVE_BVP_ORDER:
        return HermiteInterpolant(t, y, slopes)
    df_dy = None if jacobians is None else jacobians()[0]
    return HermiteInterpolant(t, y, slopes, curvatures(problem, t, y, p, slopes, df_dy))


class CollocationSystem:
    """The collocation equations of ``problem`` (of its ``collocation_order``: solve_bvp's, or
    MIRK6) on the fixed mesh ``t``."""

    def __init__(self, problem: BoundaryValueProblem, t: np.ndarray) -> None:
        self.problem = problem
        self.order = problem.collocation_order
        self.t = np.asarray(t, dtype=float)
        self.h = np.diff(self.t)
        self.t_mid = self.t[:-1] + 0.5 * self.h

    @property
    def interior_stages(self) -> int:
        """How many interior stages an interval has (``CollocationState.y_stages``): the
        midpoint of solve_bvp's collocation, or MIRK6's stages 2, 3, 4."""
        return 1 if self.order == SOLVE_BVP_ORDER else MIRK6_B.size - 2

    def evaluate(self, y: np.ndarray, p: np.ndarray) -> CollocationState:
        """The equations at (y, p): at order 6 MIRK6's interior stages 2, 3, 4 (``y_stages[r - 2]``)
        in order, each reading the right-hand sides of the stages before it.  The nodes and the
        stages are evaluated in one compiled call (:func:`_mirk6_equations`,
        :func:`_lobatto_equations`) at the problem's
        :meth:`~rodbvp.bvp.problem.BoundaryValueProblem.rhs_arguments`, prepared once (a call
        per stage cost more than the stages themselves on a 3-node mesh: 94-100 against 59-66
        us an evaluation, 101 nodes 94-150 against 70-92); the nodal states are checked against
        the layout as ``fun`` checks them."""
        rhs = self.problem.rhs_arguments(p)
        y = self.problem.equations.states(y)
        bc = np.asarray(self.problem.bc(y[:, 0], y[:, -1], p), dtype=float)
        if self.order == SOLVE_BVP_ORDER:
            residual, f, y_mid, f_mid, col_res = _lobatto_equations(y, self.h, bc, rhs)
            return CollocationState(residual, f, y_mid[None], f_mid[None], col_res)
        return CollocationState(*_mirk6_equations(y, self.h, bc, rhs, MIRK6_X, MIRK6_V, MIRK6_B))

    def jacobian(self, y: np.ndarray, p: np.ndarray, state: CollocationState) -> CollocationJacobian:
        """The Jacobian's blocks at (y, p), from the states of ``state`` (its evaluation there):
        the equations' Jacobians at the nodes and stages and the blocks in one compiled call
        (:func:`_mirk6_jacobian`, :func:`_lobatto_jacobian`)."""
        rhs, columns = self.problem.rhs_arguments(p, jacobian=True), self.problem.unknown_columns
        y = self.problem.equations.states(y)
        if self.order == SOLVE_BVP_ORDER:
            blocks = _lobatto_jacobian(y, state.y_stages[0], self.h, columns, rhs)
        else:
            blocks = _mirk6_jacobian(y, state.y_stages, self.h, columns, rhs, MIRK6_X, MIRK6_V, MIRK6_B)
        dbc_dya, dbc_dyb, dbc_dp = self.problem.bc_jac(y[:, 0], y[:, -1], p)
        contiguous = np.ascontiguousarray
        return CollocationJacobian(*blocks, contiguous(dbc_dya), contiguous(dbc_dyb), contiguous(dbc_dp))

    def rms_residuals(self, y: np.ndarray, p: np.ndarray, state: CollocationState,
                      spline: HermiteInterpolant | None = None) -> np.ndarray:
        """solve_bvp's RMS relative residual of the continuous solution (``spline``, when built)
        on each interval: the mean of |y' - f|^2 / (1 + |f|)^2 by Lobatto quadrature, zero at the
        nodes -- order 4 solve_bvp's five-point rule, with the midpoint residual 1.5 col_res / h
        from the collocation equations; order 6 the seven-point rule (SIXTH_ORDER_RULE)."""
        spline = continuous_solution(self.problem, self.t, y, p, state.f) if spline is None else spline
        if self.order == SOLVE_BVP_ORDER:
            offsets, weights = np.array([LOBATTO_OFFSET, -LOBATTO_OFFSET]), (LOBATTO_WEIGHTS[1],) * 2
        else:
            offsets, weights = 0.5 * SIXTH_ORDER_RULE[0], SIXTH_ORDER_RULE[1]
        # the quadrature's inner points in one evaluation
        ts = np.concatenate([self.t_mid + offset * self.h for offset in offsets])
        ys, slopes = spline.with_derivatives(ts)
        fs = self.problem.fun(ts, ys, p)
        total = np.zeros(self.h.size)
        if self.order == SOLVE_BVP_ORDER:
            middle = 1.5 * state.col_res / self.h / (1.0 + np.abs(state.f_stages[0]))
            total = LOBATTO_WEIGHTS[0] * np.sum(middle ** 2, axis=0)
        return np.sqrt(0.5 * _quadrature(slopes, fs, np.asarray(weights, dtype=float), total))
