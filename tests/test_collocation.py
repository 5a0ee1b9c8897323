"""The fixed-mesh Newton solver against solve_bvp (the same discretisation, solved
independently) and against finite differences of its own residual; the sixth-order collocation
(MIRK6, quintic continuous solution) against finite differences, the exact elastica and the
order it claims."""

import functools

import numpy as np
import pytest
from scipy.integrate import solve_bvp
from scipy.optimize import brentq

from rodbvp.bvp.collocation import newton_on_mesh
from rodbvp.bvp.problem import COLLOCATION_ORDERS, SOLVE_BVP_ORDER, ProblemDefinitionError
from rodbvp.bvp.schemes import CollocationSystem
from rodbvp.bvp.solve import solve
from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import clamped_helix
from rodbvp.problems.straight_rod import elastica_load, elastica_pinned, greenhill

#: The relative step of the central differences, and the agreement they reach with it
#: (truncation ~ step^2, round-off ~ eps / step).
FD_STEP = 1e-6
FD_TOL = 1e-7


def _buckled_elastica():
    problem, guess = elastica_pinned(elastica_load(1.5), amplitude=1.35)
    return problem, solve(problem, guess, tol=1e-6)


def _twisted_helix():
    problem, guess = clamped_helix(Helix(alpha=0.6, radius=1.3, chi3=2 / 3, s3=1.2))
    return problem, solve(problem, guess, tol=1e-6)


def _twisted_rod():
    """Greenhill's clamped rod, its states nudged off the straight rod (13 states with the frame)."""
    problem, (t, y, p) = greenhill("clamped", twist=5.0)
    y = y + 1e-2 * np.cos(np.pi * t)
    return problem, solve(problem, (t, y, p), tol=1e-6)


CASES = {"elastica": _buckled_elastica, "helix": _twisted_helix, "greenhill": _twisted_rod}


@pytest.mark.parametrize("order", COLLOCATION_ORDERS)
@pytest.mark.parametrize("case", CASES)
def test_collocation_jacobian_matches_finite_differences(case, order, rng):
    problem, solution = CASES[case]()
    assert solution.converged, solution.failure
    problem = problem.with_collocation_order(order)
    system = CollocationSystem(problem, solution.t)
    y = solution.y + 1e-3 * rng.standard_normal(solution.y.shape)  # off the solution, all blocks at work
    p = solution.p * (1 + 1e-3)
    jac = system.jacobian(y, p, system.evaluate(y, p)).tocsc().toarray()
    n, m = y.shape
    x = np.concatenate([y.ravel(order="F"), p])
    columns = rng.choice(x.size, size=min(x.size, 60), replace=False)
    for col in np.union1d(columns, np.arange(x.size - p.size, x.size)):  # every parameter column
        step = FD_STEP * (1.0 + abs(x[col]))
        plus, minus = x.copy(), x.copy()
        plus[col] += step
        minus[col] -= step
        res = [system.evaluate(v[:n * m].reshape((n, m), order="F"), v[n * m:]).residual for v in (plus, minus)]
        np.testing.assert_allclose(jac[:, col], (res[0] - res[1]) / (2 * step), atol=FD_TOL * (1 + np.abs(jac).max()))


@pytest.mark.parametrize("case", CASES)
def test_newton_on_mesh_finds_solve_bvps_solution(case, rng):
    """From a perturbed guess on solve_bvp's mesh, Newton on solve_bvp's equations (collocation
    order 4) lands on what solve_bvp itself finds on that mesh at its tightest tolerance, and its
    interval residuals are solve_bvp's."""
    problem, solution = CASES[case]()
    problem = problem.with_collocation_order(SOLVE_BVP_ORDER)
    t = solution.t
    reference = solve_bvp(problem.fun, problem.bc, t, solution.y, solution.p, fun_jac=problem.fun_jac,
                          bc_jac=problem.bc_jac, tol=1e-12, bc_tol=1e-12, max_nodes=t.size)
    assert reference.x.size == t.size
    guess = solution.y * (1 + 1e-4 * rng.standard_normal(solution.y.shape))
    result = newton_on_mesh(problem, t, guess, solution.p)
    assert not result.singular
    scale = 1 + np.abs(reference.y)
    assert np.max(np.abs(result.y - reference.y) / scale) < 1e-11
    np.testing.assert_allclose(result.p, reference.p, rtol=1e-11)
    system = CollocationSystem(problem, t)
    residuals = system.rms_residuals(reference.y, reference.p, system.evaluate(reference.y, reference.p))
    np.testing.assert_allclose(residuals, reference.rms_residuals, rtol=1e-6, atol=1e-15)


@pytest.mark.parametrize("case", CASES)
def test_polish_of_a_converged_corrector_takes_one_factorisation(case):
    """From a converged solution Newton needs one factorisation and ends at round-off: the
    last correction is no larger than round-off's, and one more would change nothing."""
    problem, solution = CASES[case]()
    result = newton_on_mesh(problem, solution.t, solution.y, solution.p)
    assert result.factorizations == 1
    again = newton_on_mesh(problem, solution.t, result.y, result.p)
    scale = 1 + np.abs(result.y)
    assert np.max(np.abs(again.y - result.y) / scale) < 1e-13
    assert np.max(np.abs(result.state.col_res)) < 1e-13 * (1 + np.abs(result.y).max())


def test_refinement_meets_solve_bvps_criterion_and_the_elliptic_solution():
    """From 11 nodes, solve(roundoff=True) refines as solve_bvp does until every interval's RMS
    residual is within tol, and lands on the buckled elastica of the elliptic closed form
    sqrt(P) L = 2 K(sin(theta0 / 2))."""
    load = elastica_load(1.5)
    problem, (t, y, p) = elastica_pinned(load, amplitude=1.35)
    coarse = np.linspace(t[0], t[-1], 11)
    guess = (coarse, np.array([np.interp(coarse, t, row) for row in y]), p)
    tol = 1e-8
    direct = solve(problem, guess, tol=tol, roundoff=True)
    assert direct.converged, direct.failure
    assert "round-off" in direct.message  # solved by Newton on the refined meshes, not solve_bvp
    assert direct.t.size > coarse.size and np.max(direct.rms_residuals) <= tol
    theta0 = abs(direct(np.array([-0.5]))[problem.equations.layout.row("psi"), 0])
    assert elastica_load(theta0) == pytest.approx(load, rel=1e-7)
    reference = solve(problem, guess, tol=tol)  # solve_bvp's own loop
    assert direct.t.size == pytest.approx(reference.t.size, rel=0.2)


@functools.lru_cache(maxsize=None)
def _steep_elastica(load: float = 70.0):
    """(problem, exact theta0, solve_bvp's solution at tol 1e-9: ~4000 nodes, within ~1e-12 of
    the continuous elastica) at the load ``load``."""
    theta0 = brentq(lambda theta: elastica_load(theta) - load, 1e-3, np.pi - 1e-3)
    problem, guess = elastica_pinned(load, amplitude=0.9 * theta0)
    reference = solve(problem, guess, tol=1e-9)
    assert reference.converged, reference.failure
    return problem, theta0, reference


def _elastica_errors(order: int, nodes: int) -> tuple[float, float]:
    """(|theta0 - exact|, max relative error of the continuous solution against the reference of
    :func:`_steep_elastica`) of the buckled elastica on ``nodes`` uniform nodes, in the
    collocation of ``order``."""
    problem, theta0, reference = _steep_elastica()
    t = np.linspace(-0.5, 0.5, nodes)
    sixth = problem.with_collocation_order(order)
    solution = solve(sixth, (t, reference(t), reference.p), tol=1.0, fixed_mesh=True, roundoff=True)
    x = np.linspace(-0.5, 0.5, 2001)
    exact = reference(x)
    continuous = np.max(np.abs(solution(x) - exact) / (1 + np.abs(exact).max(axis=1)[:, None]))
    return abs(abs(solution.y[problem.equations.layout.row("psi"), 0]) - theta0), continuous


def test_sixth_order_collocation_converges_at_sixth_order():
    """The buckled elastica at P = 70 (theta0 = 3.02) in the MIRK6 collocation: the end rotation
    against the elliptic closed form, and the quintic continuous solution everywhere, gain 2^6
    per halving of the mesh (2^5.5 asked), where solve_bvp's gains 2^4."""
    errors = [_elastica_errors(6, nodes) for nodes in (41, 81, 161)]
    for coarse, fine in zip(errors, errors[1:]):
        assert coarse[0] / fine[0] > 2 ** 5.5 and coarse[1] / fine[1] > 2 ** 5.5
    assert errors[-1][0] < 1e-11 and errors[-1][1] < 1e-9
    fourth = [_elastica_errors(4, nodes) for nodes in (81, 161)]
    assert 2 ** 3.5 < fourth[0][1] / fourth[1][1] < 2 ** 4.5
    assert fourth[1][1] > 1e3 * errors[-1][1]


def test_a_collocation_order_must_be_known():
    problem, _ = elastica_pinned(1.0)
    with pytest.raises(ProblemDefinitionError, match="collocation_order"):
        problem.with_collocation_order(5)


@pytest.mark.parametrize("nodes", [41, 81])
def test_the_sixth_order_rms_residual_is_the_mean_square_it_stands_for(nodes):
    """The RMS residual that refines and coarsens order-6 meshes estimates the mean of
    |y' - f|^2 / (1 + |f|)^2 of the quintic continuous solution over each interval, measured by
    a 60-point Gauss-Legendre rule, within a factor two at the steep buckled elastica (0.59 and
    0.50 at 41 and 81 nodes; the five-point rule of order 4 gives 0.40 and 0.29)."""
    problem, theta0, reference = _steep_elastica()
    sixth = problem.with_collocation_order(6)
    t = np.linspace(-0.5, 0.5, nodes)
    result = newton_on_mesh(sixth, t, reference(t), reference.p)
    x, w = np.polynomial.legendre.leggauss(60)
    mid, half = 0.5 * (t[1:] + t[:-1]), 0.5 * np.diff(t)
    points = (mid[None, :] + half[None, :] * x[:, None]).ravel()
    values, slopes = result.continuous.with_derivatives(points)
    f = sixth.fun(points, values, result.p)
    squares = (((slopes - f) / (1 + np.abs(f))) ** 2).sum(axis=0).reshape(x.size, -1)
    dense = np.sqrt(0.5 * (w[:, None] * squares).sum(axis=0))
    ratio = result.rms_residuals / dense
    assert 0.45 < ratio.min() and ratio.max() < 1.05
