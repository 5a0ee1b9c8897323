"""The compiled cubic Hermite interpolant against scipy's CubicHermiteSpline (solve_bvp's own
continuous solution) and against cubics, which it reproduces exactly; the quintic one (values,
slopes and second derivatives: the continuous solution at collocation order 6) against scipy's
``BPoly.from_derivatives`` and against quintics."""

import numpy as np
import pytest
from scipy.interpolate import BPoly, CubicHermiteSpline

from rodbvp.bvp.hermite import HermiteInterpolant


@pytest.fixture
def nodes_and_data():
    rng = np.random.default_rng(3)
    t = np.sort(np.concatenate([[-0.5, 0.5], rng.uniform(-0.5, 0.5, 37)]))
    return t, rng.normal(size=(4, t.size)), rng.normal(size=(4, t.size))


@pytest.mark.parametrize("points", ["increasing", "shuffled", "outside"])
def test_values_and_slopes_are_scipys(nodes_and_data, points):
    t, y, slopes = nodes_and_data
    x = np.linspace(-0.5, 0.5, 301)
    if points == "shuffled":
        x = np.random.default_rng(4).permutation(x)
    elif points == "outside":  # scipy extrapolates with the end intervals' cubics
        x = np.array([-0.52, -0.5, 0.5, 0.51, t[5], t[5] - 1e-3])
    reference = CubicHermiteSpline(t, y, slopes, axis=1)
    values, derivatives = HermiteInterpolant(t, y, slopes).with_derivatives(x)
    scale = np.abs(reference(x)).max() + np.abs(reference(x, 1)).max()
    assert np.abs(values - reference(x)).max() <= 1e-13 * scale
    assert np.abs(derivatives - reference(x, 1)).max() <= 1e-13 * scale
    assert np.array_equal(HermiteInterpolant(t, y, slopes)(x), values)


@pytest.mark.parametrize("points", ["increasing", "shuffled", "outside"])
def test_quintic_values_and_slopes_are_scipys(nodes_and_data, points):
    t, y, slopes = nodes_and_data
    curvatures = np.random.default_rng(5).normal(size=y.shape)
    x = np.linspace(-0.5, 0.5, 301)
    if points == "shuffled":
        x = np.random.default_rng(4).permutation(x)
    elif points == "outside":  # both extrapolate with the end intervals' quintics
        x = np.array([-0.52, -0.5, 0.5, 0.51, t[5], t[5] - 1e-3])
    references = [BPoly.from_derivatives(t, np.stack([y[r], slopes[r], curvatures[r]], axis=1)) for r in range(4)]
    expected = np.array([ref(x) for ref in references])
    expected_slopes = np.array([ref(x, 1) for ref in references])
    values, derivatives = HermiteInterpolant(t, y, slopes, curvatures).with_derivatives(x)
    scale = np.abs(expected).max() + np.abs(expected_slopes).max()
    assert np.abs(values - expected).max() <= 1e-12 * scale
    assert np.abs(derivatives - expected_slopes).max() <= 1e-12 * scale


def test_a_quintic_is_reproduced_with_its_derivatives():
    t = np.array([-0.5, -0.3, 0.05, 0.5])
    coefficients = np.array([[1.0, -2.0, 0.5, 3.0, -1.5, 2.0], [0.0, 1.0, 0.0, -4.0, 0.0, 5.0]])

    def quintic(x, derivative=0):
        poly = [np.polynomial.Polynomial(c).deriv(derivative) for c in coefficients]
        return np.array([p(x) for p in poly])

    x = np.linspace(-0.5, 0.5, 41)
    values, derivatives = HermiteInterpolant(t, quintic(t), quintic(t, 1), quintic(t, 2)).with_derivatives(x)
    assert np.abs(values - quintic(x)).max() < 1e-13
    assert np.abs(derivatives - quintic(x, 1)).max() < 1e-12


def test_a_cubic_is_reproduced_with_its_slope():
    t = np.array([-0.5, -0.2, 0.1, 0.5])
    coefficients = np.array([[1.0, -2.0, 0.5, 3.0], [0.0, 1.0, 0.0, -4.0]])  # c0 + c1 x + c2 x^2 + c3 x^3

    def cubic(x, derivative=0):
        poly = [np.polynomial.Polynomial(c).deriv(derivative) for c in coefficients]
        return np.array([p(x) for p in poly])

    x = np.linspace(-0.5, 0.5, 41)
    values, derivatives = HermiteInterpolant(t, cubic(t), cubic(t, 1)).with_derivatives(x)
    assert np.abs(values - cubic(x)).max() < 1e-14
    assert np.abs(derivatives - cubic(x, 1)).max() < 1e-13


def test_shapes_follow_the_points(nodes_and_data):
    t, y, slopes = nodes_and_data
    interpolant = HermiteInterpolant(t, y, slopes)
    assert interpolant(0.1).shape == (4,)
    assert interpolant(np.zeros((2, 3))).shape == (4, 2, 3)
    assert np.allclose(interpolant(t), y, rtol=0, atol=1e-15)


@pytest.mark.parametrize("bad", ["short", "unsorted", "mismatch", "curvatures"])
def test_bad_nodes_are_refused(nodes_and_data, bad):
    t, y, slopes = nodes_and_data
    curvatures = None
    if bad == "short":
        t, y, slopes = t[:1], y[:, :1], slopes[:, :1]
    elif bad == "unsorted":
        t = t[::-1]
    elif bad == "mismatch":
        slopes = slopes[:, :-1]
    else:
        curvatures = slopes[:, :-1]
    with pytest.raises(ValueError):
        HermiteInterpolant(t, y, slopes, curvatures)


def test_points_in_any_order_take_the_intervals_of_increasing_ones(nodes_and_data):
    """Points in increasing order walk the intervals one after another; shuffled, each is found by
    bisection: at the nodes themselves, their neighbouring floats, between nodes and beyond both
    ends, both ways give the same bits (an interval off by one at a node would differ by
    round-off), and scipy's values."""
    t, y, slopes = nodes_and_data
    x = np.unique(np.concatenate([t, 0.5 * (t[1:] + t[:-1]), [-1.0, -0.5 - 1e-12, 0.5 + 1e-12, 2.0],
                                  np.nextafter(t, -np.inf), np.nextafter(t, np.inf)]))
    shuffled = np.random.default_rng(7).permutation(x.size)
    for interpolant in (HermiteInterpolant(t, y, slopes),
                        HermiteInterpolant(t, y, slopes, np.random.default_rng(8).normal(size=y.shape))):
        values, derivatives = interpolant.with_derivatives(x)
        values_shuffled, derivatives_shuffled = interpolant.with_derivatives(x[shuffled])
        assert np.array_equal(values_shuffled, values[:, shuffled])
        assert np.array_equal(derivatives_shuffled, derivatives[:, shuffled])
    reference = CubicHermiteSpline(t, y, slopes, axis=1)
    assert np.abs(HermiteInterpolant(t, y, slopes)(x) - reference(x)).max() <= 1e-13 * np.abs(reference(x)).max()


def test_read_only_points_take_the_compiled_kernel_of_writable_ones(nodes_and_data):
    """Points in a read-only array (the cached check and variational grids) give the values of the
    same points in a writable one, through the one compiled specialisation.  The kernel's own
    signatures are read: a specialisation for read-only points would come from the on-disk cache
    once it has been compiled, and loading it raises no compile event that a public probe could
    see."""
    from rodbvp.bvp.hermite import _evaluate_quintic

    t, y, slopes = nodes_and_data
    interpolant = HermiteInterpolant(t, y, slopes, np.random.default_rng(6).normal(size=y.shape))
    x = np.linspace(-0.5, 0.5, 41)
    writable = interpolant.with_derivatives(x)
    compiled = list(_evaluate_quintic.signatures)
    x.flags.writeable = False
    read_only = interpolant.with_derivatives(x)
    assert all(np.array_equal(a, b) for a, b in zip(writable, read_only))
    assert _evaluate_quintic.signatures == compiled
