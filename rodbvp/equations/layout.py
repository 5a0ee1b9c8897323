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

``twist_free`` (rotationally symmetric energies only) writes the bending variables in the
twist-free frame instead of the material frame: the frame from which the material frame is
turned about the tangent by the accumulated twist theta, theta' = kappa_3 (a state).  With
R(theta) the rotation by theta about the tangent, the twist-free components are
u = R(theta) (kappa_1, kappa_2) and Pi = R(theta) (S_1', S_2'); the rows "kappa1",
"kappa2", "dS1", "dS2" then hold u and Pi.  The equations of a rotationally symmetric
rod are equivariant under that rotation, so u and Pi obey the material-frame equations
plus the frame-rotation terms

    u' = f_kappa(u, kappa_3, Pi) + kappa_3 J u,    Pi' = f_S'(u, kappa_3, Pi) + kappa_3 J Pi,

(J the quarter turn, J (a, b) = (-b, a)), and the quaternion follows the twist-free frame,
whose angular velocity is (u_1, u_2, 0); the material frame is q (x) (cos theta/2, 0, 0,
sin theta/2).  A helix's u turns at its torsion rate (the Bishop frame), a ring's u is
constant: the twisted ring is then represented exactly by polynomials in s, and its
discretisation keeps the ring's rotational symmetry (no imperfection at Michell's double
branch point).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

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

    def __post_init__(self) -> None:
        if self.planar and (self.cylindrical or self.frame):
            raise LayoutError(
                "a planar layout reconstructs with its own tangent angle and (x, z); "
                "drop cylindrical/frame or drop planar"
            )
        if self.planar and self.twist_free:
            raise LayoutError("a planar rod has no twist: drop twist_free or drop planar")

    @property
    def names(self) -> tuple[str, ...]:
        """State names, row by row."""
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

    def row(self, name: str) -> int:
        """Row of state ``name`` (``z`` is the cylindrical or planar height)."""
        try:
            return self.names.index(name)
        except ValueError:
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

    def material_states(self, y: np.ndarray) -> tuple[StateLayout, np.ndarray]:
        """The states y (n, m) of this layout in the material frame: (its material-frame
        layout, states).  A twist-free layout's bending rows are turned back by theta, its
        quaternion turned by theta about e3, and theta dropped; other layouts are returned
        as they are."""
        if not self.twist_free:
            return self, np.asarray(y)
        y = np.asarray(y, dtype=float)
        material = replace(self, twist_free=False)
        return material, _turned(y, self, material, -y[self.row("theta")])

    def twist_free_states(self, y: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`material_states` for this twist-free layout: states y of
        its material-frame layout, with the accumulated twist theta, in this layout."""
        if not self.twist_free:
            raise LayoutError("twist_free_states needs a twist-free layout")
        y = np.asarray(y, dtype=float)
        theta = np.broadcast_to(np.asarray(theta, dtype=float), y.shape[1:])
        out = _turned(y, replace(self, twist_free=False), self, theta)
        out[self.row("theta")] = theta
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
