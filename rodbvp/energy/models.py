"""Energy densities F(kappa_1, kappa_2, kappa_3) of inextensible rods.

All densities are scaled by the bending stiffness k (k1 for anisotropic rods), as in
the paper.  A model is data: the coefficients of a polynomial in the material
curvatures plus, optionally, a multiple of the Frenet curvature kappa.  That data is
what the compiled kernels (:mod:`rodbvp.energy.kernels`) evaluate, so any density of
this form -- the quadratic Kirchhoff energies ``eq:BendEnDens`` and ``eq:ABendEnDens``,
the bend-twist coupling ``Fchiral``/``eq:sifichiral``, the cubic and quartic terms of
``def:anisocubquaren`` -- plugs into the solver unchanged.  Models add with ``+``.

For these energies (no kappa' dependence) the intrinsic torques are S_i = dF/dkappa_i
and the Hamiltonian of ``def:piHam`` is H = -F.

**Continuable energy parameters.**  A model may declare named parameters p_k that enter the
density linearly, F = F_fixed(kappa) + sum_k p_k T_k(kappa), each T_k a term set of the same
polynomial form (:class:`LinearParameter`): the stiffness ratios chi2 = k2/k1 and chi3 of the
Kirchhoff energies (``eq:ABendEnDens``: 1/2 chi2 (kappa_2 - c2)^2 is chi2 times a fixed term set)
and the couplings chi13, chi23 (``Fchiral``).  A boundary-value problem that lists such a name
among its parameters controls the energy through it: the compiled kernels get the coefficients
at the problem's value and dF/dp_k = T_k, so that the Jacobian column of p_k is exact
(:mod:`rodbvp.equations.kernels`) and the parameter can be continued like nu or a load.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from rodbvp.energy.kernels import MAX_EXPONENT, evaluate_energy

#: A torque Jacobian dS/dkappa whose condition number exceeds 1 / SINGULAR_TOLERANCE
#: at the model's reference curvatures cannot be inverted reliably for kappa'.
SINGULAR_TOLERANCE = 1e-10

#: Number of random curvature triples used to detect symmetry under rotations of the
#: cross section (kappa_1, kappa_2) -> R(angle) (kappa_1, kappa_2).
_SYMMETRY_SAMPLES = 4
#: Relative tolerance of that symmetry test (round-off of a few polynomial terms).
_SYMMETRY_RTOL = 1e-12


class EnergyModelError(ValueError):
    """An energy model was given parameters it cannot be built with."""


Exponent = tuple[int, int, int]

#: Slots of the quadratic fast-path data (:meth:`EnergyModel.quadratic_data`): the flag, G0 row
#: by row, b, c.
QUADRATIC_SLOTS = 14


@dataclass(frozen=True)
class LinearParameter:
    """A named energy parameter p that enters the density linearly: dF/dp = ``terms``.

    Attributes
    ----------
    value : float
        The value the model is built at (its ``terms`` include ``value`` x ``terms`` of this).
    terms : mapping of exponent -> coefficient
        T(kappa) = dF/dp as polynomial data, e.g. {(0, 2, 0): 1/2} for chi2 of
        ``eq:ABendEnDens`` with c2 = 0.
    lower : float
        The parameter must stay above this for the model to be an energy (e.g. 0 for a
        stiffness ratio: dS/dkappa must stay invertible); a problem's domain.
    """

    value: float
    terms: Mapping[Exponent, float]
    lower: float = -np.inf

    def __post_init__(self) -> None:
        if not np.isfinite(self.value):
            raise EnergyModelError(f"a linear energy parameter needs a finite value, got {self.value}")
        for exponent, coef in self.terms.items():
            if len(exponent) != 3 or any(int(e) != e or e < 0 for e in exponent) or not np.isfinite(coef):
                raise EnergyModelError(f"a linear energy parameter's term {exponent}: {coef} is not polynomial data")


@dataclass(frozen=True)
class EnergyModel:
    """F = sum coef * k1^a k2^b k3^c + curvature_coef * |(k1, k2)|, scaled by k.

    ``reference_curvatures`` is a state where the model is regular (its spontaneous
    curvatures); it is where invertibility of dS/dkappa is checked on construction.
    """

    terms: Mapping[Exponent, float]
    curvature_coef: float = 0.0
    name: str = "energy"
    parameters: Mapping[str, float] = field(default_factory=dict)
    reference_curvatures: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: False for term sets (couplings, anharmonic terms) that are added to a Kirchhoff
    #: model and are no energy on their own; only complete models are checked.
    complete: bool = True
    #: Continuable parameters entering F linearly (module docstring), by name; ``terms``
    #: already holds each one's ``value`` x its term set.
    linear: Mapping[str, LinearParameter] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for exponent, coef in self.terms.items():
            if len(exponent) != 3 or any(int(e) != e or e < 0 for e in exponent):
                raise EnergyModelError(
                    f"{self.name}: term exponents must be three non-negative integers, got {exponent}"
                )
            if max(exponent) > MAX_EXPONENT:
                raise EnergyModelError(
                    f"{self.name}: exponent {max(exponent)} in term {exponent} exceeds "
                    f"the supported maximum {MAX_EXPONENT}"
                )
            if not np.isfinite(coef):
                raise EnergyModelError(f"{self.name}: coefficient of {exponent} is {coef}")
        if self.complete:
            self._check_invertible()

    def _check_invertible(self) -> None:
        reference = np.asarray(self.reference_curvatures, dtype=float)
        hessian = self.torque_jacobian(reference)
        condition = np.linalg.cond(hessian)
        if not np.isfinite(condition) or condition * SINGULAR_TOLERANCE > 1.0:
            raise EnergyModelError(
                f"{self.name}: the torque Jacobian dS/dkappa is singular at the reference "
                f"curvatures {tuple(reference)} (condition number {condition:.3g}); the "
                "equilibrium equations need it invertible. Check the stiffness ratios and "
                f"couplings {dict(self.parameters)}."
            )

    # -- data handed to the compiled kernels -------------------------------------
    # cached where the kernels ask at every evaluation: the model is frozen
    @cached_property
    def _exponent_list(self) -> tuple[Exponent, ...]:
        """Every exponent of the density and of the linear parameters' term sets, in order."""
        exponents = [tuple(int(e) for e in x) for x in self.terms]
        for parameter in self.linear.values():
            exponents += [tuple(int(e) for e in x) for x in parameter.terms if tuple(x) not in exponents]
        return tuple(exponents)

    @property
    def exponents(self) -> np.ndarray:
        """(n, 3) int64 exponents of the polynomial part (with those of the linear parameters)."""
        exponents = self._exponent_list
        if not exponents:
            return np.zeros((0, 3), dtype=np.int64)
        return np.array(exponents, dtype=np.int64).reshape(-1, 3)

    def _coefficients_of(self, terms: Mapping[Exponent, float]) -> np.ndarray:
        lookup = {tuple(int(e) for e in k): v for k, v in terms.items()}
        return np.array([lookup.get(x, 0.0) for x in self._exponent_list], dtype=np.float64)

    @property
    def coefficients(self) -> np.ndarray:
        """(n,) float64 coefficients, in the order of :attr:`exponents`."""
        return self._coefficients_of(self.terms)

    @property
    def is_quadratic(self) -> bool:
        """A polynomial of degree <= 2 without the Frenet-curvature term (for every value of the
        linear parameters)."""
        return self.curvature_coef == 0.0 and all(
            sum(e) <= 2 for e in self._exponent_list)

    def quadratic_data(self) -> np.ndarray:
        """(flag, G0 row by row, b, c) with F = kappa.G0 kappa/2 + b.kappa + c; the flag is 0
        (and the rest unused) unless the model is quadratic."""
        if not self.is_quadratic:
            return np.zeros(QUADRATIC_SLOTS)
        quad = _quadratic_terms(self.terms)
        quad[0] = 1.0
        return quad

    @property
    def linear_names(self) -> tuple[str, ...]:
        """Names of the continuable parameters, in order (the kernels' extra columns)."""
        return tuple(self.linear)

    @property
    def linear_values(self) -> np.ndarray:
        """The values the model is built at, in the order of :attr:`linear_names`."""
        return self._linear_values.copy()

    @cached_property
    def _linear_values(self) -> np.ndarray:
        return np.array([p.value for p in self.linear.values()], dtype=np.float64)

    def linear_data(self, names: tuple[str, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(coefficients (k, n), quadratic data (k, 14)) of dF/dp for the linear parameters
        ``names`` (default all), aligned with :attr:`exponents`; the quadratic flag slot holds 1
        where the term set is quadratic (the kernels' fast path), the rest is linear in the
        coefficients."""
        names = self.linear_names if names is None else tuple(names)
        unknown = [n for n in names if n not in self.linear]
        if unknown:
            raise EnergyModelError(f"{self.name}: no linear energy parameters {unknown}; it has {self.linear_names}")
        coefs = np.zeros((len(names), len(self._exponent_list)))
        quads = np.zeros((len(names), QUADRATIC_SLOTS))
        for k, name in enumerate(names):
            terms = self.linear[name].terms
            coefs[k] = self._coefficients_of(terms)
            if all(sum(e) <= 2 for e in terms):
                quads[k] = _quadratic_terms(terms)
                quads[k, 0] = 1.0
        return coefs, quads

    def kernel_data(self, values: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """The arrays the compiled kernels take: (exponents, coefficients, curvature_coef,
        quadratic fast-path data), at the linear parameters' ``values`` (in the order of
        :attr:`linear_names`; default: the model's own, whose arrays are the model's: read them,
        do not write them)."""
        exponents, coefs, quad, pcoefs, pquads = self._kernel_base
        if values is not None and self.linear:
            delta = np.asarray(values, dtype=np.float64) - self._linear_values
            if delta.shape != (len(self.linear),):
                raise EnergyModelError(f"{self.name}: {len(self.linear)} linear parameter values needed "
                                       f"({self.linear_names}), got {np.shape(values)}")
            if np.any(delta != 0.0):
                coefs = coefs + delta @ pcoefs
                if quad[0] != 0.0:
                    quad = quad + delta @ pquads
        return exponents, coefs, float(self.curvature_coef), quad

    @cached_property
    def _kernel_base(self) -> tuple[np.ndarray, ...]:
        """:meth:`kernel_data`'s arrays at the model's own values, and the linear parameters'
        term sets it adds at other values (their quadratic flags cleared), made once: every
        evaluation of the equations asks for them, and away from the model's own values they
        took 77 us a call to make (the anisotropic Kirchhoff model), 8.6 us from these.  Read,
        never written: kernel_data hands them out as they are at the model's own values."""
        pcoefs, pquads = self.linear_data()
        pquads[:, 0] = 0.0
        return self.exponents, self.coefficients, self.quadratic_data(), pcoefs, pquads

    def with_values(self, **values: float) -> EnergyModel:
        """The same model with some linear parameters at other values (checked again)."""
        unknown = set(values) - set(self.linear)
        if unknown:
            raise EnergyModelError(f"{self.name}: no linear energy parameters {sorted(unknown)}; "
                                   f"it has {self.linear_names}")
        terms = dict(self.terms)
        linear = dict(self.linear)
        parameters = dict(self.parameters)
        for name, value in values.items():
            old = linear[name]
            for exponent, coef in old.terms.items():
                terms[exponent] = terms.get(exponent, 0.0) + (float(value) - old.value) * coef
            linear[name] = replace(old, value=float(value))
            for key in parameters:
                if key == name or key.endswith(f".{name}"):
                    parameters[key] = float(value)
        return replace(self, terms=terms, linear=linear, parameters=parameters)

    # -- evaluation (NumPy-facing; the solver uses the compiled kernels) ---------
    def _evaluate(self, kappa: np.ndarray):
        """(F, S, G, dG) at kappa: in closed form for a quadratic model (no compiled kernel, so
        that building and checking one costs no compilation), else by the compiled polynomial."""
        kappa = np.asarray(kappa, dtype=float)
        flat = kappa.reshape(3, -1)
        m = flat.shape[1]
        if self.is_quadratic:
            quad = self.quadratic_data()
            G0, b = quad[1:10].reshape(3, 3), quad[10:13]
            S = G0 @ flat + b[:, None]
            F = 0.5 * np.einsum("im,im->m", flat, S - b[:, None]) + b @ flat + quad[13]
            G = np.repeat(G0[:, :, None], m, axis=2)
            dG = np.zeros((3, 3, 3, m))
        else:
            exps, coefs, ccoef, _ = self.kernel_data()
            F = np.empty(m)
            S = np.empty((3, m))
            G = np.empty((3, 3, m))
            dG = np.empty((3, 3, 3, m))
            s, g, dg = np.empty(3), np.empty((3, 3)), np.empty((3, 3, 3))
            for col in range(m):
                F[col] = evaluate_energy(flat[0, col], flat[1, col], flat[2, col], exps, coefs, ccoef, s, g, dg)
                S[:, col], G[:, :, col], dG[:, :, :, col] = s, g, dg
        shape = kappa.shape[1:]
        return (
            F.reshape(shape),
            S.reshape((3,) + shape),
            G.reshape((3, 3) + shape),
            dG.reshape((3, 3, 3) + shape),
        )

    def density(self, kappa: np.ndarray) -> np.ndarray:
        """Energy density F at kappa of shape (3,) or (3, m)."""
        return self._evaluate(kappa)[0]

    def intrinsic_torque(self, kappa: np.ndarray) -> np.ndarray:
        """S_i = dF/dkappa_i (``def:Si``), shape like kappa."""
        return self._evaluate(kappa)[1]

    def torque_jacobian(self, kappa: np.ndarray) -> np.ndarray:
        """G_ij = dS_i/dkappa_j, shape (3, 3) + kappa.shape[1:]."""
        return self._evaluate(kappa)[2]

    def hamiltonian(self, kappa: np.ndarray) -> np.ndarray:
        """H = kappa_i' p_i - F = -F for energies without kappa' dependence (``def:piHam``)."""
        return -self.density(kappa)

    @property
    def rotationally_symmetric(self) -> bool:
        """True when F is invariant under rotations of the cross section.

        Then a rotation of (e1, e2) about the tangent maps solutions to solutions: a
        gauge symmetry that boundary-value problems must fix explicitly.
        """
        rng = np.random.default_rng(0)
        kappa = rng.normal(size=(3, _SYMMETRY_SAMPLES))
        angle = rng.uniform(0.3, 2.5)
        rotated = kappa.copy()
        rotated[0] = np.cos(angle) * kappa[0] - np.sin(angle) * kappa[1]
        rotated[1] = np.sin(angle) * kappa[0] + np.cos(angle) * kappa[1]
        F, Fr = self.density(kappa), self.density(rotated)
        return bool(np.allclose(F, Fr, rtol=_SYMMETRY_RTOL, atol=_SYMMETRY_RTOL * np.abs(F).max()))

    def __add__(self, other: EnergyModel) -> EnergyModel:
        terms = dict(self.terms)
        for exponent, coef in other.terms.items():
            terms[exponent] = terms.get(exponent, 0.0) + coef
        parameters = {**{f"{self.name}.{k}": v for k, v in self.parameters.items()},
                      **{f"{other.name}.{k}": v for k, v in other.parameters.items()}}
        shared = set(self.linear) & set(other.linear)
        if shared:
            raise EnergyModelError(f"{self.name} + {other.name}: both declare the linear energy parameters "
                                   f"{sorted(shared)}; a sum can be continued in one of them only")
        return EnergyModel(
            terms=terms,
            curvature_coef=self.curvature_coef + other.curvature_coef,
            name=f"{self.name}+{other.name}",
            parameters=parameters,
            reference_curvatures=(self if self.complete else other).reference_curvatures,
            complete=self.complete or other.complete,
            linear={**self.linear, **other.linear},
        )


def _quadratic_terms(terms: Mapping[Exponent, float]) -> np.ndarray:
    """(0, G0 row by row, b, c) of a quadratic term set F = kappa.G0 kappa/2 + b.kappa + c (the
    flag slot left 0: the caller sets it)."""
    quad = np.zeros(QUADRATIC_SLOTS)
    G0 = quad[1:10].reshape(3, 3)
    for exponent, coef in terms.items():
        indices = [i for i in range(3) for _ in range(exponent[i])]
        if len(indices) == 2:
            i, j = indices
            G0[i, j] += coef if i != j else 2.0 * coef
            if i != j:
                G0[j, i] += coef
        elif len(indices) == 1:
            quad[10 + indices[0]] += coef
        else:
            quad[13] += coef
    return quad


def _square_terms(unit: Exponent, c: float) -> dict[Exponent, float]:
    """d/dchi of chi/2 (kappa_i - c)^2: 1/2 kappa_i^2 - c kappa_i + c^2/2 (``eq:ABendEnDens``)."""
    square = tuple(2 * u for u in unit)
    terms: dict[Exponent, float] = {square: 0.5}
    if c != 0.0:
        terms[unit] = -c
        terms[(0, 0, 0)] = 0.5 * c * c
    return terms


def _positive(name: str, value: float, model: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise EnergyModelError(f"{model}: stiffness ratio {name} must be positive and finite, got {value}")
    return value


def _finite(name: str, value: float, model: str) -> float:
    value = float(value)
    if not np.isfinite(value):
        raise EnergyModelError(f"{model}: parameter {name} must be finite, got {value}")
    return value


def _quadratic(stiffness: tuple[float, float, float], spontaneous: tuple[float, float, float]) -> dict:
    """Terms of sum_i chi_i/2 (kappa_i - c_i)^2, constants included (they enter H = -F)."""
    terms: dict[Exponent, float] = {}
    units = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
    constant = 0.0
    for chi, c, unit in zip(stiffness, spontaneous, units):
        square = tuple(2 * u for u in unit)
        terms[square] = terms.get(square, 0.0) + 0.5 * chi
        if c != 0.0:
            terms[unit] = terms.get(unit, 0.0) - chi * c
            constant += 0.5 * chi * c * c
    if constant != 0.0:
        terms[(0, 0, 0)] = constant
    return terms


def isotropic_kirchhoff(chi3: float = 2.0 / 3.0, c0: float = 0.0, c3: float = 0.0) -> EnergyModel:
    """F = 1/2 (kappa - c0)^2 + chi3/2 (kappa_3 - c3)^2 (``eq:BendEnDens``), chi3 = k3/k.

    The paper's figures use chi3 = 2/3 (the default).  With c0 != 0 the torque Jacobian
    is singular wherever kappa = c0 (rotating the curvature vector at fixed |kappa| costs
    nothing) and undefined at kappa = 0: the kappa' = G^{-1} S' form of the equations
    needs kappa away from both, so the model is checked at kappa = 2 c0.
    """
    name = "isotropic"
    chi3 = _positive("chi3", chi3, name)
    c0 = _finite("c0", c0, name)
    c3 = _finite("c3", c3, name)
    terms = _quadratic((1.0, 1.0, chi3), (0.0, 0.0, c3))
    if c0 != 0.0:
        terms[(0, 0, 0)] = terms.get((0, 0, 0), 0.0) + 0.5 * c0 * c0
    return EnergyModel(
        terms=terms,
        curvature_coef=-c0,
        name=name,
        parameters={"chi3": chi3, "c0": c0, "c3": c3},
        reference_curvatures=(2.0 * c0, 0.0, c3),
        linear={"chi3": LinearParameter(chi3, _square_terms((0, 0, 1), c3), lower=0.0)},
    )


def bend_twist_coupling(chi13: float = 0.0, chi23: float = 0.0) -> EnergyModel:
    """F_BT = chi13 kappa_1 kappa_3 + chi23 kappa_2 kappa_3 (``Fchiral``); not convex alone."""
    name = "bend_twist"
    chi13 = _finite("chi13", chi13, name)
    chi23 = _finite("chi23", chi23, name)
    return _unchecked(
        {(1, 0, 1): chi13, (0, 1, 1): chi23}, name, {"chi13": chi13, "chi23": chi23}
    )


def anisotropic_kirchhoff(
    chi2: float = 1.0,
    chi3: float = 2.0 / 3.0,
    c1: float = 0.0,
    c2: float = 0.0,
    c3: float = 0.0,
    chi13: float = 0.0,
    chi23: float = 0.0,
) -> EnergyModel:
    """F = 1/2(k1-c1)^2 + chi2/2 (k2-c2)^2 + chi3/2 (k3-c3)^2 (``eq:ABendEnDens``)
    + chi13 k1 k3 + chi23 k2 k3 (``Fchiral``), scaled by k1.

    The torque Jacobian [[1, 0, chi13], [0, chi2, chi23], [chi13, chi23, chi3]] must be
    positive definite (a stable elastic response); otherwise the model is refused.

    chi2, chi3, chi13 and chi23 enter F linearly and are declared continuable
    (:class:`LinearParameter`): a problem with a parameter ``"chi2"`` controls k2/k1 through it,
    with an exact Jacobian column (the anisotropic helix, ``Sec:Anisorods``).  Only the model's
    own values are checked for positive definiteness; a problem bounds chi2 and chi3 below by 0.
    """
    name = "anisotropic"
    chi2 = _positive("chi2", chi2, name)
    chi3 = _positive("chi3", chi3, name)
    spontaneous = tuple(_finite(n, v, name) for n, v in (("c1", c1), ("c2", c2), ("c3", c3)))
    chi13 = _finite("chi13", chi13, name)
    chi23 = _finite("chi23", chi23, name)
    stiffness = np.array([[1.0, 0.0, chi13], [0.0, chi2, chi23], [chi13, chi23, chi3]])
    if np.linalg.eigvalsh(stiffness).min() <= SINGULAR_TOLERANCE * chi2 * chi3:
        raise EnergyModelError(
            f"{name}: the bend-twist couplings chi13={chi13}, chi23={chi23} make the stiffness "
            f"matrix [[1, 0, chi13], [0, chi2, chi23], [chi13, chi23, chi3]] with chi2={chi2}, "
            f"chi3={chi3} not positive definite; reduce the couplings below "
            "chi13^2 chi2 + chi23^2 < chi2 chi3."
        )
    terms = _quadratic((1.0, chi2, chi3), spontaneous)
    terms[(1, 0, 1)] = chi13
    terms[(0, 1, 1)] = chi23
    linear = {
        "chi2": LinearParameter(chi2, _square_terms((0, 1, 0), spontaneous[1]), lower=0.0),
        "chi3": LinearParameter(chi3, _square_terms((0, 0, 1), spontaneous[2]), lower=0.0),
        "chi13": LinearParameter(chi13, {(1, 0, 1): 1.0}),
        "chi23": LinearParameter(chi23, {(0, 1, 1): 1.0}),
    }
    return EnergyModel(
        terms={k: v for k, v in terms.items() if v != 0.0},
        name=name,
        parameters={"chi2": chi2, "chi3": chi3, "c1": spontaneous[0], "c2": spontaneous[1],
                    "c3": spontaneous[2], "chi13": chi13, "chi23": chi23},
        reference_curvatures=spontaneous,
        linear=linear,
    )


def _unchecked(terms: dict, name: str, parameters: dict) -> EnergyModel:
    """A term set that is meant to be added to a Kirchhoff model (the sum is checked)."""
    return EnergyModel(
        terms={k: v for k, v in terms.items() if v != 0.0},
        name=name,
        parameters=parameters,
        complete=False,
    )


def anisotropic_cubic(kC1=0.0, kC2=0.0, kC13=0.0, kC23=0.0, kC3=0.0) -> EnergyModel:
    """F_AC = kC1 k1^3 + kC2 k2^3 + (kC13 k1^2 + kC23 k2^2) k3 + kC3 k3^3 (``def:anisocubquaren``)."""
    p = {"kC1": kC1, "kC2": kC2, "kC13": kC13, "kC23": kC23, "kC3": kC3}
    p = {k: _finite(k, v, "cubic") for k, v in p.items()}
    terms = {(3, 0, 0): p["kC1"], (0, 3, 0): p["kC2"], (2, 0, 1): p["kC13"],
             (0, 2, 1): p["kC23"], (0, 0, 3): p["kC3"]}
    return _unchecked(terms, "cubic", p)


def anisotropic_quartic(kQ1=0.0, kQ2=0.0, kQ13=0.0, kQ23=0.0, kQ33=0.0) -> EnergyModel:
    """F_AQ = kQ1 k1^4 + kQ2 k2^4 + (kQ13 k1^2 + kQ23 k2^2) k3^2 + kQ33 k3^4 (``def:anisocubquaren``)."""
    p = {"kQ1": kQ1, "kQ2": kQ2, "kQ13": kQ13, "kQ23": kQ23, "kQ33": kQ33}
    p = {k: _finite(k, v, "quartic") for k, v in p.items()}
    terms = {(4, 0, 0): p["kQ1"], (0, 4, 0): p["kQ2"], (2, 0, 2): p["kQ13"],
             (0, 2, 2): p["kQ23"], (0, 0, 4): p["kQ33"]}
    return _unchecked(terms, "quartic", p)


def isotropic_cubic(kC: float = 0.0, kC3: float = 0.0) -> EnergyModel:
    """F_IC = kC kappa^2 kappa_3 + kC3 kappa_3^3 (isotropic: kappa^2 = k1^2 + k2^2)."""
    p = {"kC": _finite("kC", kC, "isotropic_cubic"), "kC3": _finite("kC3", kC3, "isotropic_cubic")}
    terms = {(2, 0, 1): p["kC"], (0, 2, 1): p["kC"], (0, 0, 3): p["kC3"]}
    return _unchecked(terms, "isotropic_cubic", p)


def isotropic_quartic(kQ: float = 0.0, kQ3: float = 0.0, kQ33: float = 0.0) -> EnergyModel:
    """F_IQ = kQ kappa^4 + kQ3 kappa^2 kappa_3^2 + kQ33 kappa_3^4."""
    p = {k: _finite(k, v, "isotropic_quartic") for k, v in (("kQ", kQ), ("kQ3", kQ3), ("kQ33", kQ33))}
    terms = {(4, 0, 0): p["kQ"], (2, 2, 0): 2.0 * p["kQ"], (0, 4, 0): p["kQ"],
             (2, 0, 2): p["kQ3"], (0, 2, 2): p["kQ3"], (0, 0, 4): p["kQ33"]}
    return _unchecked(terms, "isotropic_quartic", p)


#: Model constructors by the names configs use.
MODELS = {
    "isotropic": isotropic_kirchhoff,
    "anisotropic": anisotropic_kirchhoff,
}


def model_from_config(config: Mapping[str, object]) -> EnergyModel:
    """Build an energy model from a config table, e.g. ``{model = "isotropic", chi3 = 0.667}``.

    Optional sub-tables ``cubic`` and ``quartic`` add the anharmonic terms.
    """
    config = dict(config)
    kind = config.pop("model", "isotropic")
    if kind not in MODELS:
        raise EnergyModelError(f"unknown energy model {kind!r}; choose one of {sorted(MODELS)}")
    extras = {key: config.pop(key) for key in ("cubic", "quartic") if key in config}
    try:
        model = MODELS[kind](**config)
    except TypeError as error:
        raise EnergyModelError(f"energy model {kind!r}: {error}") from None
    builders = {
        "cubic": isotropic_cubic if kind == "isotropic" else anisotropic_cubic,
        "quartic": isotropic_quartic if kind == "isotropic" else anisotropic_quartic,
    }
    for key, table in extras.items():
        model = model + builders[key](**dict(table))
    return model
