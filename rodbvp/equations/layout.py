"""Which unknowns the first-order system carries, and in which rows.

The core of every formulation is the material-frame equilibrium (``eq:EL12`` with
``eq:sym12``) written for

    y_core = (kappa_1, kappa_2, kappa_3, S_1', S_2'),

i.e. second order in S_1, S_2 (through S_I' as states) and first order in kappa_3
through the torque constraint S_3' = kappa_2 S_1 - kappa_1 S_2.  The intrinsic tension
nu (``eq:lambda33``) and the rod length L are the system's parameters.  Optional
states reconstruct the centerline:

* ``cylindrical``: phi, z about the force axis (``eq:phipzp``; rho is algebraic, ``eq:rhocyl``);
* ``frame``: a quaternion q of the material frame and the position Y (``def:Streqs``, Y' = e3);
* ``planar``: motion in the plane normal to e2 (kappa_1 = kappa_3 = 0, S_1' = 0), with the
  tangent angle psi and the position (x, z) -- the Euler elastica.

``twist_free`` (rotationally symmetric energies only) writes the bending variables in a
reference frame instead of the material frame: a frame that turns about the tangent at the
fixed rate ``frame_rate`` = omega, from which the material frame is turned by the angle
theta, theta' = kappa_3 - omega (a state).  With R(theta) the rotation by theta about the
tangent, the reference components are u = R(theta) (kappa_1, kappa_2) and
Pi = R(theta) (S_1', S_2'); the rows "kappa1", "kappa2", "dS1", "dS2" then hold u and Pi.
The equations of a rotationally symmetric rod are equivariant under that rotation, so u and
Pi obey the material-frame equations plus the frame-rotation terms

    u' = f_kappa(u, kappa_3, Pi) + theta' J u,    Pi' = f_S'(u, kappa_3, Pi) + theta' J Pi,

(J the quarter turn, J (a, b) = (-b, a)), and the quaternion follows the reference frame,
whose angular velocity is (u_1, u_2, omega); the material frame is q (x) (cos theta/2, 0, 0,
sin theta/2).  Two rates matter (SPEC section 4):

* omega = 0, the twist-free (Bishop) frame: a ring's and a straight rod's u are constant,
  so they are represented exactly by polynomials in s and their discretisation keeps their
  rotational symmetry (no imperfection at Michell's or Greenhill's double branch point);
* omega = tau0, the Frenet frame of a helix of torsion tau0: every helix of that geometry,
  whatever its twist, has constant u = (0, kappa0) and Pi = (kappa0 q, 0) (q = kappa_3 -
  tau0), so the trivial branch of the helix problems keeps a tiny mesh and the collocation
  error cannot act as an imperfection of its bifurcations.

``helical_rate`` = Omega (frame layouts) does the same for the frame and position rows: they
hold the rod turned back about the fixed z axis by Omega s, q~ = q_z(-Omega s) (x) q and
Y~ = R_z(-Omega s) Y, which obey

    q~' = q~ (x) (0, w) / 2 - (Omega / 2) z (x) q~,    Y~' = e3(q~) - Omega z x Y~

(w the frame's angular velocity).  A helix of radius rho0 and tilt alpha about z turns about
its axis at Omega = sin(alpha) / rho0: its Frenet frame q~ is constant and Y~ = (rho0, 0,
s cos alpha) is linear, so with omega = tau0 every row of a helix is a polynomial of degree
<= 2 in s -- collocation represents it exactly, on any mesh.  The end conditions see the rod
as it is: :meth:`rodbvp.bvp.problem.BoundaryValueProblem.evaluate_bc` turns the end states
forward by Omega s = +-Omega L / 2 before evaluating them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from rodbvp.equations.rotations import quaternion_about_z, quaternion_product

#: Names of the core variables, in kernel order.
CORE_NAMES = ("kappa1", "kappa2", "kappa3", "dS1", "dS2")
#: Names of the system parameters, in kernel order (columns of df/dp).
PARAMETER_NAMES = ("nu", "L")
#: Core variables that a planar problem keeps.
PLANAR_CORE = ("kappa2", "dS2")


class LayoutError(ValueError):
    """An impossible combination of formulation options."""


@dataclass(frozen=True)
class StateLayout:
    """Row map of the first-order system; ``codes`` is what the kernels receive."""

    cylindrical: bool = False
    frame: bool = False
    planar: bool = False
    twist_free: bool = False
    #: omega, the rate at which a twist-free layout's reference frame turns about the tangent
    #: (0: the twist-free frame; tau0: the Frenet frame of a helix of torsion tau0)
    frame_rate: float = 0.0
    #: Omega, the rate at which a frame layout's quaternion and position rows are turned back
    #: about the fixed z axis (0: as they are; sin(alpha)/rho0: a helix about z is constant)
    helical_rate: float = 0.0

    def __post_init__(self) -> None:
        if self.helical_rate != 0.0 and not self.frame:
            raise LayoutError("helical_rate turns the frame and position rows about the z axis: set "
                              "frame=True or drop helical_rate")
        if not np.isfinite(self.helical_rate):
            raise LayoutError(f"helical_rate must be finite, got {self.helical_rate}")
        if self.frame_rate != 0.0 and not self.twist_free:
            raise LayoutError("frame_rate is the turning rate of a twist-free layout's reference "
                              "frame: set twist_free=True or drop frame_rate")
        if not np.isfinite(self.frame_rate):
            raise LayoutError(f"frame_rate must be finite, got {self.frame_rate}")
        if self.planar and (self.cylindrical or self.frame):
            raise LayoutError(
                "a planar layout reconstructs with its own tangent angle and (x, z); "
                "drop cylindrical/frame or drop planar"
            )
        if self.planar and self.twist_free:
            raise LayoutError("a planar rod has no twist: drop twist_free or drop planar")

    @cached_property
    def names(self) -> tuple[str, ...]:
        """State names, row by row (made once: the kernels' callers check every state array's
        rows against them)."""
        names = list(PLANAR_CORE if self.planar else CORE_NAMES)
        if self.planar:
            names += ["psi", "x", "z"]
        if self.cylindrical:
            names += ["phi", "z"]
        if self.frame:
            names += ["q0", "q1", "q2", "q3", "X", "Y", "Z"]
        if self.twist_free:
            names += ["theta"]
        return tuple(names)

    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.names)

    @cached_property
    def _rows(self) -> dict[str, int]:
        """Row by state name (made once: the exact states of a branch are put in its layout
        row by row at every corrector)."""
        return {name: row for row, name in enumerate(self.names)}

    def row(self, name: str) -> int:
        """Row of state ``name`` (``z`` is the cylindrical or planar height)."""
        try:
            return self._rows[name]
        except KeyError:
            raise KeyError(f"state {name!r} is not in layout {self.names}") from None

    def rows(self, *names: str) -> list[int]:
        """Rows of several states."""
        return [self.row(n) for n in names]

    @property
    def codes(self) -> np.ndarray:
        """int64 array: rows of the five core variables (-1: held at zero), then the first
        row of the cylindrical, frame and planar blocks and the row of the twist angle theta
        of a twist-free layout (-1: absent)."""
        core = [self.names.index(n) if n in self.names else -1 for n in CORE_NAMES]
        cyl = self.names.index("phi") if self.cylindrical else -1
        frame = self.names.index("q0") if self.frame else -1
        plane = self.names.index("psi") if self.planar else -1
        twist = self.names.index("theta") if self.twist_free else -1
        return np.array(core + [cyl, frame, plane, twist], dtype=np.int64)

    def core(self, y: np.ndarray) -> np.ndarray:
        """The five core variables from states y (n, ...) with absent ones as zeros."""
        y = np.asarray(y)
        out = np.zeros((5,) + y.shape[1:])
        for i, name in enumerate(CORE_NAMES):
            if name in self.names:
                out[i] = y[self.names.index(name)]
        return out

    @cached_property
    def material(self) -> StateLayout:
        """The material-frame layout with the same reconstruction blocks (the rod as it is;
        made once: every table row asks for it, for each of the layout's measures)."""
        return replace(self, twist_free=False, frame_rate=0.0, helical_rate=0.0)

    def material_states(self, y: np.ndarray, s: np.ndarray | None = None) -> tuple[StateLayout, np.ndarray]:
        """The states y (n, m) of this layout in the material frame and in space: (its
        material-frame layout, states).  A twist-free layout's bending rows are turned back by
        theta, its quaternion turned by theta about e3, and theta dropped; a helical layout's
        quaternion and position are turned forward about z by Omega s (``s`` the arclengths of
        the columns, needed then); other layouts are returned as they are."""
        y = np.asarray(y, dtype=float)
        if self.helical_rate != 0.0:
            if s is None:
                raise LayoutError("the states of a helical layout need their arclengths s to be put in space")
            y = _about_z(y, self, self.helical_rate * np.asarray(s, dtype=float))
        if not self.twist_free:
            return self.material, y
        return self.material, _turned(y, self, self.material, -y[self.row("theta")])

    def from_material(self, y: np.ndarray, theta: np.ndarray | None = None,
                      s: np.ndarray | None = None) -> np.ndarray:
        """The inverse of :meth:`material_states`: states y of this layout's material-frame
        layout (the rod in space) in this layout, with the twist angle theta of the material
        frame from the reference frame (twist-free layouts) and the arclengths s (helical)."""
        y = np.asarray(y, dtype=float)
        if self.twist_free:
            if theta is None:
                raise LayoutError("a twist-free layout needs the angle theta of the material frame")
            theta = np.asarray(theta, dtype=float)
            if theta.shape != y.shape[1:]:
                theta = np.broadcast_to(theta, y.shape[1:])
            out = _turned(y, self.material, self, theta)
            out[self.row("theta")] = theta
        else:
            out = y.copy()
        if self.helical_rate != 0.0:
            if s is None:
                raise LayoutError("a helical layout needs the arclengths s of the states")
            out = _about_z(out, self, -self.helical_rate * np.asarray(s, dtype=float))
        return out


def _about_z(y: np.ndarray, layout: StateLayout, angle: np.ndarray) -> np.ndarray:
    """States y with the quaternion and position rows turned about the fixed z axis by angle."""
    out = np.array(y, dtype=float)
    quat, pos = layout.rows("q0", "q1", "q2", "q3"), layout.rows("X", "Y", "Z")
    out[quat] = quaternion_product(quaternion_about_z(angle), y[quat])
    c, s = np.cos(angle), np.sin(angle)
    out[pos[0]], out[pos[1]] = c * y[pos[0]] - s * y[pos[1]], s * y[pos[0]] + c * y[pos[1]]
    return out


def _turned(y: np.ndarray, source: StateLayout, target: StateLayout, angle: np.ndarray) -> np.ndarray:
    """States y of ``source`` in the rows of ``target`` (one of them twist-free), the
    bending pairs turned by R(angle) and the quaternion q -> q (x) q_z(-angle): angle = theta
    goes from the material to the twist-free frame, -theta back."""
    out = np.empty((target.n,) + y.shape[1:])
    for name in source.names:
        if name in target.names:
            out[target.row(name)] = y[source.row(name)]
    c, s = np.cos(angle), np.sin(angle)
    for a, b in (("kappa1", "kappa2"), ("dS1", "dS2")):
        ua, ub = y[source.row(a)], y[source.row(b)]
        out[target.row(a)], out[target.row(b)] = c * ua - s * ub, s * ua + c * ub
    if source.frame:
        quat = ("q0", "q1", "q2", "q3")
        out[target.rows(*quat)] = quaternion_product(y[source.rows(*quat)], quaternion_about_z(-angle))
    return out
