"""Boundary-value problems whose trivial solution is a twisted circular helix, each with the
twist as a parameter, so that the helix branch can be continued through its twisting
instabilities (SPEC section 3).

Every problem here is written in the helix's Frenet frame: a twist-free layout whose reference
frame turns about the tangent at the helix's torsion tau0 (``StateLayout(twist_free=True,
frame_rate=tau0)``).  There every helix of the geometry (alpha, rho0), whatever its twist,
has constant bending rows u = (0, kappa0), Pi = (kappa0 q, 0); the frame problems' quaternion
and position rows are moreover turned back about the helix axis at its rate sin(alpha)/rho0
(``helical_rate``), where the helix's frame is constant and its position linear.  Collocation
then represents the trivial branch exactly with a few nodes, and the discretisation error
cannot act as an imperfection of its bifurcations (it did: with the frame rows as they are,
the transcritical branch points of the clamped helix came out 1e-6 off at 600 nodes).  The helix is phased so that the material frame is the
Frenet frame at s = -L/2 (theta(-L/2) = 0, one gauge of every problem).

Force-axis (cylindrical) formulation, SPEC section 3 "How the families become boundary-value
problems": states kappa_1..3, S_1', S_2' (in the Frenet frame), phi, z and theta; unknown nu;
the twist control is the parameter ``s3`` -- the axial intrinsic torque S_3 / k at the first
end, the twisting moment the end is held at.  Gauges: kappa_1(-L/2) = 0 (the rotation of the
cross section about the tangent, a symmetry of the isotropic rod), theta(-L/2) = 0 (the
reference frame starts as the material frame), phi(-L/2), z(-L/2) (rotation about and
translation along the force axis).  Four more conditions are physical:

* ``"a"``: rho(+-L/2) = rho0, Delta phi and Delta z held   -> families I and III (``bc:rho``);
* ``"b"``: rho(+-L/2) = rho0, |F| and J held at the helix's values f0(s3), j0(s3) -> family II;
* ``"c"``: Delta phi, Delta z held, rho'(+-L/2) = 0        -> family II (``bc:phiz``).

The force axis is F/|F|; at s3 = tau0 the helix carries no force (f0 = 0), the axis and with it
phi, z and rho are undefined.  A force-axis problem therefore lives on one side of tau0 (the
side of the helix it is built from): its parameter domain says so, and a continuation stops
before tau0 with that reason.

Frame-and-position formulation (the mechanical supports an experiment realises), states
kappa, S', the reference quaternion q, the position Y and theta; unknown nu; the twist control
is the parameter ``twist``: the rotation, about its tangent, of the second end's cross section
relative to the end frame of the untwisted helix (kappa_3 = 0).  On the helix branch
twist = kappa_3 L, so s3 = chi3 (twist / L - c3):

* :func:`clamped_helix`: position and frame held at both ends, the first at the helix's, the
  second at the untwisted end frame turned by ``twist`` about the end tangent;
* :func:`pinned_helix`: both end positions held; the end frames free to tilt, their rotation
  about the helix axis imposed (at the first end that of the helix, at the second that of the
  untwisted end frame turned by ``twist`` about its tangent); the transverse end couples S_x,
  S_y held as dead loads at the helix's values kappa0 B + s3 T of the current twist.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from rodbvp.bc import conditions as C
from rodbvp.bvp.problem import (
    T_END,
    T_START,
    BoundaryValueProblem,
    ParameterDomain,
    ProblemDefinitionError,
    TrivialState,
)
from rodbvp.equations.layout import StateLayout
from rodbvp.equations.rotations import quaternion_about_z, quaternion_product
from rodbvp.equations.system import RodEquations
from rodbvp.exact.helix import Helix, matrix_from_quaternion

FORCE_AXIS_KINDS = ("a", "b", "c")
#: Default mesh of the force-axis problems: the helix is exact on any mesh (its rows are
#: constant or linear in s), so the mesh only has to start the bifurcated branches.
FORCE_AXIS_NODES = 41
#: Default mesh of the frame problems: as for the force-axis ones, the helix is exact on any
#: mesh (helical rows); the mesh only has to start the bifurcated branches.
FRAME_NODES = 41
#: A force-axis problem's domain ends this far (relative to 1/rho0, the scale of s3) from
#: s3 = tau0, where the force axis is undefined: |f0| >= FORCE_AXIS_MARGIN sin(alpha)/rho0^2
#: there, and the cylindrical equations (which divide by |F| and by S^2 - J^2) stay well
#: conditioned.
FORCE_AXIS_MARGIN = 1e-2


def helix_mesh(helix: Helix, length: float, nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Mesh t on [-1/2, 1/2] and the arclengths s = L t."""
    t = np.linspace(T_START, T_END, nodes)
    return t, length * t


def checked_length(helix: Helix, length: float | None) -> float:
    """L of a helix problem: ``length``, default 2 pi rho0, refused unless positive and finite."""
    length = helix.default_length if length is None else float(length)
    if not np.isfinite(length) or length <= 0.0:
        raise ProblemDefinitionError(f"helix problems need a positive finite length, got {length}")
    return length


def _phased(helix: Helix, length: float | None) -> tuple[float, Helix]:
    """(length, the helix phased so that its material frame is the Frenet frame at -L/2)."""
    length = checked_length(helix, length)
    return length, replace(helix, s0=-length / 2)


def force_axis_domain(helix: Helix, reason: str) -> ParameterDomain:
    """The side of s3 = tau0 on which ``helix`` lies, FORCE_AXIS_MARGIN / rho0 away from it: the
    twists of a force-axis problem about it (``reason`` says why s3 = tau0 is excluded).  A
    helix that carries no force there is refused."""
    tau0 = helix.torsion
    margin = FORCE_AXIS_MARGIN / helix.radius
    if helix.alpha == 0.0 or abs(helix.s3 - tau0) < margin:
        raise ProblemDefinitionError(
            f"a force-axis problem needs a helix that carries a force: alpha = {helix.alpha:g}, "
            f"s3 = {helix.s3:g}, tau0 = {tau0:g} give f0 = {helix.force:.3g} (the force vanishes at "
            f"s3 = tau0 and on the straight line alpha = 0); start at |s3 - tau0| >= {margin:g}"
        )
    side = (tau0 + margin, np.inf) if helix.force > 0 else (-np.inf, tau0 - margin)
    return ParameterDomain(*side, reason)


def _trivial(helix: Helix, layout: StateLayout, length: float, twist_of: callable):
    """The trivial branch: the helix whose twist the parameters give, on any mesh."""

    def at(parameters: Mapping[str, float]) -> TrivialState:
        exact = twist_of(parameters)
        return TrivialState(lambda t: exact.state(length * np.asarray(t, dtype=float), layout),
                            {"nu": exact.tension})

    return at


def force_axis_conditions(helix: Helix, kind: str, phi: np.ndarray, z: np.ndarray) -> list:
    """The four physical end conditions of problem (a), (b) or (c), held at the values of
    ``helix`` (whose azimuth and height along the rod are ``phi``, ``z``): (a) rho(+-L/2) = rho0,
    Delta phi, Delta z; (b) rho(+-L/2) = rho0, |F| = |f0(s3)|, J = j0(s3); (c) Delta phi,
    Delta z, rho'(+-L/2) = 0 (``bc:rho``, ``bc:phiz``)."""
    conditions = []
    if kind in ("a", "b"):
        conditions += C.radius("start", helix.radius) + C.radius("end", helix.radius)
    # the force axis is F/|F|: for f0 < 0 it is minus the helix axis (phi, z and J change sign)
    sign = 1.0 if helix.force > 0 else -1.0
    ell, tau0, k0 = helix.pitch_length, helix.torsion, helix.curvature
    if kind == "a":
        conditions += C.difference("phi", float(phi[-1] - phi[0])) + C.difference("z", float(z[-1] - z[0]))
    elif kind == "b":
        # |F| = |f0(s3)| = sign (s3 - tau0) / ell and J = sign j0(s3) = sign (kappa0 sin a + s3 cos a)
        conditions += (C.force_magnitude(C.Linear("s3", sign / ell, -sign * tau0 / ell))
                       + C.axial_torque(C.Linear("s3", sign * np.cos(helix.alpha), sign * k0 * np.sin(helix.alpha))))
    else:
        conditions += (C.difference("phi", float(phi[-1] - phi[0])) + C.difference("z", float(z[-1] - z[0]))
                       + C.radial_rate("start") + C.radial_rate("end"))
    return conditions


def force_axis_problem(helix: Helix, kind: str = "a", length: float | None = None,
                       nodes: int = FORCE_AXIS_NODES) -> tuple[BoundaryValueProblem, tuple]:
    """Problem (a), (b) or (c) about ``helix`` in the force-axis formulation, continued in the
    axial intrinsic torque ``s3``, and the exact helix as (t, y, p) guess.

    Parameters
    ----------
    helix : Helix
        The trivial solution at the start (its alpha, rho0, chi3, c3 fix the geometry; its s3
        the starting twist).  It must carry a force (s3 != tau0, alpha > 0).
    kind : {"a", "b", "c"}
        The physical end conditions (module docstring).
    length : float, optional
        L (default 2 pi rho0).
    nodes : int
        Mesh nodes of the guess.

    Returns
    -------
    problem, (t, y, p)
        The problem (parameters nu, L, s3; unknown nu) and the exact helix on the mesh.
    """
    if kind not in FORCE_AXIS_KINDS:
        raise ProblemDefinitionError(f"force-axis problem kind must be one of {FORCE_AXIS_KINDS}, got {kind!r}")
    length, helix = _phased(helix, length)
    tau0 = helix.torsion
    reason = (f"at s3 = tau0 = {tau0:.6g} the helix carries no force: the force axis, and with it "
              "the cylindrical coordinates of this problem, are undefined (the frame problems "
              "clamped_helix and pinned_helix pass through it)")
    domain = force_axis_domain(helix, reason)
    layout = helix.frenet_layout(cylindrical=True)
    equations = RodEquations(helix.energy_model(), layout)
    t, s = helix_mesh(helix, length, nodes)
    y = helix.state(s, layout)
    phi, z = y[layout.row("phi")], y[layout.row("z")]
    conditions = (
        C.value("kappa1", "start", 0.0) + C.value("theta", "start", 0.0) + C.axial_twist("s3")
        + C.value("phi", "start", float(phi[0])) + C.value("z", "start", float(z[0]))
    )
    conditions += force_axis_conditions(helix, kind, phi, z)
    problem = BoundaryValueProblem(
        equations, conditions, {"nu": helix.tension, "L": length, "s3": helix.s3},
        name=f"helix problem ({kind})",
        gauges=("kappa1(-L/2) = 0: rotation of the cross section about the tangent",
                "theta(-L/2) = 0: the Frenet reference frame starts as the material frame",
                "phi(-L/2): rotation about the force axis", "z(-L/2): translation along it"),
        trivial=_trivial(helix, layout, length, lambda p: _on_side(helix, p["s3"], reason)),
        domain={"s3": domain},
    )
    return problem, (t, y, np.array([helix.tension]))


def _frenet_frame(helix: Helix, s: np.ndarray) -> np.ndarray:
    """Quaternions (4, m) of the helix's Frenet frame (N, B, T) at arclengths s: the material
    frame of the helix of this geometry with q = 0."""
    return replace(helix, s3=helix.chi3 * (helix.torsion - helix.c3)).frame_quaternion(s)


def _on_side(helix: Helix, s3: float, reason: str) -> Helix:
    """The helix at ``s3``, refused on the other side of tau0 from ``helix`` (there its force
    axis is reversed and the problem's held Delta phi, Delta z no longer fit it)."""
    if (s3 - helix.torsion) * (helix.s3 - helix.torsion) <= 0:
        raise ValueError(f"s3 = {s3:.6g} lies on the other side of tau0 = {helix.torsion:.6g} from this "
                         f"problem's helix (s3 = {helix.s3:.6g}): {reason}")
    return replace(helix, s3=s3)


def _untwisted_end_frame(helix: Helix, length: float) -> np.ndarray:
    """The material frame at +L/2 of the helix of this geometry with kappa_3 = 0: the Frenet
    frame there turned back by tau0 L about the tangent (the helix is phased at -L/2)."""
    q_end = _frenet_frame(helix, np.array([length / 2]))
    return quaternion_product(q_end, quaternion_about_z(np.array([-helix.torsion * length])))[:, 0]


#: The frame helices need their end tangents off the plane normal to the axis, cos(alpha) above
#: this: at alpha = pi/2 a pinned end's imposed rotation about the axis no longer controls the
#: twist, and a clamped ring of length 2 pi rho0 can turn about its common end tangent.
FRAME_MIN_COS_ALPHA = 1e-3


def _frame_problem(helix: Helix, length: float | None, nodes: int, support: str):
    if support == "clamped" and np.cos(helix.alpha) < FRAME_MIN_COS_ALPHA:
        raise ProblemDefinitionError(
            f"a clamped helix at alpha = {helix.alpha:.6g} of length 2 pi rho0 is a ring whose ends meet: turning "
            "the whole ring about its common end tangent keeps every condition, so the problem is singular at "
            "every twist; use twisted_ring (which fixes that rotation by a phase condition) or alpha < pi/2")
    if support == "pinned" and np.cos(helix.alpha) < FRAME_MIN_COS_ALPHA:
        raise ProblemDefinitionError(
            f"a pinned helix at alpha = {helix.alpha:.6g} has its end tangents (nearly) normal to its axis, so "
            "turning an end about its tangent does not turn it about the axis: the imposed rotation about the "
            "axis no longer controls the twist and the problem is singular at every twist; use alpha < pi/2 "
            "(or clamped_helix)")
    length, helix = _phased(helix, length)
    layout = helix.frenet_layout(frame=True)
    equations = RodEquations(helix.energy_model(), layout)
    t, s = helix_mesh(helix, length, nodes)
    y = helix.state(s, layout)
    pos = helix.position(s)  # the end conditions see the rod in space
    start_frame = helix.frame_quaternion(s[:1])[:, 0]
    end_reference = _untwisted_end_frame(helix, length)
    start = (C.position("start", tuple(pos[:, 0])) + C.quaternion_norm("start")
             + C.value("theta", "start", 0.0))
    end = C.position("end", tuple(pos[:, -1]))
    gauges = ("|q(-L/2)| = 1", "theta(-L/2) = 0: the Frenet reference frame starts as the material frame")
    if support == "clamped":
        conditions = (start + C.orientation("start", start_frame)
                      + end + C.end_rotation("twist", "end", end_reference))
    else:
        # dead transverse couples at the helix's S = kappa0 B + s3 T, s3 = chi3 (twist / L - c3)
        frames = matrix_from_quaternion(_frenet_frame(helix, s[[0, -1]]))  # columns N, B, T
        couples = []
        for index, end_name in ((0, "start"), (1, "end")):
            B, T = frames[:, 1, index], frames[:, 2, index]
            for axis in ("x", "y"):
                a = "xyz".index(axis)
                target = C.Linear("twist", helix.chi3 * T[a] / length,
                                  helix.curvature * B[a] - helix.chi3 * helix.c3 * T[a])
                couples += C.spatial_torque(axis, end_name, target)
        conditions = (start + C.rotation_about_axis(0.0, "start", start_frame)
                      + end + C.rotation_about_axis("twist", "end", end_reference) + couples)
        gauges += ("the rotation of each end about the helix axis is imposed; the ends tilt freely",)
    twist = helix.kappa3 * length
    problem = BoundaryValueProblem(
        equations, conditions, {"nu": helix.tension, "L": length, "twist": twist},
        name=f"{support} helix", gauges=gauges,
        trivial=_trivial(helix, layout, length,
                         lambda p: Helix.from_kappa3(helix.alpha, p["twist"] / length, helix.radius,
                                                     helix.chi3, helix.c3, helix.s0)),
    )
    return problem, (t, y, np.array([helix.tension]))


def clamped_helix(helix: Helix, length: float | None = None,
                  nodes: int = FRAME_NODES) -> tuple[BoundaryValueProblem, tuple]:
    """Both ends clamped at the helix's end positions and frames, continued in ``twist``: the
    second end's cross section turned about its tangent by ``twist`` from the untwisted
    helix's end frame (= kappa_3 L on the helix branch).  Returns the problem and the exact
    helix as (t, y, p)."""
    return _frame_problem(helix, length, nodes, "clamped")


def pinned_helix(helix: Helix, length: float | None = None,
                 nodes: int = FRAME_NODES) -> tuple[BoundaryValueProblem, tuple]:
    """Both ends pinned at the helix's end positions, free to tilt under the helix's
    transverse end couples (dead loads at the current twist), their rotation about the helix
    axis imposed; continued in ``twist`` (= kappa_3 L on the helix branch).  Returns the
    problem and the exact helix as (t, y, p)."""
    return _frame_problem(helix, length, nodes, "pinned")


def _left_multiply(a: np.ndarray, q: np.ndarray) -> np.ndarray:
    """a (x) q for one quaternion a and quaternions q (4, m)."""
    return quaternion_product(np.broadcast_to(np.asarray(a, dtype=float)[:, None], q.shape), q)


#: Default mesh of the twisted ring: its frame and position turn once round the ring, and 301
#: nodes hold the exact circle within the solve checks at the default tolerance (101 leave an
#: ODE residual of 1e-5; a run at a looser tolerance may take fewer, as michell_ring.toml does).
RING_NODES = 301


def twisted_ring(twist: float, chi3: float = 2.0 / 3.0, radius: float = 1.0,
                 nodes: int = RING_NODES, twist_free: bool = True,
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
    quat_rows, pos_rows = layout.rows("q0", "q1", "q2", "q3"), layout.rows("X", "Y", "Z")
    q_start = helix.state(s[:1], layout)[quat_rows, 0]
    inverse = np.array([q_start[0], -q_start[1], -q_start[2], -q_start[3]])
    R_inverse = matrix_from_quaternion(inverse)
    start = helix.position(s[:1])

    def circle(ring: Helix, arclength: np.ndarray) -> np.ndarray:
        """The circle moved rigidly so that its first end sits at the origin with the identity frame."""
        y = ring.state(arclength, layout)
        y[quat_rows] = _left_multiply(inverse, y[quat_rows])
        y[pos_rows] = R_inverse @ (y[pos_rows] - start)
        return y

    y = circle(helix, s)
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

    def trivial(parameters: Mapping[str, float]) -> TrivialState:
        ring = replace(helix, s3=chi3 * parameters["twist"] / length)
        return TrivialState(lambda tt: circle(ring, length * np.asarray(tt, dtype=float)), {"nu": ring.tension})

    problem = BoundaryValueProblem(
        equations, conditions, {"nu": helix.tension, "L": length, "twist": twist},
        name="twisted ring", gauges=gauges, trivial=trivial,
    )
    return problem, (t, y, np.array([helix.tension]))

