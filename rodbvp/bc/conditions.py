"""End conditions as composable pieces.

Each function returns one or more :class:`Condition` rows; a problem is a list of
them.  A target is a number or the name of a problem parameter (a control such as
``"s3"`` or ``"twist"``, held or continued).  Ends are ``"start"`` (s = -L/2) and
``"end"`` (s = +L/2).  All rows are evaluated by one compiled kernel
(:mod:`rodbvp.bc.kernels`).

Mechanical supports of the frame-and-position formulation:
:func:`clamped`, :func:`pinned`, :func:`free`, :func:`sliding`, :func:`closed`;
controls: :func:`end_rotation`, :func:`end_distance`, :func:`spatial_force`,
:func:`spatial_torque`, :func:`axial_twist` (s3 itself);
force-axis (cylindrical) conditions: :func:`radius`, :func:`radial_rate`,
:func:`difference`, :func:`force_magnitude`, :func:`axial_torque`, :func:`hold_parameter`;
gauges: :func:`quaternion_norm`, :func:`value`.

In a twist-free layout (:class:`~rodbvp.equations.layout.StateLayout`) the frame
conditions (:func:`orientation`, :func:`end_rotation`) still constrain the material
frame (the kernel turns the twist-free quaternion by theta); material components 1, 2
(:func:`intrinsic_torque`, :func:`value` of kappa1, ...) are the twist-free frame's,
which equal the material ones where theta = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rodbvp.bc import kernels as K

Target = float | str
END_INDEX = {"start": 0, "end": 1}
AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Condition:
    """One scalar end condition: measure(kind, end, component) - target = 0."""

    kind: int
    end: str
    component: int | str
    target: Target = 0.0
    extra: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    label: str = ""
    #: The measure equals sign x target (e.g. F_z = -P for a compressive load P).
    sign: float = 1.0

    def __post_init__(self) -> None:
        if self.end not in END_INDEX:
            raise ValueError(f"condition {self.label!r}: end must be 'start' or 'end', got {self.end!r}")


def _axis(component: int | str) -> int:
    if isinstance(component, str):
        if component not in AXES:
            raise ValueError(f"axis must be one of {sorted(AXES)}, got {component!r}")
        return AXES[component]
    return int(component)


def value(state: str, end: str, target: Target) -> list[Condition]:
    """y_state(end) = target (positions, angles, curvatures, gauges)."""
    return [Condition(K.VALUE, end, state, target, label=f"{state}({end})")]


def difference(state: str, target: Target) -> list[Condition]:
    """y_state(+L/2) - y_state(-L/2) = target (e.g. Delta phi, Delta z of ``bc:phiz``)."""
    return [Condition(K.DIFFERENCE, "end", state, target, label=f"Delta {state}")]


def hold_parameter(name: str, target: Target) -> list[Condition]:
    """An unknown parameter held at a value, e.g. nu (a load of problem (b))."""
    return [Condition(K.PARAMETER, "start", name, target, label=f"{name} held")]


def axial_twist(target: Target, end: str = "start") -> list[Condition]:
    """The scaled axial intrinsic torque s3 = S_3 / k at an end: the twist control."""
    return [Condition(K.TORQUE, end, 2, target, label=f"s3({end})")]


def intrinsic_torque(component: int, end: str, target: Target) -> list[Condition]:
    """Material component S_i(end) = target (i = 0, 1, 2)."""
    return [Condition(K.TORQUE, end, component, target, label=f"S{component + 1}({end})")]


def force_magnitude(target: Target, end: str = "start") -> list[Condition]:
    """|F| = target (conserved, so either end)."""
    return [Condition(K.FORCE_MAGNITUDE, end, 0, target, label="|F|")]


def axial_torque(target: Target, end: str = "start") -> list[Condition]:
    """J = S . F / |F| = target (conserved)."""
    return [Condition(K.AXIAL_TORQUE, end, 0, target, label="J")]


def radius(end: str, target: Target) -> list[Condition]:
    """Cylindrical radius about the force axis rho(end) = target (``eq:rhocyl``, ``bc:rho``)."""
    return [Condition(K.RADIUS, end, 0, target, label=f"rho({end})")]


def radial_rate(end: str) -> list[Condition]:
    """rho'(end) = 0, imposed as B = S.(F x e3) = 0 (B = |F|^2 rho rho')."""
    return [Condition(K.RADIAL_RATE, end, 0, 0.0, label=f"rho'({end})")]


def quaternion_norm(end: str = "start") -> list[Condition]:
    """|q|^2 = 1: the gauge of the quaternion (its norm is conserved by the equations)."""
    return [Condition(K.QUATERNION_NORM, end, 0, 0.0, label="|q|")]


def orientation(end: str, quaternion=(1.0, 0.0, 0.0, 0.0), components=(1, 2, 3)) -> list[Condition]:
    """Vector part of conj(q_target) q(end) = 0: the frame at the end equals the target
    (three conditions; with the norm fixed elsewhere they fix the rotation)."""
    t = tuple(float(c) for c in np.asarray(quaternion) / np.linalg.norm(quaternion))
    return [Condition(K.ORIENTATION, end, c, 0.0, t, label=f"frame[{c}]({end})") for c in components]


def end_rotation(angle: Target, end: str = "end") -> list[Condition]:
    """The end frame equals the reference frame turned by ``angle`` about z (three
    conditions): the imposed rotation of a clamp, the control of Greenhill's problem."""
    return [Condition(K.ROTATION_Z, end, c, angle, label=f"rotation[{c}]({end})") for c in (1, 2, 3)]


def position(end: str, target=(0.0, 0.0, 0.0), axes=("x", "y", "z")) -> list[Condition]:
    """Position components of the end (frame layout: X, Y, Z)."""
    names = {"x": "X", "y": "Y", "z": "Z"}
    out = []
    for axis in axes:
        t = target[AXES[axis]] if not isinstance(target, str) else target
        out += [Condition(K.VALUE, end, names[axis], t, label=f"{axis}({end})")]
    return out


def spatial_force(axis: int | str, target: Target, end: str = "start") -> list[Condition]:
    """Component of the force vector F = F_i e_i in the fixed basis (frame layout)."""
    a = _axis(axis)
    return [Condition(K.SPATIAL_FORCE, end, a, target, label=f"F_{'xyz'[a]}")]


def spatial_torque(axis: int | str, end: str, target: Target) -> list[Condition]:
    """Component of the intrinsic torque S = S_i e_i (the end moment) in the fixed basis."""
    a = _axis(axis)
    return [Condition(K.SPATIAL_TORQUE, end, a, target, label=f"S_{'xyz'[a]}({end})")]


def planar_force(axis: str, target: Target, end: str = "start", sign: float = 1.0) -> list[Condition]:
    """Force component (x or z) of a planar rod (planar layout): F_axis = sign x target."""
    if axis not in ("x", "z"):
        raise ValueError(f"planar force components are 'x' and 'z', got {axis!r}")
    return [Condition(K.PLANAR_FORCE, end, AXES[axis], target, label=f"F_{axis}", sign=sign)]


def compressive_load(target: Target, end: str = "start") -> list[Condition]:
    """A planar rod compressed along z by P = target: F_z = -P (F acts on the part at
    smaller s, so compression is F . e3 < 0)."""
    return planar_force("z", target, end, sign=-1.0)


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
