"""Self-contact of a rod as a continuation event.

A rod of thickness h touches itself where two of its centreline points that are not
neighbours along it come within h of each other.  :class:`SelfContact` measures the gap

    g = min { |Y(s) - Y(s')| : |s - s'| >= e } - h,

with the exclusion e a few thicknesses (points closer than that along the rod are neighbours,
whose distance is about |s - s'| > h on any centreline that is not folded within a thickness);
g > 0 while the rod is free, g = 0 at contact.  As a user event (``ContinuationSettings.events``)
its zero is located as a UZ; listed in ``terminal_events`` (or with ``contact_thickness``) it
ends the branch there
(:class:`~rodbvp.continuation.points.Stop.EVENT`).

The minimum is found on a grid of the centreline and refined over (s, s') from the grid's
best pair, so that g is a smooth function of the solution where the closest pair moves
smoothly (root finding on it needs that).  The centreline is the solution's own reconstruction
(:func:`rodbvp.bvp.shape.centreline`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from rodbvp.bvp.problem import T_END, T_START
from rodbvp.bvp.shape import centreline
from rodbvp.bvp.solve import Solution

#: Points of the grid on which the closest pair is first looked for.
CONTACT_GRID = 241
#: Default exclusion, in rod thicknesses: points closer along the rod are neighbours.
EXCLUSION_THICKNESSES = 4.0


@dataclass(frozen=True)
class SelfContact:
    """The gap between non-neighbouring parts of the rod minus its ``thickness`` (a measure of a
    solution: positive while free, zero at contact).

    Parameters
    ----------
    thickness : float
        The rod's thickness h (its diameter), in the units of the length.
    exclusion : float, optional
        Points closer than this along the rod are neighbours (default EXCLUSION_THICKNESSES h).
    """

    thickness: float
    exclusion: float | None = None

    def __post_init__(self) -> None:
        if not (np.isfinite(self.thickness) and self.thickness > 0):
            raise ValueError(f"the rod's thickness must be positive and finite, got {self.thickness}")
        if self.exclusion is not None and not (np.isfinite(self.exclusion) and self.exclusion > 0):
            raise ValueError(f"the contact exclusion must be positive and finite, got {self.exclusion}")

    @property
    def neighbourhood(self) -> float:
        return EXCLUSION_THICKNESSES * self.thickness if self.exclusion is None else self.exclusion

    def closest(self, solution: Solution) -> tuple[float, float, float]:
        """(distance, s, s') of the closest pair of non-neighbouring points."""
        length = solution.length
        t = np.linspace(T_START, T_END, CONTACT_GRID)
        points = centreline(solution, t)
        s = length * t
        gaps = np.linalg.norm(points[:, :, None] - points[:, None, :], axis=0)
        allowed = np.abs(s[:, None] - s[None, :]) >= self.neighbourhood
        if not allowed.any():
            return np.inf, np.nan, np.nan
        gaps = np.where(allowed, gaps, np.inf)
        i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
        i, j = min(i, j), max(i, j)
        spacing = s[1] - s[0]

        def distance(pair: np.ndarray) -> float:
            ends = centreline(solution, pair / length)
            return float(np.linalg.norm(ends[:, 0] - ends[:, 1]))

        bounds = [(max(s[0], s[i] - spacing), min(s[-1], s[i] + spacing)),
                  (max(s[0], s[j] - spacing), min(s[-1], s[j] + spacing))]
        result = minimize(distance, np.array([s[i], s[j]]), method="L-BFGS-B", bounds=bounds,
                          options={"ftol": 1e-15, "gtol": 1e-12})
        pair = result.x if result.fun <= gaps[i, j] and abs(result.x[1] - result.x[0]) >= self.neighbourhood \
            else np.array([s[i], s[j]])
        return distance(pair), float(pair[0]), float(pair[1])

    def __call__(self, solution: Solution) -> float:
        return self.closest(solution)[0] - self.thickness
