"""The paper's linearised predictions (rodbvp.exact.predictions) against independent facts.

The references are published numbers (the roots of tan x = x, Landau & Lifshitz; Greenhill's
clamped and hinged rods; Michell's ring), the paper's own printed numbers and statements
(Sec. VII.B, Sec. VIII, Figs. 7 and 11, checked in docs/ERRATA.md E9, E10), and limits worked
out by hand in the test docstrings.  The derivation of the wavenumber conditions themselves
is docs/derivations/families.py (docs/FAMILIES.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from rodbvp.exact.helix import Helix
from rodbvp.exact.predictions import (
    FAMILIES,
    ROOTS,
    anisotropic_critical_twist,
    anisotropic_resonances,
    critical_twist,
    critical_twists,
    tan_roots,
    wavenumber,
    zeroth_order_loads,
)

#: The first three positive roots of tan x = x as published (Landau & Lifshitz, Theory of
#: Elasticity, the clamped-rod problem; also Abramowitz & Stegun table 4.19).
PUBLISHED_TAN_ROOTS = (4.493409457909064, 7.725251836937707, 10.904121659428899)
TWO_PI = 2 * np.pi


# -- tan x = x ------------------------------------------------------------------------------

def test_tan_roots_match_published_values():
    roots = tan_roots(3)
    np.testing.assert_allclose(roots, PUBLISHED_TAN_ROOTS, rtol=1e-15, atol=0)
    np.testing.assert_allclose(np.tan(roots), roots, rtol=1e-12)
    assert np.all(np.diff(tan_roots(8)) > 0)
    np.testing.assert_array_equal(tan_roots(8)[:3], roots)


@pytest.mark.parametrize("bad", [0, -1, 1.5])
def test_tan_roots_rejects_bad_counts(bad):
    with pytest.raises(ValueError):
        tan_roots(bad)


def test_wavenumber_conditions_for_any_length():
    for L in (TWO_PI, 3.7, 11.0):
        for n in (1, 2, 3):
            assert wavenumber("I", n, L) * L == pytest.approx(2 * np.pi * n, rel=1e-15)
            assert wavenumber("II", n, L) * L == pytest.approx(np.pi * n, rel=1e-15)
            x = wavenumber("III", n, L) * L / 2
            assert x == pytest.approx(PUBLISHED_TAN_ROOTS[n - 1], rel=1e-15)


@pytest.mark.parametrize("args", [("IV", 1, 1.0), ("I", 0, 1.0), ("I", 1, 0.0), ("I", True, 1.0)])
def test_wavenumber_rejects_bad_input(args):
    with pytest.raises(ValueError):
        wavenumber(*args)


# -- classical limits -----------------------------------------------------------------------

@pytest.mark.parametrize("radius", [1.0, 0.4, 2.5])
@pytest.mark.parametrize("chi3", [2 / 3, 1.0, 1.3])
def test_michell_ring(radius, chi3):
    """Michell: a twisted ring buckles at chi3 kappa3 rho = sqrt(3) (family I, n = 2, circle),
    for either sense of twist.  s3 = chi3 kappa3, so this is rho0 s3 = +-sqrt(3)."""
    plus = critical_twist("I", 2, "+", np.pi / 2, radius=radius, chi3=chi3)
    minus = critical_twist("I", 2, "-", np.pi / 2, radius=radius, chi3=chi3)
    assert chi3 * plus.kappa3 * radius == pytest.approx(np.sqrt(3.0), rel=1e-14)
    assert chi3 * minus.kappa3 * radius == pytest.approx(-np.sqrt(3.0), rel=1e-14)
    assert plus.note == minus.note == ""


@pytest.mark.parametrize("radius", [1.0, 0.3, 4.0])
def test_greenhill_limits_of_the_line(radius):
    """alpha -> 0 (kappa0, tau0 -> 0, so s3 -> +-Q), L = 2 pi rho0.

    Family III: Q L/2 = x1 = 4.4934..., so s3 L = 2 x1 = 8.98682 (Greenhill's clamped rod,
    M L/B = 2 x 4.493409...) and rho0 s3 = 2 x1/(2 pi) = x1/pi = 1.43030.
    Family I, n = 1: Q L = 2 pi, so s3 L = 2 pi (Greenhill's hinged rod) and rho0 s3 = 1.
    """
    x1 = PUBLISHED_TAN_ROOTS[0]
    # at the line itself, and near it (2 rho0 tau0 = sin 2alpha ~ 2e-7 shifts the roots)
    for alpha, rtol in ((0.0, 1e-14), (1e-7, 3e-7)):
        clamped = critical_twist("III", 1, "+", alpha, radius=radius)
        hinged = critical_twist("I", 1, "+", alpha, radius=radius)
        assert clamped.twist_moment_length == pytest.approx(2 * x1, rel=rtol)
        assert 2 * x1 == pytest.approx(8.98682, abs=5e-6)
        assert radius * clamped.s3 == pytest.approx(x1 / np.pi, rel=rtol)
        assert hinged.twist_moment_length == pytest.approx(2 * np.pi, rel=rtol)
        assert radius * hinged.s3 == pytest.approx(1.0, rel=rtol)
        mirror = critical_twist("III", 1, "-", alpha, radius=radius)
        assert mirror.s3 == pytest.approx(-clamped.s3, rel=2 * rtol)
    line = critical_twist("III", 1, "+", 0.0, radius=radius)
    assert line.force_free and "straight line" in line.note


def test_limits_are_approached_continuously():
    """rho0 s3 - x1/pi = O(alpha) for family III (2 rho0 tau0 = sin 2alpha ~ 2 alpha)."""
    x1 = PUBLISHED_TAN_ROOTS[0]
    gaps = [critical_twist("III", 1, "+", a).s3 - x1 / np.pi for a in (1e-2, 1e-3, 1e-4)]
    np.testing.assert_allclose(gaps, 2 * np.array([1e-2, 1e-3, 1e-4]), rtol=2e-2)


# -- relations between the families ----------------------------------------------------------

@pytest.mark.parametrize("alpha", np.linspace(0.0, np.pi / 2, 9))
@pytest.mark.parametrize("root", ROOTS)
def test_even_modes_of_family_II_are_family_I(alpha, root):
    """Q L = pi (2m) = 2 pi m: family II, n = 2m, has family I's twist with mode m."""
    for m in (1, 2, 3):
        two, one = critical_twist("II", 2 * m, root, alpha), critical_twist("I", m, root, alpha)
        assert two.admissible == one.admissible
        assert two.s3 == pytest.approx(one.s3, rel=1e-15, abs=1e-15)


@pytest.mark.parametrize("length", [None, 4.2])
def test_both_roots_solve_ckappa0(length, rng):
    """Q^2 = kappa0^2 + (2 tau0 - s3)^2 at both roots; s3+ + s3- = 4 tau0 (ERRATA E5)."""
    for _ in range(30):
        alpha, radius = rng.uniform(0.0, np.pi / 2), rng.uniform(0.3, 3.0)
        family, mode = FAMILIES[rng.integers(3)], int(rng.integers(1, 5))
        plus, minus = (critical_twist(family, mode, r, alpha, radius=radius, length=length) for r in ROOTS)
        if not plus.admissible:
            assert not minus.admissible and minus.s3 is None
            continue
        h = Helix(alpha, radius)
        for c in (plus, minus):
            assert c.wavenumber ** 2 == pytest.approx(h.curvature ** 2 + (2 * h.torsion - c.s3) ** 2, rel=1e-12)
        assert plus.s3 + minus.s3 == pytest.approx(4 * h.torsion, rel=1e-12, abs=1e-14)
        assert plus.s3 >= minus.s3


# -- the paper's printed numbers --------------------------------------------------------------

def test_family_III_printed_numbers():
    """Sec. VII.B III: Q L/2 = 4.493, 7.725, 10.904; Q rho0 = 1.43, 2.459, 3.471;
    rho0 s3 = sqrt(2.046 - (rho kappa)^2) + 2 rho tau for the first; and Sec. VIII III:
    q rho0 = 0.715, 1.23, 1.735 -- each to its printed precision (L = 2 pi rho0)."""
    x = tan_roots(3)
    assert [round(v, 3) for v in x] == [4.493, 7.725, 10.904]
    rhoQ = [wavenumber("III", n, TWO_PI) for n in (1, 2, 3)]
    assert [round(rhoQ[0], 2), round(rhoQ[1], 3), round(rhoQ[2], 3)] == [1.43, 2.459, 3.471]
    assert round(rhoQ[0] ** 2, 3) == 2.046
    for alpha in np.linspace(0, np.pi / 2, 7):
        printed = np.sqrt(2.046 - np.sin(alpha) ** 4) + np.sin(2 * alpha)
        assert critical_twist("III", 1, "+", alpha).s3 == pytest.approx(printed, abs=3e-4)
    q = [anisotropic_critical_twist("III", n, "+", 0.3).q for n in (1, 2, 3)]
    assert [round(q[0], 3), round(q[1], 2), round(q[2], 3)] == [0.715, 1.23, 1.735]


def test_families_I_and_II_printed_formulas():
    """rho s3 = sqrt(n^2 - (rho kappa)^2) + 2 rho tau (I) and sqrt((n/2)^2 - ...) (II)."""
    for alpha in np.linspace(0, np.pi / 2, 7):
        for n in (2, 3):
            for family, r in (("I", n), ("II", n / 2)):
                printed = np.sqrt(r ** 2 - np.sin(alpha) ** 4) + np.sin(2 * alpha)
                assert critical_twist(family, n, "+", alpha, radius=1.0).s3 == pytest.approx(printed, rel=1e-14)


# -- admissibility and degeneracies ----------------------------------------------------------

def test_family_II_n1_exists_up_to_and_including_pi_over_4():
    """(rho0 Q)^2 = 1/4 >= sin^4 alpha <=> alpha <= pi/4; at pi/4 the roots merge (ERRATA E9)."""
    below = [critical_twist("II", 1, r, np.pi / 4 - 1e-6) for r in ROOTS]
    assert all(c.admissible and not c.double_root for c in below) and below[0].s3 > below[1].s3
    at = [critical_twist("II", 1, r, np.pi / 4) for r in ROOTS]
    assert all(c.admissible and c.double_root and not c.force_free for c in at)
    assert at[0].s3 == at[1].s3 == pytest.approx(1.0, rel=1e-15)        # s3 = 2 tau0 = 1
    assert "double root" in at[0].note
    above = critical_twist("II", 1, "+", np.pi / 4 + 1e-6)
    assert not above.admissible and above.s3 is None
    assert "(rho0 Q)^2 = 0.25" in above.note and "no real root" in above.note
    for alpha in np.linspace(0, np.pi / 2, 41):
        assert critical_twist("II", 1, "+", alpha).admissible == (alpha <= np.pi / 4)


def test_circle_admits_family_II_modes_from_three():
    """Paper: 'for the circle the admissible modes are n >= 3'.  n = 1 has no real root;
    n = 2 is the double root s3 = 0 with f0 = 0 (no force axis), like family I n = 1."""
    circle = np.pi / 2
    assert not critical_twist("II", 1, "+", circle).admissible
    for family, n in (("II", 2), ("I", 1)):
        c = critical_twist(family, n, "+", circle)
        assert c.admissible and c.double_root and c.force_free
        assert "double root" in c.note and "no force" in c.note
    for n in (3, 4, 5):
        plus, minus = (critical_twist("II", n, r, circle) for r in ROOTS)
        assert plus.admissible and not plus.double_root and not plus.force_free and plus.note == ""
        assert plus.s3 == pytest.approx(-minus.s3, rel=1e-14) and plus.s3 > 0


def test_force_free_critical_twist_of_family_II_n1():
    """s3 = tau0 <=> Q^2 = kappa0^2 + tau0^2 = 1/ell^2 <=> rho0 Q = sin alpha: for family II
    n = 1 at alpha = pi/6, on the '-' root (sqrt(Q^2 - kappa0^2) = tau0)."""
    c = critical_twist("II", 1, "-", np.pi / 6)
    assert c.force_free and "s3 = tau0" in c.note
    assert zeroth_order_loads(c.alpha, c.s3)["f0"] == pytest.approx(0.0, abs=1e-15)
    assert not critical_twist("II", 1, "+", np.pi / 6).force_free


def test_family_III_always_admissible():
    for alpha in np.linspace(0, np.pi / 2, 11):
        for n in (1, 2, 3):
            assert all(critical_twist("III", n, r, alpha).admissible for r in ROOTS)


def test_critical_twists_grid_order_and_single_values():
    grid = critical_twists(["I", "III"], [1, 2], [0.2, 0.7], radius=1.5)
    assert len(grid) == 2 * 2 * 2 * 2
    assert [(c.family, c.mode, c.alpha, c.root) for c in grid[:3]] == [("I", 1, 0.2, "+"), ("I", 1, 0.2, "-"),
                                                                       ("I", 1, 0.7, "+")]
    assert all(c.radius == 1.5 and c.length == pytest.approx(3 * np.pi) for c in grid)
    single = critical_twists("III", 1, 0.4)
    assert [(c.family, c.root) for c in single] == [("III", "+"), ("III", "-")]


@pytest.mark.parametrize("kwargs", [dict(root="x"), dict(family="IV"), dict(mode=0), dict(alpha=2.0),
                                    dict(radius=-1.0)])
def test_critical_twist_rejects_bad_input(kwargs):
    args = dict(family="I", mode=1, root="+", alpha=0.5, radius=1.0) | kwargs
    with pytest.raises(ValueError):
        critical_twist(**args)


# -- loads at the critical twists (Fig. 7 statements, ERRATA E9) --------------------------------

@pytest.mark.parametrize("radius", [1.0, 1.7])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_force_at_the_circle_tends_to_sqrt_rhoQ2_minus_1(n, radius):
    """Fig. 7(a) text (lines 812-818): as the helices tend to the circle, rho0^2 f0 ->
    sqrt((rho0 Q)^2 - 1) (+ root; E9: right), vanishing only for family I n = 1.  The '-'
    root tends to -sqrt(...) (compression).  Approached from alpha < pi/2, as a limit."""
    limit = np.sqrt(n ** 2 - 1.0)
    for delta, tol in ((1e-4, 3e-4), (1e-6, 3e-6)):
        alpha = np.pi / 2 - delta
        for root, sign in (("+", 1), ("-", -1)):
            c = critical_twist("I", n, root, alpha, radius=radius)
            assert radius ** 2 * c.loads()["f0"] == pytest.approx(sign * limit, abs=tol * max(1, limit) + tol)


def test_fig7_line_and_circle_values_of_the_loads():
    """Fig. 7(b)-(d) statements at the line and the circle for the + root (E9, right):
    rho0 j0 = rho0 Q (line), 1 (circle); rho0^2 nu0 = (rho0 Q)^2/(2 chi3) (line),
    (1 - 1/chi3 + (rho0 Q)^2/chi3)/2 (circle); rho0 h0/pi = (rho0 Q)^2/chi3 (line),
    1 - 1/chi3 + (rho0 Q)^2/chi3 (circle).  rho0 = 1.7 shows the statements are scale-free."""
    rho, chi3 = 1.7, 2 / 3
    for family, n in (("I", 2), ("II", 3), ("III", 1), ("III", 2)):
        line = critical_twist(family, n, "+", 0.0, radius=rho, chi3=chi3)
        circle = critical_twist(family, n, "+", np.pi / 2, radius=rho, chi3=chi3)
        R = rho * line.wavenumber
        lo, ci = line.loads(), circle.loads()
        assert rho * lo["j0"] == pytest.approx(R, rel=1e-14)
        assert rho * ci["j0"] == pytest.approx(1.0, rel=1e-14)
        assert rho ** 2 * lo["nu0"] == pytest.approx(R ** 2 / (2 * chi3), rel=1e-14)
        assert rho ** 2 * ci["nu0"] == pytest.approx((1 - 1 / chi3 + R ** 2 / chi3) / 2, rel=1e-14)
        assert rho * lo["h0"] / np.pi == pytest.approx(R ** 2 / chi3, rel=1e-14)
        assert rho * ci["h0"] / np.pi == pytest.approx(1 - 1 / chi3 + R ** 2 / chi3, rel=1e-14)
        assert lo["f0"] == 0.0


def test_intermediate_helices_under_tension_on_the_plus_root_only():
    """Fig. 7(a): f0 > 0 between line and circle on the + root; the - root is mostly in
    compression (E5) -- e.g. family I n = 2 at alpha = 1."""
    for alpha in np.linspace(0.05, np.pi / 2 - 0.05, 12):
        for family, n in (("I", 1), ("I", 2), ("III", 1)):
            assert critical_twist(family, n, "+", alpha).loads()["f0"] > 0
    assert critical_twist("I", 2, "-", 1.0).loads()["f0"] < 0


def test_loads_are_those_of_the_helix(rng):
    """Consistency only: the loads come from Helix, at the critical s3, energy for L."""
    for _ in range(10):
        alpha, radius, chi3 = rng.uniform(0, np.pi / 2), rng.uniform(0.5, 2), rng.uniform(0.5, 1.5)
        c = critical_twist("III", 1, "-", alpha, radius=radius, chi3=chi3, length=5.0)
        h = Helix(alpha, radius, chi3, s3=c.s3)
        assert c.loads() == dict(f0=h.force, j0=h.axial_torque, zeta0=h.zeta, nu0=h.tension, h0=h.energy(5.0))
        assert c.helix() == h
    missing = critical_twist("II", 1, "+", 1.2)
    with pytest.raises(ValueError, match="no real root"):
        missing.loads()


# -- anisotropic rods ---------------------------------------------------------------------------

@pytest.mark.parametrize("radius", [1.0, 0.6])
def test_anisotropic_wavenumbers_and_twist(radius):
    """Sec. VIII: q rho0 = n/2 (I), n/4 (II), x_n/(2 pi) (III); rho0 kappa3 = rho0 q + rho0 tau0;
    s3 = chi3 kappa3 (c3 = 0); the '-' sign is the undertwisted mirror q -> -q."""
    alpha, chi3 = 0.9, 0.8
    tau0 = np.sin(2 * alpha) / (2 * radius)
    for n in (1, 2, 3):
        for family, r in (("I", n / 2), ("II", n / 4), ("III", PUBLISHED_TAN_ROOTS[n - 1] / TWO_PI)):
            for sign, sg in (("+", 1), ("-", -1)):
                a = anisotropic_critical_twist(family, n, sign, alpha, radius=radius, chi3=chi3)
                assert radius * a.q == pytest.approx(sg * r, rel=1e-14)
                assert a.kappa3 == pytest.approx(a.q + tau0, rel=1e-14)
                assert a.s3 == pytest.approx(chi3 * a.kappa3, rel=1e-14)


def test_fig11_statements():
    """Fig. 11 (E10, right): rho0^2 f0 -> chi3 q rho0 at the circle, rho0 j0 = chi3 rho0 q at
    the line; the lowest mode of family II has f0 = 0 at alpha = pi/4 (s3 = tau0, chi3 = 2/3)."""
    rho, chi3 = 1.0, 2 / 3
    for family, n in (("I", 1), ("I", 2), ("II", 3), ("III", 1)):
        circle = anisotropic_critical_twist(family, n, "+", np.pi / 2, radius=rho, chi3=chi3)
        line = anisotropic_critical_twist(family, n, "+", 0.0, radius=rho, chi3=chi3)
        assert rho ** 2 * circle.loads()["f0"] == pytest.approx(chi3 * circle.q * rho, rel=1e-14)
        assert rho * line.loads()["j0"] == pytest.approx(chi3 * rho * line.q, rel=1e-14)
    lowest = anisotropic_critical_twist("II", 1, "+", np.pi / 4, chi3=chi3)
    assert lowest.force_free and "s3 = tau0" in lowest.note


@pytest.mark.parametrize("sign", ROOTS)
def test_anisotropic_resonances_meet_isotropic_critical_twists(sign):
    """D = kappa0^2 - 4q^2 + (s3 - 2 tau0)^2 = 0 (the paper's first-order denominators) exactly
    where the anisotropic twist equals an isotropic critical twist of the same family and mode
    (2|q| is that family's Q).  For chi3 = 2/3 it happens in the lowest modes of I and II, for
    both signs of q, and not for I n = 2, II n = 3 or III."""
    for family, n in (("I", 1), ("II", 1)):
        tilts = anisotropic_resonances(family, n, sign)
        assert len(tilts) == 1 and 0 < tilts[0] < np.pi / 2
        a = anisotropic_critical_twist(family, n, sign, tilts[0])
        assert abs(a.detuning) < 1e-12
        iso = [critical_twist(family, n, r, tilts[0]).s3 for r in ROOTS]
        assert min(abs(a.s3 - s) for s in iso) < 1e-10
        off = anisotropic_critical_twist(family, n, sign, tilts[0] - 0.05)
        assert min(abs(off.s3 - critical_twist(family, n, r, off.alpha).s3) for r in ROOTS
                   if critical_twist(family, n, r, off.alpha).admissible) > 1e-3
    for family, n in (("I", 2), ("II", 3), ("III", 1), ("III", 2)):
        assert len(anisotropic_resonances(family, n, sign)) == 0


def test_anisotropic_rejects_bad_sign():
    with pytest.raises(ValueError):
        anisotropic_critical_twist("I", 1, 1, 0.5)
