"""Special points as events: what crosses between two accepted points, and how it is located
and confirmed on the segment between them (:class:`~rodbvp.continuation.segment.Segment`).

Each detector has a ``kind`` (AUTO's type), ``crossed(before, previous, new)`` and
``locate(segment, before, previous, new) -> list[Finding]``; a new detector is a new class.

* :class:`Fold` (LP): the tangent's parameter component changes sign.
* :class:`BranchPoint` (BP): sign(det A) sigma_min(A) changes sign (A the bordered matrix).
* :class:`DoubleKernel` (BP): sigma_min(A) dips without a sign change -- a symmetry-induced
  kernel of dimension two (the isotropic straight rod, the ring), where no determinant
  changes sign; located as the double root of det A (two singular values vanish linearly, so
  det A ~ (delta - delta*)^2), else as the minimum of sigma_min.
* :class:`UserEvent` (UZ): a user measure changes sign.
* :class:`Bound` (EP): the parameter reaches a bound or the edge of the problem's domain;
  located by one corrector with the parameter held at the edge.

**No label without proof.**  A sign change is not yet a branch point: the bordered matrix's
determinant also changes sign where the tangent's orientation flips or the corrector crossed
to another branch, without any singular value vanishing.  A located branch point is confirmed
only where singular values of A vanish, judged against their values at the segment's ends
(:func:`rodbvp.bvp.locate.vanishing`: a scale every problem carries with it); the kernel
dimension is the number of vanishing singular values.  A sign change whose smallest singular
value does not vanish is kept as "unconfirmed", with its numbers, and labels nothing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from rodbvp.bvp.locate import (
    CONFIRM_RATIO,
    DIP_DEPTH,
    LocationError,
    chebyshev_roots,
    double_root,
    minimum_on,
    root_on,
    vanishing,
)
from rodbvp.bvp.solve import Solution
from rodbvp.continuation.points import BRACKETED, LOCATED, UNCONFIRMED, Point, SpecialPoint
from rodbvp.continuation.segment import Segment

#: Interior samples of sigma_min that bracket its minimum before Brent refines it.
MINIMUM_SAMPLES = 7
#: Degree of the Chebyshev interpolant of det A whose roots are the branch points on a segment.  Near a
#: branch point a corrector carries round-off amplified by its Jacobian's condition number,
#: ~ e / d at a distance d, which moves the BP test at first order at a transcritical point
#: (measured: e ~ 2e-16 to 1e-15 in tau x delta on helices, while the slope of tau is 0.2 at
#: alpha = pi/4 and 1e-4 at alpha = pi/64, where tau ~ kappa0^2): no root finder that closes in
#: on the root can beat that noise.  The Chebyshev points of the segment keep their distance
#: from the root and tau is analytic in delta there.  With the correctors at round-off, the
#: critical-twist table (benchmarks/bench_table.py, 130 critical twists) came out within 1.1e-12,
#: 7.6e-12 and 1.3e-12 of the linearised problem's at degrees 6, 8 and 10; degree 8 moved the 90
#: helix BPs of ``rodbvp plots`` by at most 1.4e-12 from degree 10's, and the BPs of the straight
#: elastica and the anisotropic Greenhill rod (benchmarks/bench_auto.py, collocation order 4)
#: by nothing visible at their accuracy (9e-16 and 1.8e-10), in 32 segment correctors against 40
#: and 20 against 24; at order 6 Greenhill's come out 4e-11 off, against degree 10's 4e-14 (the
#: fit stops at CHEBYSHEV_RTOL).  Degree 6 would need a zoom on the straight elastica's segments
#: (56 correctors).  The stored point is the same interpolant of the correctors' states, at the
#: root.  Where the segment's end points are its own correctors
#: (:attr:`~rodbvp.continuation.segment.Segment.exact_ends`: straight rods, helices in their
#: frame) they are two of the points (Chebyshev-Lobatto): 7 correctors, not 9.
BP_DEGREE = 8


@dataclass
class Finding:
    """What locating a crossing gave: the located point (None when not located or not
    confirmed) and its record."""

    point: Point | None
    special: SpecialPoint


def _bracketed(kind: str, previous: Point, new: Point, error: Exception, event: str = "") -> Finding:
    lo, hi = previous.parameter, new.parameter
    return Finding(None, SpecialPoint(kind, None, 0.5 * (lo + hi), event=event, status=BRACKETED,
                                      bracket=(lo, hi), message=f"not located: {error}"))


def _located(kind: str, point: Point, previous: Point, new: Point, test: float, event: str = "") -> Finding:
    """The finding of a point located between ``previous`` and ``new``, its test value ``test``."""
    return Finding(point, SpecialPoint(kind, None, point.parameter, event=event, status=LOCATED,
                                       bracket=(previous.parameter, new.parameter), test=float(test)))


def _root(kind: str, segment: Segment, previous: Point, new: Point, measure: Callable[[Point], float],
          event: str = "") -> Finding:
    """Locate the root of ``measure`` on the segment; a failure keeps the bracket."""
    try:
        found = root_on(lambda delta: measure(segment.at(delta)), 0.0, segment.length, segment.xtol,
                        fa=measure(previous), fb=measure(new))
        point = segment.located(found.x)
    except (LocationError, RuntimeError) as error:
        return _bracketed(kind, previous, new, error, event)
    point.ds = found.x
    return _located(kind, point, previous, new, measure(point), event)


def _confirmed(kind: str, point: Point, references: list[Point], bracket: tuple[float, float]) -> Finding:
    """The finding of a root of the BP test located at ``point``: confirmed, with its kernel
    dimension, where singular values vanish against their values at the ``references``; else
    kept "unconfirmed" with its numbers (module docstring)."""
    dimension = vanishing(point.singular_values, [ref.singular_values for ref in references])
    if dimension == 0:
        ratio = point.sigma_min / max(ref.sigma_min for ref in references)
        message = (f"detected, not confirmed: the BP test changes sign between {bracket[0]:.10g} and "
                   f"{bracket[1]:.10g}, but sigma_min = {point.sigma_min:.3e} at the root {point.parameter:.10g} "
                   f"is {ratio:.2e} of its value at the neighbours (> {CONFIRM_RATIO:g}): a sign change without a "
                   "singular point")
        return Finding(None, SpecialPoint(kind, None, point.parameter, status=UNCONFIRMED, bracket=bracket,
                                          test=point.bp_test, message=message))
    point.kernel_dimension = dimension
    return Finding(point, SpecialPoint(kind, None, point.parameter, kernel_dimension=dimension, status=LOCATED,
                                       bracket=bracket, test=point.bp_test))


class Fold:
    """LP: the parameter component of the tangent changes sign."""

    kind = "LP"
    #: the segment it is located on starts at the previous point (DoubleKernel: the one before)
    starts_before = False

    def crossed(self, before: Point | None, previous: Point, new: Point) -> bool:
        return previous.lp_test * new.lp_test < 0

    def locate(self, segment: Segment, before: Point | None, previous: Point, new: Point) -> list[Finding]:
        return [_root(self.kind, segment, previous, new, lambda pt: pt.lp_test)]


class BranchPoint:
    """BP (simple kernel): sign(det A) sigma_min(A) changes sign; confirmed by the vanishing
    singular values (module docstring)."""

    kind = "BP"
    starts_before = False

    def crossed(self, before: Point | None, previous: Point, new: Point) -> bool:
        return previous.bp_test * new.bp_test < 0

    def locate(self, segment: Segment, before: Point | None, previous: Point, new: Point) -> list[Finding]:
        bracket = (previous.parameter, new.parameter)
        try:
            # det A, not sign(det A) sigma_min: the determinant is analytic in delta, while
            # sigma_min has kinks where two singular values cross (near-double kernels)
            scale = previous.log_determinant
            roots, nodes, _ = chebyshev_roots(lambda delta: segment.at(delta).determinant(scale), 0.0,
                                              segment.length, BP_DEGREE, known_ends=segment.exact_ends)
        except (LocationError, RuntimeError) as error:
            return [_bracketed(self.kind, previous, new, error)]
        if roots.size == 0:
            return [_bracketed(self.kind, previous, new, "the interpolant of the BP test has no root on the segment")]
        return [_confirmed(self.kind, segment.interpolated(nodes, delta), [previous, new], bracket)
                for delta in roots]


class DoubleKernel:
    """BP (kernel of dimension two or more): a V-shaped dip of sigma_min without a sign
    change over the two steps around it.

    Where two singular values of A vanish, each linearly, det A = c (delta - delta*)^2 (1 +
    O(delta - delta*)) is analytic and touches zero: the root of the derivative of its
    Chebyshev interpolant (:func:`~rodbvp.bvp.locate.chebyshev_roots`, BP_DEGREE + 1 correctors,
    kept away from the singular corrector at delta*), the one where the interpolant is smallest,
    is the double kernel (:func:`~rodbvp.bvp.locate.double_root`), and the point there is the
    interpolant of the correctors, as a simple BP's is.  Where the interpolant crosses zero twice
    instead, the dip holds two simple branch points close together: its two roots.  Where the
    interpolant has no single extremum on the segment, or no singular value vanishes at it (a
    dip that is no zero), the minimum of sigma_min is located instead, by Brent's minimiser,
    which closes in on a V-shaped minimum only linearly: 34 correctors at the isotropic
    Greenhill rod's double BP (``greenhill("clamped", ...)``, ds = 0.5), against BP_DEGREE + 1.
    """

    kind = "BP"
    starts_before = True

    def crossed(self, before: Point | None, previous: Point, new: Point) -> bool:
        if before is None:
            return False
        return (previous.sigma_min < before.sigma_min and previous.sigma_min < new.sigma_min
                and previous.sigma_min <= DIP_DEPTH * max(before.sigma_min, new.sigma_min)
                and previous.bp_test * new.bp_test > 0 and before.bp_test * previous.bp_test > 0)

    def locate(self, segment: Segment, before: Point | None, previous: Point, new: Point) -> list[Finding]:
        references = [before, previous, new]
        points = self._double_root(segment, previous)
        bracket = (before.parameter, new.parameter)
        if len(points) == 2:  # det A crosses zero twice: two simple branch points
            return [_confirmed(self.kind, point, references, bracket) for point in points]
        point = points[0] if points else None
        reference_values = [ref.singular_values for ref in references]
        dimension = 0 if point is None else vanishing(point.singular_values, reference_values)
        if dimension == 0:
            try:
                found = minimum_on(lambda delta: segment.at(delta).sigma_min, 0.0, segment.length,
                                   MINIMUM_SAMPLES, segment.xtol)
                point = segment.located(found.x)
            except (LocationError, RuntimeError) as error:
                return [_bracketed(self.kind, before, new, error)]
            point.ds = found.x
            dimension = vanishing(point.singular_values, reference_values)
        if dimension == 0:
            ratio = point.sigma_min / max(ref.sigma_min for ref in references)
            message = (f"detected, not confirmed: sigma_min has a minimum {point.sigma_min:.3e} at "
                       f"{point.parameter:.10g}, {ratio:.2e} of its value at the neighbours "
                       f"(> {CONFIRM_RATIO:g}): not a singular point")
            return [Finding(None, SpecialPoint(self.kind, None, point.parameter, status=UNCONFIRMED,
                                               bracket=(before.parameter, new.parameter), test=point.sigma_min,
                                               message=message))]
        point.kernel_dimension = dimension
        return [Finding(point, SpecialPoint(self.kind, None, point.parameter, kernel_dimension=dimension,
                                            status=LOCATED, bracket=(before.parameter, new.parameter),
                                            test=point.sigma_min))]

    @staticmethod
    def _double_root(segment: Segment, previous: Point) -> list[Point]:
        """The point at the double root of det A on the segment, or the two where it crosses
        zero twice (class docstring, :func:`~rodbvp.bvp.locate.double_root`); none when its
        interpolant has no single extremum there or a corrector fails."""
        scale = previous.log_determinant
        try:
            found = double_root(lambda delta: segment.at(delta).determinant(scale), 0.0, segment.length, BP_DEGREE,
                                previous.bp_test)
            if found is None:
                return []
            roots, nodes = found
            return [segment.interpolated(nodes, delta) for delta in roots]
        except (LocationError, RuntimeError, ValueError):
            return []


@dataclass(frozen=True)
class UserEvent:
    """UZ: the user measure ``name`` changes sign (its values are computed at every point)."""

    name: str
    kind = "UZ"
    starts_before = False

    def crossed(self, before: Point | None, previous: Point, new: Point) -> bool:
        return previous.events[self.name] * new.events[self.name] < 0

    def locate(self, segment: Segment, before: Point | None, previous: Point, new: Point) -> list[Finding]:
        return [_root(self.kind, segment, previous, new, lambda pt: pt.events[self.name], event=self.name)]


@dataclass(frozen=True)
class Bound:
    """EP: the parameter leaves [lower, upper] (the bounds, or the problem's domain)."""

    lower: float
    upper: float
    kind = "EP"
    starts_before = False

    def edge(self, previous: Point, new: Point) -> float | None:
        """The edge the step from ``previous`` to ``new`` crossed, or None."""
        if new.parameter > self.upper >= previous.parameter:
            return self.upper
        if new.parameter < self.lower <= previous.parameter:
            return self.lower
        return None

    def crossed(self, before: Point | None, previous: Point, new: Point) -> bool:
        return self.edge(previous, new) is not None

    def locate(self, segment: Segment, before: Point | None, previous: Point, new: Point) -> list[Finding]:
        """The point at the edge itself, by one corrector with the parameter held there; where
        that fails (a fold at the edge: the parameter is no coordinate), the root of
        parameter - edge along the segment."""
        value = self.edge(previous, new)
        try:
            point = segment.at_parameter(value)
        except RuntimeError:
            return [_root(self.kind, segment, previous, new, lambda pt: pt.parameter - value)]
        return [_located(self.kind, point, previous, new, point.parameter - value)]


def user_events(events: dict[str, Callable[[Solution], float]]) -> list[UserEvent]:
    """One detector per user measure."""
    return [UserEvent(name) for name in events]

