"""The paper's linearised predictions: critical twists of the three families.

Isotropic rods (``subsec:persoliso``), c0 = 0.  A helix of radius rho0 and tilt alpha
(``ktISOhlx``: kappa0 = sin^2(alpha)/rho0, tau0 = sin(2 alpha)/(2 rho0)) perturbed at first
order has the curvature perturbation kappa_(1) = kappa_M sin Q(s - s0) + kappa_c with
(``ckappa0``)

    Q^2 = kappa0^2 + (2 tau0 - s3)^2.

Each family fixes the wavenumber through its end conditions (lengths L, default
L = 2 pi rho0, the paper's choice):

* family I   (``bc:rho``, radial coordinate fixed):         Q L = 2 pi n   (rho0 Q = n);
* family II  (``bc:phiz``, azimuth and height fixed):       Q L = pi n     (rho0 Q = n/2);
* family III (both, fixed boundaries):                      tan(Q L/2) = Q L/2.

Solving ``ckappa0`` for the twist gives two critical twists per family and mode,

    s3 = 2 tau0 +- sqrt(Q^2 - kappa0^2),   i.e.  rho0 s3 = sin 2alpha +- sqrt((rho0 Q)^2 - sin^4 alpha)

for L = 2 pi rho0.  The paper prints only the '+' root; the '-' root is the other chirality
of the same instability (docs/ERRATA.md E5).  A root is real only where Q^2 >= kappa0^2; where
Q^2 = kappa0^2 the two roots coincide (s3 = 2 tau0), and where s3 = tau0 (or alpha = 0, the
straight line) the helix carries no force (f0 = (s3 - tau0)/ell = 0), so the force axis about
which the families' cylindrical coordinates are taken is undefined.

Anisotropic rods (``Sec:Anisorods``), chi2 = 1 + eps, eps -> 0, c_i = 0: the first-order
shapes vary as cos 2q(s - s0) with q = kappa3 - tau0 (``anisok1k2thetaqzero``), so 2q plays the
role of Q and the families read q L = pi n (I), q L = pi n/2 (II), tan(q L) = q L (III); see
:func:`anisotropic_critical_twist` for the sign of q.

Which boundary-value problems realise the families (docs/FAMILIES.md, derived in
docs/derivations/families.py): about the force axis, with the gauges kappa1(-L/2), phi(-L/2),
z(-L/2) and s3 held, problem (a) (rho(+-L/2) = rho0, Delta phi and Delta z held) is singular
exactly on families I (delta rho and delta kappa odd in s) and III (even); problems (b)
(rho(+-L/2) = rho0, |F| and J held) and (c) (Delta phi, Delta z held, rho'(+-L/2) = 0) exactly on
family II -- on both roots.  At a double root the shooting determinant touches zero without a
sign change.

Every number here is computed from these formulas (the roots of tan x = x by root finding);
the closed-form loads of the helix come from :class:`rodbvp.exact.helix.Helix`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from itertools import product

import numpy as np
from scipy.optimize import brentq

from rodbvp.exact.helix import Helix

__all__ = [
    "FAMILIES", "ROOTS", "DEFAULT_CHI3", "ROUNDOFF_RTOL",
    "CriticalTwist", "AnisotropicCriticalTwist",
    "tan_roots", "wavenumber", "critical_twist", "critical_twists", "zeroth_order_loads",
    "anisotropic_critical_twist", "anisotropic_resonances",
]

#: The paper's three families of deformed isotropic helices (Sec. VII.B, items I-III).
FAMILIES = ("I", "II", "III")
#: The two solutions s3 = 2 tau0 +- sqrt(Q^2 - kappa0^2) of ``ckappa0`` (two chiralities).
ROOTS = ("+", "-")
#: chi3 = k3/k of the paper's figures (Figs. 4-11).
DEFAULT_CHI3 = 2.0 / 3.0
#: Relative tolerance for "equal up to round-off".  The differences tested with it
#: (Q^2 - kappa0^2, s3 - tau0) are of quantities that each carry a few ulps of error from
#: sin, a division and a square root (e.g. sin(pi/4)^2 = 0.4999999999999999); 64 ulps
#: covers that with a wide margin and is still ~1e-14, far below any physical separation.
#: Without the snap, sqrt of a round-off-sized negative or positive Q^2 - kappa0^2 would
#: turn a double root into "no root" or split it by ~1e-8.
ROUNDOFF_RTOL = 64.0 * np.finfo(float).eps

#: The n-th positive root of tan x = x lies in (n pi, n pi + pi/2): there sin x - x cos x
#: changes sign (-n pi (-1)^n at n pi, (-1)^n at n pi + pi/2) and is monotone
#: (its derivative is x sin x, of one sign on the interval).
_HALF_PI = 0.5 * np.pi
#: brentq's smallest admissible relative tolerance (4 eps): roots to full double precision.
_BRENTQ_RTOL = 4.0 * np.finfo(float).eps
#: Sampling of alpha in [0, pi/2] used to bracket sign changes of the anisotropic
#: detuning.  The detuning is a trigonometric polynomial of degree 4 in alpha (terms in
#: sin^4 alpha and sin^2 2alpha), so it has at most 8 zeros per period; 256 samples give
#: more than 30 per possible zero on the quarter period.  (Tangential zeros, where the
#: detuning touches 0 without changing sign, are not bracketed.)
_RESONANCE_SAMPLES = 256


# ---------------------------------------------------------------------------------------
# wavenumbers
# ---------------------------------------------------------------------------------------
def tan_roots(count: int) -> np.ndarray:
    """The first ``count`` positive roots of tan x = x (family III, ``tan QL/2 = QL/2``).

    Parameters
    ----------
    count : int
        Number of roots, >= 1.

    Returns
    -------
    numpy.ndarray
        x_1 < x_2 < ... (x_1 = 4.4934..., the root x = 0 is excluded), each found by
        Brent's method on sin x - x cos x in (n pi, n pi + pi/2) to full double precision.
    """
    if int(count) != count or count < 1:
        raise ValueError(f"count must be a positive integer, got {count!r}")
    return np.array([
        brentq(lambda x: np.sin(x) - x * np.cos(x), n * np.pi, n * np.pi + _HALF_PI,
               xtol=np.finfo(float).tiny, rtol=_BRENTQ_RTOL)
        for n in range(1, int(count) + 1)
    ])


def _check_family(family: str) -> str:
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {FAMILIES}, got {family!r}")
    return family


def _check_mode(mode: int) -> int:
    if isinstance(mode, bool) or int(mode) != mode or mode < 1:
        raise ValueError(f"mode must be a positive integer, got {mode!r}")
    return int(mode)


def wavenumber(family: str, mode: int, length: float) -> float:
    """Perturbation wavenumber Q of ``family`` and ``mode`` for a rod of length L.

    Parameters
    ----------
    family : {'I', 'II', 'III'}
        I: Q L = 2 pi n (``bc:rho``); II: Q L = pi n (``bc:phiz``); III: Q L/2 = x_n,
        the n-th positive root of tan x = x (both conditions).
    mode : int
        n >= 1.
    length : float
        L > 0.

    Returns
    -------
    float
        Q, an inverse length.
    """
    family, mode = _check_family(family), _check_mode(mode)
    if not np.isfinite(length) or length <= 0.0:
        raise ValueError(f"length must be positive, got {length!r}")
    if family == "I":
        return 2.0 * np.pi * mode / length
    if family == "II":
        return np.pi * mode / length
    return 2.0 * tan_roots(mode)[-1] / length


# ---------------------------------------------------------------------------------------
# isotropic critical twists
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CriticalTwist:
    """One predicted critical twist of an isotropic helix (one family, mode and root).

    Attributes
    ----------
    family, mode, root : str, int, str
        Family 'I', 'II' or 'III', mode n >= 1, root '+' (the paper's) or '-'.
    alpha, radius, chi3, length : float
        Tilt, rho0, k3/k and the rod length L.
    wavenumber : float
        Q of the family and mode for this L.
    s3 : float or None
        The critical s3 = chi3 kappa3 (c3 = 0); None when inadmissible.
    admissible : bool
        Q^2 >= kappa0^2 (up to round-off): the root is real.
    note : str
        Why a root is missing or degenerate ('' for a regular root).
    double_root : bool
        Q^2 = kappa0^2 to round-off: the two roots coincide at s3 = 2 tau0.
    force_free : bool
        f0 = 0 at this twist (s3 = tau0, or alpha = 0): the force axis is undefined.
    """

    family: str
    mode: int
    root: str
    alpha: float
    radius: float
    chi3: float
    length: float
    wavenumber: float
    s3: float | None
    admissible: bool
    note: str
    double_root: bool = False
    force_free: bool = False

    @property
    def kappa3(self) -> float | None:
        """Critical twist kappa3 = s3/chi3 (c3 = 0)."""
        return None if self.s3 is None else self.s3 / self.chi3

    @property
    def twist_moment_length(self) -> float | None:
        """s3 L = M L / B, Greenhill's scaling of the twisting moment."""
        return None if self.s3 is None else self.s3 * self.length

    def helix(self) -> Helix:
        """The helix at the critical twist (c3 = 0)."""
        if self.s3 is None:
            raise ValueError(f"no critical twist: {self.note}")
        return Helix(alpha=self.alpha, radius=self.radius, chi3=self.chi3, s3=self.s3)

    def loads(self) -> dict[str, float]:
        """Zeroth-order loads at the critical twist (see :func:`zeroth_order_loads`)."""
        if self.s3 is None:
            raise ValueError(f"no critical twist: {self.note}")
        return zeroth_order_loads(self.alpha, self.s3, self.radius, self.chi3, self.length)


def _roundoff_equal(a: float, b: float, scale: float) -> bool:
    """a = b up to ROUNDOFF_RTOL relative to ``scale`` (a magnitude of the same units)."""
    return bool(abs(a - b) <= ROUNDOFF_RTOL * scale)


def _force_free_note(helix: Helix, s3: float, scale: float) -> str:
    """Why f0 = (s3 - tau0)/ell vanishes at (helix, s3), or ''."""
    if np.sin(helix.alpha) == 0.0:
        return ("alpha = 0: the straight line carries no force (ell is infinite, f0 = 0) and "
                "the force axis is undefined; the limit is Greenhill's straight rod")
    if _roundoff_equal(s3, helix.torsion, scale):
        return ("s3 = tau0: the helix carries no force (f0 = 0), the force axis is "
                "undefined and so are the force-axis problems")
    return ""


def critical_twist(family: str, mode: int, root: str, alpha: float, radius: float = 1.0,
                   chi3: float = DEFAULT_CHI3, length: float | None = None) -> CriticalTwist:
    """Critical twist of an isotropic helix predicted by ``ckappa0`` for one family and root.

    Parameters
    ----------
    family : {'I', 'II', 'III'}
        Wavenumber condition, see :func:`wavenumber`.
    mode : int
        n >= 1.
    root : {'+', '-'}
        s3 = 2 tau0 + sqrt(Q^2 - kappa0^2) (the paper's, e.g. ``rho_(0) s_3(0) =
        sqrt(n^2 - (rho kappa)^2) + 2 rho tau`` for family I) or the '-' root, the other
        chirality (docs/ERRATA.md E5).
    alpha : float
        Tilt in [0, pi/2] (0: line, pi/2: circle).
    radius : float
        rho0 > 0.
    chi3 : float
        k3/k (enters only through kappa3 = s3/chi3 and the loads; the critical s3 does not
        depend on it).
    length : float, optional
        L; default 2 pi rho0.

    Returns
    -------
    CriticalTwist
        With s3 = None and ``admissible = False`` where Q^2 < kappa0^2
        ((rho0 Q)^2 < sin^4 alpha); ``double_root`` where Q^2 = kappa0^2 to round-off
        (the two chiralities meet, e.g. family II n = 1 at alpha = pi/4, family I n = 1 and
        II n = 2 at alpha = pi/2; there the determinant of the linearised problem has a double
        zero in s3, with no sign change); ``force_free`` where f0 = 0 at the critical twist
        (s3 = tau0 <=> rho0 Q = sin alpha, e.g. family II n = 1, '-' root, at alpha = pi/6).
    """
    if root not in ROOTS:
        raise ValueError(f"root must be one of {ROOTS}, got {root!r}")
    geometry = Helix(alpha=alpha, radius=radius, chi3=chi3)
    length = geometry.default_length if length is None else float(length)
    Q = wavenumber(family, mode, length)
    kappa0, tau0 = float(geometry.curvature), float(geometry.torsion)
    base = dict(family=family, mode=_check_mode(mode), root=root, alpha=float(alpha),
                radius=float(radius), chi3=float(chi3), length=length, wavenumber=Q)
    discriminant = Q ** 2 - kappa0 ** 2
    double = bool(_roundoff_equal(Q ** 2, kappa0 ** 2, max(Q ** 2, kappa0 ** 2)))
    if discriminant < 0.0 and not double:
        note = (f"(rho0 Q)^2 = {(radius * Q) ** 2:.6g} < sin^4(alpha) = {np.sin(alpha) ** 4:.6g}: "
                "no real root (Q^2 < kappa0^2)")
        return CriticalTwist(s3=None, admissible=False, note=note, **base)
    sign = 1.0 if root == "+" else -1.0
    s3 = 2.0 * tau0 + (0.0 if double else sign * float(np.sqrt(discriminant)))
    notes = []
    if double:
        notes.append("double root: the two chiralities meet (Q^2 = kappa0^2, s3 = 2 tau0)")
    force_note = _force_free_note(geometry, s3, max(Q, kappa0, abs(tau0), abs(s3)))
    if force_note:
        notes.append(force_note)
    return CriticalTwist(s3=s3, admissible=True, note="; ".join(notes), double_root=double,
                         force_free=bool(force_note), **base)


def critical_twists(families: Iterable[str] | str, modes: Iterable[int] | int,
                    alphas: Iterable[float] | float, radius: float = 1.0,
                    chi3: float = DEFAULT_CHI3, length: float | None = None) -> list[CriticalTwist]:
    """:func:`critical_twist` over families x modes x alphas x both roots ('+' then '-').

    Parameters
    ----------
    families, modes, alphas
        A single value or an iterable of values each.
    radius, chi3, length
        As in :func:`critical_twist`.

    Returns
    -------
    list of CriticalTwist
        In the order family, mode, alpha, root.
    """
    families = (families,) if isinstance(families, str) else tuple(families)
    modes = np.atleast_1d(np.asarray(modes)).tolist()
    alphas = np.atleast_1d(np.asarray(alphas, dtype=float)).tolist()
    return [critical_twist(f, n, r, a, radius, chi3, length)
            for f, n, a, r in product(families, modes, alphas, ROOTS)]


def zeroth_order_loads(alpha: float, s3: float, radius: float = 1.0, chi3: float = DEFAULT_CHI3,
                       length: float | None = None) -> dict[str, float]:
    """Loads of the helix at twist s3 (``eq:f0j0zeta0``, ``eq:istoten``), from :class:`Helix`.

    Parameters
    ----------
    alpha, s3, radius, chi3
        The helix (c3 = 0).
    length : float, optional
        Length for the energy; default 2 pi rho0.

    Returns
    -------
    dict
        ``f0`` (force, > 0 tension), ``j0`` (axial torque), ``zeta0``, ``nu0`` = zeta0 +
        s3^2/(2 chi3) (intrinsic tension; the paper's "s3/(2 chi3)" is a slip, ERRATA E1) and
        ``h0`` (energy of the length L, pi rho0 (kappa0^2 + s3^2/chi3) for L = 2 pi rho0).
    """
    helix = Helix(alpha=alpha, radius=radius, chi3=chi3, s3=s3)
    return {"f0": float(helix.force), "j0": float(helix.axial_torque), "zeta0": float(helix.zeta),
            "nu0": float(helix.tension), "h0": float(helix.energy(length))}


# ---------------------------------------------------------------------------------------
# anisotropic rods
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AnisotropicCriticalTwist:
    """A predicted deformed-helix twist of a slightly anisotropic rod (chi2 -> 1, c_i = 0).

    Attributes
    ----------
    family, mode, sign : str, int, str
        Family, n >= 1 and the sign of q ('+': overtwisted, the paper's; '-': undertwisted).
    alpha, radius, chi3, length : float
        The zeroth-order helix and the rod length.
    q : float
        kappa3 - tau0, with 2|q| the family's wavenumber (q rho0 = +-n/2, +-n/4, +-x_n/(2 pi)
        for L = 2 pi rho0).
    kappa3 : float
        q + tau0.
    s3 : float
        chi3 kappa3.
    detuning : float
        D = kappa0^2 - 4 q^2 + (s3 - 2 tau0)^2 = Q_iso(s3)^2 - (2q)^2, the factor in every
        denominator of the paper's first-order solution (A_(0), B_(0), C_(0),
        ``anisocrhophiz``).  D = 0: resonance, no first-order solution.
    force_free : bool
        f0 = 0 (s3 = tau0 or alpha = 0).
    note : str
        Degeneracies ('' for a regular prediction).
    """

    family: str
    mode: int
    sign: str
    alpha: float
    radius: float
    chi3: float
    length: float
    q: float
    kappa3: float
    s3: float
    detuning: float
    force_free: bool
    note: str

    def helix(self) -> Helix:
        """The zeroth-order (isotropic) helix, s3 = chi3 kappa3."""
        return Helix(alpha=self.alpha, radius=self.radius, chi3=self.chi3, s3=self.s3)

    def loads(self) -> dict[str, float]:
        """Zeroth-order loads, as for the isotropic helix (Sec. VIII, ``eq:istoten``)."""
        return zeroth_order_loads(self.alpha, self.s3, self.radius, self.chi3, self.length)


def _anisotropic_detuning(alpha, q, radius, chi3):
    """D = kappa0^2 - 4 q^2 + (chi3 (q + tau0) - 2 tau0)^2 (vectorised over alpha)."""
    kappa0 = np.sin(alpha) ** 2 / radius
    tau0 = np.sin(2 * alpha) / (2 * radius)
    return kappa0 ** 2 - 4.0 * q ** 2 + (chi3 * (q + tau0) - 2.0 * tau0) ** 2


def _sign_value(sign: str) -> float:
    if sign not in ROOTS:
        raise ValueError(f"sign must be one of {ROOTS}, got {sign!r}")
    return 1.0 if sign == "+" else -1.0


def anisotropic_critical_twist(family: str, mode: int, sign: str, alpha: float, radius: float = 1.0,
                               chi3: float = DEFAULT_CHI3,
                               length: float | None = None) -> AnisotropicCriticalTwist:
    """Twist of the paper's deformed slightly anisotropic helices (``anisok1k2thetaqzero``).

    To first order in chi2 - 1 the curvature, radius, azimuth and height vary as
    cos 2q(s - s0), q = kappa3 - tau0, so the families' conditions are those of the isotropic
    ones with Q -> 2q: q L = pi n (I; q rho0 = n/2), q L = pi n/2 (II; n/4),
    tan(q L) = q L (III; q rho0 = x_n/(2 pi), 0.715... for n = 1); kappa3 = q + tau0,
    s3 = chi3 kappa3 (c3 = 0).

    Both signs of q are predictions.  The paper writes q rho0 = n/2 with n in N, i.e. only
    q > 0 (overtwisted), but nothing in its derivation uses q > 0: the footnote to
    ``ELeqsanisoord1`` excludes only q = 0; s3_(1) = kappa0^2 chi2_(1) cos 2q(s - s0)/(4q),
    A_(0), B_(0), C_(0) and ``anisocrhophiz`` hold for either sign; the conditions are
    sin(qL) = 0 (I), sin(2qL) = 0 (II) and tan(qL) = qL (III), invariant under q -> -q, and the
    phase choices q s0 = pi/4, mod(n, 2) pi/4 are met for q < 0 by s0 -> -s0.  This is the
    anisotropic counterpart of the two isotropic roots (ERRATA E5): here kappa3 = tau0 +- |q|.
    The paper is silent on it.

    The paper is also silent on resonances: every first-order coefficient carries
    1/D with D = kappa0^2 - 4q^2 + (s3 - 2 tau0)^2 = Q_iso(s3)^2 - (2q)^2 (``ckappa0`` at this
    twist minus the squared wavenumber 2q).  Since 2|q| is the isotropic wavenumber of the
    same family and mode, D = 0 exactly where the anisotropic twist meets one of the two
    isotropic critical twists of that family and mode; there the first-order solution is
    infinite and the prediction fails.  For chi3 = 2/3 and L = 2 pi rho0 this happens, for both
    signs, in the lowest modes of families I and II (see :func:`anisotropic_resonances`).

    What these twists are: the first-order anisotropic problem is a linear problem forced at the
    frequencies 0 and 2q in the Frenet frame, whose homogeneous part is the isotropic one.  With
    the end conditions of a force-axis problem it has a unique solution wherever the isotropic
    problem is non-singular, so the paper's conditions mark where its particular forced shape
    (its s0, no isotropic modes) meets the end conditions by itself, not singular points of those
    problems (docs/FAMILIES.md section 6; checked by continuation in docs/ANISOTROPIC.md).

    Parameters
    ----------
    family, mode
        As in :func:`wavenumber`.
    sign : {'+', '-'}
        Sign of q.
    alpha, radius, chi3, length
        The zeroth-order helix, L default 2 pi rho0.

    Returns
    -------
    AnisotropicCriticalTwist
    """
    geometry = Helix(alpha=alpha, radius=radius, chi3=chi3)
    length = geometry.default_length if length is None else float(length)
    q = _sign_value(sign) * wavenumber(family, mode, length) / 2.0
    tau0, kappa0 = float(geometry.torsion), float(geometry.curvature)
    kappa3 = q + tau0
    s3 = chi3 * kappa3
    detuning = float(_anisotropic_detuning(alpha, q, radius, chi3))
    scale = max(abs(q), kappa0, abs(tau0), abs(s3))
    notes = []
    if _roundoff_equal(detuning, 0.0, scale ** 2):
        notes.append("resonance: D = Q_iso(s3)^2 - 4 q^2 = 0, the anisotropic twist meets an "
                     "isotropic critical twist and the first-order solution is infinite")
    force_note = _force_free_note(geometry, s3, scale)
    if force_note:
        notes.append(force_note)
    return AnisotropicCriticalTwist(
        family=family, mode=_check_mode(mode), sign=sign, alpha=float(alpha), radius=float(radius),
        chi3=float(chi3), length=length, q=q, kappa3=kappa3, s3=s3, detuning=detuning,
        force_free=bool(force_note), note="; ".join(notes),
    )


def anisotropic_resonances(family: str, mode: int, sign: str, radius: float = 1.0,
                           chi3: float = DEFAULT_CHI3, length: float | None = None) -> np.ndarray:
    """Tilts alpha in [0, pi/2] where the anisotropic prediction is resonant (D = 0).

    At these tilts the anisotropic twist kappa3 = tau0 + q of (family, mode, sign) equals an
    isotropic critical twist of the same family and mode, and the paper's first-order
    coefficients diverge (see :func:`anisotropic_critical_twist`).

    Returns
    -------
    numpy.ndarray
        The sign changes of D(alpha), each located by Brent's method to full precision.
    """
    length = 2 * np.pi * radius if length is None else float(length)
    q = _sign_value(sign) * wavenumber(family, mode, length) / 2.0
    alphas = np.linspace(0.0, _HALF_PI, _RESONANCE_SAMPLES + 1)
    values = _anisotropic_detuning(alphas, q, radius, chi3)
    brackets = np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]
    return np.array([
        brentq(_anisotropic_detuning, alphas[i], alphas[i + 1], args=(q, radius, chi3),
               xtol=np.finfo(float).tiny, rtol=_BRENTQ_RTOL)
        for i in brackets
    ])
