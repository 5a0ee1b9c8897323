"""Near each branch point the computed bifurcated helix is the paper's first-order solution:
the null mode of the problem at the located twist, fitted, against ``crhophiz`` and the
families' shapes (``eq:rhophiz12``, ``eq:rhophizII`` and family III's)."""

import numpy as np
import pytest

from rodbvp.continuation import Continuation, ContinuationSettings
from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import force_axis_problem
from rodbvp.tables.families import exponent_wavenumber, family_mode
from rodbvp.tables.first_order import first_order_comparison

ALPHA = np.pi / 4
#: The issue's bar for the first-order shapes (they come out at ~1e-9).
SHAPE_RTOL = 1e-3


def _modes(kind, s3, direction, upper):
    """(s3, family, mode, comparison) for every BP found by continuation along the helix."""
    problem, guess = force_axis_problem(Helix(alpha=ALPHA, s3=s3), kind)
    settings = ContinuationSettings(ds=0.1, ds_max=0.3, max_steps=80, bounds=(-upper, upper), stay_on_trivial=True)
    engine = Continuation(problem, "s3", settings)
    branch = engine.run(engine.start_point(guess), direction=direction)
    out = []
    for bp in branch.of_type("BP"):
        _, _, vt = np.linalg.svd(bp.linearization.matrix[:, :-1])  # the mode at fixed twist
        parameters = bp.solution.parameters
        Q = exponent_wavenumber(engine.extended, parameters)
        helix = Helix(alpha=ALPHA, s3=bp.parameter)
        comparison = first_order_comparison(engine.extended, parameters, bp.linearization,
                                            np.append(vt[-1], 0.0), helix, Q)
        family, mode, _ = family_mode(kind, Q, parameters["L"], "")
        out.append((bp.parameter, family, mode, comparison, helix))
    return out


@pytest.fixture(scope="module")
def problem_a():
    return _modes("a", 1.0, 1.0, 3.5) + _modes("a", 0.0, -1.0, 2.5)


@pytest.fixture(scope="module")
def problem_c():
    return _modes("c", 1.0, 1.0, 3.5) + _modes("c", 0.0, -1.0, 2.0)


def test_shapes_of_problem_a_are_families_one_and_three(problem_a):
    """rho, phi, z oscillate with the curvature as c_rho0, c_phi0 / Q, c_z0 / Q say; the phase
    is Q s0 = 0 (family I, eq:rhophiz12) or -pi/2 (family III); the wavenumber is Q."""
    assert len(problem_a) >= 8
    for s3, family, mode, comparison, helix in problem_a:
        assert max(comparison.relative_errors().values()) <= SHAPE_RTOL, (s3, comparison)
        assert comparison.fit_residual <= SHAPE_RTOL
        expected = 0.0 if family == "I" else np.pi / 2
        assert abs(abs(comparison.phase) - expected) <= SHAPE_RTOL, (s3, family, comparison.phase)
        Q = comparison.wavenumber
        assert Q ** 2 == pytest.approx(helix.curvature ** 2 + (2 * helix.torsion - s3) ** 2, rel=1e-9)


def test_family_three_amplitude_relation(problem_a):
    """Family III: kappa_M = csc^2(alpha) rho0^2 f0^2 rho_0(1) / (1 - cos(QL/2)), with
    rho_0(1) the radius change at the middle (the ends are held)."""
    found = 0
    for s3, family, mode, comparison, helix in problem_a:
        if family != "III":
            continue
        found += 1
        QL = comparison.wavenumber * 2 * np.pi * helix.radius
        expected = (1 - np.cos(QL / 2)) * np.sin(ALPHA) ** 2 / (helix.radius ** 2 * helix.force ** 2)
        assert comparison.rho_middle == pytest.approx(expected, rel=SHAPE_RTOL)
        assert abs(comparison.rho_end) <= 1e-6 * abs(comparison.rho_middle)
    assert found >= 3


def test_shapes_of_problem_c_are_family_two(problem_c):
    """Problem (c): the phase is 0 for odd n and -pi/2 for even n (eq:rhophizII), and the radius
    at the ends follows kappa_M = (-1)^((n-1)/2) or (-1)^(n/2) csc^2(alpha) rho0^2 f0^2 rho_b(1)."""
    assert len(problem_c) >= 8
    for s3, family, mode, comparison, helix in problem_c:
        assert family == "II"
        assert max(comparison.relative_errors().values()) <= SHAPE_RTOL, (s3, comparison)
        expected = 0.0 if mode % 2 else np.pi / 2
        assert abs(abs(comparison.phase) - expected) <= SHAPE_RTOL, (s3, mode, comparison.phase)
        sign = (-1.0) ** ((mode - 1) // 2) if mode % 2 else (-1.0) ** (mode // 2)
        expected_end = sign * np.sin(ALPHA) ** 2 / (helix.radius ** 2 * helix.force ** 2)
        assert comparison.rho_end == pytest.approx(expected_end, rel=SHAPE_RTOL), (s3, mode)


@pytest.mark.parametrize("family, mode", [("I", 1), ("II", 2), ("III", 1)])
def test_first_order_shapes_drawn_are_the_papers(family, mode):
    """The displacement of the centreline that the families' figures draw (null mode of the
    linearised problem, mapped through the centreline reconstruction) is, about the force
    axis, a single wavenumber Q in rho and z with |delta rho| / |delta z| = |c_rho0 Q / c_z0|
    (``crhophiz``: rho_(1) = c_rho0 kappa_(1), z_(1)' = c_z0 kappa_(1))."""
    from rodbvp.tables.families import FAMILY_PROBLEM, first_order_mode
    from rodbvp.tables.first_order import paper_coefficients

    points = 401
    helix, displacement, located = first_order_mode(FAMILY_PROBLEM[family], family, mode, ALPHA, points=points)
    assert (located.family, located.mode) == (family, mode)
    x, y, z = helix
    radius = np.hypot(x, y)
    assert np.allclose(radius, 1.0, rtol=1e-12)  # the axis is z
    s = (z - z[0]) / np.cos(ALPHA)  # the helix climbs cos(alpha) per unit length
    Q = located.wavenumber
    basis = np.column_stack([np.ones_like(s), s, np.cos(Q * s), np.sin(Q * s)])
    amplitudes = []
    for component in ((x * displacement[0] + y * displacement[1]) / radius, displacement[2]):
        c, *_ = np.linalg.lstsq(basis, component, rcond=None)
        amplitude = np.hypot(c[2], c[3])
        assert np.abs(basis @ c - component).max() < 1e-6 * amplitude
        amplitudes.append(amplitude)
    c_rho, _, c_z = paper_coefficients(Helix(alpha=ALPHA, s3=located.s3))
    assert amplitudes[0] / amplitudes[1] == pytest.approx(abs(c_rho * Q / c_z), rel=1e-7)
