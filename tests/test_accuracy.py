"""The accuracy policy: a branch continued at ``accuracy`` has every stored point within it of
the exact branch, and its branch points within 1e-8, at a corrector tolerance the policy
chooses (the pinned elastica, whose buckled branch is known in closed form: sqrt(P) L =
2 K(sin(theta0/2)))."""

import numpy as np
import pytest

from rodbvp.continuation import Continuation, ContinuationSettings
from rodbvp.continuation.accuracy import TIGHTEST_TOL, bisects, coarse_mesh, coarse_meshes, error_estimate
from rodbvp.continuation.arclength import ArclengthProblem
from rodbvp.continuation.step import EXACT_STATE_NODES
from rodbvp.problems.straight_rod import elastica_load, elastica_pinned

#: The pinned elastica's ends touch at this load on its first buckled branch (elliptic
#: integrals: K(k) with 2E(k) = K(k), P = 4 K^2).
ENDS_TOUCH = 21.5490874435
#: theta0 steps of the central difference of log P(theta0).
SLOPE_STEP = 1e-6


def _distance_from_exact(load: float, end_rotation: float) -> float:
    """Relative distance of (theta0, P) from the exact buckled branch, normal to it in the
    (theta0, log P) plane."""
    theta = abs(end_rotation)
    slope = (np.log(elastica_load(theta + SLOPE_STEP)) - np.log(elastica_load(theta - SLOPE_STEP))) / (2 * SLOPE_STEP)
    return abs(load / elastica_load(theta) - 1.0) / np.hypot(1.0, slope)


@pytest.fixture(scope="module", params=[(1e-6, 4), (1e-8, 4), (1e-8, 6)], ids=lambda p: f"{p[0]:g}-order{p[1]}")
def buckled(request):
    accuracy, order = request.param
    problem, guess = elastica_pinned(0.0, nodes=101)
    problem = problem.with_collocation_order(order)
    settings = ContinuationSettings(ds=1.0, ds_max=5.0, max_steps=40, bounds=(-1.0, 50.0), accuracy=accuracy)
    engine = Continuation(problem, "P", settings)
    straight = engine.run(engine.start_point(guess))
    engine.settings = ContinuationSettings(ds=1.0, ds_max=3.0, max_steps=80, bounds=(0.0, 70.0), accuracy=accuracy)
    return accuracy, straight, engine.switch(straight, straight.of_type("BP")[0], senses=(1.0,))[0]


def test_every_stored_point_meets_the_accuracy(buckled):
    accuracy, _, branch = buckled
    frame = branch.frame
    # the regular points off the BP (its theta0 is 0); the located points carry no estimate
    rows = frame[(frame["value"] > np.pi ** 2 + 1e-6) & (frame["type"] == "")]
    assert len(rows) > 20
    distances = [_distance_from_exact(P, theta) for P, theta in zip(rows["value"], rows["end_rotation"])]
    assert max(distances) <= accuracy
    # the estimate is not below the error it estimates by more than a factor two anywhere
    estimates = rows["error"].astype(float).to_numpy()
    assert np.all(estimates >= 0.5 * np.array(distances))
    assert not branch.warnings
    located = frame[frame["type"] != ""]
    assert max(_distance_from_exact(P, theta) for P, theta in zip(located["value"], located["end_rotation"])
               if P > np.pi ** 2 + 1e-6) <= accuracy


def test_the_tolerance_follows_the_accuracy(buckled):
    """The tolerance is chosen, not fixed: it stays at tol on the straight rod (exact on any
    mesh) and settles, on the buckled branch, where the error meets the accuracy; at collocation
    order 6 the loosest tolerance already meets 1e-8 there, on meshes a fraction of order 4's."""
    accuracy, straight, branch = buckled
    loosest = straight.frame["tol"].astype(float)
    assert (loosest[straight.frame["type"] == ""] == ContinuationSettings().tol).all()
    tols = branch.frame["tol"].astype(float)
    assert TIGHTEST_TOL <= tols.min() and tols.max() <= ContinuationSettings().tol
    nodes = max(point.solution.t.size for point in branch.points)
    if branch.points[0].solution.problem.collocation_order == 6:
        assert tols.min() > accuracy and nodes < 150
    elif accuracy < ContinuationSettings().tol:  # asked for more than the loosest corrector gives
        assert tols.nunique() > 1 and tols.min() < ContinuationSettings().tol and nodes > 300


def test_states_exact_on_every_mesh_are_not_estimated(buckled):
    """The straight rod has constant Jacobians and an affine interpolant: its points are given
    error 0 without the coarse-mesh estimate, which would only find round-off there (computed
    here for every such point); the buckled rod is no such state and keeps its estimates."""
    accuracy, straight, branch = buckled
    regular = [pt for pt in straight.points if not pt.type]
    assert len(regular) > 5
    for point in regular:
        assert point.linearization.constant_coefficients and point.error == 0.0
        itself = ArclengthProblem(point.solution.problem, point.u, straight.scales.weights * point.tangent, 0.0)
        assert error_estimate(itself, point.solution, straight.scales, point.tol) <= 1e-14
    moved = [pt for pt in branch.points if not pt.type and pt.parameter > np.pi ** 2 + 1e-6]
    assert moved and not any(pt.linearization.constant_coefficients for pt in moved)
    assert all(pt.error > 0.0 for pt in moved)


def test_branch_points_within_1e8(buckled):
    accuracy, straight, branch = buckled
    euler = np.pi ** 2 * np.array([1.0, 4.0])
    assert np.allclose([bp.parameter for bp in straight.of_type("BP")], euler, rtol=1e-8, atol=0)
    touching = [bp.parameter for bp in branch.of_type("BP")]
    assert len(touching) == 1 and touching[0] == pytest.approx(ENDS_TOUCH, rel=1e-8)


def test_fixed_tolerance_without_adapt_tol():
    problem, guess = elastica_pinned(0.0, nodes=101)
    settings = ContinuationSettings(ds=1.0, ds_max=5.0, max_steps=5, tol=1e-7, adapt_tol=False)
    engine = Continuation(problem, "P", settings)
    frame = engine.run(engine.start_point(guess)).frame
    assert set(frame["tol"]) == {1e-7} and set(frame["error"]) == {""}


@pytest.mark.parametrize("nodes", [5, 6, 41])
def test_coarse_mesh_keeps_both_ends(nodes):
    t = np.linspace(-0.5, 0.5, nodes)
    coarse = coarse_mesh(t)
    assert coarse[0] == t[0] and coarse[-1] == t[-1] and np.all(np.isin(coarse, t))
    assert coarse.size == (nodes + 1) // 2 + (nodes % 2 == 0)


def _switched_from_straight(nodes: int, accuracy: float, **buckled) -> tuple:
    """(the straight pinned elastica from P = 0 past its first BP on a uniform mesh of ``nodes``,
    the branch switched there in the sense +1 under ``buckled`` settings)."""
    problem, guess = elastica_pinned(0.0, nodes=nodes)
    engine = Continuation(problem, "P", ContinuationSettings(ds=1.0, ds_max=5.0, max_steps=10, bounds=(-1.0, 12.0),
                                                               accuracy=accuracy))
    straight = engine.run(engine.start_point(guess))
    engine.settings = ContinuationSettings(accuracy=accuracy, **buckled)
    return straight, engine.switch(straight, straight.of_type("BP")[0], senses=(1.0,))[0]


@pytest.mark.parametrize("nodes", [3, 5])
def test_a_branch_switched_from_a_coarse_mesh_refines_at_its_first_step(nodes):
    """The straight elastica is exact on a mesh of three nodes, and its BP is located on it;
    the buckled branch's first step must resolve the bifurcation mode (a half sine), which that
    mesh carries at 3-5 points.  Its corrector refines as far as max_nodes: the branch reaches
    its bound with every point within the accuracy of the elliptic solution, its first step at
    the ds asked for (with the mesh growth of later steps, at most twofold, it was halved eleven
    times at 5 nodes, and at 3 nodes the branch ended at ds_min), and it takes as many steps
    as the branch switched from a mesh of 101 nodes.  Past its start the straight rod is carried
    on three nodes whatever its start's mesh (step_mesh), and the branch switched off its BP starts
    from the start's mesh."""
    accuracy = 1e-8
    buckled = dict(ds=1.0, ds_max=3.0, max_steps=40, bounds=(0.0, 30.0))
    straight, branch = _switched_from_straight(nodes, accuracy, **buckled)
    assert straight.points[0].solution.t.size == nodes
    assert {point.solution.t.size for point in straight.points[1:]} == {EXACT_STATE_NODES}
    assert branch.stop.name == "BOUND" and not branch.warnings
    assert branch.points[1].solution.t.size >= nodes
    straight_101, reference = _switched_from_straight(101, accuracy, **buckled)
    assert {point.solution.t.size for point in straight_101.points[1:]} == {EXACT_STATE_NODES}
    assert reference.points[1].solution.t.size >= 101
    assert branch.points[1].ds == 1.0 and len(branch.points) <= len(reference.points) + 1
    frame = branch.frame
    rows = frame[frame["value"] > np.pi ** 2 + 1e-6]
    assert max(_distance_from_exact(P, theta) for P, theta in zip(rows["value"], rows["end_rotation"])) <= accuracy


@pytest.mark.parametrize("nodes", [3, 101])
def test_a_long_first_step_of_a_switched_branch_stays_on_its_branch(nodes):
    """A first step of ds = 20 from the pinned elastica's first BP: its corrector, free to refine
    the mesh, converged on the third buckling mode (P = 89.4 = 9 P(theta0), 8 off the first
    mode's branch).  It is rejected for landing off the plane of the BP's kernel, and the step is
    halved until it lands on the first mode's branch (the elliptic solution, to the accuracy)."""
    accuracy = 1e-8
    _, branch = _switched_from_straight(nodes, accuracy, ds=20.0, ds_max=20.0, max_steps=1, bounds=(0.0, 1e4))
    first = branch.frame.iloc[1]
    assert branch.points[1].ds < 20.0
    assert _distance_from_exact(first["value"], first["end_rotation"]) <= accuracy


def test_an_unpaired_mesh_is_estimated_against_both_of_its_halves():
    """A mesh that bisects its every other node (a linspace, or one with every interval cut) is
    compared with that one alone; one refined in a single interval is not its bisection there,
    and its other nodes (both ends added) are a second coarse mesh."""
    uniform = np.linspace(-0.5, 0.5, 11)
    assert [m.size for m in coarse_meshes(uniform)] == [6]
    refined = np.sort(np.append(uniform, 0.5 * (uniform[3] + uniform[4])))
    even, odd = coarse_meshes(refined)
    assert not bisects(refined, even)
    for mesh in (even, odd):
        assert mesh[0] == refined[0] and mesh[-1] == refined[-1] and np.all(np.isin(mesh, refined))
    assert np.array_equal(np.union1d(even, odd), refined)
