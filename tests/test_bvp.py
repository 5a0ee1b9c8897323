"""BVP layer: end conditions, the checked solve wrapper, the linearised problem."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import ellipe, ellipk

from rodbvp.bc import conditions as C
from rodbvp.bvp.critical import locate_critical
from rodbvp.bvp.critical import critical_points_along
from rodbvp.bvp.linearized import DEFAULT_STEPS, MIN_STEPS, StepsError, constant_jacobians, linearize, sign_fixed
from rodbvp.bvp.problem import SOLVE_BVP_ORDER, BoundaryValueProblem, ProblemDefinitionError
from rodbvp.bvp.solve import (
    CHECK_POINTS_PER_INTERVAL,
    ConvergenceError,
    Solution,
    check_grid_on,
    solution_from_states,
    solve,
)
from rodbvp.energy.models import anisotropic_kirchhoff, isotropic_kirchhoff
from rodbvp.equations.layout import LayoutError, StateLayout
from rodbvp.equations.system import RodEquations
from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import (
    clamped_helix,
    force_axis_problem,
    pinned_helix,
    twisted_ring,
)
from rodbvp.problems.straight_rod import elastica_load, elastica_pinned, greenhill

GREENHILL_CLAMPED = 2 * 4.493409457909064  # twice the first positive root of tan x = x
CURVATURE_TOL = 1e-8
BUILDERS = {
    "clamped": clamped_helix,
    "pinned": pinned_helix,
    "a": lambda h: force_axis_problem(h, "a"),
    "b": lambda h: force_axis_problem(h, "b"),
    "c": lambda h: force_axis_problem(h, "c"),
}


@pytest.mark.parametrize("support", BUILDERS)
@pytest.mark.parametrize("alpha, s3", [(0.6, 1.2), (1.1, -0.4)])
def test_helix_recovered_from_perturbed_guess(support, alpha, s3, rng):
    helix = Helix(alpha=alpha, radius=1.3, chi3=2 / 3, s3=s3)
    problem, (t, y, p) = BUILDERS[support](helix)
    guess = y.copy()
    guess[:5] *= rng.uniform(1.1, 1.2)  # curvatures 10-20 % off
    if support in ("a", "b", "c"):
        guess[2] = y[2]  # the cylindrical formulation is fragile in kappa3 (see notes)
    solution = solve(problem, (t, guess, 1.1 * p), tol=1e-10)
    assert solution.converged, solution.failure
    np.testing.assert_allclose(solution(t)[:5], y[:5], atol=CURVATURE_TOL)
    assert solution.nu == pytest.approx(helix.tension, abs=1e-10)
    assert solution.force == pytest.approx(abs(helix.force), abs=1e-10)
    assert abs(solution.axial_torque) == pytest.approx(helix.axial_torque, abs=1e-10)
    assert solution.energy == pytest.approx(helix.energy(), rel=1e-9)
    assert solution.s3 == pytest.approx(helix.s3, abs=1e-10)


@pytest.mark.parametrize("end_rotation", [0.5, 1.5, 2.5])
def test_pinned_elastica_matches_elliptic_solution(end_rotation):
    """sqrt(P) L = 2 K(k), k = sin(theta0 / 2), to 1e-8 in P; the elastic energy (1/2) int
    theta'^2 ds = 4 sqrt(P) (E(k) - (1 - k^2) K(k)) (theta' = 2 k sqrt(P) cos(phi) with
    sin(theta / 2) = k sin(phi)) and |F| = P, integrated by the check grid's quadrature."""
    load = elastica_load(end_rotation)
    problem, guess = elastica_pinned(load, amplitude=0.9 * end_rotation)
    solution = solve(problem, guess, tol=1e-10)
    assert solution.converged, solution.failure
    theta0 = abs(solution(np.array([-0.5]))[problem.equations.layout.row("psi"), 0])
    assert theta0 == pytest.approx(end_rotation, rel=1e-3)  # the buckled, not the straight state
    assert elastica_load(theta0) == pytest.approx(load, rel=1e-8)
    m = np.sin(end_rotation / 2) ** 2
    assert solution.energy == pytest.approx(4 * np.sqrt(load) * (ellipe(m) - (1 - m) * ellipk(m)), rel=1e-10)
    assert solution.force == pytest.approx(load, rel=1e-10)


@pytest.mark.parametrize("order", [4, 6])
def test_a_problem_without_unknowns_is_solved(order):
    """The pinned elastica with the tension held at its value on the elliptic solution (no
    unknown parameter, the load condition dropped) goes through solve_bvp's path, whose
    callbacks then take no p, and comes out at the elliptic end rotation."""
    end_rotation = 1.5
    buckled, guess = elastica_pinned(elastica_load(end_rotation), amplitude=1.35)
    reference = solve(buckled, guess, tol=1e-10)
    conditions = (C.value("kappa2", "start", 0.0) + C.value("kappa2", "end", 0.0) + C.value("x", "start", 0.0)
                  + C.value("z", "start", 0.0) + C.value("x", "end", 0.0))
    held = BoundaryValueProblem(buckled.equations, conditions, {"nu": float(reference.p[0]), "L": 1.0}, unknowns=(),
                                name="elastica at its tension", collocation_order=order)
    t = np.linspace(-0.5, 0.5, 5)
    solution = solve(held, (t, reference(t), np.zeros(0)), tol=1e-8)
    assert solution.converged, solution.failure
    assert solution.p.size == 0
    assert abs(solution.y[held.equations.layout.row("psi"), 0]) == pytest.approx(end_rotation, rel=1e-7)


def test_a_continuous_solution_of_other_states_is_refused():
    problem, guess = elastica_pinned(elastica_load(1.5), amplitude=1.35)
    problem = problem.with_collocation_order(SOLVE_BVP_ORDER)
    solution = solve(problem, guess, tol=1e-6)
    other = Solution(problem, solution.t[::2], solution.y[:, ::2], solution.p)
    with pytest.raises(ValueError, match="not one of these states"):
        Solution(problem, solution.t, solution.y, solution.p, continuous=other._interpolant)
    with pytest.raises(ValueError, match="collocation order 6"):
        Solution(problem.with_collocation_order(6), solution.t, solution.y, solution.p,
                 continuous=solution._interpolant)


def test_a_solution_carries_the_node_jacobians_of_its_own_states():
    """The node Jacobians a solution keeps (the quintic interpolant's curvatures and the
    linearisation's constancy test share one evaluation) are the equations' Jacobians at its
    final nodal states, to the last bit: after Newton from a guess far enough off for its chord
    iterations (whose factorisation is of an earlier iterate), and for states given as they are."""
    problem, guess = elastica_pinned(elastica_load(1.5), amplitude=1.35)
    solution = solve(problem, guess, tol=1e-8)
    assert solution.converged and solution.jacobians is not None
    for kept, fresh in zip(solution.jacobians, problem.fun_jac(solution.t, solution.y, solution.p)):
        np.testing.assert_array_equal(kept, fresh)
    given = Solution(problem, solution.t, solution.y, solution.p)
    for kept, fresh in zip(given.node_jacobians(), problem.fun_jac(solution.t, solution.y, solution.p)):
        np.testing.assert_array_equal(kept, fresh)


def test_wrong_condition_count_is_refused():
    equations = RodEquations(isotropic_kirchhoff(), StateLayout(cylindrical=True))
    with pytest.raises(ProblemDefinitionError, match=r"7 states \+ 1 unknown.*need 8.*7 are given"):
        BoundaryValueProblem(equations, C.value("kappa1", "start", 0.0) * 7, {"nu": 0.0, "L": 1.0})


def test_unknown_target_parameter_is_refused():
    equations = RodEquations(isotropic_kirchhoff(), StateLayout())
    conditions = C.axial_twist("twist") + C.value("kappa1", "start", 0.0) * 5
    with pytest.raises(ProblemDefinitionError, match="twist"):
        BoundaryValueProblem(equations, conditions, {"nu": 0.0, "L": 1.0})


def test_frame_conditions_need_a_frame_layout():
    equations = RodEquations(isotropic_kirchhoff(), StateLayout())
    with pytest.raises(ProblemDefinitionError, match="frame=True"):
        BoundaryValueProblem(equations, C.quaternion_norm() + C.value("kappa1", "start", 0.0) * 5,
                             {"nu": 0.0, "L": 1.0})


def test_planar_layout_refuses_non_planar_energy():
    with pytest.raises(LayoutError, match="planar"):
        RodEquations(anisotropic_kirchhoff(c3=0.2), StateLayout(planar=True))


def _all_kinds_problem(twist_free: bool = False, frame_rate: float = 0.0, helical_rate: float = 0.0):
    """A problem touching every condition kind, constant, parameter and linear targets
    (counts need not be physical here); a twist-free layout needs a rotationally symmetric
    energy and carries theta."""
    if twist_free:
        energy = isotropic_kirchhoff(chi3=0.8, c3=0.2)
    else:
        energy = anisotropic_kirchhoff(chi2=1.3, chi3=0.8, chi13=0.1)
    layout = StateLayout(cylindrical=True, frame=True, twist_free=twist_free, frame_rate=frame_rate,
                         helical_rate=helical_rate)
    reference = (0.3, -0.5, 0.7, 0.4)
    conditions = (C.value("kappa1", "start", 0.1) + C.difference("phi", 0.3) + C.axial_twist("s3")
                  + C.position("end", (0.0, 1.0, 2.0), axes=("y",))
                  + C.force_magnitude(C.Linear("s3", 0.7, -0.2), "end")
                  + C.axial_torque("s3")
                  + C.radius("end", 1.0) + C.radial_rate("start") + C.quaternion_norm("end")
                  + C.orientation("end", (0.9, 0.1, 0.2, 0.3), components=(2,))
                  + C.end_rotation(C.Linear("twist", 1.3, 0.4), "start", reference)
                  + C.rotation_about_axis(C.Linear("twist", -0.6, 0.2), "end", reference)
                  + C.spatial_force("x", 0.1, "end") + C.spatial_torque("z", "start", "s3")
                  + C.spatial_torque("y", "end", C.Linear("s3", -1.1, 0.3))
                  + C.hold_parameter("nu", 0.2))
    if twist_free:
        conditions += C.value("theta", "start", 0.0)
    params = {"nu": 0.3, "L": 2.0, "s3": 0.4, "twist": 0.7}
    return BoundaryValueProblem(RodEquations(energy, layout), conditions, params,
                                unknowns=("nu", "s3", "twist", "L"))


@pytest.mark.parametrize("twist_free, frame_rate, helical_rate",
                         [(False, 0.0, 0.0), (True, 0.0, 0.0), (True, 0.45, 0.0), (True, 0.45, 0.7), (False, 0.0, 0.7)])
def test_bc_jacobian_matches_finite_differences(twist_free, frame_rate, helical_rate, rng):
    """Every condition kind, with L an unknown (a helical layout's end turn depends on it)."""
    problem = _all_kinds_problem(twist_free, frame_rate, helical_rate)
    n = problem.equations.layout.n
    ya, yb = rng.normal(scale=0.7, size=n), rng.normal(scale=0.7, size=n)
    p = np.array([0.3, 0.4, 0.7, 2.0])
    ja, jb, jp = problem.bc_jac(ya, yb, p)
    h = 1e-6
    fa = np.array([(problem.bc(ya + h * e, yb, p) - problem.bc(ya - h * e, yb, p)) / (2 * h) for e in np.eye(n)]).T
    fb = np.array([(problem.bc(ya, yb + h * e, p) - problem.bc(ya, yb - h * e, p)) / (2 * h) for e in np.eye(n)]).T
    fp = np.array([(problem.bc(ya, yb, p + h * e) - problem.bc(ya, yb, p - h * e)) / (2 * h) for e in np.eye(4)]).T
    for analytic, fd in ((ja, fa), (jb, fb), (jp, fp)):
        np.testing.assert_allclose(analytic, fd, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(fd).max()))


def test_planar_conditions_jacobian(rng):
    problem, (t, y, p) = elastica_pinned(12.0, amplitude=1.0)
    ya, yb = y[:, 0] + 0.1 * rng.normal(size=5), y[:, -1] + 0.1 * rng.normal(size=5)
    ja, jb, jp = problem.bc_jac(ya, yb, p)
    h = 1e-6
    fa = np.array([(problem.bc(ya + h * e, yb, p) - problem.bc(ya - h * e, yb, p)) / (2 * h) for e in np.eye(5)]).T
    np.testing.assert_allclose(ja, fa, atol=1e-7)


def test_shooting_matrix_matches_finite_differences():
    """The variational integration equals differences of IVP shots from perturbed data."""
    helix = Helix(alpha=0.8, radius=1.0, chi3=0.7, s3=0.9)
    problem, (t, y, p) = clamped_helix(helix)
    solution = solution_from_states(problem, t, y, p)
    lin = linearize(solution)
    n = problem.equations.layout.n

    def shoot(y0, params):
        sol = solve_ivp(lambda tt, yy: problem.fun(tt, yy[:, None], params)[:, 0], (-0.5, 0.5), y0,
                        method="DOP853", rtol=1e-12, atol=1e-12)
        return problem.bc(y0, sol.y[:, -1], params)

    h = 1e-6
    columns = []
    for j in range(n + 1):
        e = np.zeros(n + 1)
        e[j] = h
        columns.append((shoot(y[:, 0] + e[:n], p + e[n:]) - shoot(y[:, 0] - e[:n], p - e[n:])) / (2 * h))
    np.testing.assert_allclose(lin.matrix, np.array(columns).T, atol=1e-6 * np.abs(lin.matrix).max())



class _SmoothCurve(Solution):
    """States given by a function of t (``curve``), not by their interpolant: the variational
    equations along a smooth curve that is no solution, so that the Runge-Kutta integration
    shows its order (along a cubic interpolant, C1 at its nodes, it does not)."""

    def __init__(self, problem, t, p, curve):
        self.curve = curve
        super().__init__(problem, t, curve(t), p)

    def __call__(self, t):
        return self.curve(np.atleast_1d(t))


def _helix_and_bent_curve():
    """The clamped helix (constant Jacobians in its frame) and a smooth curve that is not constant:
    the helix's states plus 5 % of their size times sin(2 pi t)."""
    problem, (t, y, p) = clamped_helix(Helix(alpha=0.8, radius=1.0, chi3=0.7, s3=0.9))
    helix = solution_from_states(problem, t, y, p)
    trivial = problem.trivial(helix.parameters)
    size = np.abs(y).max(axis=1, keepdims=True)
    bent = _SmoothCurve(problem, t, p, lambda tt: trivial.states(tt) + 0.05 * np.sin(2 * np.pi * tt) * size)
    return helix, bent


def _variational_matrix(solution):
    """The shooting matrix from an independent DOP853 integration of X' = A X + B along ``solution``."""
    problem, p = solution.problem, solution.p
    n, k = problem.equations.layout.n, p.size

    def variational(tt, x):
        jac_y, jac_p = problem.fun_jac(np.array([tt]), solution(np.array([tt])), p)
        X = jac_y[:, :, 0] @ x.reshape(n, n + k)
        X[:, n:] += jac_p[:, :, 0]
        return X.ravel()

    start = np.hstack([np.eye(n), np.zeros((n, k))]).ravel()
    end = solve_ivp(variational, (-0.5, 0.5), start, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
    X = end.reshape(n, n + k)
    ja, jb, jp = problem.bc_jac(solution.y[:, 0], solution.y[:, -1], p)
    return np.hstack([ja + jb @ X[:, :n], jb @ X[:, n:] + jp])


@pytest.mark.parametrize("which", ["helix", "bent"])
def test_linearised_solution_between_the_steps_is_the_variational_solution(which, rng):
    """Linearization.perturbation off the grid (the exponential's on the helix, the Runge-Kutta
    solution's on the bent curve) against an independent DOP853 integration of the variational
    equations X' = A X + B along the same states."""
    solution = dict(zip(["helix", "bent"], _helix_and_bent_curve()))[which]
    problem, p = solution.problem, solution.p
    lin = linearize(solution, record=True)
    assert (lin.propagator is not None) == (which == "helix")
    n, k = problem.equations.layout.n, p.size
    direction = rng.standard_normal(n + k)

    def variational(tt, x):
        jac_y, jac_p = problem.fun_jac(np.array([tt]), solution(np.array([tt])), p)
        return jac_y[:, :, 0] @ x + jac_p[:, :, 0] @ direction[n:]

    reference = solve_ivp(variational, (-0.5, 0.5), direction[:n], method="DOP853", rtol=1e-12, atol=1e-12,
                          dense_output=True)
    between = np.sort(np.concatenate([[-0.5, 0.5], rng.uniform(-0.5, 0.5, 200)]))
    expected = reference.sol(between)
    np.testing.assert_allclose(lin.perturbation(direction, between), expected, atol=1e-9 * np.abs(expected).max())


def test_extrapolated_shooting_matrix_converges_at_fifth_order():
    """The shooting matrix (Runge-Kutta with N and N/2 steps, extrapolated) along a curve whose
    Jacobians vary, against the one from an independent DOP853 integration of X' = A X + B: its
    error falls by about 2^5 per halving of the step (2^4 for the classical scheme alone)."""
    _, bent = _helix_and_bent_curve()
    assert constant_jacobians(bent) is None
    reference = _variational_matrix(bent)
    errors = [np.abs(linearize(bent, steps).matrix - reference).max() for steps in (16, 32, 64)]
    assert errors[-1] <= 1e-7 * np.abs(reference).max()
    for coarse, fine in zip(errors, errors[1:]):
        assert coarse / fine >= 2 ** 4.5, errors


def test_constant_jacobians_give_the_exact_exponential():
    """Along the helix, whose Jacobians are constant in its frame, the shooting matrix is the
    matrix exponential's: it agrees with DOP853 to that integration's tolerance however few the
    steps (four Runge-Kutta steps, extrapolated, are 2.2e-2 off; sixteen 4.7e-5), and its error
    estimate is round-off."""
    helix, _ = _helix_and_bent_curve()
    assert constant_jacobians(helix) is not None
    reference = _variational_matrix(helix)
    scale = np.abs(reference).max()
    for steps in (MIN_STEPS, 16, DEFAULT_STEPS):
        lin = linearize(helix, steps)
        assert np.abs(lin.matrix - reference).max() <= 1e-11 * scale
        assert np.linalg.norm(lin.truncation) <= 1e-12 * scale


def test_variational_steps_must_be_even():
    """Odd steps are refused where they are given, also by the critical-point scan (whose
    trials' ValueErrors mean "undefined here": odd steps had made every point unconfirmed)."""
    problem, (t, y, p) = clamped_helix(Helix(alpha=0.8, radius=1.0, chi3=0.7, s3=0.9))
    with pytest.raises(StepsError, match="even"):
        linearize(solution_from_states(problem, t, y, p), steps=15)
    helix_problem, guess = force_axis_problem(Helix(alpha=np.pi / 4, chi3=2 / 3, s3=1.0), "a")
    with pytest.raises(StepsError, match="even"):
        critical_points_along(helix_problem, "s3", np.linspace(1.5, 2.0, 5), guess[0], steps=1001)


def test_sign_fixed_null_vectors_do_not_depend_on_their_computed_sign(rng):
    """A null vector and its negative (LAPACK returns either) get one sign: the largest
    component positive, for vectors and for fields (a displacement of the centreline)."""
    for shape in ((7,), (3, 11)):
        vector = rng.standard_normal(shape)
        fixed = sign_fixed(vector)
        np.testing.assert_array_equal(fixed, sign_fixed(-vector))
        assert fixed.ravel()[np.argmax(np.abs(fixed))] > 0
        np.testing.assert_array_equal(np.abs(fixed), np.abs(vector))


def test_sign_fixed_ties_between_mirrored_components_are_decided_by_position():
    """An antisymmetric mode's two largest components are equal and opposite but for round-off:
    whichever of them round-off makes the larger, the first of the pair is made positive."""
    mode = np.sin(2 * np.pi * np.linspace(-0.5, 0.5, 41))  # antisymmetric: -0.5 .. 0.5
    for bump in (1e-13, -1e-13):
        bumped = mode.copy()
        bumped[np.argmax(mode)] *= 1 + bump
        for signed in (bumped, -bumped):
            fixed = sign_fixed(signed)
            assert fixed[np.argmax(np.abs(mode) >= np.abs(mode).max() * (1 - 1e-9))] > 0


def test_exact_states_that_are_no_solution_are_flagged():
    helix = Helix(alpha=0.8, radius=1.0, chi3=0.7, s3=0.9)
    problem, (t, y, p) = clamped_helix(helix, nodes=401)
    assert solution_from_states(problem, t, y, p).converged
    bad = solution_from_states(problem, t, y, p + 0.1)
    assert not bad.converged and "ode_residual" in bad.failure


def test_check_grid_integrates_polynomials_exactly_on_a_graded_mesh(rng):
    """The check grid holds the nodes at every (CHECK_POINTS_PER_INTERVAL + 1)-th place and
    the Gauss-Legendre points of each interval between them; its quadrature over [-1/2, 1/2]
    is exact for polynomials of degree 2 CHECK_POINTS_PER_INTERVAL - 1 (numpy's integral of
    the polynomial), on each of two graded meshes of one size asked for in turn (the grids are
    kept per mesh)."""
    stride = CHECK_POINTS_PER_INTERVAL + 1
    # two meshes of one size, each asked for twice: the grids are kept per mesh, not per size
    meshes = [np.concatenate([[-0.5], np.sort(rng.uniform(-0.5, 0.5, 17) ** 3 * 0.5), [0.5]]) for _ in range(2)]
    for t in meshes + meshes:
        grid, weights = check_grid_on(t)
        np.testing.assert_array_equal(grid[::stride], t)
        assert np.all(np.diff(grid) > 0) and np.all(weights[::stride] == 0)
        assert not (grid.flags.writeable or weights.flags.writeable)  # shared by every solution on the mesh
        for degree in range(2 * CHECK_POINTS_PER_INTERVAL):
            poly = np.polynomial.Polynomial(rng.normal(size=degree + 1))
            exact = poly.integ()(0.5) - poly.integ()(-0.5)
            assert weights @ poly(grid) == pytest.approx(exact, rel=1e-13, abs=1e-14)


@pytest.mark.parametrize("node", [1, 2, 1999, 2000, 3999])
def test_check_sees_a_bad_node_on_a_mesh_finer_than_any_fixed_grid(node):
    """On a uniform mesh of 4001 nodes, one node's states 1e-6 off the exact helix: the cubic
    interpolant's ODE residual is ~1e-6 / h next to it and zero at the nodes.  The check's grid
    has points inside every interval, so it fails the states (a fixed grid of 2001 points, as
    before, put its residual points on the mesh's odd nodes and its observables on the even
    ones, and passed the odd nodes' errors)."""
    helix = Helix(alpha=0.8, radius=1.0, chi3=0.7, s3=0.9)
    problem, (t, y, p) = clamped_helix(helix, nodes=4001)
    assert solution_from_states(problem, t, y, p).converged
    bad = y.copy()
    bad[:, node] += 1e-6
    flagged = solution_from_states(problem, t, bad, p)
    assert not flagged.converged and "ode_residual" in flagged.failure


@pytest.mark.parametrize("order", [4, 6])
def test_check_tolerates_roundoff_on_tiny_intervals_and_still_sees_a_bad_node(order):
    """The exact helix (affine states in its frame) on a mesh with 50 intervals of 1e-9: the
    interpolant's derivative there carries the states' round-off over h, 6.7e-7 (order 4) and
    2.5e-6 (order 6) against the check's 1e-7 at tol = 1e-10, and the check used to fail the
    exact states.  A node in the cluster 1e-12 off (a residual of ~1e-3) still fails."""
    helix = Helix(alpha=0.8, radius=1.0, chi3=0.7, s3=0.9)
    problem, (t, y, p) = clamped_helix(helix, nodes=11)
    problem = problem.with_collocation_order(order)
    cluster = 0.123 + 1e-9 * np.arange(51)
    mesh = np.sort(np.concatenate([t, cluster]))
    states = solution_from_states(problem, t, y, p)(mesh)  # the line through the exact states
    assert solution_from_states(problem, mesh, states, p, tol=1e-10).converged
    bad = states.copy()
    bad[:, np.searchsorted(mesh, cluster[25])] += 1e-12
    flagged = solution_from_states(problem, mesh, bad, p, tol=1e-10)
    assert not flagged.converged and "ode_residual" in flagged.failure


def test_failure_is_reported_with_advice():
    helix = Helix(alpha=0.6, radius=1.0, chi3=2 / 3, s3=1.2)
    problem, (t, y, p) = force_axis_problem(helix, "a", nodes=11)
    with pytest.raises(ConvergenceError, match="Try"):
        solve(problem, (t, 3 * y, p), tol=1e-10, max_nodes=30, raise_on_failure=True)


def _greenhill_linearization(support):
    def at(x):
        problem, (t, y, p) = greenhill(support, x, chi3=1.0, nodes=401)
        return linearize(solution_from_states(problem, t, y, p))
    return at


@pytest.mark.parametrize("support, bracket, expected", [
    ("clamped", (8.5, 9.5), GREENHILL_CLAMPED),
    ("hinged", (6.0, 6.5), 2 * np.pi),
])
def test_greenhill_critical_twist(support, bracket, expected):
    """M L / B where both smallest singular values vanish (a double kernel: no sign change)."""
    point = locate_critical(_greenhill_linearization(support), *bracket)
    assert point.value == pytest.approx(expected, rel=1e-8)
    assert point.kernel_dimension == 2 and point.kind == "double"


def test_greenhill_regular_below_critical():
    lin = _greenhill_linearization("clamped")(5.0)
    assert lin.smallest > 1e-3 * lin.singular_values[0]


@pytest.mark.parametrize("twist_free", [True, False])
def test_twisted_ring_phase_condition_keeps_closure(twist_free):
    """The ring's x closure, replaced by the phase condition, still holds at solutions."""
    problem, (t, y, p) = twisted_ring(3.0, chi3=1.0, nodes=201, twist_free=twist_free)
    assert "Delta X" not in [c.label for c in problem.conditions]
    lin = linearize(solution_from_states(problem, t, y, p))
    assert lin.smallest > 1e-3 * lin.singular_values[0]
    guess = y.copy()
    guess[0] += 0.2 * np.sin(4 * np.pi * (t + 0.5))
    solution = solve(problem, (t, guess, p), tol=1e-6)
    assert solution.converged, solution.failure
    X = problem.equations.layout.row("X")
    assert abs(solution.y[X, -1] - solution.y[X, 0]) < 1e-9


def test_twist_free_ring_is_the_material_frame_ring():
    """Both formulations of the twisted ring give one rod: the same material-frame states
    (curvatures, frame, centreline) and the same loads."""
    guess_shift = 0.05
    solutions = {}
    for twist_free in (False, True):
        problem, (t, y, p) = twisted_ring(4.0, chi3=0.8, nodes=201, twist_free=twist_free)
        guess = y.copy()
        guess[problem.equations.layout.rows("kappa1", "kappa2")] *= 1 + guess_shift
        solution = solve(problem, (t, guess, p), tol=1e-8)
        assert solution.converged, solution.failure
        solutions[twist_free] = solution
    t = np.linspace(-0.5, 0.5, 101)
    material, free = solutions[False], solutions[True]
    layout, converted = free.problem.equations.layout.material_states(free(t))
    assert layout == material.problem.equations.layout
    np.testing.assert_allclose(converted, material(t), atol=1e-8)
    for key in ("f", "nu", "energy", "s3"):
        assert free.loads()[key] == pytest.approx(material.loads()[key], rel=1e-8, abs=1e-10)


def test_twist_free_layout_refuses_anisotropic_energy():
    with pytest.raises(LayoutError, match="twist_free=False"):
        RodEquations(anisotropic_kirchhoff(chi2=1.2), StateLayout(frame=True, twist_free=True))


def test_shift_fixed_ring_makes_michells_point_simple():
    """With the starting point fixed (fix_shift) the circle stays regular away from
    Michell's twist and its double kernel there becomes simple."""
    michell = 2 * np.pi * np.sqrt(3.0)
    for twist, singular in ((10.0, 0), (michell, 1)):
        problem, (t, y, p) = twisted_ring(twist, chi3=1.0, nodes=201, fix_shift=True)
        sigma = linearize(solution_from_states(problem, t, y, p)).singular_values
        assert int(np.sum(sigma < 1e-9 * sigma[0])) == singular
        assert sigma[-1 - singular] > 1e-3 * sigma[0]


def test_states_of_another_layout_are_refused():
    equations = RodEquations(isotropic_kirchhoff(), StateLayout(frame=True, twist_free=True))
    with pytest.raises(ValueError, match="do not fit the layout"):
        equations.rhs(np.zeros((12, 5)), 0.0)


def test_quaternion_differences_are_refused_in_a_twist_free_layout():
    equations = RodEquations(isotropic_kirchhoff(), StateLayout(frame=True, twist_free=True))
    conditions = (C.position("start") + C.quaternion_norm("start") + C.orientation("start")
                  + C.closed() + C.value("theta", "start", 0.0))
    with pytest.raises(ProblemDefinitionError, match="end_rotation"):
        BoundaryValueProblem(equations, conditions, {"nu": 0.0, "L": 1.0})


@pytest.mark.parametrize("alpha", [1e-3, 1e-2, np.pi / 64])
def test_nearly_straight_helices_in_the_frame_layout_count_as_constant(alpha):
    """The exact clamped and pinned helices at small tilts have constant Jacobians: q0 is 0 with
    2e-16 of round-off against a row size that shrinks with alpha, which is measured against
    the largest state (they were refused below alpha = 0.028)."""
    for builder in (clamped_helix, pinned_helix):
        problem, (t, y, p) = builder(Helix(alpha=alpha, radius=1.0, chi3=0.7, s3=0.9))
        assert constant_jacobians(solution_from_states(problem, t, y, p)) is not None
