"""Circular helices of isotropic rods: the trivial branch of every family.

A helix of radius rho0 and tilt alpha (alpha = 0: straight line, alpha = pi/2: circle),
with vanishing spontaneous curvature (c0 = 0), has (``ktISOhlx``)

    kappa0 = sin^2(alpha) / rho0,   tau0 = sin(2 alpha) / (2 rho0),   ell = rho0 / sin(alpha),

material curvatures kappa1 = kappa0 sin q(s - s0), kappa2 = kappa0 cos q(s - s0)
(``kIsolsISOKR``) with q = kappa3 - tau0, and the loads (``eq:f0j0zeta0``)

    f0 = (s3 - tau0) / ell,  j0 = ell (kappa0^2 + s3 tau0),  zeta0 = kappa0^2/2 + tau0 (s3 - tau0),

where s3 = chi3 (kappa3 - c3).  The intrinsic tension follows from F_3 = -(kappa.S + H - nu)
with H = -F: nu0 = zeta0 + chi3 (kappa3^2 - c3^2) / 2 = zeta0 + s3^2/(2 chi3) + c3 s3 (the
paper's "zeta + s3/(2 chi3)" in Sec. VI is a slip; see docs/ERRATA.md).  The energy of a
piece of length L is L (kappa0^2 + s3^2/chi3) / 2, i.e. pi rho0 (kappa0^2 + s3^2/chi3) for
L = 2 pi rho0 (``eq:istoten``).

Sign of f: F = f z_hat with z the helix axis oriented so that z' = cos(alpha) >= 0, hence
F_3 = F . e3 = f cos(alpha): f > 0 is tension (Sec. IV's convention, F_3 > 0 tension).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from rodbvp.energy.models import EnergyModel, isotropic_kirchhoff
from rodbvp.equations.layout import StateLayout
from rodbvp.equations.rotations import (
    matrix_from_quaternion,
    quaternion_about_z,
    quaternion_from_matrix,
    quaternion_product,
)

__all__ = ["Helix", "HelixGeometryError", "matrix_from_quaternion", "quaternion_about_z",
           "quaternion_from_matrix", "quaternion_product"]


#: Tilts whose Frenet-frame quaternion at phi = 0 is kept (a table sweeps a handful).
FRAME_CACHE_TILTS = 64


@lru_cache(maxsize=FRAME_CACHE_TILTS)
def _start_frame_quaternion(alpha: float) -> np.ndarray:
    """The quaternion of the Frenet frame (N, B, T) at phi = 0 of every helix of tilt ``alpha``
    (:meth:`Helix.frame_quaternion`), made once per tilt: a branch of helices keeps its tilt, and
    its exact states are put together at every corrector.  Read-only (it is shared)."""
    T0 = np.array([0.0, np.sin(alpha), np.cos(alpha)])
    N0 = np.array([-1.0, 0.0, 0.0])
    B0 = np.cross(T0, N0)
    quaternion = quaternion_from_matrix(np.column_stack([N0, B0, T0]))
    quaternion.flags.writeable = False
    return quaternion


class HelixGeometryError(ValueError):
    """A helix that cannot exist (non-positive radius, tilt outside [0, pi/2])."""


@dataclass(frozen=True)
class Helix:
    """A circular helix with twist, an equilibrium of the isotropic rod for any s3."""

    alpha: float
    radius: float = 1.0
    chi3: float = 2.0 / 3.0
    s3: float = 0.0
    c3: float = 0.0
    #: Arclength at which kappa1 = 0 (the phase of the material frame, ``kIsolsISOKR``).
    s0: float = 0.0

    def __post_init__(self) -> None:
        if not np.isfinite(self.radius) or self.radius <= 0.0:
            raise HelixGeometryError(f"helix radius rho0 must be positive, got {self.radius}")
        if not (0.0 <= self.alpha <= np.pi / 2):
            raise HelixGeometryError(
                f"helix tilt alpha must lie in [0, pi/2] (0: straight line, pi/2: circle), got {self.alpha}"
            )
        if not np.isfinite(self.chi3) or self.chi3 <= 0.0:
            raise HelixGeometryError(f"twist stiffness ratio chi3 must be positive, got {self.chi3}")

    @classmethod
    def from_kappa3(cls, alpha: float, kappa3: float, radius: float = 1.0,
                    chi3: float = 2.0 / 3.0, c3: float = 0.0, s0: float = 0.0) -> Helix:
        """The helix with twist kappa3 (s3 = chi3 (kappa3 - c3))."""
        return cls(alpha=alpha, radius=radius, chi3=chi3, s3=chi3 * (kappa3 - c3), c3=c3, s0=s0)

    # -- geometry ----------------------------------------------------------------
    @property
    def curvature(self) -> float:
        """kappa0 = sin^2(alpha) / rho0 (``ktISOhlx``)."""
        return np.sin(self.alpha) ** 2 / self.radius

    @property
    def torsion(self) -> float:
        """tau0 = sin(2 alpha) / (2 rho0) (``ktISOhlx``)."""
        return np.sin(2 * self.alpha) / (2 * self.radius)

    @property
    def pitch_length(self) -> float:
        """ell = (kappa0^2 + tau0^2)^(-1/2) = rho0 / sin(alpha) (infinite for the line)."""
        return 1.0 / np.hypot(self.curvature, self.torsion) if self.alpha > 0 else np.inf

    @property
    def kappa3(self) -> float:
        """Twist kappa3 = s3/chi3 + c3."""
        return self.s3 / self.chi3 + self.c3

    @property
    def q(self) -> float:
        """Rate of the twist angle theta' = kappa3 - tau0 (> 0 overtwisted)."""
        return self.kappa3 - self.torsion

    @property
    def default_length(self) -> float:
        """L = 2 pi rho0, the paper's choice."""
        return 2 * np.pi * self.radius

    # -- loads -------------------------------------------------------------------
    @property
    def force(self) -> float:
        """f0 = (s3 - tau0) / ell = (s3 sin(alpha) - kappa0 cos(alpha)) / rho0; f > 0 is tension."""
        return (self.s3 * np.sin(self.alpha) - self.curvature * np.cos(self.alpha)) / self.radius

    @property
    def axial_torque(self) -> float:
        """j0 = kappa0 sin(alpha) + s3 cos(alpha) = ell (kappa0^2 + s3 tau0) (``fjzetaisohlx``)."""
        return self.curvature * np.sin(self.alpha) + self.s3 * np.cos(self.alpha)

    @property
    def zeta(self) -> float:
        """zeta0 = kappa0^2/2 + tau0 (s3 - tau0) (``eq:f0j0zeta0``)."""
        return 0.5 * self.curvature ** 2 + self.torsion * (self.s3 - self.torsion)

    @property
    def tension(self) -> float:
        """Intrinsic tension nu0 = zeta0 + chi3 (kappa3^2 - c3^2) / 2."""
        return self.zeta + 0.5 * self.chi3 * (self.kappa3 ** 2 - self.c3 ** 2)

    def energy(self, length: float | None = None) -> float:
        """Elastic energy of a piece of length L (default 2 pi rho0, ``eq:istoten``)."""
        length = self.default_length if length is None else length
        return 0.5 * length * (self.curvature ** 2 + self.s3 ** 2 / self.chi3)

    def energy_model(self) -> EnergyModel:
        """The isotropic Kirchhoff energy this helix is an equilibrium of."""
        return isotropic_kirchhoff(chi3=self.chi3, c3=self.c3)

    # -- exact solution on a mesh --------------------------------------------------
    def theta(self, s: np.ndarray) -> np.ndarray:
        """Twist angle theta = q (s - s0) between the material and Frenet frames."""
        return self.q * (np.asarray(s, dtype=float) - self.s0)

    def azimuth(self, s: np.ndarray) -> np.ndarray:
        """Azimuth phi = s sin(alpha) / rho0 about the helix axis."""
        return np.asarray(s, dtype=float) * np.sin(self.alpha) / self.radius

    def position(self, s: np.ndarray) -> np.ndarray:
        """Centerline Y(s) = (rho0 cos phi, rho0 sin phi, s cos alpha), shape (3, m)."""
        s = np.asarray(s, dtype=float)
        phi = self.azimuth(s)
        return np.array([self.radius * np.cos(phi), self.radius * np.sin(phi), s * np.cos(self.alpha)])

    def frame_quaternion(self, s: np.ndarray) -> np.ndarray:
        """Unit quaternions of the material frame (e1, e2, e3), shape (4, m).

        Frame = R_z(phi) R_0 R_3(theta): the Frenet frame (N, B, T) at phi = 0, carried
        round the axis, then turned about the tangent by the twist angle theta.
        """
        s = np.asarray(s, dtype=float)
        q0 = np.broadcast_to(_start_frame_quaternion(self.alpha)[:, None], (4, s.size))
        return quaternion_product(
            quaternion_product(quaternion_about_z(self.azimuth(s)), q0),
            quaternion_about_z(self.theta(s)),
        )

    def frenet_layout(self, cylindrical: bool = False, frame: bool = False) -> StateLayout:
        """The layout in which every row of this helix, and of every helix of its tilt and
        radius, is constant or linear in s (SPEC section 4): twist-free with its reference frame
        turning at tau0 (the Frenet frame), and with a frame block the quaternion and position
        turned back about the axis at the azimuth's rate sin(alpha) / rho0."""
        return StateLayout(cylindrical=cylindrical, frame=frame, twist_free=True, frame_rate=self.torsion,
                           helical_rate=self.azimuth_rate if frame else 0.0)

    @property
    def azimuth_rate(self) -> float:
        """d phi / ds = sin(alpha) / rho0."""
        return np.sin(self.alpha) / self.radius

    def in_frenet_frame(self, layout: StateLayout) -> bool:
        """Whether ``layout`` is this helix's :meth:`frenet_layout` (with any blocks): its rates
        equal to the last bit, as the helix problems build it; a layout turning at any other rate,
        however close, has rows that are not constant, and :meth:`state` turns them."""
        return (layout.twist_free and layout.frame_rate == self.torsion
                and layout.helical_rate == (self.azimuth_rate if layout.frame else 0.0))

    def state(self, s: np.ndarray, layout: StateLayout | None = None) -> np.ndarray:
        """The exact helix in the rows of ``layout`` at arclengths s, shape (n, m).

        In a twist-free layout the bending rows and the quaternion are those of its
        reference frame (turning at the layout's ``frame_rate`` about the tangent), which
        coincides with the material frame at s0; with ``frame_rate`` = tau0 it is the Frenet
        frame and the bending rows are constant.  In the helix's :meth:`frenet_layout` the rows
        are written in that closed form (:meth:`_frenet_state`), exactly constant; in any other
        layout the material-frame states are turned into it.

        Cylindrical coordinates are about the force axis F/|F|, which is the helix axis
        for f > 0 and its reverse for f < 0 (so phi and z change sign with f).
        """
        layout = StateLayout() if layout is None else layout
        if layout.planar:
            raise HelixGeometryError("a helix is not planar; use a layout with planar=False")
        s = np.asarray(s, dtype=float)
        if self.in_frenet_frame(layout):
            return self._frenet_state(s, layout)
        theta = self.theta(s)
        sin, cos = np.sin(theta), np.cos(theta)
        k0, q = self.curvature, self.q
        values = {
            "kappa1": k0 * sin,
            "kappa2": k0 * cos,
            "kappa3": np.full_like(s, self.kappa3),
            "dS1": k0 * q * cos,
            "dS2": -k0 * q * sin,
        }
        if layout.cylindrical:
            values.update(self._cylindrical_rows(s))
        if layout.frame:
            quat = self.frame_quaternion(s)
            for i in range(4):
                values[f"q{i}"] = quat[i]
            values["X"], values["Y"], values["Z"] = self.position(s)
        y = np.array([values[name] for name in layout.material.names])
        return layout.from_material(y, self.reference_angle(s, layout.frame_rate), s)

    def _cylindrical_rows(self, s: np.ndarray) -> dict[str, np.ndarray]:
        """phi and z about the force axis (:meth:`state`)."""
        axis_sign = 1.0 if self.force >= 0 else -1.0
        return {"phi": axis_sign * self.azimuth(s), "z": axis_sign * s * np.cos(self.alpha)}

    def _frenet_state(self, s: np.ndarray, layout: StateLayout) -> np.ndarray:
        """:meth:`state` in the helix's :meth:`frenet_layout`, in closed form: turned back by
        the reference angle theta (``kIsolsISOKR``), the bending pairs are (kappa1, kappa2) =
        (0, kappa0) and (dS1, dS2) = (kappa0 q, 0); turned back about the axis by the azimuth,
        the quaternion is the Frenet frame's at phi = 0 and the position (rho0, 0, s cos alpha).
        The turns forth and back that the other layouts take cancel here exactly (they left
        round-off of 1e-16 in rows that are zero)."""
        k0 = self.curvature
        rows = {"kappa1": 0.0, "kappa2": k0, "kappa3": self.kappa3, "dS1": k0 * self.q, "dS2": 0.0,
                "theta": self.reference_angle(s, layout.frame_rate)}
        if layout.cylindrical:
            rows.update(self._cylindrical_rows(s))
        if layout.frame:
            rows.update(zip(("q0", "q1", "q2", "q3"), _start_frame_quaternion(self.alpha)))
            rows.update(X=self.radius, Y=0.0, Z=s * np.cos(self.alpha))
        out = np.empty((layout.n,) + s.shape)
        for row, name in enumerate(layout.names):
            out[row] = rows[name]
        return out

    def reference_angle(self, s: np.ndarray, frame_rate: float = 0.0) -> np.ndarray:
        """theta = (kappa_3 - omega)(s - s0): the material frame's turn about the tangent from
        a reference frame turning at the rate omega that coincides with it at s0 (twist-free
        layouts; omega = 0 the twist-free frame, omega = tau0 the Frenet frame, where theta
        is the twist angle of :meth:`theta`)."""
        return (self.kappa3 - frame_rate) * (np.asarray(s, dtype=float) - self.s0)

    def state_derivative(self, s: np.ndarray) -> np.ndarray:
        """d/ds of the five core states of :meth:`state` in the material frame (not of a
        twist-free layout's rows), exactly, shape (5, m)."""
        s = np.asarray(s, dtype=float)
        theta = self.theta(s)
        k0, q = self.curvature, self.q
        return np.array([
            k0 * q * np.cos(theta),
            -k0 * q * np.sin(theta),
            np.zeros_like(s),
            -k0 * q * q * np.sin(theta),
            -k0 * q * q * np.cos(theta),
        ])

    def summary(self) -> dict[str, float]:
        """The closed-form quantities, by the names the CLI prints."""
        return {
            "alpha": self.alpha, "rho": self.radius, "chi3": self.chi3, "s3": self.s3,
            "c3": self.c3, "kappa": self.curvature, "tau": self.torsion, "kappa3": self.kappa3,
            "q": self.q, "f": self.force, "j": self.axial_torque, "zeta": self.zeta,
            "nu": self.tension, "energy": self.energy(), "length": self.default_length,
        }
