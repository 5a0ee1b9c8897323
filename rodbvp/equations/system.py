"""The equilibrium equations of one energy model in one state layout.

:class:`RodEquations` binds an :class:`~rodbvp.energy.models.EnergyModel` to a
:class:`~rodbvp.equations.layout.StateLayout` and exposes the compiled kernels in
the array shapes of ``scipy.integrate.solve_bvp``: states (n, m) over m mesh points,
right-hand side (n, m), ``df_dy`` (n, n, m), ``df_dp`` (n, k, m).

The system's parameters are nu and L, and the energy's continuable parameters
(:class:`~rodbvp.energy.models.LinearParameter`: chi2, chi3, ... of the Kirchhoff models),
whose values every method takes as ``energy`` (a mapping by name, or the values in the order of
:attr:`RodEquations.energy_parameter_names`; default the model's own) and whose Jacobian
columns :meth:`RodEquations.jacobian` returns after those of nu and L, exactly (forward mode).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from rodbvp.energy.models import EnergyModel
from rodbvp.equations import kernels
from rodbvp.equations.layout import PARAMETER_NAMES, LayoutError, StateLayout


#: Energy-parameter values: a mapping by name, or the values in the order of
#: :attr:`RodEquations.energy_parameter_names`; None for the model's own.
EnergyValues = Mapping[str, float] | Sequence[float] | np.ndarray | None


class KernelArgs(NamedTuple):
    """What every compiled kernel takes after the states: the layout's row codes and the
    energy's polynomial data (:meth:`rodbvp.energy.models.EnergyModel.kernel_data`) at given
    energy-parameter values.

    ``exponents`` is None for a quadratic energy (:attr:`EnergyModel.is_quadratic`): the kernels
    are then compiled for that type, and Numba prunes their ``exps is None`` branches, so the
    general-polynomial path is not in the loop over the mesh at all.  Its mere presence there
    (never taken) made the quadratic right-hand side 9x slower per point (183 against 20 ns).
    """

    codes: np.ndarray
    exponents: np.ndarray | None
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
    #: the arguments of the compiled kernels at the model's own energy values (set on construction)
    kernel_args: KernelArgs = field(init=False, repr=False, compare=False)
    #: the term sets dF/dp of every energy parameter: (coefficients (k, n), quadratic data (k, 14))
    _linear: tuple = field(init=False, repr=False, compare=False)
    #: the same with no rows (no energy-parameter columns)
    _no_columns: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.layout.planar:
            self._check_planar()
        if self.layout.twist_free and not self.energy.rotationally_symmetric:
            raise LayoutError(
                f"energy {self.energy.name!r} is not invariant under rotations of the cross "
                "section, so its equations are not equivariant and the twist-free frame does "
                "not decouple the twist: use twist_free=False (the material frame)"
            )
        object.__setattr__(self, "kernel_args", self._kernel_args(self.energy.kernel_data()))
        object.__setattr__(self, "_linear", self.energy.linear_data())
        object.__setattr__(self, "_no_columns", (self._linear[0][:0].copy(), self._linear[1][:0].copy()))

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
        """Columns of :meth:`jacobian`'s parameter block (by default): nu, L, then the energy
        parameters."""
        return PARAMETER_NAMES + self.energy_parameter_names

    @property
    def energy_parameter_names(self) -> tuple[str, ...]:
        """The energy's continuable parameters (:attr:`EnergyModel.linear_names`)."""
        return self.energy.linear_names

    def energy_values(self, energy: EnergyValues = None) -> np.ndarray:
        """The energy-parameter values as an array in the order of :attr:`energy_parameter_names`
        (missing names keep the model's own value)."""
        defaults = self.energy.linear_values
        if energy is None:
            return defaults
        names = self.energy_parameter_names
        if isinstance(energy, Mapping):
            unknown = set(energy) - set(names)
            if unknown:
                raise ValueError(f"energy {self.energy.name!r} has no continuable parameters {sorted(unknown)}; "
                                 f"it has {names}")
            return np.array([float(energy.get(n, d)) for n, d in zip(names, defaults)])
        values = np.asarray(energy, dtype=np.float64)
        if values.shape != defaults.shape:
            raise ValueError(f"energy {self.energy.name!r} takes {len(names)} parameter values {names}, "
                             f"got shape {values.shape}")
        return values

    def kernel_arguments(self, energy: EnergyValues = None) -> KernelArgs:
        """The compiled kernels' arguments at the energy values ``energy``."""
        if energy is None or (isinstance(energy, Mapping) and not energy):  # the model's own values
            return self.kernel_args
        values = self.energy_values(energy)
        if np.array_equal(values, self.energy.linear_values):
            return self.kernel_args
        return self._kernel_args(self.energy.kernel_data(values))

    def _kernel_args(self, data: tuple) -> KernelArgs:
        exponents, coefficients, curvature_coef, quadratic = data
        return KernelArgs(self.layout.codes, None if self.energy.is_quadratic else exponents, coefficients,
                          curvature_coef, quadratic)

    def linear_columns(self, names: Sequence[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Term sets (coefficients (k, n), quadratic data (k, 14)) of the energy parameters
        ``names`` (default all): the kernels' extra Jacobian columns, in that order."""
        all_names = self.energy_parameter_names
        if names is None:
            return self._linear
        if len(names) == 0:
            return self._no_columns
        rows = []
        for name in names:
            if name not in all_names:
                raise ValueError(f"energy {self.energy.name!r} has no continuable parameter {name!r}; "
                                 f"it has {all_names}")
            rows.append(all_names.index(name))
        return np.ascontiguousarray(self._linear[0][rows]), np.ascontiguousarray(self._linear[1][rows])

    def states(self, y: np.ndarray, ndim: int = 2) -> np.ndarray:
        """y as a contiguous float (n, m) array, or with ``ndim`` 1 one state (n,), checked
        against the layout (the compiled kernels index rows by the layout and must never see
        another shape)."""
        y = np.ascontiguousarray(y, dtype=np.float64)
        if y.ndim != ndim or y.shape[0] != self.layout.n:
            raise ValueError(
                f"states of shape {y.shape} do not fit the layout {self.layout.names} "
                f"({self.layout.n} rows): were they made for another layout (e.g. before "
                "twist_free became a default)?"
            )
        return y

    def rhs_arguments(self, nu: float, length: float = 1.0, energy: EnergyValues = None,
                      columns: Sequence[str] | None = ()) -> tuple:
        """The arguments of :func:`~rodbvp.equations.kernels.evaluate_system` between the states
        and ``want_jac``, at nu, L and the energy values ``energy``, with the energy-parameter
        Jacobian columns of ``columns`` (None: all, :attr:`energy_parameter_names`): what the
        collocation's compiled equations pass to it at every stage."""
        pcoefs, pquad = self.linear_columns(columns)
        return (float(nu), float(length), self.layout.frame_rate, self.layout.helical_rate,
                *self.kernel_arguments(energy), pcoefs, pquad)

    def rhs(self, y: np.ndarray, nu: float, length: float = 1.0, energy: EnergyValues = None) -> np.ndarray:
        """dy/dt at states y of shape (n, m), at the energy values ``energy``."""
        return kernels.evaluate_system(self.states(y), *self.rhs_arguments(nu, length, energy), None)[0]

    def rhs_and_jacobian(self, y: np.ndarray, nu: float, length: float = 1.0, energy: EnergyValues = None,
                         columns: Sequence[str] | None = None):
        """(dy/dt, df/dy (n, n, m), df/d(nu, L, p...) (n, 2 + k, m)) in one compiled pass; the
        energy-parameter columns are those of ``columns`` (default all,
        :attr:`energy_parameter_names`), exact (forward mode, no differences)."""
        return kernels.evaluate_system(self.states(y), *self.rhs_arguments(nu, length, energy, columns), True)

    def jacobian(self, y: np.ndarray, nu: float, length: float = 1.0, energy: EnergyValues = None,
                 columns: Sequence[str] | None = None):
        """(df/dy (n, n, m), df/d(nu, L, p...) (n, 2 + k, m)); see :meth:`rhs_and_jacobian`."""
        _, jac_y, jac_p = self.rhs_and_jacobian(y, nu, length, energy, columns)
        return jac_y, jac_p

    # -- observables -------------------------------------------------------------
    def observables(self, y: np.ndarray, nu: float, energy: EnergyValues = None) -> dict[str, np.ndarray]:
        """Material force, F^2, F.S, torques, energy density and kappa.S at every point."""
        y = np.asarray(y, dtype=np.float64)
        table = kernels.observables(self.states(y.reshape(y.shape[0], -1)), float(nu),
                                    *self.kernel_arguments(energy))
        out = dict(zip(kernels.OBSERVABLES, table))
        out["hamiltonian"] = -out["energy_density"]
        return out

    def force_material(self, y: np.ndarray, nu: float, energy: EnergyValues = None) -> np.ndarray:
        """(F_1, F_2, F_3) of ``eq:vecF``, shape (3, m) (in a twist-free layout F_1, F_2 are
        the twist-free frame's components; :meth:`StateLayout.material_states` converts)."""
        obs = self.observables(y, nu, energy)
        return np.array([obs["F1"], obs["F2"], obs["F3"]])

    def force_magnitude(self, y: np.ndarray, nu: float, energy: EnergyValues = None) -> np.ndarray:
        """|F| (a first integral, ``eq:H1pH2p``)."""
        return np.sqrt(self.observables(y, nu, energy)["F_squared"])

    def axial_torque(self, y: np.ndarray, nu: float, energy: EnergyValues = None) -> np.ndarray:
        """J = S . F / |F| (a first integral: F J = M . F = S . F)."""
        obs = self.observables(y, nu, energy)
        return obs["F_dot_S"] / np.sqrt(obs["F_squared"])

    def intrinsic_torque(self, y: np.ndarray, nu: float, energy: EnergyValues = None) -> np.ndarray:
        """(S_1, S_2, S_3), shape (3, m) (twist-free components in a twist-free layout)."""
        obs = self.observables(y, nu, energy)
        return np.array([obs["S1"], obs["S2"], obs["S3"]])

    def cylindrical_radius(self, y: np.ndarray, nu: float, energy: EnergyValues = None) -> np.ndarray:
        """rho = sqrt(S^2 - J^2) / |F| about the force axis (``eq:rhocyl``)."""
        obs = self.observables(y, nu, energy)
        S2 = obs["S1"] ** 2 + obs["S2"] ** 2 + obs["S3"] ** 2
        J2 = obs["F_dot_S"] ** 2 / obs["F_squared"]
        return np.sqrt(np.maximum(S2 - J2, 0.0) / obs["F_squared"])

    def residuals(self, y: np.ndarray, dyds: np.ndarray, nu: float,
                  energy: EnergyValues = None) -> dict[str, np.ndarray]:
        """E_1, E_2, the torque constraint and the S_I' consistency for y(s), y'(s)."""
        table = kernels.equilibrium_residuals(self.states(y), self.states(dyds), float(nu), self.layout.frame_rate,
                                              *self.kernel_arguments(energy))
        return dict(zip(("E1", "E2", "torque_constraint", "dS1", "dS2"), table))
