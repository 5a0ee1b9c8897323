"""Locating a root or a minimum of a scalar measure on an interval: the one locator that the
critical points of the linearised problem (:mod:`rodbvp.bvp.critical`) and the special points
of a continuation (:mod:`rodbvp.continuation.events`) share.

The measures are expensive (each evaluation solves or linearises a BVP) and may fail to
evaluate: a corrector solved at a branch point meets a singular Jacobian, because the branch
point is where it is singular, and one solved within d of it carries round-off amplified by
the Jacobian's condition number ~1/d.  Brent's inverse interpolation can land on the root to
round-off long before the bracket has shrunk.  :func:`root_on` therefore treats a failed
evaluation inside a sign-changing bracket as a hit of the root, and confirms it by the sign
change across [x - h, x + h] at the first of h = xtol, 10 xtol, 100 xtol, ... where both
sides evaluate, instead of discarding what was found.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

#: Relative tolerance in x of Brent's root finder (4 eps, scipy's smallest allowed).
ROOT_RTOL = 4 * np.finfo(float).eps
#: How far from a failed evaluation the sign change is confirmed: h = xtol x 10^k, k < this.
CONFIRM_WIDENINGS = 4
#: A Chebyshev point this close (relative to the interval) to a root of the interpolant sees the
#: measure's noise there (:func:`chebyshev_roots`), and the next degree's points are used.
CHEBYSHEV_GUARD = 1e-3
#: A Chebyshev interpolant's root is trusted when dropping its two highest degrees moves it by
#: less than this fraction of the interval (2e-9 of a continuation step of <= 0.5 keeps branch
#: points an order inside 1e-8 relative), and the interval is narrowed at most this many times.
CHEBYSHEV_RTOL = 2e-9
CHEBYSHEV_ZOOMS = 3
#: A measure at its double root, relative to its largest value at the Chebyshev points, within
#: which it touches zero (det A: 9.5e-15 at the isotropic Greenhill rod's double kernel); of the
#: sign opposite to the measure's elsewhere and larger, it crosses zero twice (:func:`double_root`).
DOUBLE_ROOT_RTOL = 1e-10
#: A singular value at a located singular point vanishes when it is below this fraction of
#: its values at the reference points around it (:func:`vanishing`).
CONFIRM_RATIO = 1e-4
#: A local minimum of a singular value sampled along a family is a candidate zero (a double
#: kernel, where no determinant changes sign) when it is below this fraction of its larger
#: neighbour: a V-shaped |c (x - x*)| sampled at three points, the middle one nearest to x*,
#: gives at most 1/3 (1/2 with spacings that grow by 1.5 between them), while a smooth minimum
#: of a non-vanishing value sampled finely gives nearly 1.
DIP_DEPTH = 0.5


class LocationError(RuntimeError):
    """A root or minimum that could not be located; ``bracket`` is what is known."""

    def __init__(self, message: str, bracket: tuple[float, float]) -> None:
        super().__init__(message)
        self.bracket = bracket


class _FailedTrial(Exception):
    def __init__(self, x: float, error: Exception) -> None:
        super().__init__(str(error))
        self.x, self.error = x, error


@dataclass(frozen=True)
class Located:
    """A located root or minimum: where, the measure there, and the bracket it came from."""

    x: float
    value: float
    bracket: tuple[float, float]


def root_on(measure: Callable[[float], float], a: float, b: float, xtol: float,
            fa: float | None = None, fb: float | None = None) -> Located:
    """The root of ``measure`` in [a, b], where it changes sign, to ``xtol`` in x.

    ``fa``, ``fb`` are the measure at the ends when already known.  An evaluation that raises
    (``RuntimeError`` or ``ValueError``) at x is taken as the root to round-off when the
    measure has opposite signs at x - xtol and x + xtol; otherwise :class:`LocationError`.
    """
    fa = measure(a) if fa is None else fa
    fb = measure(b) if fb is None else fb
    if not fa * fb < 0:
        raise LocationError(f"no sign change on [{a:.12g}, {b:.12g}]: the measure is {fa:.3g} and {fb:.3g} "
                            "at the ends; move or widen the interval", (a, b))

    def guarded(x: float) -> float:
        if x == a:
            return fa
        if x == b:
            return fb
        try:
            return measure(x)
        except (RuntimeError, ValueError) as error:
            raise _FailedTrial(x, error) from error

    try:
        x = brentq(guarded, a, b, xtol=xtol, rtol=ROOT_RTOL)
    except _FailedTrial as failed:
        return _around_failure(measure, failed, a, b, xtol)
    return Located(x, measure(x), (a, b))


def _around_failure(measure: Callable[[float], float], failed: _FailedTrial, a: float, b: float,
                    xtol: float) -> Located:
    """A root hit by an evaluation that failed: confirmed by a sign change across it."""
    x = failed.x
    for k in range(CONFIRM_WIDENINGS):
        h = xtol * 10.0 ** k
        left, right = max(a, x - h), min(b, x + h)
        try:
            f_left, f_right = measure(left), measure(right)
        except (RuntimeError, ValueError):
            continue
        if f_left * f_right > 0:
            break
        best = left if abs(f_left) <= abs(f_right) else right
        return Located(best, min(f_left, f_right, key=abs), (left, right))
    raise LocationError(f"the measure cannot be evaluated at {x:.12g} ({failed.error}), and no sign change "
                        f"across it confirms a root there", (a, b)) from None


def vanishing(located: np.ndarray, references: list[np.ndarray]) -> int:
    """The number of singular values (arrays sorted largest first) that vanish at a located
    singular point, judged against the problem's own scale rather than sigma_max.

    Near a zero at x*, a vanishing singular value behaves like c |x - x*|, so at a point located
    to ~1e-9 of the interval its ratio to its values at points ~the interval away (the
    ``references``) is ~1e-9, while a singular value that does not vanish keeps a ratio of
    order one -- whatever the size of the matrix's entries (on a nearly straight helix every
    singular value is small, ~kappa0^2, and sigma_min / sigma_max < 1e-6 at regular points).
    The k-th smallest counts while it is below CONFIRM_RATIO times its largest reference value:
    1e-4 leaves orders of margin on both sides.
    """
    count = 0
    for k in range(1, located.size + 1):
        scale = max(ref[-k] for ref in references)
        if located[-k] <= CONFIRM_RATIO * scale:
            count += 1
        else:
            break
    return count


def gap_dimension(singular_values: np.ndarray, largest: int = 3) -> int:
    """How many of the smallest singular values (sorted largest first) lie below a gap of
    CONFIRM_RATIO from the next one: the kernel dimension of a matrix at a located singular
    point judged from its own spectrum (when no neighbouring point gives a reference), at most
    ``largest``; 0 without such a gap."""
    ascending = np.sort(np.asarray(singular_values))
    dimension = 0
    for j in range(1, min(largest, ascending.size - 1) + 1):
        if ascending[j - 1] <= CONFIRM_RATIO * ascending[j]:
            dimension = j
    return dimension


def chebyshev_roots(measure: Callable[[float], float], a: float, b: float, degree: int, derivative: int = 0,
                    known_ends: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The roots in [a, b] of the interpolant of ``measure`` (or of its ``derivative``-th
    derivative: a double root, where the measure touches zero without changing sign, is a root
    of the first) at the ``degree`` + 1 Chebyshev points of an interval around them, and those
    points and values: (roots, nodes, values).

    For measures that cannot be evaluated accurately close to their roots (a corrector near a
    branch point carries round-off amplified like 1 / distance): the Chebyshev points keep
    their distance from a root, the interpolant of a function analytic on the interval
    converges geometrically in the degree, and it carries the precision.  The interpolant is
    trusted when truncating it by two degrees moves its root by less than CHEBYSHEV_RTOL of
    the interval; otherwise the interval shrinks to a quarter around the root (a function
    with a nearby singularity, e.g. a helix problem near s3 = tau0) and the points are laid
    again (at an odd degree, so that none lies at the centre, on the root found), at most
    CHEBYSHEV_ZOOMS times, as long as that shift keeps falling (the points of
    a narrow interval come near the root, where the measure's noise grows); the fit with the
    smallest shift is returned.  Should a point fall within CHEBYSHEV_GUARD of the
    interval of a root, the points of the next degree are used.

    With ``known_ends`` the measure at a and b costs nothing (it is known there, free of noise)
    and the first fit is on the Chebyshev-Lobatto points of the degree, a and b among them:
    degree - 1 evaluations instead of degree + 1, with the same geometric convergence; should a
    root fall within CHEBYSHEV_GUARD of one of them, the Chebyshev points are laid as above.
    """
    lower, upper = a, b
    best = None
    for zoom in range(CHEBYSHEV_ZOOMS + 1):
        # a zoomed interval is centred on the root found, where an odd number of Chebyshev
        # points (an even degree) has its middle point, in the measure's noise: zooms use an
        # odd degree, whose points straddle the centre
        order = degree if zoom == 0 or degree % 2 else degree + 1
        roots, nodes, values, shift = _chebyshev_fit(measure, lower, upper, order, derivative,
                                                     known_ends and zoom == 0)
        if best is not None and shift >= best[3]:
            break  # a narrower interval brings the points nearer the root's noise: no gain
        best = (roots, nodes, values, shift)
        if roots.size != 1 or shift <= CHEBYSHEV_RTOL * (upper - lower):
            break
        width = 0.25 * (upper - lower)
        lower, upper = max(a, roots[0] - 0.5 * width), min(b, roots[0] + 0.5 * width)
    return best[0], best[1], best[2]


def double_root(measure: Callable[[float], float], a: float, b: float, degree: int, outside: float
                ) -> tuple[np.ndarray, np.ndarray] | None:
    """Where in [a, b] a ``measure`` that has the sign of ``outside`` at both ends and dips
    towards zero between them reaches it: (roots, Chebyshev points), or None.

    * Its double root, where it touches zero: the root of the derivative of its Chebyshev
      interpolant (:func:`chebyshev_roots`), one root;
    * or, where the interpolant there has the sign opposite to ``outside`` beyond
      DOUBLE_ROOT_RTOL of its largest value, the measure crosses zero twice (two simple roots
      close together): the interpolant's own roots on either side of the extremum;
    * None where the interpolant has no extremum or more than one in [a, b] (its fit was then
      neither zoomed nor trusted)."""
    extrema, nodes, values = chebyshev_roots(measure, a, b, degree, derivative=1)
    if extrema.size != 1:
        return None
    x = float(extrema[0])
    bottom = float(lagrange_weights(nodes, x) @ values)
    if not (bottom * outside < 0 and abs(bottom) > DOUBLE_ROOT_RTOL * np.abs(values).max()):
        return np.array([x]), nodes
    # the crossings next to the extremum, one on each side (the interpolant may swing through
    # zero again between an end and the Chebyshev point next to it, where the measure does not)
    crossings = _real_roots(np.polynomial.Chebyshev.fit(nodes, values, nodes.size - 1, domain=[a, b]), a, b)
    left, right = crossings[crossings < x], crossings[crossings > x]
    return (np.array([left.max(), right.min()]), nodes) if left.size and right.size else None


def _chebyshev_points(a: float, b: float, order: int, lobatto: bool) -> np.ndarray:
    """The order + 1 Chebyshev points of [a, b] (the roots of T_{order+1}), or with ``lobatto``
    its Chebyshev-Lobatto points (the extrema of T_order, a and b among them)."""
    k = np.arange(order + 1)
    angles = np.pi * k / order if lobatto else np.pi * (2 * k + 1) / (2 * (order + 1))
    points = 0.5 * (a + b) + 0.5 * (b - a) * np.cos(angles)
    if lobatto:
        points[0], points[-1] = b, a  # exactly the ends, where the measure is known
    return points


def _chebyshev_fit(measure, a: float, b: float, degree: int, derivative: int = 0, lobatto: bool = False):
    """(roots in [a, b] of the interpolant's ``derivative``-th derivative, nodes, values, how far
    the root moves when two degrees are dropped); first on the Chebyshev-Lobatto points with
    ``lobatto`` (:func:`chebyshev_roots`)."""
    layouts = [(degree, False), (degree + 1, False)]
    if lobatto:
        layouts.insert(0, (degree, True))
    for order, ends in layouts:
        nodes = _chebyshev_points(a, b, order, ends)
        try:
            values = np.array([measure(x) for x in nodes])
        except (RuntimeError, ValueError) as error:
            raise LocationError(f"the measure cannot be evaluated on [{a:.12g}, {b:.12g}]: {error}", (a, b)) from None
        series = np.polynomial.Chebyshev.fit(nodes, values, order, domain=[a, b])
        roots = _real_roots(series.deriv(derivative), a, b)
        if roots.size == 0 or np.abs(nodes[:, None] - roots[None, :]).min() > CHEBYSHEV_GUARD * (b - a):
            break
    shift = np.inf
    if roots.size == 1:
        coarse = _real_roots(series.truncate(order - 1).deriv(derivative), a, b)
        if coarse.size:
            shift = float(np.abs(coarse - roots[0]).min())
    return roots, nodes, values, shift


def _real_roots(series, a: float, b: float) -> np.ndarray:
    roots = series.roots()
    roots = np.sort(roots[np.abs(roots.imag) <= CHEBYSHEV_GUARD * (b - a)].real)
    return roots[(roots >= a) & (roots <= b)]


def lagrange_weights(xs: np.ndarray, x: float) -> np.ndarray:
    """Weights w with sum_k w_k f(xs_k) the polynomial interpolant of f at x."""
    xs = np.asarray(xs, dtype=float)
    weights = np.ones(xs.size)
    for k in range(xs.size):
        for j in range(xs.size):
            if j != k:
                weights[k] *= (x - xs[j]) / (xs[k] - xs[j])
    return weights


def minimum_on(measure: Callable[[float], float], a: float, b: float, samples: int,
               xtol: float) -> Located:
    """The smallest interior minimum of ``measure`` on [a, b]: the best of ``samples`` samples
    between the ends, refined by Brent's minimiser (golden section and parabolic steps, which
    also converge on the V-shaped minimum of a singular value) to ``xtol`` in x.  Evaluations
    that raise count as +inf (the minimum is not there)."""

    def guarded(x: float) -> float:
        try:
            return measure(x)
        except (RuntimeError, ValueError):
            return np.inf

    grid = np.linspace(a, b, samples + 2)
    values = np.array([guarded(x) for x in grid])
    if not np.isfinite(values[1:-1]).any():
        raise LocationError(f"the measure cannot be evaluated anywhere inside [{a:.12g}, {b:.12g}]", (a, b))
    best = int(np.argmin(values))
    if best in (0, grid.size - 1):
        raise LocationError(f"the smallest value on [{a:.12g}, {b:.12g}] lies at its end {grid[best]:.12g}: "
                            "no interior minimum", (a, b))
    triple = (float(grid[best - 1]), float(grid[best]), float(grid[best + 1]))
    result = minimize_scalar(guarded, bracket=triple, method="brent",
                             options={"xtol": xtol / max(abs(triple[1]), 1.0)})
    x = float(result.x) if np.isfinite(result.fun) and result.fun <= values[best] else triple[1]
    return Located(x, guarded(x), (triple[0], triple[2]))
