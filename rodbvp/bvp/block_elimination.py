"""Gaussian elimination with partial pivoting on the block structure of the collocation
Jacobian (the linear algebra of :mod:`rodbvp.bvp.collocation` on the schemes of
:mod:`rodbvp.bvp.schemes`).

solve_bvp's collocation equations on m nodes couple each interval's n residuals to the states
at its two ends and to the k parameters; the n + k end conditions couple the states at both
ends and the parameters.  With the unknowns ordered node by node (y_0, ..., y_m-1, p) and the
rows interval by interval, then the end conditions, the Jacobian is

    [ D0_0  D1_0                  P_0 ]
    [       D0_1  D1_1            P_1 ]
    [              ...   ...      ... ]
    [             D0_m-2  D1_m-2  P_m-2 ]
    [ Ba                    Bb    Bp  ]

The elimination here takes the node columns in order.  The rows that can hold an entry in the
columns of y_i are interval i's and the n + k rows carried from step i - 1: the rows of its
panel that were not chosen as pivots (at step 0, the end conditions).  Carried rows also hold
entries in the columns of y_m-1 and p.  So step i picks its n pivots by partial pivoting among
those 2n + k rows, which is every row with an entry in those columns, and eliminates them.
This is Gaussian elimination with partial pivoting (GEPP) of the whole matrix in this column
order -- the pivots are LAPACK's on the assembled matrix -- done in dense (2n + k) x (3n + k)
panels instead of a general sparse factorisation.  The n + k rows left after the last
interval form a dense system in (y_m-1, p).

It has GEPP's stability, including GEPP's known weakness: with end conditions that couple
both ends (closure, periodicity) the growth of the pivots can be exponential in the length
of the interval for some problems (Wright, SIAM J. Sci. Comput. 14, 1993), as in SuperLU or
LAPACK on the same matrix.  The Newton iteration that uses it measures its corrections
against the round-off floor and falls back to solve_bvp where it does not converge.

Rows whose entry in the pivot column is an exact zero are skipped, and so are the columns of
y_m-1 for a pivot row with no entries there (every interval's own row).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@njit(cache=True)
def _factor(D0, D1, P, Ba, Bb, Bp):
    """The elimination of the module docstring.  Returns (pivots, lower, upper, final,
    final_pivots, singular): per interval step the panel row swapped into each pivot
    position, the multipliers and the n pivot rows (columns: y_i, y_i+1, y_m-1, p), then the
    LU factors of the last dense block in (y_m-1, p); ``singular`` is True where a pivot is
    an exact zero (the matrix is singular)."""
    intervals, n, _ = D0.shape
    k = P.shape[2]
    rows = 2 * n + k
    width = 3 * n + k
    last, par = 2 * n, 3 * n  # the column offsets of y_m-1 and p in a panel
    pivots = np.zeros((intervals, n), dtype=np.int64)
    lower = np.zeros((intervals, n, rows))  # lower[i, c, r]: the multiplier of row r at pivot c
    upper = np.zeros((intervals, n, width))
    final = np.zeros((n + k, n + k))
    final_pivots = np.zeros(n + k, dtype=np.int64)
    # (element loops throughout: a slice assignment would compile numba's shape-error
    # formatting, seconds of a cold start)
    panel = np.zeros((rows, width))
    carried = np.zeros((n + k, width))  # the carried rows: y_i (at 0), -, y_m-1, p
    for r in range(n + k):
        for c in range(n):
            carried[r, c] = Ba[r, c]
            carried[r, last + c] = Bb[r, c]
        for c in range(k):
            carried[r, par + c] = Bp[r, c]
    for i in range(intervals):
        for r in range(n):
            for c in range(n):
                panel[r, c] = D0[i, r, c]
                panel[r, n + c] = D1[i, r, c]
                panel[r, last + c] = 0.0
            for c in range(k):
                panel[r, par + c] = P[i, r, c]
        for r in range(n + k):
            for c in range(width):
                panel[n + r, c] = carried[r, c]
        if i == intervals - 1:  # y_i+1 is y_m-1: one set of columns
            for r in range(rows):
                for c in range(n):
                    panel[r, n + c] += panel[r, last + c]
                    panel[r, last + c] = 0.0
        for c in range(n):
            best, piv = 0.0, c
            for r in range(c, rows):
                size = abs(panel[r, c])
                if size > best:
                    best, piv = size, r
            if best == 0.0:
                return pivots, lower, upper, final, final_pivots, True
            pivots[i, c] = piv
            if piv != c:  # as in the rhs, which _solve swaps column by column
                for j in range(c, width):
                    panel[c, j], panel[piv, j] = panel[piv, j], panel[c, j]
            # whether the pivot row reaches into the columns of y_m-1 (only end-condition rows do)
            reaches_last = False
            for j in range(last, last + n):
                if panel[c, j] != 0.0:
                    reaches_last = True
                    break
            inverse = 1.0 / panel[c, c]
            for r in range(c + 1, rows):
                if panel[r, c] == 0.0:
                    continue
                factor = panel[r, c] * inverse
                lower[i, c, r] = factor
                panel[r, c] = 0.0
                for j in range(c + 1, last):
                    panel[r, j] -= factor * panel[c, j]
                if reaches_last:
                    for j in range(last, last + n):
                        panel[r, j] -= factor * panel[c, j]
                for j in range(par, width):
                    panel[r, j] -= factor * panel[c, j]
        for r in range(n):
            for c in range(width):
                upper[i, r, c] = panel[r, c]
        for r in range(n + k):
            for c in range(n):
                carried[r, c] = panel[n + r, n + c]
                carried[r, n + c] = 0.0
            for c in range(last, width):
                carried[r, c] = panel[n + r, c]
    # the dense block in (y_m-1, p): its columns are the carried rows' y_i+1 and p columns
    for r in range(n + k):
        for c in range(n):
            final[r, c] = carried[r, c]
        for c in range(k):
            final[r, n + c] = carried[r, par + c]
    size = n + k
    for c in range(size):
        best, piv = 0.0, c
        for r in range(c, size):
            if abs(final[r, c]) > best:
                best, piv = abs(final[r, c]), r
        if best == 0.0:
            return pivots, lower, upper, final, final_pivots, True
        final_pivots[c] = piv
        if piv != c:  # the multipliers of earlier columns stay where they were computed
            for j in range(c, size):
                final[c, j], final[piv, j] = final[piv, j], final[c, j]
        for r in range(c + 1, size):
            final[r, c] /= final[c, c]
            for j in range(c + 1, size):
                final[r, j] -= final[r, c] * final[c, j]
    return pivots, lower, upper, final, final_pivots, False


@njit(cache=True)
def _solve(pivots, lower, upper, final, final_pivots, b):
    """x with J x = b from the factors of :func:`_factor` (b ordered as the residual)."""
    intervals, n, rows = lower.shape
    size = final.shape[0]
    k = size - n
    m = intervals + 1
    last, par = 2 * n, 3 * n
    reduced = np.empty((intervals, n))  # the pivot rows' right-hand sides
    v = np.empty(rows)
    for r in range(n, rows):  # the end conditions' rows start as the carried ones
        v[r] = b[intervals * n + r - n]
    for i in range(intervals):
        for r in range(n):
            v[r] = b[i * n + r]
        for c in range(n):
            piv = pivots[i, c]
            if piv != c:
                v[c], v[piv] = v[piv], v[c]
            for r in range(c + 1, rows):
                v[r] -= lower[i, c, r] * v[c]
        for r in range(n):
            reduced[i, r] = v[r]
    # the dense block: forward and back substitution
    z = v[n:]
    for c in range(size):
        piv = final_pivots[c]
        if piv != c:
            z[c], z[piv] = z[piv], z[c]
        for r in range(c + 1, size):
            z[r] -= final[r, c] * z[c]
    for c in range(size - 1, -1, -1):
        for j in range(c + 1, size):
            z[c] -= final[c, j] * z[j]
        z[c] /= final[c, c]
    x = np.empty(m * n + k)
    for c in range(size):
        x[(m - 1) * n + c] = z[c]
    end = x[(m - 1) * n:m * n]
    p = x[m * n:]
    for i in range(intervals - 1, -1, -1):
        nxt = x[(i + 1) * n:(i + 2) * n]
        for c in range(n - 1, -1, -1):
            s = reduced[i, c]
            for j in range(c + 1, n):
                s -= upper[i, c, j] * x[i * n + j]
            for j in range(n):
                s -= upper[i, c, n + j] * nxt[j]
            if i < intervals - 1:
                for j in range(n):
                    s -= upper[i, c, last + j] * end[j]
            for j in range(k):
                s -= upper[i, c, par + j] * p[j]
            x[i * n + c] = s / upper[i, c, c]
    return x


@dataclass
class BlockLU:
    """The factors of a collocation Jacobian given by its blocks (module docstring)."""

    pivots: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    final: np.ndarray
    final_pivots: np.ndarray

    def solve(self, b: np.ndarray) -> np.ndarray:
        """x with J x = b."""
        intervals, n, _ = self.lower.shape
        size = (intervals + 1) * n + self.final.shape[0] - n
        b = np.ascontiguousarray(b, dtype=float)
        if b.shape != (size,):
            raise ValueError(f"the right-hand side needs shape ({size},), got {b.shape}")
        return _solve(self.pivots, self.lower, self.upper, self.final, self.final_pivots, b)


class SingularJacobianError(ArithmeticError):
    """No nonzero pivot: every candidate was an exact zero (or not a number) -- the collocation
    Jacobian is singular to working precision, or not finite."""


def block_lu(D0: np.ndarray, D1: np.ndarray, P: np.ndarray, Ba: np.ndarray, Bb: np.ndarray,
             Bp: np.ndarray) -> BlockLU:
    """Factorise the collocation Jacobian with interval blocks D0 = d res_i / d y_i,
    D1 = d res_i / d y_i+1, P = d res_i / d p (shapes (m - 1, n, n), (m - 1, n, n),
    (m - 1, n, k)) and end-condition blocks Ba, Bb, Bp (shapes (n + k, n), (n + k, n),
    (n + k, k)).  Raises :class:`SingularJacobianError` where no pivot is nonzero."""
    intervals, n, k = P.shape
    for name, block, shape in (("D0", D0, (intervals, n, n)), ("D1", D1, (intervals, n, n)), ("Ba", Ba, (n + k, n)),
                               ("Bb", Bb, (n + k, n)), ("Bp", Bp, (n + k, k))):
        if block.shape != shape:
            raise ValueError(f"block {name} needs shape {shape} (from P's {P.shape}), got {block.shape}")
    if intervals < 1:
        raise ValueError("a collocation Jacobian needs at least one interval (two nodes)")
    *factors, singular = _factor(D0, D1, P, Ba, Bb, Bp)
    if singular:
        raise SingularJacobianError("the collocation Jacobian is singular to working precision (a column "
                                    "without a nonzero pivot) or not finite")
    return BlockLU(*factors)
