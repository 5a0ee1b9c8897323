"""The equilibrium equations of one energy model in one state layout.

:class:`RodEquations` binds an :class:`~rodbvp.energy.models.EnergyModel` to a
:class:`~rodbvp.equations.layout.StateLayout` and exposes the compiled kernels in
the array shapes of ``scipy.integrate.solve_bvp``: states (n, m) over m mesh points,
right-hand side (n, m), ``df_dy`` (n, n, m), ``df_dp`` (n, k, m).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from rodbvp.energy.models import EnergyModel
from rodbvp.equations import kernels
from rodbvp.equations.layout import PARAMETER_NAMES, LayoutError, StateLayout


class KernelArgs(NamedTuple):
    """What every compiled kernel takes after the states: the layout's row codes and the
    energy's polynomial data (:meth:`rodbvp.energy.models.EnergyModel.kernel_data`)."""

    codes: np.ndarray
    exponents: np.ndarray
    coefficients: np.ndarray
    curvature_coef: float
    quadratic: np.ndarray


@dataclass(frozen=True)
class RodEquations:
    """Compiled material-frame equations (``eq:EL12`` + ``eq:sym12``) of ``energy``.

    The independent variable is t = s / length, so every derivative carries a factor
    ``length``; with ``length = 1`` the system is written in arclength s directly.
    """

    energy: EnergyModel
    layout: StateLayout = field(default_factory=StateLayout)
    #: the arguments of the compiled kernels (set on construction)
    kernel_args: KernelArgs = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.layout.planar:
            self._check_planar()
        if self.layout.twist_free and not self.energy.rotationally_symmetric:
            raise LayoutError(
                f"energy {self.energy.name!r} is not invariant under rotations of the cross "
                "section, so its equations are not equivariant and the twist-free frame does "
                "not decouple the twist: use twist_free=False (the material frame)"
            )
        object.__setattr__(self, "kernel_args", KernelArgs(self.layout.codes, *self.energy.kernel_data()))

    def _check_planar(self) -> None:
        """Planar motion (kappa_1 = kappa_3 = 0) is invariant only if S_1 = S_3 = 0 there."""
        kappa2 = np.linspace(-2.0, 2.0, 9)
        kappa = np.array([np.zeros_like(kappa2), kappa2, np.zeros_like(kappa2)])
        S = self.energy.intrinsic_torque(kappa)
        if np.abs(S[0]).max() > 0 or np.abs(S[2]).max() > 0:
            raise LayoutError(
                f"energy {self.energy.name!r} has S_1 or S_3 != 0 at kappa_1 = kappa_3 = 0 "
                "(spontaneous c1, c3 or a chi23 coupling): planar motion is not an equilibrium; "
                "use a 3D layout"
            )

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Columns of :meth:`jacobian`'s parameter block."""
        return PARAMETER_NAMES

    def states(self, y: np.ndarray) -> np.ndarray:
        """y as a contiguous float (n, m) array, checked against the layout (the compiled
        kernels index rows by the layout and must never see another shape)."""
        y = np.ascontiguousarray(y, dtype=np.float64)
        if y.ndim != 2 or y.shape[0] != self.layout.n:
            raise ValueError(
                f"states of shape {y.shape} do not fit the layout {self.layout.names} "
                f"({self.layout.n} rows): were they made for another layout (e.g. before "
                "twist_free became a default)?"
            )
        return y

    def rhs(self, y: np.ndarray, nu: float, length: float = 1.0) -> np.ndarray:
        """dy/dt at states y of shape (n, m)."""
        return kernels.evaluate_system(self.states(y), float(nu), float(length), self.layout.frame_rate,
                                       self.layout.helical_rate, *self.kernel_args, False)[0]

    def rhs_and_jacobian(self, y: np.ndarray, nu: float, length: float = 1.0):
        """(dy/dt, df/dy (n, n, m), df/d(nu, L) (n, 2, m)) in one compiled pass."""
        return kernels.evaluate_system(self.states(y), float(nu), float(length), self.layout.frame_rate,
                                       self.layout.helical_rate, *self.kernel_args, True)

    def jacobian(self, y: np.ndarray, nu: float, length: float = 1.0):
        """(df/dy (n, n, m), df/d(nu, L) (n, 2, m))."""
        _, jac_y, jac_p = self.rhs_and_jacobian(y, nu, length)
        return jac_y, jac_p

    # -- observables -------------------------------------------------------------
    def observables(self, y: np.ndarray, nu: float) -> dict[str, np.ndarray]:
        """Material force, F^2, F.S, torques, energy density and kappa.S at every point."""
        y = np.asarray(y, dtype=np.float64)
        table = kernels.observables(self.states(y.reshape(y.shape[0], -1)), float(nu), *self.kernel_args)
        out = dict(zip(kernels.OBSERVABLES, table))
        out["hamiltonian"] = -out["energy_density"]
        return out

    def force_material(self, y: np.ndarray, nu: float) -> np.ndarray:
        """(F_1, F_2, F_3) of ``eq:vecF``, shape (3, m) (in a twist-free layout F_1, F_2 are
        the twist-free frame's components; :meth:`StateLayout.material_states` converts)."""
        obs = self.observables(y, nu)
        return np.array([obs["F1"], obs["F2"], obs["F3"]])

    def force_magnitude(self, y: np.ndarray, nu: float) -> np.ndarray:
        """|F| (a first integral, ``eq:H1pH2p``)."""
        return np.sqrt(self.observables(y, nu)["F_squared"])

    def axial_torque(self, y: np.ndarray, nu: float) -> np.ndarray:
        """J = S . F / |F| (a first integral: F J = M . F = S . F)."""
        obs = self.observables(y, nu)
        return obs["F_dot_S"] / np.sqrt(obs["F_squared"])

    def intrinsic_torque(self, y: np.ndarray, nu: float) -> np.ndarray:
        """(S_1, S_2, S_3), shape (3, m) (twist-free components in a twist-free layout)."""
        obs = self.observables(y, nu)
        return np.array([obs["S1"], obs["S2"], obs["S3"]])

    def cylindrical_radius(self, y: np.ndarray, nu: float) -> np.ndarray:
        """rho = sqrt(S^2 - J^2) / |F| about the force axis (``eq:rhocyl``)."""
        obs = self.observables(y, nu)
        S2 = obs["S1"] ** 2 + obs["S2"] ** 2 + obs["S3"] ** 2
        J2 = obs["F_dot_S"] ** 2 / obs["F_squared"]
        return np.sqrt(np.maximum(S2 - J2, 0.0) / obs["F_squared"])

    def residuals(self, y: np.ndarray, dyds: np.ndarray, nu: float) -> dict[str, np.ndarray]:
        """E_1, E_2, the torque constraint and the S_I' consistency for y(s), y'(s)."""
        table = kernels.equilibrium_residuals(self.states(y), self.states(dyds), float(nu), self.layout.frame_rate,
                                              *self.kernel_args)
        return dict(zip(("E1", "E2", "torque_constraint", "dS1", "dS2"), table))
