"""The problem kinds a run config can name: ``[problem] kind = "..."`` and that kind's keys.

Each :class:`ProblemKind` declares its keys (type, range, meaning; defaults read from the
builder's signature, so they cannot drift from it), the parameters it is meant to be continued
in, its state layout (which decides the output columns) and the classical or linearised
prediction the summary compares its branch points with (:mod:`rodbvp.runs.predictions`).
``rodbvp kinds`` and docs/CONFIG.md print this registry.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

from rodbvp.runs.schema import NODES, NUMBER, POSITIVE, Boolean, Choice, Key, Number

#: The key every kind has: the discretisation its solutions are computed in (its choices come
#: with the compiled modules, :func:`_order_key`).
ORDER_KEY_NAME = "collocation_order"
#: Tilt of a helix: 0 the straight line, pi/2 the circle.
TILT = Number(lower=0.0, upper=math.pi / 2, words="a number in [0, pi/2] (0: the line, pi/2: the circle)")


@dataclass(frozen=True)
class ProblemKind:
    """One problem kind of the config schema."""

    name: str
    summary: str
    keys: tuple[Key, ...]
    #: the parameters the kind is meant to be continued in (``held_parameters`` decides)
    continuation: tuple[str, ...]
    continuation_text: str
    #: "planar", "frame" or "cylindrical": the layout, hence the measure columns and shapes
    layout: str
    prediction_text: str
    build_from: Callable[[dict], tuple]
    #: cross-key checks: values -> [(key, message)]
    relations: Callable[[dict], list[tuple[str, str]]] | None = None

    def key(self, name: str) -> Key | None:
        return next((k for k in self.keys if k.name == name), None)

    def build(self, values: Mapping) -> tuple:
        """(problem, guess) from checked values (keys left at their default are not passed), the
        problem in the collocation of the ``collocation_order`` key (every kind has it)."""
        chosen = {k: v for k, v in values.items() if v is not None}
        order = chosen.pop(ORDER_KEY_NAME, None)
        problem, guess = self.build_from(chosen)
        return (problem, guess) if order is None else (problem.with_collocation_order(order), guess)


def _defaults(function: Callable) -> dict:
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def _helix_keys(builder: Callable) -> tuple[Key, ...]:
    from rodbvp.exact.helix import Helix

    helix, own = _defaults(Helix), _defaults(builder)
    return (
        Key("alpha", TILT, "tilt alpha of the helix"),
        Key("s3", NUMBER, "twist at the start: the axial intrinsic torque s3 = chi3 (kappa3 - c3)"),
        Key("radius", POSITIVE, "radius rho0", helix["radius"]),
        Key("chi3", POSITIVE, "twist-to-bending stiffness ratio k3/k", helix["chi3"]),
        Key("c3", NUMBER, "spontaneous twist", helix["c3"]),
        Key("length", POSITIVE, "rod length L (default 2 pi rho0, the paper's)", None),
        Key("nodes", NODES, "mesh nodes of the starting helix", own["nodes"]),
    )


def _helix_builder(builder: Callable, **fixed) -> Callable[[dict], tuple]:
    def build(values: dict) -> tuple:
        from rodbvp.exact.helix import Helix

        values = dict(values)
        helix = Helix(**{k: values.pop(k) for k in ("alpha", "radius", "chi3", "s3", "c3") if k in values})
        return builder(helix, **values, **fixed)
    return build


def _force_axis_keys(builder: Callable) -> tuple[Key, ...]:
    """The helix's keys and ``conditions``, the force-axis problem (a), (b) or (c) (the
    builder's ``kind``)."""
    from rodbvp.problems import helix_problems as hp

    return _helix_keys(builder) + (Key("conditions", Choice(hp.FORCE_AXIS_KINDS), "the end conditions (a), (b) or (c)",
                                       _defaults(builder)["kind"]),)


def _force_axis_builder(builder: Callable) -> Callable[[dict], tuple]:
    """A force-axis builder fed from a config (its key ``conditions`` is the builder's ``kind``)."""
    helix_builder = _helix_builder(builder)
    return lambda values: helix_builder({("kind" if k == "conditions" else k): x for k, x in values.items()})


def _strip_relations(values: dict) -> list[tuple[str, str]]:
    distance, length = values.get("end_distance"), values.get("length")
    if distance is not None and length is not None and not 0.0 < distance < length:
        return [("end_distance", f"a number in (0, length = {length:g}): the strip buckles only when its "
                                 "ends are closer than its length")]
    return []


def _force_axis_relations(values: dict) -> list[tuple[str, str]]:
    if values.get("alpha") == 0.0:
        return [("alpha", "a tilt > 0: the straight line carries no force, and the force axis of these "
                          "problems is undefined (continue the line as kind = \"greenhill\")")]
    return []


def _order_key() -> Key:
    from rodbvp.bvp.problem import COLLOCATION_ORDERS, DEFAULT_COLLOCATION_ORDER

    return Key(ORDER_KEY_NAME, Choice(COLLOCATION_ORDERS),
               "the collocation: 4, solve_bvp's (cubic continuous solution), or 6 (MIRK6, quintic: far fewer "
               "nodes on deformed rods at the same accuracy, `python benchmarks/bench_order.py`)",
               DEFAULT_COLLOCATION_ORDER)


def _kinds() -> dict[str, ProblemKind]:
    from rodbvp.problems import anisotropic_helix as ah
    from rodbvp.problems import helix_problems as hp
    from rodbvp.problems import straight_rod as sr

    elastica, greenhill, strip = _defaults(sr.elastica_pinned), _defaults(sr.greenhill), _defaults(sr.clamped_strip)
    ring = _defaults(hp.twisted_ring)
    kinds = [
        ProblemKind(
            "elastica_pinned",
            "The planar Euler elastica, pinned at both ends, under the compressive load P (parameter `P`): "
            "branch points at P L^2/B = pi^2 n^2, the buckled branches given by elliptic integrals.",
            (Key("load", NUMBER, "compressive load P at the start (P / B, 1/length^2)"),
             Key("length", POSITIVE, "rod length L", elastica["length"]),
             Key("amplitude", NUMBER, "end rotation (rad) of the first-mode starting guess (0: straight)",
                 elastica["amplitude"]),
             Key("nodes", NODES, "mesh nodes of the guess", elastica["nodes"])),
            ("P", "L"), "`P` (compressive load)", "planar",
            "Euler: P L^2/B = pi^2 n^2.",
            lambda v: sr.elastica_pinned(**v)),
        ProblemKind(
            "greenhill",
            "Greenhill's straight twisted rod (isotropic, along z): `support = \"clamped\"` (both ends clamped, "
            "the second turned by `twist` about z and free to slide axially under zero force) or "
            "`\"hinged\"` (both ends on the axis, turning freely under the dead axial couple `M`).",
            (Key("support", Choice(("clamped", "hinged")), "the end supports"),
             Key("twist", NUMBER, "start: the end rotation (clamped) = kappa3 L; for hinged ends the couple "
                                  "is M = chi3 twist / L"),
             Key("chi3", POSITIVE, "twist-to-bending stiffness ratio k3/k", greenhill["chi3"]),
             Key("length", POSITIVE, "rod length L", greenhill["length"]),
             Key("nodes", NODES, "mesh nodes", greenhill["nodes"]),
             Key("fix_rotation", Boolean(), "fix the rotation about the axis by a phase condition "
                                            "(the buckled branch is then regular: use it in [switch])",
                 greenhill["fix_rotation"]),
             Key("twist_free", Boolean(), "write the rod in the twist-free frame", greenhill["twist_free"])),
            ("twist", "M", "L"), "`twist` (clamped) or `M` (hinged)", "frame",
            "Greenhill: M L/B = 2 x_n with tan x_n = x_n (clamped, 8.98682 for n = 1), M L/B = 2 pi n (hinged).",
            lambda v: sr.greenhill(**v)),
        ProblemKind(
            "clamped_strip",
            "A buckled planar strip clamped at both ends at the distance `end_distance` < L, the first clamp "
            "turned by the parameter `angle`: the arch snaps at folds (LP).",
            (Key("end_distance", POSITIVE, "distance of the clamps, 0 < end_distance < length", strip["end_distance"]),
             Key("clamp_angle", NUMBER, "start: the first clamp's angle (rad)", strip["clamp_angle"]),
             Key("length", POSITIVE, "rod length L", strip["length"]),
             Key("nodes", NODES, "mesh nodes", strip["nodes"])),
            ("angle", "L"), "`angle` (the first clamp's angle)", "planar",
            "none (folds only).",
            lambda v: sr.clamped_strip(**v), _strip_relations),
        ProblemKind(
            "twisted_ring",
            "Michell's twisted ring: a closed isotropic rod whose ends are joined with the cross section turned "
            "by `twist` = kappa3 L about the tangent.",
            (Key("twist", NUMBER, "start: the twist kappa3 L (the untwisted ring, 0, is singular)"),
             Key("chi3", POSITIVE, "twist-to-bending stiffness ratio k3/k", ring["chi3"]),
             Key("radius", POSITIVE, "ring radius rho", ring["radius"]),
             Key("nodes", NODES, "mesh nodes", ring["nodes"]),
             Key("twist_free", Boolean(), "write the rod in the twist-free frame", ring["twist_free"]),
             Key("fix_shift", Boolean(), "fix the starting point on the closed rod by a phase condition "
                                         "(the buckled ring is then regular: use it in [switch])", ring["fix_shift"])),
            ("twist", "L"), "`twist`", "frame",
            "Michell: chi3 kappa3 rho = sqrt(n^2 - 1), n >= 2 (family I at alpha = pi/2).",
            lambda v: hp.twisted_ring(**v)),
        ProblemKind(
            "helix_force_axis",
            "A twisted circular helix in the force-axis (cylindrical) formulation, continued in `s3`: "
            "`conditions = \"a\"` (rho fixed at the ends, Delta phi and Delta z held: families I and III), "
            "`\"b\"` (rho fixed, |F| and J held: family II) or `\"c\"` (Delta phi, Delta z held, rho' = 0 at "
            "the ends: family II).  Defined on one side of s3 = tau0 (where the force vanishes).",
            _force_axis_keys(hp.force_axis_problem),
            ("s3", "L"), "`s3`", "cylindrical",
            "the paper's critical twists, both roots: families I and III for (a), II for (b) and (c).",
            _force_axis_builder(hp.force_axis_problem), _force_axis_relations),
        ProblemKind(
            "anisotropic_helix",
            "The force-axis problems (a), (b), (c) of `helix_force_axis` for an anisotropic rod, chi2 = k2/k1: "
            "the isotropic helix at `s3` is continued in chi2 from 1 to `chi2` before the run, which then "
            "continues the deformed anisotropic helix in `s3` (the twist at the first end).  `phase` is the "
            "condition that fixes the turn of the cross section, a gauge only at chi2 = 1.",
            _force_axis_keys(ah.switch_on_anisotropy) + (
                Key("chi2", POSITIVE, "the stiffness ratio k2/k1 of the run", _defaults(ah.switch_on_anisotropy)["chi2"]),
                Key("phase", Choice(ah.PHASES), "kappa1(-L/2) = 0 (\"start\") or Delta kappa2 = 0 (\"symmetric\")",
                    _defaults(ah.switch_on_anisotropy)["phase"])),
            ("s3", ah.CHI2, "L"), "`s3`", "cylindrical",
            "the isotropic critical twists of `helix_force_axis` (the limit chi2 -> 1) and the paper's "
            "anisotropic twists (q rho0 = n/2 (I), n/4 (II), tan qL = qL (III), both signs of q).",
            _force_axis_builder(ah.switch_on_anisotropy), _force_axis_relations),
        ProblemKind(
            "clamped_helix",
            "A twisted helix clamped at both ends (positions and frames), continued in `twist`: the second "
            "end's cross section turned about its tangent (= kappa3 L on the helix).",
            _helix_keys(hp.clamped_helix), ("twist", "L"), "`twist`", "frame",
            "no closed form (tends to family III as alpha -> 0, Greenhill's clamped rod).",
            _helix_builder(hp.clamped_helix)),
        ProblemKind(
            "pinned_helix",
            "A twisted helix pinned at both ends (positions held, end frames free to tilt under dead couples, "
            "their rotation about the axis imposed), continued in `twist` (= kappa3 L on the helix).",
            _helix_keys(hp.pinned_helix), ("twist", "L"), "`twist`", "frame",
            "family I (both roots), which these ends reproduce; they have further critical twists.",
            _helix_builder(hp.pinned_helix)),
    ]
    order = _order_key()
    return {kind.name: replace(kind, keys=kind.keys + (order,)) for kind in kinds}


class _Registry(Mapping):
    """The kinds, built on first use (the builders import the compiled modules)."""

    def __init__(self) -> None:
        self._kinds: dict[str, ProblemKind] | None = None

    def _all(self) -> dict[str, ProblemKind]:
        if self._kinds is None:
            self._kinds = _kinds()
        return self._kinds

    def __getitem__(self, name: str) -> ProblemKind:
        return self._all()[name]

    def __iter__(self):
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


#: kind name -> ProblemKind
KINDS: Mapping[str, ProblemKind] = _Registry()


def kinds_listing(name: str | None = None) -> str:
    """The text of ``rodbvp kinds [NAME]``."""
    import textwrap

    chosen = [KINDS[name]] if name else list(KINDS.values())
    lines = []
    for kind in chosen:
        lines += [f"{kind.name}: continued in {kind.continuation_text}; layout {kind.layout}"]
        lines += textwrap.wrap(kind.summary, 100, initial_indent="    ", subsequent_indent="    ")
        lines += textwrap.wrap(f"prediction: {kind.prediction_text}", 100, initial_indent="    ",
                               subsequent_indent="      ")
        for key in kind.keys:
            lines += textwrap.wrap(f"{key.name:<13} {key.default_text():<10} {key.type.allowed}; {key.doc}", 100,
                                   initial_indent="    ", subsequent_indent=" " * 29)
        lines.append("")
    lines.append("The config schema, the output files and their columns: docs/CONFIG.md "
                 "(or `rodbvp reference`).")
    return "\n".join(lines)


__all__ = ["KINDS", "ProblemKind", "kinds_listing"]
