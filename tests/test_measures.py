"""The shape measures of a branch table's rows (rodbvp.continuation.measures) against the closed
form of the buckled pinned elastica (L = 1, B = 1): with k = sin(theta0 / 2), theta0 the end
rotation, and sqrt(P) = 2 K(k), the angle is sin(psi / 2) = k sn(sqrt(P) s) on s in [-1/2, 1/2],
so that

* the curvature psi' = 2 k sqrt(P) cn(v) (v = sqrt(P) s) peaks at mid-rod, where the first
  integral psi'^2 / 2 + P cos(psi) = P cos(theta0) gives it as 2 sqrt(P) sin(theta0 / 2);
* the centreline is x = (2 k / sqrt(P)) cn(v) and z = (E(am v) + E - (v + K) / 2) 2 / sqrt(P)
  from its first end (z' = cos psi = 1 - 2 k^2 sn^2 v, x' = sin psi), against the straight rod's
  z = s + 1/2 at the same parameters."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import ellipe, ellipeinc, ellipj, ellipk

from rodbvp.bvp.solve import solve
from rodbvp.continuation.measures import AMPLITUDE_POINTS, amplitude, displacement
from rodbvp.problems.straight_rod import elastica_load, elastica_pinned


@pytest.fixture(scope="module", params=[0.5, 1.5, 2.5])
def buckled(request):
    """(end rotation, load, problem, solution) of the buckled pinned elastica."""
    end_rotation = request.param
    load = elastica_load(end_rotation)
    problem, guess = elastica_pinned(load, amplitude=0.9 * end_rotation)
    solution = solve(problem, guess, tol=1e-10)
    assert solution.converged, solution.failure
    return end_rotation, load, problem, solution


def test_the_amplitude_is_the_peak_curvature_of_the_first_integral(buckled) -> None:
    end_rotation, load, problem, solution = buckled
    # the straight rod, the problem's trivial solution, has no curvature
    assert amplitude(solution, problem, None) == pytest.approx(2 * np.sqrt(load) * np.sin(end_rotation / 2), rel=1e-9)


def test_the_displacement_is_the_elliptic_centreline_s_largest_distance_from_the_straight_rod(buckled) -> None:
    end_rotation, load, problem, solution = buckled
    m, root = np.sin(end_rotation / 2) ** 2, np.sqrt(load)
    v = root * np.linspace(-0.5, 0.5, AMPLITUDE_POINTS)
    _, cn, _, am = ellipj(v, m)  # am: the Jacobi amplitude of v
    x = 2 * np.sqrt(m) / root * cn
    z_offset = 2 * (ellipeinc(am, m) + ellipe(m) - v - ellipk(m)) / root
    assert displacement(solution, problem) == pytest.approx(np.hypot(x, z_offset).max(), rel=1e-9)
