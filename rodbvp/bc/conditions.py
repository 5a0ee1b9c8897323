"""End conditions as composable pieces.

Each function returns one or more :class:`Condition` rows; a problem is a list of
them.  A target is a number, the name of a problem parameter (a control such as
``"s3"`` or ``"twist"``, held or continued), or a :class:`Linear` function of one (a load
that moves with the control, e.g. the dead end couple of a helix at the current twist).
Ends are ``"start"`` (s = -L/2) and ``"end"`` (s = +L/2).  All rows are evaluated by one
compiled kernel (:mod:`rodbvp.bc.kernels`).

Mechanical supports of the frame-and-position formulation:
:func:`clamped`, :func:`pinned`, :func:`free`, :func:`sliding`, :func:`closed`;
controls: :func:`end_rotation`, :func:`rotation_about_axis`, :func:`spatial_force`,
:func:`spatial_torque`, :func:`axial_twist` (s3 itself);
force-axis (cylindrical) conditions: :func:`radius`, :func:`radial_rate`,
:func:`difference`, :func:`force_magnitude`, :func:`axial_torque`, :func:`hold_parameter`;
gauges: :func:`quaternion_norm`, :func:`value`.

In a twist-free layout (:class:`~rodbvp.equations.layout.StateLayout`) the frame
conditions (:func:`orientation`, :func:`end_rotation`, :func:`rotation_about_axis`) still
constrain the material frame (the kernel turns the reference quaternion by theta);
material components 1, 2 (:func:`intrinsic_torque`, :func:`value` of kappa1, ...) are the
reference frame's, which equal the material ones where theta = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rodbvp.bc.kernels import Kind

END_INDEX = {"start": 0, "end": 1}
AXES = {"x": 0, "y": 1, "z": 2}
#: The unit quaternion of the identity rotation.
IDENTITY = (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Linear:
    """A target that moves with a parameter: ``offset + scale * parameter``."""

    parameter: str
    scale: float = 1.0
    offset: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.scale) and np.isfinite(self.offset)):
            raise ValueError(f"a linear target needs a finite scale and offset, got {self}")


Target = float | str | Linear


def scaled(target: Target, factor: float) -> Target:
    """``factor`` x target, as a number or a :class:`Linear` target."""
    if isinstance(target, Linear):
        return Linear(target.parameter, factor * target.scale, factor * target.offset)
    if isinstance(target, str):
        return Linear(target, factor)
    return factor * float(target)


@dataclass(frozen=True)
class Condition:
    """One scalar end condition: measure(kind, end, component) - target = 0 (for a
    :data:`~rodbvp.bc.kernels.Kind.FRAME` row the target is the angle inside the measure)."""

    kind: Kind
    end: str
    component: int | str
    target: Target = 0.0
    #: the quaternions A, B of a FRAME row (conj(A) (x) q (x) q_z(-angle) (x) conj(B))
    frames: tuple[float, ...] = IDENTITY + IDENTITY
    label: str = ""

    def __post_init__(self) -> None:
        if self.end not in END_INDEX:
            raise ValueError(f"condition {self.label!r}: end must be 'start' or 'end', got {self.end!r}")
        object.__setattr__(self, "kind", Kind(self.kind))

    @property
    def target_parameter(self) -> str | None:
        """The parameter the target moves with, if any."""
        if isinstance(self.target, Linear):
            return self.target.parameter
        return self.target if isinstance(self.target, str) else None

    @property
    def target_affine(self) -> tuple[float, float]:
        """(scale, offset): target = offset + scale x parameter (scale unused for a constant)."""
        if isinstance(self.target, Linear):
            return self.target.scale, self.target.offset
        if isinstance(self.target, str):
            return 1.0, 0.0
        return 1.0, float(self.target)


def _unit(quaternion) -> tuple[float, ...]:
    q = np.asarray(quaternion, dtype=float)
    return tuple(float(c) for c in q / np.linalg.norm(q))


def _axis(component: int | str) -> int:
    if isinstance(component, str):
        if component not in AXES:
            raise ValueError(f"axis must be one of {sorted(AXES)}, got {component!r}")
        return AXES[component]
    return int(component)


def value(state: str, end: str, target: Target) -> list[Condition]:
    """y_state(end) = target (positions, angles, curvatures, gauges)."""
    return [Condition(Kind.VALUE, end, state, target, label=f"{state}({end})")]


def difference(state: str, target: Target) -> list[Condition]:
    """y_state(+L/2) - y_state(-L/2) = target (e.g. Delta phi, Delta z of ``bc:phiz``)."""
    return [Condition(Kind.DIFFERENCE, "end", state, target, label=f"Delta {state}")]


def hold_parameter(name: str, target: Target) -> list[Condition]:
    """An unknown parameter held at a value, e.g. nu (a load of problem (b))."""
    return [Condition(Kind.PARAMETER, "start", name, target, label=f"{name} held")]


def axial_twist(target: Target, end: str = "start") -> list[Condition]:
    """The scaled axial intrinsic torque s3 = S_3 / k at an end: the twist control."""
    return [Condition(Kind.TORQUE, end, 2, target, label=f"s3({end})")]


def intrinsic_torque(component: int, end: str, target: Target) -> list[Condition]:
    """Material component S_i(end) = target (i = 0, 1, 2)."""
    return [Condition(Kind.TORQUE, end, component, target, label=f"S{component + 1}({end})")]


def force_magnitude(target: Target, end: str = "start") -> list[Condition]:
    """|F| = target (conserved, so either end)."""
    return [Condition(Kind.FORCE_MAGNITUDE, end, 0, target, label="|F|")]


def axial_torque(target: Target, end: str = "start") -> list[Condition]:
    """J = S . F / |F| = target (conserved)."""
    return [Condition(Kind.AXIAL_TORQUE, end, 0, target, label="J")]


def radius(end: str, target: Target) -> list[Condition]:
    """Cylindrical radius about the force axis rho(end) = target (``eq:rhocyl``, ``bc:rho``)."""
    return [Condition(Kind.RADIUS, end, 0, target, label=f"rho({end})")]


def radial_rate(end: str) -> list[Condition]:
    """rho'(end) = 0, imposed as B = S.(F x e3) = 0 (B = |F|^2 rho rho')."""
    return [Condition(Kind.RADIAL_RATE, end, 0, 0.0, label=f"rho'({end})")]


def quaternion_norm(end: str = "start") -> list[Condition]:
    """|q|^2 = 1: the gauge of the quaternion (its norm is conserved by the equations)."""
    return [Condition(Kind.QUATERNION_NORM, end, 0, 0.0, label="|q|")]


def orientation(end: str, quaternion=IDENTITY, components=(1, 2, 3)) -> list[Condition]:
    """Vector part of conj(q_target) q(end) = 0: the frame at the end equals the target
    (three conditions; with the norm fixed elsewhere they fix the rotation)."""
    frames = _unit(quaternion) + IDENTITY
    return [Condition(Kind.FRAME, end, c, 0.0, frames, label=f"frame[{c}]({end})") for c in components]


def end_rotation(angle: Target, end: str = "end", reference=IDENTITY) -> list[Condition]:
    """The end frame equals the ``reference`` frame turned by ``angle`` about its own third
    axis (the tangent) -- three conditions: the imposed rotation of a clamp, the control of
    Greenhill's problem (reference = identity: a turn about z) and of a clamped helix."""
    frames = _unit(reference) + IDENTITY
    return [Condition(Kind.FRAME, end, c, angle, frames, label=f"rotation[{c}]({end})") for c in (1, 2, 3)]


def rotation_about_axis(angle: Target, end: str, reference=IDENTITY) -> list[Condition]:
    """The end frame is turned about the fixed z axis by no more than the ``reference`` frame
    turned by ``angle`` about its tangent: one condition, the z component of the rotation
    vector part of q(end) (x) conj(reference (x) q_z(angle)) vanishes.

    The rest of that rotation is a swing about a horizontal axis, left free: the end of a
    pinned rod tilts freely (under its dead transverse couples) while its rotation about the
    axis is imposed -- the twist control of a pinned helix (``pinned_helix``).
    """
    frames = IDENTITY + _unit(reference)
    return [Condition(Kind.FRAME, end, 3, angle, frames, label=f"axial rotation({end})")]


def position(end: str, target=(0.0, 0.0, 0.0), axes=("x", "y", "z")) -> list[Condition]:
    """Position components of the end (frame layout: X, Y, Z)."""
    names = {"x": "X", "y": "Y", "z": "Z"}
    out = []
    for axis in axes:
        t = target[AXES[axis]] if not isinstance(target, str) else target
        out += [Condition(Kind.VALUE, end, names[axis], t, label=f"{axis}({end})")]
    return out


def spatial_force(axis: int | str, target: Target, end: str = "start") -> list[Condition]:
    """Component of the force vector F = F_i e_i in the fixed basis (frame layout)."""
    a = _axis(axis)
    return [Condition(Kind.SPATIAL_FORCE, end, a, target, label=f"F_{'xyz'[a]}")]


def spatial_torque(axis: int | str, end: str, target: Target) -> list[Condition]:
    """Component of the intrinsic torque S = S_i e_i (the end moment) in the fixed basis."""
    a = _axis(axis)
    return [Condition(Kind.SPATIAL_TORQUE, end, a, target, label=f"S_{'xyz'[a]}({end})")]


def planar_force(axis: str, target: Target, end: str = "start") -> list[Condition]:
    """Force component (x or z) of a planar rod (planar layout): F_axis = target."""
    if axis not in ("x", "z"):
        raise ValueError(f"planar force components are 'x' and 'z', got {axis!r}")
    return [Condition(Kind.PLANAR_FORCE, end, AXES[axis], target, label=f"F_{axis}")]


def compressive_load(target: Target, end: str = "start") -> list[Condition]:
    """A planar rod compressed along z by P = target: F_z = -P (F acts on the part at
    smaller s, so compression is F . e3 < 0)."""
    return planar_force("z", scaled(target, -1.0), end)


# -- mechanical supports of the frame-and-position formulation ----------------------
def clamped(end: str, rotation: Target = 0.0, at=(0.0, 0.0, 0.0), axes=("x", "y", "z")) -> list[Condition]:
    """Position and frame fixed; the frame turned by ``rotation`` about z (6 conditions)."""
    return position(end, at, axes) + end_rotation(rotation, end)


def sliding(end: str, axial_force: Target = 0.0) -> list[Condition]:
    """A clamp free to slide along z under the axial force ``axial_force`` (replaces z)."""
    return spatial_force("z", axial_force, end)


def pinned(end: str, moment=(0.0, 0.0, 0.0), at=(0.0, 0.0, 0.0), axes=("x", "y", "z"),
           moment_axes=("x", "y", "z")) -> list[Condition]:
    """Position fixed, the end free to turn under a dead couple ``moment`` (S(end) = moment)."""
    out = position(end, at, axes)
    for axis in moment_axes:
        t = moment if isinstance(moment, str) else moment[AXES[axis]]
        out += spatial_torque(axis, end, t)
    return out


def free(end: str, force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0)) -> list[Condition]:
    """A free end under a dead force and couple: F(end) = force, S(end) = moment."""
    out = []
    for axis in ("x", "y", "z"):
        out += spatial_force(axis, force[AXES[axis]], end)
        out += spatial_torque(axis, end, moment[AXES[axis]])
    return out


def closed(frame_states=("q1", "q2", "q3"), position_states=("X", "Y", "Z")) -> list[Condition]:
    """A closed rod: periodic position and frame (the starting point is fixed separately).
    The frame rows are differences of the quaternion rows, so this suits material-frame
    layouts; a twist-free problem refuses them (use ``frame_states=()`` and
    :func:`end_rotation`)."""
    out = []
    for name in frame_states + position_states:
        out += difference(name, 0.0)
    return out
