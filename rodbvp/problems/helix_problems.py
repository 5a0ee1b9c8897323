"""Boundary-value problems whose trivial solution is a twisted circular helix.

Force-axis (cylindrical) formulation, SPEC section 3: states kappa_1..3, S_1', S_2', phi, z;
unknown nu.  Four conditions fix gauges and the twist:

* kappa_1(-L/2) = 0 (the phase of (kappa_1, kappa_2): the frame rotation of an isotropic
  rod about its tangent; the helix is re-phased so that theta(-L/2) = 0, which leaves the
  gauge copy theta = pi as the only other root, far from any guess near the helix),
* s3(-L/2) = the parameter ``s3`` (the twist control),
* phi(-L/2), z(-L/2) (rotation about and translation along the force axis).

Four more are physical:

* ``"a"``: rho(+-L/2) = rho0, Delta phi and Delta z held  -> families I and III (``bc:rho``);
* ``"b"``: rho(+-L/2) = rho0, |F| and J held              -> family II;
* ``"c"``: Delta phi, Delta z held, rho'(+-L/2) = 0           -> family II (``bc:phiz``).

Frame-and-position formulation: :func:`clamped_helix` and :func:`pinned_helix` hold the
ends of the helix in place (clamped: position and frame; pinned: position and the helix's
end moment as a dead couple).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rodbvp.bc import conditions as C
from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem
from rodbvp.equations.layout import StateLayout
from rodbvp.equations.system import RodEquations
from rodbvp.exact.helix import Helix, matrix_from_quaternion

FORCE_AXIS_KINDS = ("a", "b", "c")


def helix_mesh(helix: Helix, length: float, nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Mesh t on [-1/2, 1/2] and the arclengths s = L t."""
    t = np.linspace(T_START, T_END, nodes)
    return t, length * t


def _exact_helix(helix: Helix, length: float | None, nodes: int, layout: StateLayout):
    """(length, re-phased helix, equations, t, exact states) of a helix problem."""
    length = helix.default_length if length is None else length
    helix = replace(helix, s0=-length / 2)
    equations = RodEquations(helix.energy_model(), layout)
    t, s = helix_mesh(helix, length, nodes)
    return length, helix, equations, t, helix.state(s, layout)


def force_axis_problem(helix: Helix, kind: str = "a", length: float | None = None,
                       nodes: int = 101) -> tuple[BoundaryValueProblem, tuple]:
    """Problem (a), (b) or (c) about ``helix`` and the exact helix (phase theta(-L/2) = 0)
    as (t, y, p) guess."""
    if kind not in FORCE_AXIS_KINDS:
        raise ValueError(f"force-axis problem kind must be one of {FORCE_AXIS_KINDS}, got {kind!r}")
    layout = StateLayout(cylindrical=True)
    length, helix, equations, t, y = _exact_helix(helix, length, nodes, layout)
    phi, z = y[layout.row("phi")], y[layout.row("z")]
    conditions = (
        C.value("kappa1", "start", 0.0)
        + C.axial_twist("s3")
        + C.value("phi", "start", float(phi[0]))
        + C.value("z", "start", float(z[0]))
    )
    if kind in ("a", "b"):
        conditions += C.radius("start", helix.radius) + C.radius("end", helix.radius)
    if kind == "a":
        conditions += C.difference("phi", float(phi[-1] - phi[0])) + C.difference("z", float(z[-1] - z[0]))
    elif kind == "b":
        sign = 1.0 if helix.force >= 0 else -1.0
        conditions += C.force_magnitude(abs(helix.force)) + C.axial_torque(sign * helix.axial_torque)
    else:
        conditions += (C.difference("phi", float(phi[-1] - phi[0])) + C.difference("z", float(z[-1] - z[0]))
                       + C.radial_rate("start") + C.radial_rate("end"))
    problem = BoundaryValueProblem(
        equations, conditions, {"nu": helix.tension, "L": length, "s3": helix.s3},
        name=f"helix problem ({kind})",
        gauges=("kappa1(-L/2): rotation of the cross section about the tangent",
                "phi(-L/2): rotation about the force axis", "z(-L/2): translation along it"),
    )
    return problem, (t, y, np.array([helix.tension]))


def _frame_problem(helix: Helix, length: float | None, nodes: int, support: str):
    layout = StateLayout(frame=True)
    length, helix, equations, t, y = _exact_helix(helix, length, nodes, layout)
    quat = y[layout.rows("q0", "q1", "q2", "q3")]
    pos = y[layout.rows("X", "Y", "Z")]
    start = C.position("start", tuple(pos[:, 0])) + C.quaternion_norm("start")
    if support == "clamped":
        conditions = (start + C.orientation("start", tuple(quat[:, 0]))
                      + C.position("end", tuple(pos[:, -1])) + C.orientation("end", tuple(quat[:, -1])))
        gauges = ("|q(-L/2)| = 1",)
    else:
        R = matrix_from_quaternion(quat)
        S_material = equations.intrinsic_torque(y, helix.tension)
        S_space = np.einsum("ijm,jm->im", R, S_material)
        # the end couples are dead loads; the rotation of the whole rod about the end-to-end
        # line is free, fixed here by kappa1(-L/2) (the frame's phase at the first end)
        conditions = (start + C.value("kappa1", "start", 0.0)
                      + [c for a in "xyz" for c in C.spatial_torque(a, "start", float(S_space["xyz".index(a), 0]))]
                      + C.position("end", tuple(pos[:, -1]))
                      + [c for a in "xy" for c in C.spatial_torque(a, "end", float(S_space["xyz".index(a), -1]))])
        gauges = ("|q(-L/2)| = 1", "kappa1(-L/2): rotation about the tangent")
    problem = BoundaryValueProblem(equations, conditions, {"nu": helix.tension, "L": length},
                                   name=f"{support} helix", gauges=gauges)
    return problem, (t, y, np.array([helix.tension]))


def clamped_helix(helix: Helix, length: float | None = None, nodes: int = 101):
    """Both ends clamped at the helix's end positions and frames (frame formulation)."""
    return _frame_problem(helix, length, nodes, "clamped")


def pinned_helix(helix: Helix, length: float | None = None, nodes: int = 101):
    """Both ends pinned at the helix's end positions under the helix's end couples."""
    return _frame_problem(helix, length, nodes, "pinned")


def _left_multiply(a: np.ndarray, q: np.ndarray) -> np.ndarray:
    """a (x) q for one quaternion a and quaternions q (4, m)."""
    a0, a1, a2, a3 = a
    return np.array([
        a0 * q[0] - a1 * q[1] - a2 * q[2] - a3 * q[3],
        a0 * q[1] + a1 * q[0] + a2 * q[3] - a3 * q[2],
        a0 * q[2] - a1 * q[3] + a2 * q[0] + a3 * q[1],
        a0 * q[3] + a1 * q[2] - a2 * q[1] + a3 * q[0],
    ])


def twisted_ring(twist: float, chi3: float = 2.0 / 3.0, radius: float = 1.0,
                 nodes: int = 101, twist_free: bool = True,
                 fix_shift: bool = False) -> tuple[BoundaryValueProblem, tuple]:
    """Michell's problem: a closed isotropic ring whose ends are joined with the cross
    section turned by ``twist`` (the parameter ``twist`` = kappa3 L) about the tangent.

    Gauges: the first end sits at the origin with the identity frame (rigid motions; the
    starting point on the closed rod is thereby fixed too); |q(-L/2)| = 1.  Closure: the
    position is periodic and the frame at +L/2 is the first frame turned by ``twist``
    about the common tangent z.  The trivial solution is the circle (a helix of tilt
    pi/2) with s3 = chi3 twist / L.

    With ``twist_free`` (the default) the bending variables and the quaternion are those of
    the twist-free frame (:class:`~rodbvp.equations.layout.StateLayout`), with the twist
    angle theta(-L/2) = 0 as one more gauge.  The circle is then constant in u, Pi and
    kappa_3, so collocation represents it with the ring's rotational symmetry intact; in
    the material frame (``twist_free=False``) the curvature turns at the rate kappa_3, the
    discretisation error differs from point to point, acts as an imperfection of the
    symmetric branch and moves the sigma_min minimum at Michell's point by ~(error)^(2/3).

    A buckled ring has one more symmetry: the starting point can slide along the closed
    rod (the shifted ring, moved rigidly back to the gauge, keeps every condition), so in
    this formulation every buckled state is singular.  ``fix_shift`` fixes the starting
    point with the phase condition S_2'(-L/2) = 0 (with kappa_1(-L/2) = 0: the bending
    curvature is extremal there, (|kappa|^2)' = 2 kappa.S' for the Kirchhoff rod; the
    circle satisfies it), in place of the first component of the start orientation, which
    the symmetry then implies (the left null vector of the shooting matrix along the
    buckled branch weights it by 1/sqrt(2) throughout; checked along the branch in the
    tests).  Michell's double branch point becomes simple: switch into this formulation to
    follow the buckled ring.  (The end-rotation components are weighted by the twist, and
    dropping one makes the problem singular where that weight vanishes.)
    """
    length = 2 * np.pi * radius
    helix = Helix(alpha=np.pi / 2, radius=radius, chi3=chi3, s3=chi3 * twist / length, s0=-length / 2)
    layout = StateLayout(frame=True, twist_free=twist_free)
    equations = RodEquations(helix.energy_model(), layout)
    t, s = helix_mesh(helix, length, nodes)
    y = helix.state(s, layout)
    quat_rows, pos_rows = layout.rows("q0", "q1", "q2", "q3"), layout.rows("X", "Y", "Z")
    q_start = y[quat_rows, 0]
    inverse = np.array([q_start[0], -q_start[1], -q_start[2], -q_start[3]])
    R_inverse = matrix_from_quaternion(inverse)
    y[quat_rows] = _left_multiply(inverse, y[quat_rows])
    y[pos_rows] = R_inverse @ (y[pos_rows] - y[pos_rows, :1])
    # The isotropic ring has a continuous symmetry that keeps every condition: turn the
    # whole rod about the common tangent z and turn the material frame back.  It makes one
    # closure condition a consequence of the others (checked: the x closure, Delta X, holds
    # to round-off at every converged solution, tests/test_continuation.py), which is
    # replaced by the phase condition kappa1(-L/2) = 0 that fixes the symmetry.
    conditions = (C.position("start") + C.quaternion_norm("start") + C.orientation("start")
                  + C.closed(frame_states=(), position_states=("Y", "Z"))
                  + C.end_rotation("twist") + C.value("kappa1", "start", 0.0))
    gauges = ("position and frame of the first end (rigid motions and the starting point)",
              "|q(-L/2)| = 1", "kappa1(-L/2) = 0: the rotation about the first tangent (Delta X implied)")
    if twist_free:
        conditions += C.value("theta", "start", 0.0)
        gauges += ("theta(-L/2) = 0: the twist-free frame starts as the material frame",)
    if fix_shift:
        conditions = [c for c in conditions if c.label != "frame[1](start)"] + C.value("dS2", "start", 0.0)
        gauges += ("S2'(-L/2) = 0: the starting point on the closed rod (frame[1](-L/2) implied)",)
    problem = BoundaryValueProblem(
        equations, conditions, {"nu": helix.tension, "L": length, "twist": twist},
        name="twisted ring", gauges=gauges,
    )
    return problem, (t, y, np.array([helix.tension]))
