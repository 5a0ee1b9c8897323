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

import numpy as np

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
                 origin: Point, end: Point, length: float) -> None:
        self.extended, self.scales, self.settings = extended, scales, settings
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

    def predicted(self, delta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, y, p) at ``delta`` on the frozen mesh: the cubic Hermite interpolant of the two end
        points, their derivatives in delta from their tangents."""
        t = self.mesh()
        origin, end, weights = self.origin, self.end, self.scales.weights
        n = origin.solution.y.shape[0]
        # d u / d delta at the ends: the tangents, scaled so that d(t0 . v)/d delta = 1
        d0 = origin.tangent / weights
        d1 = end.tangent / weights / float(origin.tangent @ end.tangent)
        x = delta / self.length
        h00, h10, h01, h11 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x, -2 * x**3 + 3 * x**2, x**3 - x**2
        span = self.length
        y = (h00 * origin.solution(t) + h10 * span * origin.linearization.perturbation(d0, t)
             + h01 * end.solution(t) + h11 * span * end.linearization.perturbation(d1, t))
        p = (h00 * origin.solution.p + h10 * span * d0[n:] + h01 * end.solution.p + h11 * span * d1[n:])
        return t, y, p

    def at(self, delta: float) -> Point:
        """The analysed point at arclength ``delta`` (test functions only, no variational
        solution); RuntimeError when its corrector fails."""
        delta = float(delta)
        if delta not in self._cache:
            s = self.settings
            solution = correct(self.extended, self.origin, self.origin.tangent, delta, self.scales,
                               self.tol, s.max_nodes, guess=self.predicted(delta))
            if not solution.converged:
                raise RuntimeError(solution.failure)
            point = analyse(solution, self.scales, s.variational_steps, self.origin.tangent, events=s.event_measures,
                            record=False)
            point.ds, point.tol = delta, self.tol
            self._cache[delta] = point
        return self._cache[delta]

    def at_parameter(self, value: float) -> Point:
        """The point of the segment at which the continuation parameter is ``value`` (between the
        end points' values), analysed in full: one corrector on the frozen mesh with the
        arclength condition replaced by lambda = value, from the predictor at the delta where the
        secant of the segment reaches ``value``.  RuntimeError when it fails (lambda is no
        coordinate of the branch there: a fold next to ``value``)."""
        origin, end = self.origin, self.end
        delta = self.length * (value - origin.parameter) / (end.parameter - origin.parameter)
        # the arclength condition w . (u - u_origin) = ds with w = e_lambda: lambda = value
        parameter_axis = np.zeros(origin.u.size)
        parameter_axis[-1] = 1.0
        problem = ArclengthProblem(self.extended, origin.u, parameter_axis, value - origin.parameter)
        solution = solve(problem, self.predicted(delta), tol=self.tol, fixed_mesh=True, roundoff=True)
        solution.problem = self.extended
        if not solution.converged:
            raise RuntimeError(solution.failure)
        point = analyse(solution, self.scales, self.settings.variational_steps, origin.tangent,
                        events=self.settings.event_measures)
        point.tol = self.tol
        point.ds = self.offset_of(point)
        return point

    def located(self, delta: float) -> Point:
        """The point at ``delta`` analysed in full (with its variational solution, as an accepted
        point has it: a located special point is a point of the branch)."""
        trial = self.at(delta)
        if trial.linearization is not None and trial.linearization.history is not None:
            return trial
        point = analyse(trial.solution, self.scales, self.settings.variational_steps, self.origin.tangent,
                        events=self.settings.event_measures)
        point.ds, point.tol = float(delta), self.tol
        return point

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
        point = analyse(solution, self.scales, self.settings.variational_steps, self.origin.tangent,
                        events=self.settings.event_measures)
        point.ds, point.tol = float(delta), self.tol
        return point

    def offset_of(self, point: Point) -> float:
        """Arclength of a point from the origin along the origin's tangent."""
        return float(self.origin.tangent @ self.scales.scaled(point.u - self.origin.u))
