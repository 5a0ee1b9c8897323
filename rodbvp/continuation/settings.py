"""Step control, stop conditions and detection switches of a continuation, checked once.

:class:`ContinuationSettings` is frozen and validated when it is built (in the spirit of
BifurcationKit's ``ContinuationPar``): a bad value raises :class:`SettingsError` naming the
field and what is allowed.  A switched branch gets ``dataclasses.replace(settings, ...)``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from rodbvp.bvp.linearized import StepsError, check_steps
from rodbvp.bvp.solve import DEFAULT_MAX_NODES, Solution

#: Variational steps per point along a branch (see ContinuationSettings.variational_steps),
#: extrapolated with half as many (:mod:`rodbvp.bvp.linearized`), with the Jacobians at two
#: thirds of the points of the 1500 plain steps this replaced and closer to converged shooting
#: matrices (max-norm, relative, against 12000-step references): 2.3e-9 against 4.4e-7 on the
#: buckled elastica at P L^2/B = 70, 2.1e-12 against 9.8e-11 on a buckled Greenhill rod, and on
#: helices at alpha = pi/64 3.6e-10 against 3.7e-9 at s3 = 3.6, 1.1e-8 against 6.7e-8 at s3 = 6.
CONTINUATION_VARIATIONAL_STEPS = 1000
#: Variational steps at the accepted points of a branch (ContinuationSettings.detection_steps),
#: half of CONTINUATION_VARIATIONAL_STEPS: their test functions only bracket special points and
#: their variational solutions are predictors.  Extrapolated, 500 steps are closer to converged
#: than the 500 plain steps this replaced: 7.5e-8 against 3.6e-5 on the buckled elastica at 70,
#: 6.2e-11 against 7.9e-9 on the Greenhill rod, 1.2e-8 against 3.0e-7 on the helix at pi/64 and
#: s3 = 3.6.  The accepted points also set where the segments lie and their correctors' start,
#: and at alpha = pi/64, where Newton's correctors make the location noise-limited, 250
#: extrapolated steps moved family II's n = 7 point of problem (b) by 1.7e-8 (500: 7.2e-9; 500
#: plain: 3.7e-9).  Symmetric states need none of this: their shooting matrices are exact
#: exponentials, and held to their trivial branch (stay_on_trivial) that point comes out 1.1e-12
#: from the prediction.
CONTINUATION_DETECTION_STEPS = CONTINUATION_VARIATIONAL_STEPS // 2
#: The name of the self-contact event (``contact_thickness``).
CONTACT_EVENT = "contact"


class SettingsError(ValueError):
    """Continuation settings that cannot work; the message names the field."""


def _finite_positive(name: str, value: float) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not np.isfinite(value) or value <= 0:
        raise SettingsError(f"{name} must be a positive finite number, got {value!r}")


@dataclass(frozen=True)
class ContinuationSettings:
    """Step control, stop conditions, detection switches (defaults suit unit-size rods).

    Step sizes are arclengths in the scaled coordinates of the branch (each coordinate of
    u = (y(-1/2), p) divided by its size on the first point, at least 1).
    """

    ds: float = 0.05
    ds_min: float = 1e-5
    ds_max: float = 0.5
    max_steps: int = 100
    bounds: tuple[float, float] = (-np.inf, np.inf)
    #: solve_bvp's tolerance (its relative collocation residual): the first corrector's and,
    #: with adapt_tol, the loosest; with adapt_tol False every corrector's
    tol: float = 1e-6
    #: tolerance of the correctors that locate special points (None: the tightest of the
    #: segment's points' tolerances and tol)
    locate_tol: float | None = None
    #: the relative error of the loads, the end states and the parameters of every point of
    #: the branch: each point's error is estimated and the corrector tolerance chosen from it
    #: along the branch, starting from tol (:mod:`rodbvp.continuation.accuracy`)
    accuracy: float = 1e-8
    #: choose the corrector tolerance to meet ``accuracy`` (False: tol throughout, no estimate)
    adapt_tol: bool = True
    max_nodes: int = DEFAULT_MAX_NODES
    grow: float = 1.5
    shrink: float = 0.5
    #: corrector iterations (solve_bvp's niter) at or below which ds grows
    easy_iterations: int = 2
    #: largest angle (rad) between consecutive tangents, and between the secant of a step
    #: and the tangent it started from: a larger turn is a jump to another branch (or a
    #: branch too sharply curved for the step), and the step is retried shorter
    max_turn: float = 0.3
    detect_folds: bool = True
    detect_branch_points: bool = True
    detect_double_kernels: bool = True
    #: hold the branch to the problem's trivial branch (helix, straight rod, ring; only problems
    #: that know theirs, ``BoundaryValueProblem.trivial``; not on switched branches): the
    #: correctors are the closed-form trivial solutions, checked like any other
    #: (:func:`~rodbvp.continuation.step.trivial_corrector`), and a step that leaves it where
    #: Newton corrects instead is rejected
    stay_on_trivial: bool = False
    #: Runge-Kutta steps of the variational solution at every point (fewer than the
    #: linearised-problem default: the tests only need its sign and smoothness, and the
    #: located points keep ~1e-10 relative accuracy); on states with constant Jacobians
    #: (helices, straight rods) the shooting matrix is the exact exponential and the steps set
    #: the grid from which the recorded solution is interpolated
    variational_steps: int = CONTINUATION_VARIATIONAL_STEPS
    #: Runge-Kutta steps at the accepted points of a branch: their test functions only bracket
    #: special points (by their signs and dips), their tangents and variational solutions are
    #: predictors; the first point, the located points and switching use variational_steps
    detection_steps: int = CONTINUATION_DETECTION_STEPS
    #: user events: name -> scalar measure of a solution; zeros are labelled UZ
    events: Mapping[str, Callable[[Solution], float]] = field(default_factory=dict)
    #: names of user events whose located zero ends the branch (e.g. a self-contact,
    #: :class:`~rodbvp.continuation.contact.SelfContact`)
    terminal_events: Sequence[str] = ()
    #: types of special points ("LP", "BP") whose first located one ends the branch there
    stop_at: Sequence[str] = ()
    #: the rod's thickness: self-contact (the gap of non-neighbouring points, less it) is an
    #: event "contact" that is located and ends the branch (None: not watched)
    contact_thickness: float | None = None
    #: end the branch once the centreline's largest distance from the trivial solution at the
    #: same parameters exceeds this (a length; problems that know their trivial branch)
    max_displacement: float | None = None
    #: user stop predicates: a point for which one returns True ends the branch (EP)
    stop_when: Sequence[Callable[[Solution], bool]] = ()

    def __post_init__(self) -> None:
        for name in ("ds", "ds_min", "ds_max", "tol", "accuracy"):
            _finite_positive(name, getattr(self, name))
        if self.locate_tol is not None:
            _finite_positive("locate_tol", self.locate_tol)
        if not self.ds_min <= self.ds <= self.ds_max:
            raise SettingsError(f"step sizes must satisfy ds_min <= ds <= ds_max, got ds_min = {self.ds_min}, "
                                f"ds = {self.ds}, ds_max = {self.ds_max}")
        for name in ("max_steps", "max_nodes", "easy_iterations"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < (0 if name == "easy_iterations" else 1):
                raise SettingsError(f"{name} must be a whole number >= {0 if name == 'easy_iterations' else 1}, "
                                    f"got {value!r}")
        for name in ("variational_steps", "detection_steps"):
            try:
                check_steps(getattr(self, name))
            except StepsError as error:
                raise SettingsError(f"{name}: {error}") from None
        if not 0.0 < self.shrink < 1.0 < self.grow:
            raise SettingsError(f"the step factors must satisfy 0 < shrink < 1 < grow, got shrink = {self.shrink}, "
                                f"grow = {self.grow}")
        if not 0.0 < self.max_turn < np.pi / 2:
            raise SettingsError(f"max_turn must lie in (0, pi/2) rad, got {self.max_turn}")
        bounds = tuple(self.bounds)
        if len(bounds) != 2 or not all(isinstance(b, (int, float)) and not np.isnan(b) for b in bounds) \
                or not bounds[0] < bounds[1]:
            raise SettingsError(f"bounds must be (lower, upper) with lower < upper, got {self.bounds!r}")
        object.__setattr__(self, "bounds", (float(bounds[0]), float(bounds[1])))
        for name in ("contact_thickness", "max_displacement"):
            if getattr(self, name) is not None:
                _finite_positive(name, getattr(self, name))
        if self.contact_thickness is not None and CONTACT_EVENT in self.events:
            raise SettingsError(f"an event is already named {CONTACT_EVENT!r}: rename it or drop contact_thickness")
        unknown = [name for name in self.terminal_events if name not in self.events]
        if unknown:
            raise SettingsError(f"terminal_events {unknown} are not among the events {sorted(self.events)}")
        wrong = [kind for kind in self.stop_at if kind not in ("LP", "BP")]
        if wrong:
            raise SettingsError(f"stop_at takes special-point types 'LP' and 'BP', got {wrong}")

    @property
    def event_measures(self) -> dict[str, Callable[[Solution], float]]:
        """The user events and, with ``contact_thickness``, the self-contact gap."""
        measures = dict(self.events)
        if self.contact_thickness is not None:
            from rodbvp.continuation.contact import SelfContact

            measures[CONTACT_EVENT] = SelfContact(self.contact_thickness)
        return measures

    @property
    def terminal_event_names(self) -> tuple[str, ...]:
        return tuple(self.terminal_events) + ((CONTACT_EVENT,) if self.contact_thickness is not None else ())

    def location_tol(self, *point_tols: float) -> float:
        """The tolerance of the correctors that locate special points between points corrected
        at ``point_tols``: locate_tol, else the tightest of them and of tol."""
        if self.locate_tol is not None:
            return self.locate_tol
        known = [t for t in point_tols if np.isfinite(t)] + [self.tol]
        return min(known)
