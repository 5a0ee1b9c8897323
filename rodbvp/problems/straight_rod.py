"""Classical problems whose trivial solution is straight: Greenhill's twisted rod and the
planar Euler elastica.

Greenhill (frame formulation, isotropic rod along z, states kappa, S', q, Y and, in the
default twist-free layout, theta; unknown nu):

* clamped: both ends clamped in orientation, the second turned by the parameter
  ``twist`` about z; the second end on the z axis but free to slide along it under the
  axial force T = 0 (``sliding``).  Holding the end distance at exactly L instead would
  leave the tension of the inextensible straight rod undetermined: singular everywhere.
* hinged: both ends on the z axis (the second sliding with T = 0), each free to turn
  under the dead axial couple M = the parameter ``M`` (S = M z_hat at the first end,
  S_x = S_y = 0 at the second), the rotation about z fixed by q3(-L/2) = 0.

Elastica (planar layout: kappa_2, S_2', psi, x, z; unknown nu): pinned-pinned under the
compressive load P = the parameter ``P``: kappa_2(+-L/2) = 0, both ends on the z axis.
"""

from __future__ import annotations

from collections.abc import Mapping


import numpy as np
from scipy.special import ellipk

from rodbvp.bc import conditions as C
from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem, TrivialState
from rodbvp.energy.models import EnergyModel, isotropic_kirchhoff
from rodbvp.equations.layout import StateLayout
from rodbvp.equations.rotations import quaternion_about_z
from rodbvp.equations.system import RodEquations


def straight_twisted_state(layout: StateLayout, kappa3: float, length: float, t: np.ndarray) -> np.ndarray:
    """The straight rod along z from the origin with uniform twist kappa3 (in a twist-free
    layout the reference frame turns at its ``frame_rate`` omega and theta = (kappa3 - omega) s
    carries the rest of the twist)."""
    s = length * (t - T_START)
    material = layout.material
    y = np.zeros((material.n, t.size))
    y[material.row("kappa3")] = kappa3
    y[material.rows("q0", "q1", "q2", "q3")] = quaternion_about_z(kappa3 * s)
    y[material.row("Z")] = s
    return layout.from_material(y, (kappa3 - layout.frame_rate) * s, s - length / 2)


def greenhill(support: str, twist: float, chi3: float = 1.0, length: float = 1.0,
              nodes: int = 201, fix_rotation: bool = False,
              twist_free: bool = True, energy: EnergyModel | None = None) -> tuple[BoundaryValueProblem, tuple]:
    """Greenhill's problem (``support`` = "clamped" or "hinged") at axial torque
    s3 = chi3 * twist / length, and the straight solution as (t, y, p).

    The isotropic rod keeps every condition when it is turned about the z axis and its
    material frame is turned back: buckled states come in circles, and the straight
    rod's branch point has a double kernel.  ``fix_rotation`` fixes that symmetry with
    the phase condition kappa1(-L/2) = 0 (the clamp's curvature along x) in place of
    y(+L/2) = 0, which the symmetry then makes a consequence of the other conditions
    (checked at every point of the buckled branch in the tests); the branch point is
    then simple and the buckled branch regular.

    With ``twist_free`` (the default) the rod is written in the twist-free frame, with
    theta(-L/2) = 0 as one more gauge: the straight rod's frame then does not turn (its
    twist is in theta), so the mesh resolves the bending only, not the twist.

    ``energy`` replaces the isotropic rod of twist stiffness ``chi3`` (e.g. a slightly
    anisotropic one, whose double branch point splits into two simple ones; it needs
    ``twist_free=False``), and the twist stiffness is then read from it.
    """
    energy = isotropic_kirchhoff(chi3=chi3) if energy is None else energy
    chi3 = float(energy.torque_jacobian(np.zeros(3))[2, 2])
    layout = StateLayout(frame=True, twist_free=twist_free)
    equations = RodEquations(energy, layout)
    kappa3 = twist / length
    s3 = chi3 * kappa3
    nu = 0.5 * chi3 * kappa3 ** 2  # F_3 = -(kappa3 s3 - chi3 kappa3^2 / 2 - nu) = 0
    start = C.position("start") + C.quaternion_norm("start")
    end = C.position("end", axes=("x", "y")) + C.sliding("end", 0.0)
    if support == "clamped":
        conditions = start + C.orientation("start") + end + C.end_rotation("twist")
        parameters = {"nu": nu, "L": length, "twist": twist}
        gauges = ("|q(-L/2)| = 1",)
    elif support == "hinged":
        conditions = (start + C.value("q3", "start", 0.0)
                      + C.pinned("start", moment=(0.0, 0.0, "M"), axes=())
                      + end + C.spatial_torque("x", "end", 0.0) + C.spatial_torque("y", "end", 0.0))
        parameters = {"nu": nu, "L": length, "M": s3}
        gauges = ("|q(-L/2)| = 1", "q3(-L/2) = 0: rotation of the rod about z")
    else:
        raise ValueError(f"Greenhill support must be 'clamped' or 'hinged', got {support!r}")
    if twist_free:
        conditions = conditions + C.value("theta", "start", 0.0)
        gauges = gauges + ("theta(-L/2) = 0: the twist-free frame starts as the material frame",)
    if fix_rotation:
        conditions = [c for c in conditions if c.label != "y(end)"] + C.value("kappa1", "start", 0.0)
        gauges = gauges + ("kappa1(-L/2) = 0: the rotation about z (y(+L/2) = 0 then holds by symmetry)",)

    def trivial(values: Mapping[str, float]) -> TrivialState:
        """The straight rod at the control's twist (kappa3 = twist / L, or M / chi3)."""
        k3 = values["twist"] / length if support == "clamped" else values["M"] / chi3
        return TrivialState(lambda tt: straight_twisted_state(layout, k3, length, np.asarray(tt, dtype=float)),
                            {"nu": 0.5 * chi3 * k3 ** 2})

    problem = BoundaryValueProblem(equations, conditions, parameters, name=f"Greenhill {support}",
                                   gauges=gauges, trivial=trivial)
    t = np.linspace(T_START, T_END, nodes)
    return problem, (t, trivial(parameters).states(t), np.array([nu]))


def elastica_end_rotation(load: float, length: float = 1.0) -> float:
    """Inverse of sqrt(P) L = 2 K(k), k = sin(theta0 / 2): the first-mode end rotation."""
    from scipy.optimize import brentq

    target = np.sqrt(load) * length / 2
    if target <= np.pi / 2:
        return 0.0
    m = brentq(lambda m: ellipk(m) - target, 0.0, 1.0 - 1e-16)
    return 2 * np.arcsin(np.sqrt(m))


def elastica_load(end_rotation: float, length: float = 1.0) -> float:
    """P of the first buckled mode with end rotation theta0: sqrt(P) L = 2 K(sin(theta0/2))."""
    k = np.sin(end_rotation / 2)
    return (2 * ellipk(k * k) / length) ** 2


def elastica_pinned(load: float, length: float = 1.0, energy: EnergyModel | None = None,
                    amplitude: float = 0.0, nodes: int = 201) -> tuple[BoundaryValueProblem, tuple]:
    """Pinned-pinned planar elastica under compressive load P, with a first-mode guess of
    end rotation ``amplitude`` (0: the straight rod)."""
    energy = isotropic_kirchhoff() if energy is None else energy
    layout = StateLayout(planar=True)
    equations = RodEquations(energy, layout)
    conditions = (C.value("kappa2", "start", 0.0) + C.value("kappa2", "end", 0.0)
                  + C.value("x", "start", 0.0) + C.value("z", "start", 0.0) + C.value("x", "end", 0.0)
                  + C.compressive_load("P"))
    def straight(values: Mapping[str, float]) -> TrivialState:
        """The straight rod along z under the load: F_3 = nu = -P."""
        def states(tt: np.ndarray) -> np.ndarray:
            tt = np.asarray(tt, dtype=float)
            y = np.zeros((layout.n, tt.size))
            y[layout.row("z")] = length * (tt - T_START)
            return y
        return TrivialState(states, {"nu": -values["P"]})

    problem = BoundaryValueProblem(equations, conditions, {"nu": -load, "L": length, "P": load},
                                   name="pinned elastica", trivial=straight)
    t = np.linspace(T_START, T_END, nodes)
    phase = np.pi * (t - T_START)
    psi = amplitude * np.cos(phase)
    kappa2 = -amplitude * np.pi / length * np.sin(phase)
    y = np.zeros((layout.n, nodes))
    y[layout.row("kappa2")] = kappa2
    y[layout.row("dS2")] = -amplitude * (np.pi / length) ** 2 * np.cos(phase)
    y[layout.row("psi")] = psi
    ds = length * np.gradient(t)
    y[layout.row("x")] = np.concatenate([[0.0], np.cumsum(0.5 * (np.sin(psi[1:]) + np.sin(psi[:-1])) * ds[1:])])
    y[layout.row("z")] = np.concatenate([[0.0], np.cumsum(0.5 * (np.cos(psi[1:]) + np.cos(psi[:-1])) * ds[1:])])
    # at a moment-free end F_3 = nu and F . e3 = -P cos(psi)
    nu = -load * np.cos(amplitude)
    return problem, (t, y, np.array([nu]))


def clamped_strip(end_distance: float = 0.8, clamp_angle: float = 0.0, length: float = 1.0,
                  energy: EnergyModel | None = None, nodes: int = 201) -> tuple[BoundaryValueProblem, tuple]:
    """A buckled planar strip clamped at both ends at the fixed end distance
    ``end_distance`` < L, the first clamp turned by ``clamp_angle`` (the parameter
    ``angle``), the second held at 0: turning one clamp of a bistable arch makes it snap
    at a fold (no reflection symmetry is left to turn the fold into a pitchfork, as
    turning both clamps alike would).  The guess is the first clamped mode.
    """
    if not 0.0 < end_distance < length:
        raise ValueError(f"the clamped strip buckles only for 0 < end distance < L, got {end_distance}")
    energy = isotropic_kirchhoff() if energy is None else energy
    layout = StateLayout(planar=True)
    equations = RodEquations(energy, layout)
    conditions = (C.value("psi", "start", "angle") + C.value("psi", "end", 0.0)
                  + C.value("x", "start", 0.0) + C.value("z", "start", 0.0)
                  + C.value("x", "end", 0.0) + C.value("z", "end", end_distance))
    t = np.linspace(T_START, T_END, nodes)
    # first clamped mode psi = A sin(2 pi (t + 1/2)), amplitude from the end shortening
    # 1 - d/L ~ A^2 / 4 for small A
    amplitude = 2 * np.sqrt(1 - end_distance / length)
    phase = 2 * np.pi * (t - T_START)
    psi = clamp_angle * (T_END - t) + amplitude * np.sin(phase)
    y = np.zeros((layout.n, nodes))
    y[layout.row("psi")] = psi
    y[layout.row("kappa2")] = amplitude * 2 * np.pi / length * np.cos(phase)
    y[layout.row("dS2")] = -amplitude * (2 * np.pi / length) ** 2 * np.sin(phase)
    ds = length * np.gradient(t)
    y[layout.row("x")] = np.concatenate([[0.0], np.cumsum(0.5 * (np.sin(psi[1:]) + np.sin(psi[:-1])) * ds[1:])])
    y[layout.row("z")] = np.concatenate([[0.0], np.cumsum(0.5 * (np.cos(psi[1:]) + np.cos(psi[:-1])) * ds[1:])])
    # Euler load of the clamped first mode, 4 pi^2 / L^2, as the compressive guess
    nu = -(2 * np.pi / length) ** 2
    problem = BoundaryValueProblem(equations, conditions, {"nu": nu, "L": length, "angle": clamp_angle},
                                   name="clamped strip")
    return problem, (t, y, np.array([nu]))
