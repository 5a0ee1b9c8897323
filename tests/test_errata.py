"""The paper's slips (docs/ERRATA.md), each demonstrated with the toolkit.

Every test names the erratum it demonstrates (E1 ... E10).  The compiled equations
(``RodEquations``: eq:EL12 + eq:sym12 with F_3 = -(kappa.S + H - nu), H = -F) and the
exact helices (``Helix``) are the evidence; closed forms appear only as the paper's
printed statements and as the corrected ones that the toolkit must agree with.
The symbolic derivations are in docs/derivations/helix_loads.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from rodbvp.energy.models import anisotropic_kirchhoff, isotropic_kirchhoff
from rodbvp.equations.layout import StateLayout
from rodbvp.equations.system import RodEquations
from rodbvp.exact.helix import Helix

CORE = StateLayout()
CYL = StateLayout(cylindrical=True)
#: Roots of tan x = x (family III), x = Q L / 2 (isotropic) or q L (anisotropic).
TAN_ROOTS = tuple(brentq(lambda x: np.tan(x) - x, (k + 0.5) * np.pi - 0.6, (k + 0.5) * np.pi - 1e-9)
                  for k in (1, 2, 3))


def _equations(helix: Helix, layout: StateLayout = CORE) -> RodEquations:
    return RodEquations(helix.energy_model(), layout)


def _random_helix(rng, c3=True, positive_s3=False) -> Helix:
    alpha = rng.uniform(0.15, np.pi / 2 - 0.1)
    s3 = rng.uniform(0.3, 3.0) * (1 if positive_s3 else rng.choice([-1, 1]))
    return Helix(alpha, radius=rng.uniform(0.5, 2.0), chi3=rng.uniform(0.5, 1.3), s3=s3,
                 c3=rng.uniform(-0.6, 0.6) if c3 else 0.0, s0=rng.uniform(-1, 1))


def _plus_root(alpha: float, rho: float, rhoQ: float, sign: int = +1) -> float:
    """s3 with rho s3 = 2 rho tau0 +- sqrt((rho Q)^2 - sin^4 alpha)."""
    return (np.sin(2 * alpha) + sign * np.sqrt(rhoQ ** 2 - np.sin(alpha) ** 4)) / rho


def _signed_loads(eq: RodEquations, y: np.ndarray, nu: float):
    """(f, j, s3) of a state from the compiled observables; f carries the sign of F3."""
    obs = eq.observables(y, nu)
    f = np.sign(obs["F3"]) * np.sqrt(obs["F_squared"])
    return f, obs["F_dot_S"] / f, obs["S3"]


# -- E1: nu_(0) = zeta_(0) + s3^2/(2 chi3) + c3 s3, not zeta_(0) + s3/(2 chi3) -------------

def test_E1_tension_solved_from_compiled_equations(rng):
    """The compiled rhs is affine in nu; the nu that makes the exact helix a solution is
    zeta + chi3 (kappa3^2 - c3^2)/2 = zeta + s3^2/(2 chi3) + c3 s3."""
    s = np.linspace(-3.0, 3.0, 13)
    for _ in range(20):
        h = _random_helix(rng)
        eq = _equations(h)
        y, exact = h.state(s), h.state_derivative(s)
        r0 = (eq.rhs(y, 0.0) - exact).ravel()
        r1 = (eq.rhs(y, 1.0) - exact).ravel()
        slope = r1 - r0
        nu = -slope @ r0 / (slope @ slope)                      # least squares in nu
        assert np.abs(r0 + nu * slope).max() < 1e-12            # and it is exact
        corrected = h.zeta + h.s3 ** 2 / (2 * h.chi3) + h.c3 * h.s3
        assert nu == pytest.approx(corrected, rel=1e-10, abs=1e-12)
        assert nu == pytest.approx(h.zeta + 0.5 * h.chi3 * (h.kappa3 ** 2 - h.c3 ** 2), rel=1e-10, abs=1e-12)


def test_E1_rhs_residual_with_paper_and_corrected_tension(rng):
    """Residual of the exact helix: < 1e-10 with the corrected nu, kappa0 |Delta nu| > 1e-3
    with the paper's zeta + s3/(2 chi3) (and with zeta + s3^2/(2 chi3) when c3 != 0)."""
    s = np.linspace(-2.0, 2.0, 9)
    for _ in range(20):
        h = Helix(rng.uniform(0.3, 1.5), radius=rng.uniform(0.5, 2.0), chi3=rng.uniform(0.5, 1.2),
                  s3=rng.choice([-1, 1]) * rng.uniform(1.5, 3.0), c3=rng.uniform(0.2, 0.5))
        eq = _equations(h)
        y, exact = h.state(s), h.state_derivative(s)
        residual = lambda nu: np.abs(eq.rhs(y, nu) - exact).max()
        corrected = h.zeta + h.s3 ** 2 / (2 * h.chi3) + h.c3 * h.s3
        paper = h.zeta + h.s3 / (2 * h.chi3)
        c3_free = h.zeta + h.s3 ** 2 / (2 * h.chi3)             # the anisotropic section's form
        assert residual(corrected) < 1e-10
        assert residual(h.tension) < 1e-10
        assert residual(paper) > 1e-3
        # the rows S_I'' = ... - kappa_I (W + ...) carry the error kappa0 |Delta nu| exactly
        assert residual(paper) == pytest.approx(h.curvature * abs(corrected - paper), rel=1e-9)
        assert residual(c3_free) == pytest.approx(h.curvature * abs(h.c3 * h.s3), rel=1e-9)


def test_E1_compiled_F3_is_minus_W_and_equals_f_cos_alpha(rng):
    """F3 = -(kappa.S - F - nu) from the observables, = f cos(alpha) only with corrected nu."""
    s = np.linspace(-1.0, 1.0, 5)
    for _ in range(10):
        h = _random_helix(rng)
        eq = _equations(h)
        obs = eq.observables(h.state(s), h.tension)
        W = obs["kappa_dot_S"] + obs["hamiltonian"] - h.tension
        np.testing.assert_allclose(obs["hamiltonian"], -obs["energy_density"], atol=1e-15)
        np.testing.assert_allclose(obs["F3"], -W, atol=1e-13)
        np.testing.assert_allclose(obs["F3"], h.force * np.cos(h.alpha), atol=1e-12)
        paper = eq.observables(h.state(s), h.zeta + h.s3 / (2 * h.chi3))["F3"]
        assert np.all(np.abs(paper - h.force * np.cos(h.alpha)) > 1e-6)


# -- E2: sign of f -- F = f z_hat, F3 = f cos(alpha): f > 0 is tension ---------------------

def test_E2_compiled_F3_is_f_cos_alpha_and_z_prime(rng):
    s = np.linspace(-2.0, 2.0, 9)
    for _ in range(20):
        h = _random_helix(rng)
        eq, eqc = _equations(h), _equations(h, CYL)
        obs = eq.observables(h.state(s), h.tension)
        np.testing.assert_allclose(obs["F3"], h.force * np.cos(h.alpha), atol=1e-12)
        np.testing.assert_allclose(np.sqrt(obs["F_squared"]), abs(h.force), atol=1e-12)
        assert np.all(np.sign(obs["F3"]) == np.sign(h.force))
        # eq:phipzp z' = F3/|F| about the force axis: +cos(alpha) for f > 0, -cos(alpha) for f < 0
        zp = eqc.rhs(h.state(s, CYL), h.tension)[CYL.row("z")]
        np.testing.assert_allclose(zp, obs["F3"] / np.sqrt(obs["F_squared"]), atol=1e-12)
        np.testing.assert_allclose(zp, np.sign(h.force) * np.cos(h.alpha), atol=1e-12)


def test_E2_compression_is_F3_negative_euler_buckling():
    """Straight rod: the compiled linearisation is kappa_I'' = F3 kappa_I with F3 = nu.
    Oscillatory (Euler buckling possible) only for F3 < 0: F3 < 0 is compression (Sec. IV)."""
    eq = RodEquations(isotropic_kirchhoff(chi3=2 / 3), CORE)
    y = np.zeros((5, 1))
    for nu in (-1.3, 1.3):
        assert eq.observables(y, nu)["F3"][0] == pytest.approx(nu)
        lam = np.linalg.eigvals(eq.jacobian(y, nu)[0][:, :, 0])
        if nu < 0:
            assert np.abs(lam.real).max() < 1e-12
            assert np.sort(np.abs(lam.imag))[-1] == pytest.approx(np.sqrt(-nu))
        else:
            assert lam.real.max() == pytest.approx(np.sqrt(nu))


@pytest.mark.parametrize("c0", [0.9, 0.2])
def test_E2_helix_with_spontaneous_curvature_is_in_tension_when_straightened(c0):
    """Sentence after fjzetaisohlx: 'under compression (tension), f>0 (f<0), the curvature of
    the helix gets smaller (larger) than c0'.  With the compiled force: kappa < c0 (s3 = 0)
    gives F3 > 0, i.e. tension.  The labels compression/tension are swapped."""
    alpha, rho, chi3, c3, s3 = 0.8, 1.2, 0.7, 0.2, 0.0
    kap, tau = np.sin(alpha) ** 2 / rho, np.sin(2 * alpha) / (2 * rho)
    k3 = s3 / chi3 + c3
    q = k3 - tau
    s = np.linspace(-1.0, 1.0, 5)
    th = q * s
    fac = 1 - c0 / kap
    y = np.array([kap * np.sin(th), kap * np.cos(th), np.full_like(s, k3),
                  fac * kap * q * np.cos(th), -fac * kap * q * np.sin(th)])
    dy = np.array([kap * q * np.cos(th), -kap * q * np.sin(th), 0 * s,
                   -fac * kap * q * q * np.sin(th), -fac * kap * q * q * np.cos(th)])
    f = (-(kap - c0) * np.cos(alpha) + s3 * np.sin(alpha)) / rho             # fjzetaisohlx
    zeta = 0.5 * (kap ** 2 - c0 ** 2) - (kap - c0) * np.cos(alpha) ** 2 / rho + tau * s3
    nu = zeta + 0.5 * chi3 * (k3 ** 2 - c3 ** 2)
    eq = RodEquations(isotropic_kirchhoff(chi3=chi3, c0=c0, c3=c3), CORE)
    assert np.abs(eq.rhs(y, nu) - dy).max() < 1e-12                          # an equilibrium
    F3 = eq.observables(y, nu)["F3"]
    np.testing.assert_allclose(F3, f * np.cos(alpha), atol=1e-12)
    assert (kap < c0) == bool(np.all(F3 > 0)) == (f > 0)


# -- E3: H = -F gives eq:F123aniso (a clarification, the paper is right) ------------------

def test_E3_F123aniso_from_compiled_force_with_H_minus_F(rng):
    for _ in range(10):
        chi2, chi3 = rng.uniform(0.5, 2.0), rng.uniform(0.5, 1.5)
        c1, c2, c3 = rng.normal(size=3)
        eq = RodEquations(anisotropic_kirchhoff(chi2=chi2, chi3=chi3, c1=c1, c2=c2, c3=c3), CORE)
        y = rng.normal(size=(5, 7))
        nu = rng.normal()
        k1, k2, k3, dS1, dS2 = y
        obs = eq.observables(y, nu)
        f1 = -dS2 + (chi3 - 1) * k1 * k3 + c1 * k3 - chi3 * c3 * k1            # dS2 = chi2 kappa2'
        f2 = dS1 + (chi3 - chi2) * k2 * k3 + chi2 * c2 * k3 - chi3 * c3 * k2    # dS1 = kappa1'
        f3 = (-(k1 ** 2 - c1 ** 2) / 2 - chi2 * (k2 ** 2 - c2 ** 2) / 2
              - chi3 * (k3 ** 2 - c3 ** 2) / 2 + nu)
        np.testing.assert_allclose(obs["F1"], f1, atol=1e-12)
        np.testing.assert_allclose(obs["F2"], f2, atol=1e-12)
        np.testing.assert_allclose(obs["F3"], f3, atol=1e-12)
        np.testing.assert_allclose(obs["hamiltonian"], -obs["energy_density"], atol=1e-15)
        # with H = 0 instead, F3 would be -(kappa.S - nu): off by the energy density
        np.testing.assert_allclose(-(obs["kappa_dot_S"] - nu) - f3, -obs["energy_density"], atol=1e-12)
        assert np.abs(obs["energy_density"]).min() > 1e-3


# -- E4: eq:tauIsoKR reads tau = -a_I ------------------------------------------------------

def test_E4_a_I_is_minus_torsion_on_the_helix(rng):
    s = np.linspace(-1.0, 1.0, 5)
    for _ in range(10):
        h = _random_helix(rng, c3=False)
        obs = _equations(h).observables(h.state(s), h.tension)
        A = obs["F_dot_S"] - obs["F3"] * obs["S3"]                 # A = F J - F3 S3 (eq:defAB)
        a_I = A / h.curvature ** 2 - h.s3                          # def:alphabetaisoKR, c0 = 0
        np.testing.assert_allclose(a_I, -h.torsion, atol=1e-11)
        assert np.all(np.abs(a_I - h.torsion) > 0.1 * abs(h.torsion))


# -- E5: both roots are critical (same Q); the - root has the smaller |s3| ----------------

def _perturbed_orbit(h: Helix, dstate, dnu, periods=2.0, points=20001):
    """Integrate the compiled equations from a perturbed helix state at s = 0.3."""
    eq = _equations(h)
    y0 = h.state(np.array([0.3]))[:, 0] + np.asarray(dstate, dtype=float)
    nu = h.tension + dnu
    Q = np.hypot(h.curvature, 2 * h.torsion - h.s3)
    span = periods * 2 * np.pi / Q
    sol = solve_ivp(lambda s, y: eq.rhs(y[:, None], nu)[:, 0], (0.0, span), y0, method="DOP853",
                    rtol=1e-12, atol=1e-15, dense_output=True)
    s = np.linspace(0.0, span, points)
    y = sol.sol(s)
    kappa = np.hypot(y[0], y[1])
    f, j, s3 = (v[0] for v in _signed_loads(eq, y0[:, None], nu))
    zeta = nu - 0.5 * h.chi3 * (y0[2] ** 2 - h.c3 ** 2)
    dp = dict(f=f - h.force, j=j - h.axial_torque, zeta=zeta - h.zeta, s3=s3 - h.s3)
    return s, kappa, Q, dp


def _wavenumber(s, kappa):
    d = kappa - 0.5 * (kappa.max() + kappa.min())
    i = np.where(np.sign(d[1:]) != np.sign(d[:-1]))[0]
    crossings = s[i] - d[i] * (s[i + 1] - s[i]) / (d[i + 1] - d[i])
    return np.pi / np.mean(np.diff(crossings))


PERTURBATION = (1e-5, -2e-5, 1e-5, 2e-5, -1e-5)


@pytest.mark.parametrize("alpha, rhoQ", [(0.6, 1.3), (np.pi / 4, 1.0), (1.1, 2.0)])
def test_E5_both_roots_give_the_same_wavenumber(alpha, rhoQ):
    rho = 1.0
    measured = {}
    for sign in (+1, -1):
        h = Helix(alpha, radius=rho, chi3=2 / 3, s3=_plus_root(alpha, rho, rhoQ, sign))
        s, kappa, Q, _ = _perturbed_orbit(h, PERTURBATION, 1e-5)
        assert Q * rho == pytest.approx(rhoQ, rel=1e-12)
        measured[sign] = _wavenumber(s, kappa)
        assert measured[sign] * rho == pytest.approx(rhoQ, rel=2e-4)
    s3p, s3m = (_plus_root(alpha, rho, rhoQ, sg) for sg in (+1, -1))
    assert abs(s3m) < s3p                                          # the - root twists less
    if rhoQ ** 2 < np.sin(alpha) ** 4 + np.sin(2 * alpha) ** 2:
        assert 0 < s3m < s3p                                       # met first when twisting up


# -- E6/E7: c_kappa(1), c_kappa(2) (printed with ell = 1) and kappa_c(1), kappa_M(1) signs ---

def _ck1(h: Helix, dp, printed: bool) -> float:
    a, rho, k0, t0, s3, ell = h.alpha, h.radius, h.curvature, h.torsion, h.s3, h.pitch_length
    cf = 2 * rho * (t0 - s3) if printed else 2 * np.sin(a) * (t0 - s3)
    cj = -2 * (k0 ** 2 + t0 * (2 * t0 - s3)) / rho * (1 if printed else ell)
    cs = (2 * s3 * (k0 ** 2 - t0 ** 2) + 4 * t0 ** 3) / k0
    return cf * dp["f"] + cj * dp["j"] + cs * dp["s3"]


def _ck2(h: Helix, dp, printed: bool) -> float:
    """c_kappa(2) with p2 -> the whole load change (G_p p1 = 0) and p1 -> the whole change
    in the quadratic terms.  printed: the paper's expression, valid only with ell = 1."""
    a, rho, k0, t0, s3, ell = h.alpha, h.radius, h.curvature, h.torsion, h.s3, h.pitch_length
    f, j, z, s = dp["f"], dp["j"], dp["zeta"], dp["s3"]
    if printed:
        p = rho / np.tan(a)
        return ((t0 - s3) ** 2 * (-p * f + z - j / ell + t0 * s) + 2 * (t0 - s3) * (j - ell * t0 * s) * f
                - (k0 ** 2 + t0 ** 2) / rho ** 2 * j ** 2 + 2 * (k0 ** 2 * s3 + t0 ** 3) / (k0 * rho) * s * j
                - t0 * (t0 ** 3 / k0 ** 2 - t0 + 2 * s3) * s ** 2)
    return (2 * (t0 - s3) ** 2 * (-ell * t0 * f + z - j / ell + t0 * s) + 2 * (t0 - s3) * (j - ell * t0 * s) * f
            - j ** 2 / rho ** 2 + 2 * (k0 ** 2 * s3 + t0 ** 3) / (k0 * np.sin(a)) * s * j
            - t0 * (t0 ** 3 / k0 ** 2 - t0 + 2 * s3) * s ** 2)


def test_E6_E7_curvature_offset_and_amplitude_unit_pitch_length():
    """rho0 = sin(alpha), i.e. ell = 1, where the printed c_kappa(1) is right.  The measured
    mean of kappa - kappa0 is -c_k1/(2Q^2) (paper: +); the amplitude is
    sqrt(c_k2/Q^2 + c_k1^2/(4Q^4)) with the corrected c_k2 (paper: minus, and half the
    load term)."""
    alpha = 0.7
    h = Helix(alpha, radius=np.sin(alpha), chi3=2 / 3, s3=1.9)
    assert h.pitch_length == pytest.approx(1.0)
    s, kappa, Q, dp = _perturbed_orbit(h, PERTURBATION, 1e-5, periods=3.0, points=30001)
    offset = 0.5 * (kappa.max() + kappa.min()) - h.curvature
    amplitude = 0.5 * (kappa.max() - kappa.min())
    ck1 = _ck1(h, dp, printed=True)
    assert ck1 == pytest.approx(_ck1(h, dp, printed=False), rel=1e-12)     # ell = 1
    assert offset == pytest.approx(-ck1 / (2 * Q ** 2), rel=1e-3)
    assert abs(offset - ck1 / (2 * Q ** 2)) > abs(offset)                   # paper's sign fails
    ck2 = _ck2(h, dp, printed=False)
    assert amplitude == pytest.approx(np.sqrt(ck2 / Q ** 2 + ck1 ** 2 / (4 * Q ** 4)), rel=1e-3)
    paper_sign = np.sqrt(ck2 / Q ** 2 - ck1 ** 2 / (4 * Q ** 4))
    paper_ck2 = _ck2(h, dp, printed=True)
    assert abs(paper_sign - amplitude) > 5e-3 * amplitude
    assert abs(np.sqrt(paper_ck2 / Q ** 2 + ck1 ** 2 / (4 * Q ** 4)) - amplitude) > 0.1 * amplitude


def test_E6_printed_c_kappa1_fails_for_general_units():
    """rho0 = 1 (ell = 1/sin(alpha)): only the corrected c_kappa(1) predicts the offset."""
    h = Helix(0.7, radius=1.0, chi3=2 / 3, s3=1.9)
    s, kappa, Q, dp = _perturbed_orbit(h, PERTURBATION, 1e-5, periods=3.0, points=30001)
    offset = 0.5 * (kappa.max() + kappa.min()) - h.curvature
    assert offset == pytest.approx(-_ck1(h, dp, printed=False) / (2 * Q ** 2), rel=1e-3)
    assert abs(offset + _ck1(h, dp, printed=True) / (2 * Q ** 2)) > 0.05 * abs(offset)


# -- E8: c_rho(1) sign of the s3(1) term; c_z(1) printed with ell = 1 -----------------------

def test_E8_c_rho1_and_c_z1_against_compiled_reconstruction(rng):
    for _ in range(10):
        h = _random_helix(rng, c3=False, positive_s3=True)
        if h.force <= 0.05:
            continue
        eq, eqc = _equations(h), _equations(h, CYL)
        s = np.array([0.4])
        y = h.state(s, CYL)
        rho0, f0, j0, s3, ell, t0 = h.radius, h.force, h.axial_torque, h.s3, h.pitch_length, h.torsion
        dy = np.zeros_like(y)
        dy[2] = 1e-6                                   # kappa3 (hence s3, f, j) perturbed
        dy[3] = -2e-6                                  # and S1' (f, j), kappa unchanged
        yp = y + dy
        f, j, s3p = (v[0] for v in _signed_loads(eq, yp[:5], h.tension))
        df, dj, ds3 = f - f0, j - j0, s3p - s3
        drho = eq.cylindrical_radius(yp[:5], h.tension)[0] - rho0
        corrected = -rho0 * df / f0 - j0 * dj / (f0 ** 2 * rho0) + s3 * ds3 / (f0 ** 2 * rho0)
        paper = -(rho0 * df + (j0 * dj + s3 * ds3) / (f0 * rho0)) / f0
        assert drho == pytest.approx(corrected, rel=1e-4, abs=1e-11)
        assert abs(drho - paper) == pytest.approx(2 * abs(s3 * ds3) / (f0 ** 2 * rho0), rel=1e-3)
        # z' = F3/F (eq:phipzp) from the compiled cylindrical rows; kappa unchanged so c_z0 drops out
        dz = eqc.rhs(yp, h.tension)[CYL.row("z")][0] - np.cos(h.alpha)
        zeta1 = (h.tension - 0.5 * h.chi3 * yp[2, 0] ** 2) - h.zeta   # = ell tau0 df + dj/ell - tau0 ds3 + O(d^2)
        cz1_full = zeta1 / f0 - np.cos(h.alpha) * df / f0             # before eliminating zeta1
        cz1 = (dj / ell - t0 * ds3) / f0                              # corrected: no f1 term
        p = rho0 / np.tan(h.alpha)
        cz1_printed = -(((h.curvature ** 2 - 2 * h.zeta) / (2 * f0) + p) * df - dj / ell + t0 * ds3) / f0
        assert dz == pytest.approx(cz1_full, rel=1e-4, abs=1e-12)
        assert dz == pytest.approx(cz1, rel=1e-3, abs=1e-10)
        if abs((p - np.cos(h.alpha)) * df / f0) > 1e-3 * abs(dz):
            assert abs(dz - cz1_printed) > 1e-3 * abs(dz)


# -- E9: Fig. 7 (isotropic helices, + root) -------------------------------------------------

FIG7_FAMILIES = {
    "I n=1": 1.0, "I n=2": 2.0, "II n=1": 0.5, "II n=3": 1.5,
    "III 1st": 2 * TAN_ROOTS[0] / (2 * np.pi), "III 2nd": 2 * TAN_ROOTS[1] / (2 * np.pi),
}


def _scaled(h: Helix, compiled=True):
    """(rho^2 f0, rho j0, rho^2 nu0, rho h0/pi), loads from the compiled observables."""
    rho = h.radius
    if compiled:
        eq = _equations(h)
        y = h.state(np.array([0.0]))
        obs = eq.observables(y, h.tension)
        F = np.sqrt(obs["F_squared"][0])
        sign = 1.0 if h.force >= 0 else -1.0
        assert F == pytest.approx(abs(h.force), abs=1e-12)
        f = sign * F
        j = obs["F_dot_S"][0] / f if F > 1e-12 else h.axial_torque     # J undefined where F = 0
        energy = obs["energy_density"][0] * h.default_length
    else:
        f, j, energy = h.force, h.axial_torque, h.energy()
    return rho ** 2 * f, rho * j, rho ** 2 * h.tension, rho * energy / np.pi


@pytest.mark.parametrize("family", list(FIG7_FAMILIES))
def test_E9_fig7_limits(family):
    R, rho, chi3 = FIG7_FAMILIES[family], 1.7, 2 / 3          # scale-free statements: rho0 != 1
    line = Helix(0.0, radius=rho, chi3=chi3, s3=_plus_root(0.0, rho, R))
    f, j, nu, h = _scaled(line)
    assert f == pytest.approx(0.0, abs=1e-12)                       # force vanishes for the line
    assert j == pytest.approx(R, rel=1e-12)                         # rho0 j0 = rho0 Q
    assert nu == pytest.approx(R ** 2 / (2 * chi3), rel=1e-12)      # (rho0 Q)^2/(2 chi3)
    assert h == pytest.approx(R ** 2 / chi3, rel=1e-12)             # (rho0 Q)^2/chi3
    paper_nu = rho ** 2 * (line.zeta + line.s3 / (2 * chi3))       # with the slipped formula
    assert paper_nu == pytest.approx(rho * R / (2 * chi3)) and abs(paper_nu - nu) > 1e-2
    # remark: the maximum of rho0^2 f0 over alpha is rho0 Q exactly (Cauchy-Schwarz)
    top = np.pi / 4 if R ** 2 < 1 else np.pi / 2
    fmax = max(rho ** 2 * Helix(a, radius=rho, chi3=chi3, s3=_plus_root(a, rho, R)).force
               for a in np.linspace(0.0, top, 4001))
    assert fmax == pytest.approx(R, rel=1e-6)
    if R ** 2 < 1:                                                   # II n = 1 ends at alpha = pi/4
        assert R ** 2 - np.sin(np.pi / 4) ** 4 == pytest.approx(0.0, abs=1e-15)
        return
    circle = Helix(np.pi / 2, radius=rho, chi3=chi3, s3=_plus_root(np.pi / 2, rho, R))
    f, j, nu, h = _scaled(circle)
    assert f == pytest.approx(np.sqrt(R ** 2 - 1), abs=1e-12)        # sqrt((rho0 Q)^2 - 1)
    assert j == pytest.approx(1.0, rel=1e-12)
    assert nu == pytest.approx(0.5 * (1 - 1 / chi3 + R ** 2 / chi3), rel=1e-12)
    assert h == pytest.approx(1 - 1 / chi3 + R ** 2 / chi3, rel=1e-12)
    # intermediate helices of the + root are under tension: compiled F3 > 0
    for alpha in np.linspace(0.1, np.pi / 2 - 0.1, 7):
        hh = Helix(alpha, radius=rho, chi3=chi3, s3=_plus_root(alpha, rho, R))
        assert _equations(hh).observables(hh.state(np.array([0.0])), hh.tension)["F3"][0] > 0


def test_E9_fig7_pure_bending():
    rho, chi3 = 1.7, 2 / 3
    alphas = np.linspace(0.05, np.pi / 2 - 0.05, 30)
    F3 = [(lambda hh: _equations(hh).observables(hh.state(np.array([0.0])), hh.tension)["F3"][0])(
        Helix(a, radius=rho, chi3=chi3, s3=0.0)) for a in alphas]
    assert max(F3) < 0                                               # always compressed
    f, j, nu, h = _scaled(Helix(0.0, radius=rho, chi3=chi3), compiled=False)
    assert (f, j, nu, h) == (0.0, 0.0, 0.0, 0.0)
    f, j, nu, h = _scaled(Helix(np.pi / 2, radius=rho, chi3=chi3))
    assert (j, nu, h) == pytest.approx((1.0, 0.5, 1.0))
    nus = [_scaled(Helix(a, radius=rho, chi3=chi3), compiled=False)[2] for a in alphas]
    assert nus[0] < 0 < nus[-1]                                      # negative first, then positive
    # "In all cases [the torque] increases, reaching a maximum and then decreases": not for
    # pure bending, where rho0 j0 = sin^3(alpha) increases monotonically to 1.
    js = np.array([_scaled(Helix(a, radius=rho, chi3=chi3))[1] for a in alphas])
    np.testing.assert_allclose(js, np.sin(alphas) ** 3, rtol=1e-12)
    assert np.all(np.diff(js) > 0)


def test_E9_family_III_numbers():
    x1 = TAN_ROOTS[0]
    assert [round(x, 3) for x in TAN_ROOTS] == [4.493, 7.725, 10.904]
    assert [round(x / np.pi, 3) for x in TAN_ROOTS] == [1.43, 2.459, 3.471]
    assert round((x1 / np.pi) ** 2, 3) == 2.046


# -- E10: Fig. 11 (anisotropic zeroth order) ------------------------------------------------

FIG11_FAMILIES = {"I n=1": 0.5, "I n=2": 1.0, "II n=1": 0.25, "II n=3": 0.75,
                  "III 1st": TAN_ROOTS[0] / (2 * np.pi), "III 2nd": TAN_ROOTS[1] / (2 * np.pi)}


@pytest.mark.parametrize("family", list(FIG11_FAMILIES))
def test_E10_fig11_limits(family):
    r, rho, chi3 = FIG11_FAMILIES[family], 1.7, 2 / 3               # r = q rho0
    helix = lambda a: Helix(a, radius=rho, chi3=chi3, s3=chi3 * (r + np.sin(2 * a) / 2) / rho)
    # the zeroth order is an equilibrium of the anisotropic model at chi2 = 1, with the same loads
    h = helix(0.9)
    eqa = RodEquations(anisotropic_kirchhoff(chi2=1.0, chi3=chi3), CORE)
    s = np.linspace(-1, 1, 5)
    assert np.abs(eqa.rhs(h.state(s), h.tension) - h.state_derivative(s)).max() < 1e-12
    f, j, nu, e = _scaled(helix(0.0))
    assert f == pytest.approx(0.0, abs=1e-12)
    assert j == pytest.approx(chi3 * r, rel=1e-12)       # rho0 j0 = chi3 rho0 q (paper: "chi3 q")
    assert j / rho != pytest.approx(chi3 * r)              # ... the unscaled j0 is chi3 q, not rho0 j0
    assert nu == pytest.approx(chi3 * r ** 2 / 2, rel=1e-12)
    assert e == pytest.approx(chi3 * r ** 2, rel=1e-12)
    f, j, nu, e = _scaled(helix(np.pi / 2))
    assert f == pytest.approx(chi3 * r, rel=1e-12)       # f0 = chi3 q / rho0
    assert j == pytest.approx(1.0, rel=1e-12)
    assert nu == pytest.approx((1 + chi3 * r ** 2) / 2, rel=1e-12)
    assert e == pytest.approx(1 + chi3 * r ** 2, rel=1e-12)
    fs = np.array([_scaled(helix(a), compiled=False)[0] for a in np.linspace(0, np.pi / 2, 41)])
    assert fs.min() >= -1e-15                              # under tension (chi3 = 2/3)
    if family == "II n=1":
        assert _scaled(helix(np.pi / 4), compiled=False)[0] == pytest.approx(0.0, abs=1e-15)
    else:
        assert np.all(np.diff(fs) > 0)                     # increases to its maximum at the circle


def test_E10_family_III_anisotropic_numbers():
    q_rho = [x / (2 * np.pi) for x in TAN_ROOTS]
    assert [round(v, 3) for v in q_rho] == [0.715, 1.23, 1.735]
    assert round(q_rho[0], 3) != 0.714                     # the text near Fig. 11 says 0.714
