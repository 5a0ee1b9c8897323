"""The cubic Hermite interpolant of nodal values and slopes: the continuous solution of
solve_bvp's collocation (its ``sol`` is the same interpolant, built as a
``scipy.interpolate.CubicHermiteSpline``); with nodal second derivatives as well, the quintic
one, the continuous solution of the sixth-order collocation (:mod:`rodbvp.bvp.schemes`).

On the interval [t_i, t_i+1] of length h, at s = (x - t_i) / h,

    y(x) = (1 + 2 s)(1 - s)^2 y_i + s (1 - s)^2 h y'_i
           + s^2 (3 - 2 s) y_i+1 + s^2 (s - 1) h y'_i+1,

and beyond the ends the first and last intervals' cubics go on (scipy's extrapolation).
The quintic on [t_i, t_i+1] matches values, slopes and second derivatives at both ends:

    y(x) = H0(s) y_i + H1(s) h y'_i + H2(s) h^2 y''_i + H0(1 - s) y_i+1 - H1(1 - s) h y'_i+1
           + H2(1 - s) h^2 y''_i+1,
    H0 = 1 - 10 s^3 + 15 s^4 - 6 s^5,  H1 = s - 6 s^3 + 8 s^4 - 3 s^5,
    H2 = (s^2 - 3 s^3 + 3 s^4 - s^5) / 2;

it interpolates a smooth function to O(h^6), the cubic to O(h^4).
Values and slopes are evaluated in one compiled pass.  A solution is built and evaluated
thousands of times along a branch (its checks on the check grid, the variational solution's
Runge-Kutta points, predictors), and scipy's general piecewise polynomial took about 15% of
the straight Greenhill branch of ``benchmarks/bench_auto.py`` (cProfile).
``python benchmarks/bench_newton.py`` measured 64-277 us to build a CubicHermiteSpline of 5-13
states and 167-327 us for its values and slopes at 2000 points, against 6-13 us and 50-80 us
here, the results 6e-16 apart (three runs).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _interval_of(t, xj):
    """The last i with t[i] <= xj (-1 below t[0]), by bisection: np.searchsorted(t, xj, side="right")
    - 1, written out because Numba's searchsorted compiles its NaN- and complex-aware comparisons
    with it, 0.6 s of every cold start."""
    low, high = 0, t.size
    while low < high:
        middle = (low + high) // 2
        if t[middle] <= xj:
            low = middle + 1
        else:
            high = middle
    return low - 1


@njit(cache=True, inline="always")
def _locate(t, xj, i, last):
    """(the interval of xj, its length, xj's place s in it): from the last interval ``i``, it or
    the next when x increases through the nodes (the usual case: O(m + x.size) in all), by
    bisection otherwise; the end intervals beyond the ends (``last`` = m - 2)."""
    if xj < t[i] or (i < last and xj >= t[i + 2]):
        i = _interval_of(t, xj)
    elif i < last and xj >= t[i + 1]:
        i += 1
    i = 0 if i < 0 else (last if i > last else i)
    h = t[i + 1] - t[i]
    return i, h, (xj - t[i]) / h


@njit(cache=True, error_model="numpy")
def _evaluate(t, y, slopes, x, values, derivatives, with_derivatives):
    """Values (and, if ``with_derivatives``, x-derivatives) of the interpolant at x into the
    (n, x.size) arrays ``values`` and ``derivatives``; t increasing."""
    n, i = y.shape[0], 0
    for j in range(x.size):
        i, h, s = _locate(t, x[j], i, t.size - 2)
        r = 1.0 - s
        h00 = (1.0 + 2.0 * s) * r * r
        h10 = s * r * r * h
        h01 = s * s * (3.0 - 2.0 * s)
        h11 = s * s * (s - 1.0) * h
        for row in range(n):
            values[row, j] = (h00 * y[row, i] + h10 * slopes[row, i] + h01 * y[row, i + 1]
                              + h11 * slopes[row, i + 1])
        if with_derivatives:
            d00 = 6.0 * s * (s - 1.0) / h
            d10 = (1.0 - s) * (1.0 - 3.0 * s)
            d11 = s * (3.0 * s - 2.0)
            for row in range(n):
                derivatives[row, j] = (d00 * (y[row, i] - y[row, i + 1]) + d10 * slopes[row, i]
                                       + d11 * slopes[row, i + 1])


@njit(cache=True, error_model="numpy")
def _evaluate_quintic(t, y, slopes, curvatures, x, values, derivatives, with_derivatives):
    """:func:`_evaluate` for the quintic through values, slopes and second derivatives."""
    n, i = y.shape[0], 0
    for j in range(x.size):
        i, h, s = _locate(t, x[j], i, t.size - 2)
        r = 1.0 - s
        # H0, H1, H2 at s (the first node's) and at r = 1 - s (the second's, H1 with a sign)
        a0 = 1.0 - s ** 3 * (10.0 - 15.0 * s + 6.0 * s * s)
        a1 = (s - s ** 3 * (6.0 - 8.0 * s + 3.0 * s * s)) * h
        a2 = 0.5 * s * s * r ** 3 * h * h
        b0 = 1.0 - r ** 3 * (10.0 - 15.0 * r + 6.0 * r * r)
        b1 = -(r - r ** 3 * (6.0 - 8.0 * r + 3.0 * r * r)) * h
        b2 = 0.5 * r * r * s ** 3 * h * h
        for row in range(n):
            values[row, j] = (a0 * y[row, i] + a1 * slopes[row, i] + a2 * curvatures[row, i]
                              + b0 * y[row, i + 1] + b1 * slopes[row, i + 1] + b2 * curvatures[row, i + 1])
        if with_derivatives:
            # d/dx = (1/h) d/ds; d/ds of the second node's terms is -d/dr
            d0 = -30.0 * s * s * r * r / h
            d1 = 1.0 - s * s * (18.0 - 32.0 * s + 15.0 * s * s)
            e1 = 1.0 - r * r * (18.0 - 32.0 * r + 15.0 * r * r)
            d2 = 0.5 * s * r * r * (2.0 - 5.0 * s) * h
            e2 = -0.5 * r * s * s * (2.0 - 5.0 * r) * h
            for row in range(n):
                derivatives[row, j] = (d0 * (y[row, i] - y[row, i + 1]) + d1 * slopes[row, i]
                                       + e1 * slopes[row, i + 1] + d2 * curvatures[row, i]
                                       + e2 * curvatures[row, i + 1])


class HermiteInterpolant:
    """The cubic Hermite interpolant through values ``y`` (n, m) with slopes ``slopes`` (n, m)
    at the increasing finite nodes ``t`` (m,), m >= 2; with second derivatives ``curvatures``
    (n, m) too, the quintic one.  The arrays are kept, not copied, when they are contiguous
    floats: changing them later changes the interpolant (a Solution's states never change)."""

    def __init__(self, t: np.ndarray, y: np.ndarray, slopes: np.ndarray,
                 curvatures: np.ndarray | None = None) -> None:
        self.t = np.ascontiguousarray(t, dtype=float)
        self.y = np.ascontiguousarray(y, dtype=float)
        self.slopes = np.ascontiguousarray(slopes, dtype=float)
        self.curvatures = None if curvatures is None else np.ascontiguousarray(curvatures, dtype=float)
        if self.t.ndim != 1 or self.t.size < 2 or self.y.shape != (self.y.shape[0], self.t.size) \
                or self.slopes.shape != self.y.shape \
                or (self.curvatures is not None and self.curvatures.shape != self.y.shape):
            second = "" if self.curvatures is None else f" and second derivatives {self.curvatures.shape}"
            raise ValueError(f"nodes {self.t.shape}, values {self.y.shape}, slopes {self.slopes.shape}{second} "
                             "do not describe states (n, m) at m >= 2 nodes")
        if not (np.all(np.isfinite(self.t)) and np.all(np.diff(self.t) > 0)):
            raise ValueError("the nodes of a Hermite interpolant must be finite and increase strictly")

    def _run(self, x, with_derivatives: bool) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
        x = np.asarray(x, dtype=float)
        # contiguous and writeable, a copy only where it is not: the read-only grids (the check
        # grid, the variational grid) are copied, as Numba compiles a kernel again for a
        # read-only argument, 0.2-0.5 s of every cold start
        flat = np.require(x.ravel(), requirements=("C", "W"))
        values = np.empty((self.y.shape[0], flat.size))
        derivatives = np.empty_like(values) if with_derivatives else np.empty((0, 0))
        if self.curvatures is None:
            _evaluate(self.t, self.y, self.slopes, flat, values, derivatives, with_derivatives)
        else:
            _evaluate_quintic(self.t, self.y, self.slopes, self.curvatures, flat, values, derivatives,
                              with_derivatives)
        return values, derivatives, x.shape

    def __call__(self, x: np.ndarray | float) -> np.ndarray:
        """States at x: (n,) + x.shape."""
        values, _, shape = self._run(x, False)
        return values.reshape((self.y.shape[0],) + shape)

    def with_derivatives(self, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """(states, their x-derivatives) at x, each (n,) + x.shape."""
        values, derivatives, shape = self._run(x, True)
        n = self.y.shape[0]
        return values.reshape((n,) + shape), derivatives.reshape((n,) + shape)
