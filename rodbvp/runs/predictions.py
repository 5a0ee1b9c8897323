"""The classical or linearised prediction of each problem kind's branch points, in the units of
its continuation parameter (for summary.md).

* ``elastica_pinned`` in P: Euler, P L^2/B = pi^2 n^2;
* ``greenhill`` clamped in ``twist``: M L/B = chi3 twist = 2 x_n, tan x_n = x_n (8.98682 for
  n = 1); hinged in ``M``: M L/B = 2 pi n;
* ``twisted_ring`` in ``twist``: Michell, chi3 kappa3 rho = sqrt(n^2 - 1), n >= 2, i.e.
  twist = kappa3 2 pi rho = 2 pi sqrt(n^2 - 1) / chi3;
* ``helix_force_axis`` in ``s3``: the paper's critical twists (both roots,
  :func:`rodbvp.exact.predictions.critical_twist`), families I and III for conditions (a), II for
  (b) and (c); ``pinned_helix`` in ``twist`` = kappa3 L: family I;
* ``anisotropic_helix`` in ``s3``: those of ``helix_force_axis`` (the isotropic limit) and the
  paper's anisotropic twists, both signs of q
  (:func:`rodbvp.exact.predictions.anisotropic_critical_twist`).

Other kinds and parameters have none (an empty list).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

#: Modes tried per family: enough for any bounded range of the shipped problems.
MAX_MODES = 40
#: A located point is "the" prediction when within this relative distance of it.
MATCH_RTOL = 1e-3


@dataclass(frozen=True)
class Prediction:
    value: float
    name: str


def _tan_roots(count: int) -> np.ndarray:
    try:
        from rodbvp.exact.predictions import tan_roots

        return tan_roots(count)
    except ImportError:  # pragma: no cover - the predictions module is optional
        from scipy.optimize import brentq

        return np.array([brentq(lambda x: np.sin(x) - x * np.cos(x), n * np.pi, n * np.pi + np.pi / 2)
                         for n in range(1, count + 1)])


def predictions(kind: str, values: Mapping, parameter: str, bounds: tuple[float, float],
                domain=None) -> list[Prediction]:
    """The predicted branch points of branch 1 inside ``bounds`` (and ``domain``), sorted."""
    found: list[Prediction] = []
    if kind == "elastica_pinned" and parameter == "P":
        length = values["length"]
        found = [Prediction((math.pi * n / length) ** 2, f"Euler n = {n}: P L²/B = {n * n if n > 1 else ''}π²")
                 for n in range(1, MAX_MODES + 1)]
    elif kind == "greenhill" and values["support"] == "clamped" and parameter == "twist":
        roots = _tan_roots(MAX_MODES)
        found = [Prediction(2 * x / values["chi3"], f"Greenhill clamped n = {n}: M L/B = 2·{x:.6f}")
                 for n, x in enumerate(roots, start=1)]
    elif kind == "greenhill" and values["support"] == "hinged" and parameter == "M":
        found = [Prediction(2 * math.pi * n / values["length"], f"Greenhill hinged n = {n}: M L/B = {2 * n}π")
                 for n in range(1, MAX_MODES + 1)]
    elif kind == "twisted_ring" and parameter == "twist":
        found = [Prediction(2 * math.pi * math.sqrt(n * n - 1) / values["chi3"],
                            f"Michell n = {n}: χ3 κ3 ρ = √{n * n - 1}") for n in range(2, MAX_MODES + 2)]
    elif kind in ("helix_force_axis", "pinned_helix"):
        found = _helix(kind, values, parameter)
    elif kind == "anisotropic_helix":
        found = _helix("helix_force_axis", values, parameter) + _anisotropic(values, parameter)
    lower, upper = bounds
    inside = [p for p in found if lower <= p.value <= upper and (domain is None or p.value in domain)]
    return sorted(inside, key=lambda p: p.value)


def _helix(kind: str, values: Mapping, parameter: str) -> list[Prediction]:
    try:
        from rodbvp.exact.predictions import ROOTS, critical_twist
    except ImportError:  # pragma: no cover - the predictions module is optional
        return []
    if kind == "helix_force_axis":
        if parameter != "s3":
            return []
        families = ("I", "III") if values.get("conditions", "a") == "a" else ("II",)
    else:
        if parameter != "twist":
            return []
        families = ("I",)
    radius = values.get("radius", 1.0)
    length = values.get("length") or 2 * math.pi * radius
    out = []
    for family in families:
        for mode in range(1, MAX_MODES + 1):
            for root in ROOTS:
                twist = critical_twist(family, mode, root, values["alpha"], radius, values.get("chi3", 2 / 3), length)
                if twist.s3 is None:
                    continue
                value = twist.s3 if kind == "helix_force_axis" else \
                    (twist.s3 / twist.chi3 + values.get("c3", 0.0)) * length
                out.append(Prediction(value, f"family {family} n = {mode} ({root} root)"))
    return out


def _anisotropic(values: Mapping, parameter: str) -> list[Prediction]:
    try:
        from rodbvp.exact.predictions import anisotropic_critical_twist
    except ImportError:  # pragma: no cover - the predictions module is optional
        return []
    if parameter != "s3":
        return []
    families = ("I", "III") if values.get("conditions", "a") == "a" else ("II",)
    radius = values.get("radius", 1.0)
    length = values.get("length") or 2 * math.pi * radius
    return [Prediction(twist.s3, f"anisotropic family {family} n = {mode} (q {sign} 0)")
            for family in families for mode in range(1, MAX_MODES + 1) for sign in ("+", "-")
            for twist in (anisotropic_critical_twist(family, mode, sign, values["alpha"], radius,
                                                     values.get("chi3", 2 / 3), length),)]


def nearest(value: float, candidates: list[Prediction]) -> tuple[Prediction | None, float]:
    """The prediction nearest ``value`` and the relative difference (nan without one)."""
    if not candidates or not math.isfinite(value):
        return None, math.nan
    best = min(candidates, key=lambda p: abs(p.value - value))
    scale = max(abs(best.value), 1e-300)
    return best, abs(value - best.value) / scale


__all__ = ["MATCH_RTOL", "Prediction", "nearest", "predictions"]
