"""Continuation: branch points, folds, events, switching and restarts, each found by
continuation (the formulas only check the answers)."""

import dataclasses

import numpy as np
import pytest
from scipy.special import ellipk

from rodbvp.bvp.problem import TRIVIAL_MESSAGE
from rodbvp.cli import main
from rodbvp.continuation import (
    BranchWriter,
    Continuation,
    ContinuationSettings,
    load_solution,
    read_points,
    read_special_points,
    Stop,
)
from rodbvp.continuation import segment as segment_module
from rodbvp.continuation.analysis import null_space
from rodbvp.continuation.arclength import ArclengthProblem
from rodbvp.continuation.events import BP_DEGREE
from rodbvp.continuation.points import BranchScales
from rodbvp.continuation.step import EXACT_STATE_NODES, correct, step_mesh, trivial_corrector
from rodbvp.problems.helix_problems import twisted_ring
from rodbvp.problems.straight_rod import clamped_strip, elastica_load, elastica_pinned, greenhill
from rodbvp.runs.runner import ConfigError, run_config

GREENHILL_CLAMPED = 2 * 4.493409457909064
REQUIRED_COLUMNS = {"branch", "point", "label", "type", "s3", "f", "j", "nu", "energy", "L",
                    "value", "amplitude"}
LOCATION_RTOL = 1e-8


def _bps(folder, branch=1):
    special = read_special_points(folder)
    located = special[(special["type"] == "BP") & (special["branch"] == branch) & (special["status"] == "located")]
    return located["value"].to_numpy()


@pytest.mark.slow
def test_elastica_run(tmp_path):
    """BPs at pi^2, 4 pi^2, 9 pi^2; the switched branch is the elliptic-integral elastica."""
    folder = run_config("continuation_runs/elastica_pinned.toml", out=tmp_path, progress=False)
    points = read_points(folder)
    assert REQUIRED_COLUMNS <= set(points.columns)
    assert REQUIRED_COLUMNS <= set(read_special_points(folder).columns)
    np.testing.assert_allclose(_bps(folder)[:3], np.pi ** 2 * np.array([1, 4, 9]), rtol=LOCATION_RTOL)
    buckled = points[points["branch"] == 2].iloc[1:]
    theta0 = np.abs(buckled["end_rotation"].to_numpy())
    assert theta0.max() > 2.9
    expected = np.array([elastica_load(t) for t in theta0])
    np.testing.assert_allclose(buckled["value"].to_numpy(), expected, rtol=1e-7)
    assert (folder / "bifurcation.png").stat().st_size > 0
    assert "BP" in (folder / "summary.txt").read_text()


@pytest.fixture(scope="module")
def greenhill_runs(tmp_path_factory):
    """Each Greenhill config run once through the CLI, shared by the tests that read it."""
    folders = {}
    for config in ("greenhill_clamped", "greenhill_hinged"):
        folder = tmp_path_factory.mktemp(config)
        assert main(["run", f"continuation_runs/{config}.toml", "--out", str(folder), "--quiet"]) == 0
        folders[config] = folder
    return folders


@pytest.mark.slow
@pytest.mark.parametrize("config, expected", [
    ("greenhill_clamped", GREENHILL_CLAMPED),
    ("greenhill_hinged", 2 * np.pi),
])
def test_greenhill_runs(config, expected, greenhill_runs):
    """The first BP in M L / B = s3 L (L = 1) is a double kernel (the double root of det A)."""
    special = read_special_points(greenhill_runs[config])
    bp = special[special["type"] == "BP"].iloc[0]
    assert bp["s3"] * bp["L"] == pytest.approx(expected, rel=LOCATION_RTOL)
    assert bp["value"] == pytest.approx(expected, rel=LOCATION_RTOL)
    assert bp["kernel_dimension"] == 2


def test_double_kernel_is_located_as_the_double_root_of_the_bp_test(monkeypatch):
    """The isotropic Greenhill rod's first BP, a kernel of dimension two where det A touches zero:
    located by the BP_DEGREE + 1 correctors of one Chebyshev fit of det A (one more should a
    Chebyshev point fall next to the root, and the end point's one at the bound), to 1e-13 of
    the closed form M L / B = 2 x1 (tan x1 = x1).  Brent's minimiser on the V-shaped sigma_min
    took 34 correctors and came out 1.5e-12 off."""
    counted = {"correctors": 0}
    original = segment_module.correct

    def counting(*args, **kwargs):
        counted["correctors"] += 1
        return original(*args, **kwargs)

    monkeypatch.setattr(segment_module, "correct", counting)
    problem, guess = greenhill("clamped", 0.0, nodes=101)
    engine = Continuation(problem, "twist", ContinuationSettings(ds=0.5, ds_max=0.5, max_steps=200, bounds=(-1.0, 9.5)))
    branch = engine.run(engine.start_point(guess))
    bps = branch.of_type("BP")
    assert len(bps) == 1 and bps[0].kernel_dimension == 2
    assert bps[0].parameter == pytest.approx(GREENHILL_CLAMPED, rel=1e-13)
    assert counted["correctors"] <= BP_DEGREE + 3


def test_michell_ring_run(tmp_path):
    """Michell's twisted ring: BPs at chi3 kappa3 rho = sqrt(n^2 - 1), n = 2, 3 (twist =
    kappa3 L = 2 pi sqrt(n^2 - 1) for rho = chi3 = 1), double kernels, found along the
    circle; then the buckled ring from the first."""
    assert main(["run", "continuation_runs/michell_ring.toml", "--out", str(tmp_path), "--quiet"]) == 0
    special = read_special_points(tmp_path)
    bps = special[special["type"] == "BP"]
    np.testing.assert_allclose(bps["value"].to_numpy(), 2 * np.pi * np.sqrt([3.0, 8.0]), rtol=LOCATION_RTOL)
    assert (bps["kernel_dimension"] == 2).all()
    # s3 = chi3 kappa3 at the BP, so chi3 kappa3 rho = s3 for the unit ring
    assert bps["s3"].iloc[0] == pytest.approx(np.sqrt(3.0), rel=LOCATION_RTOL)
    # the buckled ring, switched into the shift-fixed formulation: regular, and every
    # condition of the full formulation (the dropped start orientation too) holds
    points = read_points(tmp_path)
    buckled = points[points["branch"] == 2]
    assert len(buckled) > 10 and buckled["amplitude"].max() > 1.0
    assert not (special[special["branch"] == 2]["type"] == "BP").any()
    # regular all along: sigma_min stays of the order of its values away from the BP
    # (0.009 to 0.54 when measured), nowhere near a zero
    assert buckled["sigma_min"].iloc[1:].min() > 1e-3
    full, _ = twisted_ring(10.0, chi3=1.0)
    for point in buckled["point"]:
        stored = load_solution(tmp_path, 2, int(point))
        unknowns = list(stored["unknowns"])
        problem = full.with_parameters(twist=stored["p"][unknowns.index("twist")])
        residual = problem.bc(stored["y"][:, 0], stored["y"][:, -1], stored["p"][[unknowns.index("nu")]])
        assert np.abs(residual).max() < 1e-7, point


@pytest.mark.slow
def test_fold_is_traversed_and_located_without_bp():
    problem, guess = clamped_strip(0.8, nodes=101)
    engine = Continuation(problem, "angle", ContinuationSettings(ds=0.05, ds_max=0.2, max_steps=40,
                                                                bounds=(-3.0, 3.0), tol=1e-7))
    branch = engine.run(engine.start_point(guess), direction=-1.0)
    folds = branch.of_type("LP")
    assert folds, branch.stop_reason
    assert not branch.of_type("BP")
    values = np.array([pt.parameter for pt in branch.points])
    fold = folds[0].parameter
    assert fold == pytest.approx(values.min(), abs=1e-9)  # the turning point of the parameter
    assert abs(folds[0].tangent[-1]) < 1e-8
    after = values[[i for i, pt in enumerate(branch.points) if pt is folds[0]][0] + 1:]
    assert after[-1] > fold  # traversed: the parameter comes back


def test_user_event_is_located(tmp_path):
    problem, guess = elastica_pinned(12.0, amplitude=0.8, nodes=101)
    rotation = problem.equations.layout.row("psi")
    settings = ContinuationSettings(ds=0.5, ds_max=2.0, max_steps=15, bounds=(10.5, 40.0),
                                    events={"theta0_is_1": lambda sol: abs(sol(np.array([-0.5]))[rotation, 0]) - 1.0})
    engine = Continuation(problem, "P", settings, BranchWriter(tmp_path))
    branch = engine.run(engine.start_point(guess), direction=-1.0)  # theta0 = 1 lies below P = 12
    events = branch.of_type("UZ")
    assert len(events) == 1
    assert events[0].parameter == pytest.approx(elastica_load(1.0), rel=1e-9)
    assert "UZ" in set(read_special_points(tmp_path)["type"])


@pytest.mark.parametrize("bound", [10.6, 9.875])
def test_end_point_lies_on_the_bound_and_on_the_branch(bound):
    """The EP at a bound is the solution at the bound itself (to round-off in the parameter), and
    a point of the buckled elastica: sqrt(P) L = 2 K(m), m = sin^2(theta0 / 2) (Love, sec. 263);
    9.875 lies next to the pitchfork at pi^2, where P is quadratic along the branch."""
    problem, guess = elastica_pinned(12.0, amplitude=0.8, nodes=101)
    rotation = problem.equations.layout.row("psi")
    engine = Continuation(problem, "P", ContinuationSettings(ds=0.7, ds_max=2.0, max_steps=15, bounds=(bound, 40.0)))
    branch = engine.run(engine.start_point(guess), direction=-1.0)
    end = branch.points[-1]
    assert end.type == "EP"
    assert abs(end.parameter - bound) <= 1e-14 * bound
    theta0 = abs(end.solution(np.array([-0.5]))[rotation, 0])
    assert 2 * ellipk(np.sin(0.5 * theta0) ** 2) == pytest.approx(np.sqrt(bound), rel=1e-7)


def test_end_point_where_the_parameter_is_no_coordinate_is_located_along_the_segment(monkeypatch):
    """Where the corrector with the parameter held at the bound fails (a fold there), the EP is
    the root of parameter - bound along the segment instead."""
    from rodbvp.continuation.segment import Segment

    def fold_at_the_bound(self, value):
        raise RuntimeError("singular: a fold at the bound")

    monkeypatch.setattr(Segment, "at_parameter", fold_at_the_bound)
    problem, guess = elastica_pinned(12.0, amplitude=0.8, nodes=101)
    engine = Continuation(problem, "P", ContinuationSettings(ds=0.7, ds_max=2.0, max_steps=15, bounds=(10.6, 40.0)))
    branch = engine.run(engine.start_point(guess), direction=-1.0)
    assert branch.points[-1].type == "EP"
    assert branch.points[-1].parameter == pytest.approx(10.6, rel=1e-9)


class _FlippedSingularVectors:
    """numpy, except that its SVD returns (-U, S, -V^T): as valid a decomposition as LAPACK's."""

    def __getattr__(self, name):
        return getattr(np, name)

    class linalg:
        @staticmethod
        def svd(a, full_matrices=True):
            u, sigma, vt = np.linalg.svd(a, full_matrices=full_matrices)
            return -u, sigma, -vt


def test_bifurcation_direction_does_not_depend_on_the_sign_of_the_singular_vectors(monkeypatch):
    """Sense +1 is one direction whatever sign the SVD gives its singular vectors (LAPACK's
    flips with round-off)."""
    from rodbvp.continuation import switching

    problem, guess = elastica_pinned(1.0, nodes=101)
    engine = Continuation(problem, "P", ContinuationSettings(ds=2.0, ds_max=4.0, max_steps=8, bounds=(0.0, 12.0)))
    branch = engine.run(engine.start_point(guess))
    bp = branch.of_type("BP")[0]
    tangent = switching.branch_tangent(branch, bp)
    direction = switching.bifurcation_direction(bp, tangent, branch.scales, 1)
    assert np.linalg.norm(direction) == pytest.approx(1.0, abs=1e-12) and abs(direction @ tangent) < 1e-8
    monkeypatch.setattr(switching, "np", _FlippedSingularVectors())
    np.testing.assert_allclose(switching.bifurcation_direction(bp, tangent, branch.scales, 1), direction,
                               rtol=0, atol=1e-12)


def test_branch_is_a_data_frame_like_its_table(tmp_path):
    """In memory, branch.frame holds the rows written to points.csv, point by point."""
    problem, guess = elastica_pinned(1.0, nodes=101)
    engine = Continuation(problem, "P", ContinuationSettings(ds=2.0, ds_max=4.0, max_steps=8, bounds=(0.0, 12.0)),
                          BranchWriter(tmp_path))
    branch = engine.run(engine.start_point(guess))
    frame = branch.frame
    assert len(frame) == len(branch.points)
    assert REQUIRED_COLUMNS <= set(frame.columns)
    stored = read_points(tmp_path)
    np.testing.assert_allclose(frame["value"], stored["value"], rtol=1e-14)
    assert list(frame["type"]) == list(stored["type"])
    bp = frame[frame["type"] == "BP"]
    assert bp["value"].iloc[0] == pytest.approx(np.pi ** 2, rel=LOCATION_RTOL)
    assert frame["type"].iloc[-1] == "EP" and frame["value"].iloc[-1] == pytest.approx(12.0)
    without_disk = Continuation(problem, "P", ContinuationSettings(ds=2.0, ds_max=4.0, max_steps=8, bounds=(0.0, 12.0)))
    assert len(without_disk.run(without_disk.start_point(guess)).frame) == len(frame)


@pytest.mark.parametrize("interrupt_after", [3, 6, 11])
def test_interrupted_branch_resumes(tmp_path, interrupt_after):
    """A branch stopped after some steps and resumed writes exactly the tables of an
    uninterrupted run: no row twice, none lost, the BPs and the step sizes as they were."""
    problem, guess = elastica_pinned(1.0, nodes=101)

    def settings(steps):
        return ContinuationSettings(ds=1.0, ds_max=5.0, max_steps=steps, bounds=(0.0, 50.0))

    whole = Continuation(problem, "P", settings(40), BranchWriter(tmp_path / "whole"))
    whole.run(whole.start_point(guess))
    first = Continuation(problem, "P", settings(interrupt_after), BranchWriter(tmp_path / "cut"))
    first.run(first.start_point(guess))
    again = Continuation(problem, "P", settings(40), BranchWriter(tmp_path / "cut"))
    branch = again.resume(tmp_path / "cut")
    for name in ("points.csv", "special_points.csv"):
        assert (tmp_path / "cut" / name).read_text() == (tmp_path / "whole" / name).read_text(), name
    points = read_points(tmp_path / "cut")
    assert list(points["point"]) == list(range(len(points)))
    np.testing.assert_allclose(_bps(tmp_path / "cut")[:2], np.pi ** 2 * np.array([1, 4]), rtol=LOCATION_RTOL)
    assert read_special_points(tmp_path / "cut")["label"].is_unique
    assert branch.stop is Stop.BOUND and "P reached the bound 50" in branch.stop_reason


def test_bad_config_is_refused(tmp_path):
    config = tmp_path / "bad.toml"
    config.write_text('[problem]\nkind = "elastica_pinned"\nload = 1.0\n[continuation]\nparameter = "Q"\n')
    with pytest.raises(ConfigError, match="'Q'"):
        run_config(config, out=tmp_path / "out")
    config.write_text('[problem]\nkind = "noodle"\n[continuation]\nparameter = "P"\n')
    with pytest.raises(ConfigError, match="kind must be one of"):
        run_config(config, out=tmp_path / "out")
    config.write_text('[problem]\nkind = "elastica_pinned"\nload = 1.0\n[continuation]\nparameter = "P"\nstep = 1\n')
    with pytest.raises(ConfigError, match="step"):
        run_config(config, out=tmp_path / "out")
    assert main(["run", str(tmp_path / "missing.toml")]) == 2


@pytest.mark.slow
def test_greenhill_buckled_branch_with_phase_condition(greenhill_runs):
    """Switching onto the buckled Greenhill rod in the phase-fixed formulation: 60 regular
    steps, no spurious branch points, and the dropped condition y(L/2) = 0 holds all along."""
    from rodbvp.problems.straight_rod import greenhill

    folder = greenhill_runs["greenhill_clamped"]
    points = read_points(folder)
    buckled = points[points["branch"] == 2]
    assert len(buckled) == 61
    assert not (buckled["type"] == "BP").any()
    assert buckled["amplitude"].max() > 5.0
    original, _ = greenhill("clamped", 1.0)
    for point in buckled["point"].iloc[::10]:
        data = np.load(folder / "solutions" / f"b2_p{point}.npz")
        full = np.array([data["p"][0], 1.0, data["p"][-1]])
        residual = original.evaluate_bc(data["y"][:, 0], data["y"][:, -1], full)[0]
        assert np.abs(residual).max() < 1e-9


def test_resume_refuses_a_folder_of_another_formulation(tmp_path):
    """A folder written in the material frame cannot be resumed by a twist-free problem
    (the stored states have other rows): a clear error, not a crash."""
    config = tmp_path / "ring.toml"
    body = ('[problem]\nkind = "twisted_ring"\ntwist = 1.0\nchi3 = 1.0\nnodes = 101\n{extra}'
            '[continuation]\nparameter = "twist"\nds = 0.5\nmax_steps = 3\ntol = 1e-6\n')
    config.write_text(body.format(extra="twist_free = false\n"))
    folder = run_config(config, out=tmp_path / "out", progress=False)
    (folder / "summary.json").unlink()  # as if interrupted
    config.write_text(body.format(extra=""))
    with pytest.raises(ConfigError, match="twist_free = false"):
        run_config(config, out=folder, progress=False)


def _straight_elastica_start(trivial=None):
    """The analysed start of the straight pinned elastica at P = 5 (below pi^2), continued in P,
    with the problem's trivial solution replaced by ``trivial`` where given."""
    problem, guess = elastica_pinned(5.0, nodes=41)
    if trivial is not None:
        problem = dataclasses.replace(problem, trivial=trivial)
    engine = Continuation(problem, "P", ContinuationSettings(stay_on_trivial=True))
    start = engine.start_point(guess)
    scales = BranchScales.of(start)
    return engine, engine.analyse(start, None, scales), scales


def test_trivial_corrector_is_the_straight_rod_on_the_arclength_hyperplane():
    """On a branch held to the trivial branch the corrector is the closed-form straight rod at
    the load where the arclength condition holds: it meets that condition to round-off and
    agrees with Newton's corrector of the same step."""
    engine, origin, scales = _straight_elastica_start()
    ds = 0.7
    exact = trivial_corrector(engine.extended, origin, origin.tangent, ds, scales, 1e-8, origin.solution.t)
    newton = correct(engine.extended, origin, origin.tangent, ds, scales, 1e-8, 1000)
    assert exact is not None and exact.closed_form and exact.message == TRIVIAL_MESSAGE and not newton.closed_form
    condition = ArclengthProblem(engine.extended, origin.u, scales.weights * origin.tangent, ds).condition
    u = np.concatenate([exact.y[:, 0], exact.p])
    assert abs(condition(u)) <= 1e-14 * ds
    np.testing.assert_allclose(exact.p, newton.p, rtol=1e-10)
    assert exact.parameters["P"] > 5.0
    assert np.abs(exact(origin.solution.t) - newton(origin.solution.t)).max() <= 1e-10


@pytest.mark.parametrize("error", [1e-2, 1e-6])
def test_a_wrong_trivial_solution_is_refused_and_newton_corrects(error):
    """A closed form that is no solution (a straight rod under a tension ``error`` off) fails the
    trivial corrector's round-off checks, also where it would pass the corrector tolerance's
    (1e-3 at the loosest 1e-6): the trivial corrector gives none, and the step is Newton's."""
    problem, _ = elastica_pinned(5.0, nodes=41)

    def wrong(values):
        right = problem.trivial(values)
        return right._replace(unknowns={"nu": right.unknowns["nu"] * (1 + error)})

    engine, origin, scales = _straight_elastica_start(wrong)
    assert trivial_corrector(engine.extended, origin, origin.tangent, 0.7, scales, 1e-6, origin.solution.t) is None
    step = correct(engine.extended, origin, origin.tangent, 0.7, scales, 1e-8, 1000, trivial=True)
    assert step.converged and not step.closed_form
    assert step.nu == pytest.approx(-step.parameters["P"], rel=1e-10)


def test_the_trivial_corrector_keeps_to_its_step():
    """Along a direction nearly normal to the trivial branch (the buckling mode at Euler's load,
    tilted 1e-3 towards the branch) the arclength condition meets the straight rod only far
    off, at P ~ 700: that root belongs to no step of this length, and the trivial corrector
    gives none."""
    problem, guess = elastica_pinned(np.pi ** 2, nodes=41)
    engine = Continuation(problem, "P", ContinuationSettings(stay_on_trivial=True))
    start = engine.start_point(guess)
    scales = BranchScales.of(start)
    origin = engine.analyse(start, None, scales)
    mode = null_space(origin, scales, 1)[:, 0]
    mode -= (mode @ origin.tangent) * origin.tangent
    direction = mode / np.linalg.norm(mode) + 1e-3 * origin.tangent
    direction /= np.linalg.norm(direction)
    assert trivial_corrector(engine.extended, origin, direction, 0.1, scales, 1e-8, origin.solution.t) is None


def test_a_symmetric_state_is_carried_on_three_nodes_and_a_switch_starts_from_the_base_mesh():
    """The straight elastica (constant Jacobians, affine states) is exact on any mesh: past its
    start on 41 nodes it is carried on EXACT_STATE_NODES, its BPs are Euler's n^2 pi^2 there (the
    test functions are matrix exponentials), and its second BP lies on three nodes.  The branch
    switched there starts from the start's 41 uniform nodes and follows the second buckling mode,
    sqrt(P) L = 4 K(sin(theta0 / 2)) (elliptic integrals)."""
    problem, guess = elastica_pinned(0.0, nodes=41)
    engine = Continuation(problem, "P", ContinuationSettings(ds=2.0, ds_max=5.0, max_steps=40, bounds=(-1.0, 45.0)))
    straight = engine.run(engine.start_point(guess))
    assert straight.points[0].solution.t.size == 41
    assert {point.solution.t.size for point in straight.points[1:]} == {EXACT_STATE_NODES}
    bps = straight.of_type("BP")
    assert np.allclose([bp.parameter for bp in bps], np.pi ** 2 * np.array([1.0, 4.0]), rtol=1e-12, atol=0)
    second = bps[1]
    assert second.solution.t.size == EXACT_STATE_NODES
    tol = engine.settings.tol
    assert step_mesh(second, tol, straight.scales.base_nodes).size == EXACT_STATE_NODES
    assert np.array_equal(step_mesh(second, tol, straight.scales.base_nodes, bounded_growth=False),
                          np.linspace(-0.5, 0.5, 41))
    engine.settings = ContinuationSettings(ds=1.0, ds_max=3.0, max_steps=12, bounds=(0.0, 60.0))
    branch = engine.switch(straight, second, senses=(1.0,))[0]
    assert branch.scales.base_nodes == 41 and not branch.warnings
    frame = branch.frame.iloc[1:]
    rotation = np.abs(frame["end_rotation"].to_numpy())
    second_mode = (4 * ellipk(np.sin(rotation / 2) ** 2)) ** 2
    assert rotation.min() > 0.01 and np.allclose(frame["value"], second_mode, rtol=1e-7, atol=0)
