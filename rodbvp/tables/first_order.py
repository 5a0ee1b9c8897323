"""The computed bifurcated helices to first order, against the paper's first-order solutions.

At a branch point of a force-axis problem the bifurcated branch leaves the helix along the
null mode of the problem at fixed twist (the kernel of its shooting matrix without the twist
column): delta y(s), from which the first-order changes of the curvature magnitude delta kappa
(the Frenet-frame row u2, ``kappa1`` of the paper's expansion), of the radius delta rho and of
the azimuth and height delta phi, delta z about the force axis follow.  The paper's first-order
solution (``crhophiz``, ``eq:rhophiz12``, ``eq:rhophizII`` and family III's) says

    kappa_(1) = kappa_M sin Q(s - s0) + kappa_c,
    rho_(1) = c_rho0 kappa_(1) + c_rho1,   phi_(1)' = c_phi0 kappa_(1) + c_phi1,   z_(1)' = c_z0 kappa_(1) + c_z1,

with c_rho0 = kappa0 / (f0^2 rho0), c_z0 = -kappa0 / f0 and c_phi0 of the paper (ERRATA: checked
right), and each family fixes the phase Q s0 (I: 0; II: 0 for odd n, -pi/2 for even n; III:
-pi/2) and the constants.  :func:`first_order_comparison` fits the computed mode on
{1, s, cos Qs, sin Qs} and returns the measured Q, the phase, and the ratios of the oscillating
parts of rho, phi, z to that of kappa beside the paper's c_rho0, c_phi0 / Q, c_z0 / Q -- the
comparison that survives removing the rigid rotation about the axis, the translation along it
and the integration constants the paper sets by choice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rodbvp.bvp.linearized import Linearization
from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem
from rodbvp.exact.helix import Helix

#: Points of the grid on which the mode is fitted.
FIT_POINTS = 401
#: Relative step of the central differences that turn a null mode into the first-order change
#: of a nonlinear measure of the states: the radius, the centreline (the reconstruction is
#: nonlinear: at alpha = pi/64 the force is small and rho = sqrt(S^2 - J^2)/|F| curves
#: strongly, so the change must be linearised).
FIRST_ORDER_STEP = 1e-6


def first_order_change(measure, y0: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """d/de measure(y0 + e dy) at e = 0, by a central difference of relative step
    FIRST_ORDER_STEP."""
    step = FIRST_ORDER_STEP / max(np.abs(dy).max(), 1e-300)
    return (measure(y0 + step * dy) - measure(y0 - step * dy)) / (2 * step)


def radius_change(problem: BoundaryValueProblem, parameters: dict, t: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """delta rho(t), the first-order change of the cylindrical radius about the force axis
    along the states' change ``dy`` (on t) from the problem's trivial solution."""
    trivial = problem.trivial(parameters)
    nu = trivial.unknowns["nu"]
    return first_order_change(lambda y: problem.equations.cylindrical_radius(y, nu), trivial.states(t), dy)


@dataclass(frozen=True)
class FirstOrder:
    """A computed first-order mode beside the paper's coefficients (oscillating parts only).

    ``*_ratio`` are the amplitudes of the oscillating parts of delta rho, delta phi and delta z
    over that of delta kappa, signed (rho, phi and z about the helix axis, as in the paper);
    ``*_paper`` the paper's c_rho0, c_phi0 / Q, c_z0 / Q (the same ratios for its solution, up to
    the quarter period by which phi and z lag kappa).  ``phase`` is Q s0 of the fitted
    kappa_(1) = kappa_M sin Q(s - s0) + kappa_c, in (-pi/2, pi/2] (modulo the sign of kappa_M);
    ``fit_residual`` the largest misfit of the four fits, relative to each amplitude.
    """

    wavenumber: float
    phase: float
    rho_ratio: float
    phi_ratio: float
    z_ratio: float
    rho_paper: float
    phi_paper: float
    z_paper: float
    fit_residual: float
    #: delta rho at the second end and at the middle, over kappa_M (the amplitude relations)
    rho_end: float = np.nan
    rho_middle: float = np.nan

    def relative_errors(self) -> dict[str, float]:
        return {name: abs(getattr(self, f"{name}_ratio") / getattr(self, f"{name}_paper") - 1.0)
                for name in ("rho", "phi", "z")}


def paper_coefficients(helix: Helix) -> tuple[float, float, float]:
    """c_rho0, c_phi0, c_z0 of ``crhophiz`` at the helix (c0 = 0)."""
    k0, rho, f0, j0, s3 = helix.curvature, helix.radius, helix.force, helix.axial_torque, helix.s3
    zeta = helix.zeta
    c_rho = k0 / (f0 ** 2 * rho)
    c_phi = k0 / (f0 ** 3 * rho ** 3) * (((2 * zeta - k0 ** 2) / (f0 * rho) + f0 * rho) * j0 - 2 * s3 / rho)
    c_z = -k0 / f0
    return c_rho, c_phi, c_z


def _fit(s: np.ndarray, values: np.ndarray, Q: float) -> tuple[np.ndarray, float]:
    """Least-squares coefficients on (1, s, cos Qs, sin Qs) and the misfit relative to the
    oscillation's amplitude."""
    basis = np.column_stack([np.ones_like(s), s, np.cos(Q * s), np.sin(Q * s)])
    coefficients, *_ = np.linalg.lstsq(basis, values, rcond=None)
    misfit = np.abs(basis @ coefficients - values).max()
    return coefficients, float(misfit / max(np.hypot(*coefficients[2:]), 1e-300))


def first_order_comparison(problem: BoundaryValueProblem, parameters: dict, lin: Linearization,
                           direction: np.ndarray, helix: Helix, wavenumber: float) -> FirstOrder:
    """The null mode ``direction`` (at fixed twist, with the unknowns; of ``lin``, recorded)
    of a force-axis problem at the critical helix, fitted and set beside the paper's
    first-order solution (module docstring)."""
    layout = problem.equations.layout
    t = np.linspace(T_START, T_END, FIT_POINTS)
    s = parameters["L"] * t
    dy = lin.perturbation(direction, t)
    d_rho = radius_change(problem, parameters, t, dy)
    axis = 1.0 if helix.force > 0 else -1.0  # phi, z are taken about F/|F|
    d_kappa = dy[layout.row("kappa2")]  # the Frenet row u2: the change of |kappa| (u = (0, kappa0))
    d_phi, d_z = axis * dy[layout.row("phi")], axis * dy[layout.row("z")]
    fits = [_fit(s, v, wavenumber) for v in (d_kappa, d_rho, d_phi, d_z)]
    (kappa, r_kappa), (rho_c, r_rho), (phi_c, r_phi), (z_c, r_z) = fits
    # kappa_(1) = kappa_M sin(Q s - Q s0): cos part -kappa_M sin(Q s0), sin part kappa_M cos(Q s0)
    phase = float(np.arctan2(-kappa[2], kappa[3]))
    phase = (phase + np.pi / 2) % np.pi - np.pi / 2
    signed = kappa[3] if abs(kappa[3]) >= abs(kappa[2]) else kappa[2]
    # kappa_M with the sign of the paper's form at this phase (sin Qs, or cos Qs for Q s0 = -pi/2)
    kappa_m = kappa[3] if abs(phase) < np.pi / 4 else kappa[2]

    def oscillation(c: np.ndarray, lag: bool) -> float:
        # rho follows kappa in phase; phi, z (integrals) lag by a quarter period: the kappa's
        # sin (cos) becomes -cos/Q (sin/Q)
        return (-c[2] if abs(kappa[3]) >= abs(kappa[2]) else c[3]) if lag else \
            (c[3] if abs(kappa[3]) >= abs(kappa[2]) else c[2])

    c_rho, c_phi, c_z = paper_coefficients(helix)
    return FirstOrder(
        wavenumber=wavenumber, phase=phase,
        rho_ratio=oscillation(rho_c, False) / signed, phi_ratio=oscillation(phi_c, True) / signed,
        z_ratio=oscillation(z_c, True) / signed,
        rho_paper=c_rho, phi_paper=c_phi / wavenumber, z_paper=c_z / wavenumber,
        fit_residual=max(r_kappa, r_rho, r_phi, r_z),
        rho_end=float(d_rho[-1] / kappa_m), rho_middle=float(d_rho[FIT_POINTS // 2] / kappa_m),
    )
