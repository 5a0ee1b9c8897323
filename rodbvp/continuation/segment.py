"""The segment between two accepted points, where special points are located.

A segment starts at an accepted point (its origin) and is parametrised by the arclength
delta along the origin's tangent: the point at delta is the corrector from the origin with
the arclength condition at delta (so delta = ds is the next accepted point).  Every corrector
on the segment is solved on **one frozen mesh** (:func:`rodbvp.bvp.solve.solve` with
``fixed_mesh``): the test functions are then smooth functions of delta, free of the jumps that
mesh refinement adds between trials (which made Brent's iterates wander at the level of the
corrector tolerance), and a root can be located to a tolerance far below that level.

The mesh is the finer of the two end meshes (both met the tolerance they were corrected at);
where special points are located at a tighter tolerance (``locate_tol``), the end point is
first re-solved at that tolerance on an adaptive mesh, and that mesh is frozen.

The correctors start from the cubic Hermite interpolant in delta of the two end points and
their tangents (states through the variational solutions recorded there), not from the tangent
predictor of the origin alone: its error is O(ds^4) instead of O(ds^2).  Near a branch point
that matters: the corrector's Jacobian is nearly singular there, the other branch passes at a
distance ~ |delta - delta*| (or its square root), and Newton from a tangent prediction with an
O(ds^2) error can leave for it (seen at the family III point of problem (a), s3 = 2.34).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from scipy.optimize import brentq

from rodbvp.bvp.locate import lagrange_weights
from rodbvp.bvp.problem import BoundaryValueProblem
from rodbvp.bvp.solve import Solution, check, solve
from rodbvp.continuation.analysis import analyse
from rodbvp.continuation.arclength import ArclengthProblem
from rodbvp.continuation.points import BranchScales, Point
from rodbvp.continuation.settings import ContinuationSettings
from rodbvp.continuation.step import correct

#: Brent's tolerance in the arclength delta, relative to the segment's length.  On a frozen
#: mesh the test functions are smooth in delta, so the root is resolved to this: 1e-9 ds
#: puts the parameter of a located point within ~1e-9 ds |dlambda/ds| of the discrete root,
#: an order below the 1e-8 relative that the toolkit promises for branch points.  Closer is
#: not better: at a distance d from a branch point the corrector's Jacobian has a condition
#: number ~ |J| / d, and at d ~ 1e-11 its round-off (~1e-5 along the bifurcation mode) already
#: fails the solution checks (seen on the helix of problem (a) at s3 = 2.3400554).
LOCATE_RTOL = 1e-9


class Segment:
    """Correctors and their analyses along the segment from ``origin`` (to ``end`` at
    arclength ``length`` along the origin's tangent), cached by delta."""

    def __init__(self, extended: BoundaryValueProblem, scales: BranchScales, settings: ContinuationSettings,
                 origin: Point, end: Point, length: float, trivial: bool = False) -> None:
        self.extended, self.scales, self.settings = extended, scales, settings
        #: the correctors are the problem's trivial solutions (a branch held to it)
        self.trivial = trivial
        self.origin, self.end, self.length = origin, end, float(length)
        self._cache: dict[float, Point] = {0.0: origin}
        self._mesh: np.ndarray | None = None
        #: the tolerance the end points met, and the one the segment's correctors meet
        self.points_tol = min((t for t in (origin.tol, end.tol) if np.isfinite(t)), default=settings.tol)
        self.tol = settings.location_tol(origin.tol, end.tol)

    @property
    def xtol(self) -> float:
        """Brent's tolerance in delta."""
        return LOCATE_RTOL * self.length

    def mesh(self) -> np.ndarray:
        """The frozen mesh of the segment's correctors (made on first use)."""
        if self._mesh is None:
            s = self.settings
            finer = max((self.origin.solution, self.end.solution), key=lambda sol: sol.t.size)
            self._mesh = finer.t
            if self.tol < self.points_tol:
                tight = ArclengthProblem(self.extended, self.origin.u, self.scales.weights * self.origin.tangent,
                                         self.length)
                refined = solve(tight, self.end.solution, tol=self.tol, max_nodes=s.max_nodes)
                if refined.converged:
                    self._mesh = refined.t
        return self._mesh

    @property
    def exact_ends(self) -> bool:
        """Whether the two end points are the segment's correctors at delta = 0 and delta =
        length, test functions included: both on the frozen mesh (Newton to round-off there
        gives the same states) and of constant coefficients (their shooting matrices are
        exponentials, exact whatever the variational steps; the accepted points' fewer
        detection steps would otherwise differ from the correctors').  Then :meth:`at` returns
        them there, and a locator may use them as samples for free."""
        mesh = self.mesh()
        return all(np.array_equal(pt.solution.t, mesh) and pt.symmetric for pt in (self.origin, self.end))

    def _end_derivatives(self) -> tuple[np.ndarray, np.ndarray]:
        """d u / d delta at the two ends: the tangents, scaled so that d(t0 . v)/d delta = 1."""
        weights = self.scales.weights
        turn = float(self.origin.tangent @ self.end.tangent)
        return self.origin.tangent / weights, self.end.tangent / weights / turn

    def _hermite_weights(self, delta: float) -> tuple[float, float, float, float]:
        """The cubic Hermite basis at delta: the weights of (u_origin, its derivative times the
        length, u_end, its derivative times the length)."""
        x, span = delta / self.length, self.length
        return 2 * x**3 - 3 * x**2 + 1, (x**3 - 2 * x**2 + x) * span, -2 * x**3 + 3 * x**2, (x**3 - x**2) * span

    @cached_property
    def _end_states(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The two end points' states on the frozen mesh and their derivatives in delta there
        (what :meth:`predicted` blends at every delta)."""
        t = self.mesh()
        d0, d1 = self._end_derivatives()
        return (self.origin.solution(t), self.origin.linearization.perturbation(d0, t),
                self.end.solution(t), self.end.linearization.perturbation(d1, t))

    def predicted(self, delta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, y, p) at ``delta`` on the frozen mesh: the cubic Hermite interpolant of the two end
        points, their derivatives in delta from their tangents."""
        origin, end = self.origin, self.end
        n = origin.solution.y.shape[0]
        d0, d1 = self._end_derivatives()
        w00, w10, w01, w11 = self._hermite_weights(delta)
        y0, dy0, y1, dy1 = self._end_states
        y = w00 * y0 + w10 * dy0 + w01 * y1 + w11 * dy1
        p = w00 * origin.solution.p + w10 * d0[n:] + w01 * end.solution.p + w11 * d1[n:]
        return self.mesh(), y, p

    def predicted_parameter(self, delta: float) -> float:
        """The continuation parameter (the last unknown) of :meth:`predicted` at ``delta``."""
        d0, d1 = self._end_derivatives()
        w00, w10, w01, w11 = self._hermite_weights(delta)
        return float(w00 * self.origin.parameter + w10 * d0[-1] + w01 * self.end.parameter + w11 * d1[-1])

    def at(self, delta: float) -> Point:
        """The analysed point at arclength ``delta`` (test functions only, no variational
        solution); RuntimeError when its corrector fails."""
        delta = float(delta)
        if delta == self.length and self.exact_ends:
            return self.end
        if delta not in self._cache:
            s = self.settings
            solution = correct(self.extended, self.origin, self.origin.tangent, delta, self.scales,
                               self.tol, s.max_nodes, guess=self.predicted(delta), trivial=self.trivial)
            if not solution.converged:
                raise RuntimeError(solution.failure)
            point = analyse(solution, self.scales, s.variational_steps, self.origin.tangent, events=s.event_measures,
                            record=False)
            point.ds, point.tol = delta, self.tol
            self._cache[delta] = point
        return self._cache[delta]

    def at_parameter(self, value: float) -> Point:
        """The point of the segment at which the continuation parameter is ``value`` (strictly
        between the end points' values), analysed in full: one corrector on the frozen mesh along
        the parameter's own axis (the arclength condition w_lambda (lambda - lambda_origin) =
        w_lambda (value - lambda_origin), that is lambda = value), from the predictor at the delta
        where its parameter is ``value`` (near a pitchfork lambda is quadratic along the
        segment, and the secant's delta predicts another state).  RuntimeError when that
        corrector does not reach round-off on the mesh or lands off the segment (lambda is no
        coordinate of the branch there: a fold next to ``value``)."""
        origin, end = self.origin, self.end
        if not (origin.parameter - value) * (end.parameter - value) < 0:
            raise RuntimeError(f"{value:.12g} is not strictly between the segment's parameters "
                               f"{origin.parameter:.12g} and {end.parameter:.12g}")
        delta = brentq(lambda d: self.predicted_parameter(d) - value, 0.0, self.length, xtol=self.xtol)
        axis = np.zeros(origin.u.size)
        axis[-1] = 1.0
        weight = float(self.scales.weights[-1])
        solution = correct(self.extended, origin, axis, weight * (value - origin.parameter), self.scales,
                           self.tol, self.settings.max_nodes, guess=self.predicted(delta),
                           trivial=self.trivial)
        if not solution.converged or solution.status != 0:
            raise RuntimeError(solution.failure or f"the corrector at the bound ended short of round-off: "
                                                   f"{solution.message}")
        point = self._analysed(solution, 0.0)
        point.ds = self.offset_of(point)
        if not 0.0 < point.ds <= self.length:
            raise RuntimeError(f"the corrector at {value:.12g} landed off the segment (at {point.ds:.3g} of "
                               f"its length {self.length:.3g})")
        return point

    def _analysed(self, solution: Solution, delta: float) -> Point:
        """A point of the segment analysed in full, as an accepted point is."""
        point = analyse(solution, self.scales, self.settings.variational_steps, self.origin.tangent,
                        events=self.settings.event_measures)
        point.ds, point.tol = float(delta), self.tol
        return point

    def located(self, delta: float) -> Point:
        """The point at ``delta`` analysed in full (with its variational solution, as an accepted
        point has it: a located special point is a point of the branch)."""
        trial = self.at(delta)
        if trial.linearization is not None and trial.linearization.recorded:
            return trial
        return self._analysed(trial.solution, delta)

    def interpolated(self, deltas: np.ndarray, delta: float) -> Point:
        """The point at ``delta`` interpolated (polynomially in delta) from the correctors at
        ``deltas``, all on the frozen mesh: where the corrector itself is singular (at a branch
        point), its interpolant from nearby correctors is accurate to the interpolation order."""
        points = [self.at(d) for d in deltas]
        weights = lagrange_weights(np.asarray(deltas), delta)
        y = sum(w * pt.solution.y for w, pt in zip(weights, points))
        p = sum(w * pt.solution.p for w, pt in zip(weights, points))
        solution = Solution(self.extended, points[0].solution.t, y, p, message="interpolated on the segment")
        solution.diagnostics = check(solution, self.tol)
        return self._analysed(solution, delta)

    def offset_of(self, point: Point) -> float:
        """Arclength of a point from the origin along the origin's tangent."""
        return float(self.origin.tangent @ self.scales.scaled(point.u - self.origin.u))
