"""Continuation along helix branches that does not lie (issue: continuation trust).

The reference is the package's own linearised problem about the exact helix
(:func:`rodbvp.bvp.critical.critical_points_along`: the shooting matrix of the exact helix,
no corrector, no continuation), and the helix's closed-form loads (:class:`Helix`).  Every
critical twist in range must be located by continuation to 1e-8, no branch point may be
labelled where the linearised problem has none, and every stored point must be the helix.
"""

from dataclasses import replace

import numpy as np
import pytest

from rodbvp.bvp.critical import CriticalLocationError, critical_points_along, locate_critical, trivial_linearization
from rodbvp.bvp.locate import CONFIRM_RATIO, chebyshev_roots, double_root, root_on, vanishing
from rodbvp.bvp.solve import Solution, solution_from_states, solve
from rodbvp.continuation import (
    Continuation,
    ContinuationSettings,
    Stop,
)
from rodbvp.continuation.events import BranchPoint
from rodbvp.continuation.analysis import kernel_dimension, null_space
from rodbvp.continuation.points import LOCATED, UNCONFIRMED, BranchScales
from rodbvp.continuation.step import step_offset
from rodbvp.exact.helix import Helix
from rodbvp.exact.predictions import critical_twist
from rodbvp.problems.helix_problems import clamped_helix, force_axis_problem, pinned_helix, twisted_ring
from rodbvp.problems.straight_rod import clamped_strip, elastica_end_rotation, elastica_pinned, greenhill
from rodbvp.runs.runner import ConfigError, run_config

CHI3 = 2 / 3
LENGTH = 2 * np.pi
#: The continuation range of the issue, s3 in [-2.8, 2.8].
S3_RANGE = 2.8
#: Grid spacing in s3 of the linearised reference scan (critical twists lie >= 0.2 apart here).
SCAN_SPACING = 0.05
LOCATION_RTOL = 1e-8
#: Branch points of a branch held to its exact trivial solutions (measured: 1.1e-12 at worst, at
#: alpha = pi/64).
TRIVIAL_LOCATION_RTOL = 1e-11
#: A BP within this relative distance of a reference critical twist is that critical twist.
MATCH_RTOL = 1e-6
#: Stored points are the helix: their loads equal the closed forms to this (relative to the
#: loads' scale; the correctors solve to tol = 1e-8, the checks allow 1e3 tol).
LOADS_RTOL = 1e-6
#: The helix branch keeps a small mesh (the trivial solution is exact on any mesh).
MAX_NODES = 100
SETTINGS = dict(ds=0.1, ds_max=0.5, max_steps=300)


def _twist_of(problem, value):
    """s3 of the helix at the continuation parameter's value (frame problems: twist = kappa3 L)."""
    return value if "s3" in problem.parameters else CHI3 * value / LENGTH


def _reference(problem, parameter, lower, upper):
    scale = 1.0 if parameter == "s3" else LENGTH / CHI3
    values = np.linspace(lower, upper, int((upper - lower) / (SCAN_SPACING * scale)) + 2)
    return np.array([c.value for c in critical_points_along(problem, parameter, values)])


def _check_branch(problem, parameter, branch, reference, alpha):
    """Every reference critical twist located to 1e-8, no other BP, every point the helix."""
    located = np.array([pt.parameter for pt in branch.of_type("BP")])
    assert all(pt.kernel_dimension == 1 for pt in branch.of_type("BP"))
    lo, hi = sorted((branch.points[0].parameter, branch.points[-1].parameter))
    expected = reference[(reference > lo) & (reference < hi)]
    for value in expected:
        errors = np.abs(located - value) / abs(value)
        assert errors.size and errors.min() <= LOCATION_RTOL, (value, located)
    for value in located:
        assert np.abs(expected - value).min() <= MATCH_RTOL * abs(value), f"BP at {value} is no critical twist"
    assert not [w for w in branch.warnings if "BP" in w], branch.warnings
    for point in branch.points:
        sol = point.solution
        helix = Helix(alpha=alpha, chi3=CHI3, s3=_twist_of(problem, point.parameter))
        scale = max(1.0, abs(helix.tension), abs(helix.force), abs(helix.axial_torque))
        assert abs(sol.nu - helix.tension) <= LOADS_RTOL * scale
        assert abs(sol.force - abs(helix.force)) <= LOADS_RTOL * scale
        if abs(helix.force) > 1e-3:
            assert abs(abs(sol.axial_torque) - abs(helix.axial_torque)) <= LOADS_RTOL * scale
        assert sol.t.size <= MAX_NODES


@pytest.fixture(scope="module")
def frame_runs():
    """Clamped (alpha = pi/8, pi/4, pi/64) and pinned (pi/4) helices, continued in the twist
    from 0 in both directions over s3 in [-2.8, 2.8], with their linearised references."""
    runs = {}
    for support, alpha in (("clamped", np.pi / 8), ("clamped", np.pi / 4), ("pinned", np.pi / 4),
                           ("clamped", np.pi / 64)):
        builder = clamped_helix if support == "clamped" else pinned_helix
        problem, guess = builder(Helix(alpha=alpha, chi3=CHI3, s3=0.0))
        bound = S3_RANGE * LENGTH / CHI3
        engine = Continuation(problem, "twist", ContinuationSettings(bounds=(-bound, bound), **SETTINGS))
        start = engine.start_point(guess)
        branches = [engine.run(start, direction=d) for d in (1.0, -1.0)]
        runs[support, alpha] = problem, branches, _reference(problem, "twist", -bound, bound)
    return runs


@pytest.mark.slow
@pytest.mark.parametrize("support, alpha", [("clamped", np.pi / 8), ("clamped", np.pi / 4), ("pinned", np.pi / 4),
                                            ("clamped", np.pi / 64)])
def test_frame_helix_branch_points_are_the_linearised_ones(frame_runs, support, alpha):
    """Both directions: every critical twist of the linearised problem located to 1e-8, none
    labelled where there is none, every stored point the helix, a small mesh.  At alpha = pi/64
    every singular value is small (~kappa0^2): the kernel dimension is still 1."""
    problem, branches, reference = frame_runs[support, alpha]
    assert reference.size >= 4
    for branch in branches:
        assert branch.stop is Stop.BOUND, branch.stop_reason
        _check_branch(problem, "twist", branch, reference, alpha)


@pytest.fixture(scope="module")
def force_axis_runs():
    """Problem (a) at alpha = pi/4 on both sides of s3 = tau0 = 1/2, in both directions."""
    alpha = np.pi / 4
    runs = []
    for s3 in (1.0, 0.0):
        problem, guess = force_axis_problem(Helix(alpha=alpha, chi3=CHI3, s3=s3), "a")
        engine = Continuation(problem, "s3", ContinuationSettings(bounds=(-S3_RANGE, S3_RANGE), **SETTINGS))
        start = engine.start_point(guess)
        side = (0.5, S3_RANGE) if s3 > 0.5 else (-S3_RANGE, 0.5)
        reference = _reference(problem, "s3", *side)
        runs += [(problem, engine.run(start, direction=d), reference) for d in (1.0, -1.0)]
    return runs


@pytest.mark.slow
def test_force_axis_branch_points_on_each_side_of_tau0(force_axis_runs):
    """Problem (a): families I and III on both sides of tau0, located to 1e-8; towards tau0,
    where the force vanishes, the branch ends at the domain's edge with that reason."""
    towards_tau0 = 0
    for problem, branch, reference in force_axis_runs:
        _check_branch(problem, "s3", branch, reference, np.pi / 4)
        if branch.stop is Stop.DOMAIN:
            towards_tau0 += 1
            assert "carries no force" in branch.stop_reason
            assert abs(branch.points[-1].parameter - 0.5) < 0.05
        else:
            assert branch.stop is Stop.BOUND
    assert towards_tau0 == 2
    located = sorted(pt.parameter for _, branch, _ in force_axis_runs for pt in branch.of_type("BP"))
    # families I and III (SPEC section 3): rho0 s3 = 2 rho0 tau0 +- sqrt((rho0 Q)^2 - sin^4 alpha),
    # QL = 2 pi n (I) or tan(QL/2) = QL/2 (III), with L = 2 pi rho0
    x = np.array([4.493409457909064, 7.725251836937707, 10.904121659428899])
    Q = np.concatenate([[1.0, 2.0, 3.0], x / np.pi])
    expected = np.sort(np.concatenate([1 + np.sqrt(Q**2 - 0.25), 1 - np.sqrt(Q**2 - 0.25)]))
    expected = expected[np.abs(expected) < S3_RANGE]
    np.testing.assert_allclose(located, expected, rtol=LOCATION_RTOL)


@pytest.mark.slow
def test_long_steps_do_not_jump_branches():
    """With long steps near the family I/III points (ds_max = 1, max_turn = 0.5 rad, where a
    corrector once landed on a bifurcated branch and a BP was skipped), every stored point is
    still the helix and every critical twist is found."""
    alpha = np.pi / 4
    problem, guess = force_axis_problem(Helix(alpha=alpha, chi3=CHI3, s3=1.0), "a")
    settings = ContinuationSettings(ds=0.3, ds_max=1.0, max_turn=0.5, max_steps=100, bounds=(0.0, S3_RANGE))
    engine = Continuation(problem, "s3", settings)
    branch = engine.run(engine.start_point(guess))
    _check_branch(problem, "s3", branch, _reference(problem, "s3", 0.51, S3_RANGE), alpha)
    assert len(branch.of_type("BP")) == 2


def test_a_jump_to_another_branch_is_seen():
    """A corrector that lands on the buckled elastica from the straight one is far off the
    tangent line, in units of its step: the jump check rejects it (and a step on the same
    branch passes)."""
    load = 1.05 * np.pi ** 2
    problem, straight = elastica_pinned(load, nodes=101)
    _, buckled = elastica_pinned(load, amplitude=elastica_end_rotation(load), nodes=101)
    engine = Continuation(problem, "P", ContinuationSettings())
    start = engine.start_point(straight)
    scales = BranchScales.of(start)
    origin = engine.analyse(start, None, scales)

    def extended_point(guess, value):
        solution = solve(problem.with_parameters(P=value), guess, tol=1e-8)
        assert solution.converged
        full = Solution(engine.extended, solution.t, solution.y, np.append(solution.p, value))
        return engine.analyse(full, origin.tangent, scales)

    jumped = extended_point(buckled, load + 0.01)
    stayed = extended_point(straight, load + 0.01)
    assert jumped.solution.parameters["P"] == stayed.solution.parameters["P"]
    assert np.abs(jumped.solution.y[problem.equations.layout.row("psi")]).max() > 0.1  # buckled
    ds_jump = float(origin.tangent @ scales.scaled(jumped.u - origin.u))
    ds_stay = float(origin.tangent @ scales.scaled(stayed.u - origin.u))
    limit = np.tan(engine.settings.max_turn)
    assert step_offset(origin, jumped, origin.tangent, ds_jump, scales) > 10 * limit
    assert step_offset(origin, stayed, origin.tangent, ds_stay, scales) < 1e-3 * limit


class _FakePoint:
    """A point with given test values (for the confirmation logic alone)."""

    def __init__(self, parameter, bp_test, singular_values):
        self.parameter = parameter
        self.bp_test = bp_test
        self.singular_values = np.asarray(singular_values, dtype=float)
        self.log_determinant = float(np.log(self.singular_values).sum())
        self.kernel_dimension = 0
        self.ds = 0.0

    @property
    def sigma_min(self):
        return float(self.singular_values[-1])

    def determinant(self, log_scale):
        return float(np.sign(self.bp_test) * np.exp(self.log_determinant - log_scale))


class _FakeSegment:
    """A segment on which the BP test flips sign at 0.4 without any singular value vanishing
    (a flipped orientation, a crossing to another branch), or with a genuine zero."""

    length = 1.0
    exact_ends = False

    def __init__(self, genuine):
        self.genuine = genuine

    def at(self, delta):
        sigma = abs(delta - 0.4) if self.genuine else 0.3
        sign = 1.0 if delta > 0.4 else -1.0
        return _FakePoint(1.0 + delta, sign * sigma, [2.0, 1.0, sigma])

    def interpolated(self, nodes, delta):
        return self.at(delta)


@pytest.mark.parametrize("genuine", [True, False])
def test_a_sign_change_without_a_zero_labels_no_bp(genuine):
    """Regression: a BP was labelled where the test function was 1.7e-2, not 0.  Now a sign
    change is confirmed only by a vanishing singular value; otherwise it is kept as
    "unconfirmed", with its numbers, and no point is labelled."""
    segment = _FakeSegment(genuine)
    findings = BranchPoint().locate(segment, None, segment.at(0.0), segment.at(1.0))
    assert len(findings) >= 1
    if genuine:
        assert findings[0].special.status == LOCATED and findings[0].point is not None
        assert findings[0].point.parameter == pytest.approx(1.4, abs=1e-6)
    else:
        assert all(f.special.status == UNCONFIRMED and f.point is None for f in findings)
        assert "not confirmed" in findings[0].special.message and "sigma_min" in findings[0].special.message


def test_vanishing_singular_values_do_not_depend_on_the_scale():
    """Regression: sigma_min / sigma_max < 1e-6 at regular points of a nearly straight helix
    made a simple root look double.  The count compares each singular value with its own
    values at the neighbours, so scaling every singular value changes nothing."""
    located = np.array([3.0, 1e-7, 1e-12])
    neighbours = [np.array([3.1, 1.1e-7, 2e-3]), np.array([2.9, 0.9e-7, 3e-3])]
    for scale in (1.0, 1e-6, 1e-12):
        assert vanishing(scale * located, [scale * n for n in neighbours]) == 1
    assert vanishing(located, [np.array([3.0, 1e-2, 2e-3])] * 2) == 2
    assert CONFIRM_RATIO < 1e-2


def test_a_root_hit_exactly_is_kept():
    """Regression: a corrector solved at the branch point itself fails (its Jacobian is
    singular there), and that failure threw the location away.  A failed evaluation inside a
    sign change is the root, confirmed by the sign change across it."""
    root = 0.3

    def measure(x):
        if abs(x - root) < 1e-11:
            raise RuntimeError("singular Jacobian")
        return x - root

    found = root_on(measure, 0.0, 0.7, xtol=1e-10)
    assert found.x == pytest.approx(root, abs=1e-9)


@pytest.mark.parametrize("measure, expected", [
    (lambda x: (x - 0.3) ** 2 * (1 + x), [0.3]),  # touches zero: the double root
    (lambda x: (x - 0.3) * (x - 0.31) * (1 + x), [0.3, 0.31]),  # crosses twice: two simple roots
    (lambda x: (x - 0.3) ** 2 * np.exp(-4 * x), None),  # a maximum at 0.8 too: not trusted
])
def test_double_root_touches_or_crosses(measure, expected):
    """The dip of a measure positive at both ends, against closed forms: a double root, two
    simple roots close together, or no verdict where its interpolant has a second extremum."""
    found = double_root(measure, 0.0, 1.0, 10, outside=1.0)
    if expected is None:
        assert found is None
        return
    np.testing.assert_allclose(found[0], expected, atol=1e-12)


@pytest.mark.parametrize("root", [0.3, 0.0004, 0.9997])
def test_chebyshev_roots_with_known_ends_take_two_evaluations_fewer(root):
    """A measure known at the interval's ends (the segment's end points where they are its
    correctors) is sampled at the Chebyshev-Lobatto points, ends included: the same root as the
    Chebyshev points give, to 1e-12 (against the closed form of sin(x - root) e^(x/2)), with
    two new evaluations fewer.  A root within CHEBYSHEV_GUARD of an end
    falls back to the Chebyshev points, which keep their distance from it."""
    def counted(known):
        calls = []
        def measure(x):
            if not (known and x in (0.0, 1.0)):
                calls.append(x)
            return np.sin(x - root) * np.exp(0.5 * x)
        return measure, calls
    plain, plain_calls = counted(False)
    lobatto, lobatto_calls = counted(True)
    roots, _, _ = chebyshev_roots(plain, 0.0, 1.0, 10)
    ended, nodes, _ = chebyshev_roots(lobatto, 0.0, 1.0, 10, known_ends=True)
    np.testing.assert_allclose(roots, [root], atol=1e-12)
    np.testing.assert_allclose(ended, [root], atol=1e-12)
    if 0.001 < root < 0.999:
        assert len(lobatto_calls) == len(plain_calls) - 2 and {0.0, 1.0} <= set(nodes)
    else:
        assert len(lobatto_calls) == 9 + len(plain_calls) and 0.0 < nodes.min() and nodes.max() < 1.0


def test_locate_critical_explains_a_bracket_without_a_critical_point():
    """Regression: scipy's "f(a) and f(b) must have different signs" for a monotone bracket,
    and an SVD failure next to the zero of the force, reached the user raw."""
    problem, guess = force_axis_problem(Helix(alpha=np.pi / 4, chi3=CHI3, s3=1.0), "a")
    at = trivial_linearization(problem, "s3", guess[0])
    with pytest.raises(CriticalLocationError, match=r"no sign change.*move or widen the bracket"):
        locate_critical(at, 1.0, 1.5, kernel_dimension=1)
    with pytest.raises(CriticalLocationError, match="no interior minimum|no singular point"):
        locate_critical(at, 1.0, 1.5)
    with pytest.raises(CriticalLocationError, match="no force"):
        locate_critical(at, 0.3, 0.7)
    assert locate_critical(at, 1.5, 2.0).value == pytest.approx((2 + np.sqrt(3)) / 2, rel=1e-12)


def test_only_held_parameters_are_continued(tmp_path):
    """Regression: continuing in nu (an unknown) ended in a traceback and left an empty folder."""
    problem, _ = force_axis_problem(Helix(alpha=np.pi / 4, chi3=CHI3, s3=1.0), "a")
    from rodbvp.continuation import ContinuationError

    with pytest.raises(ContinuationError, match=r"'nu' cannot be continued in \(it is solved for\).*'s3'"):
        Continuation(problem, "nu")
    config = tmp_path / "nu.toml"
    config.write_text('[problem]\nkind = "helix_force_axis"\nalpha = 0.785\ns3 = 1.0\n'
                      '[continuation]\nparameter = "nu"\n')
    with pytest.raises(ConfigError, match="held parameters"):
        run_config(config, out=tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


BUILDERS = {
    "force axis a": lambda: force_axis_problem(Helix(alpha=np.pi / 4, s3=0.3), "a"),
    "force axis b": lambda: force_axis_problem(Helix(alpha=np.pi / 4, s3=0.3), "b"),
    "force axis c": lambda: force_axis_problem(Helix(alpha=np.pi / 4, s3=0.3), "c"),
    "clamped helix": lambda: clamped_helix(Helix(alpha=np.pi / 4, s3=0.3)),
    "pinned helix": lambda: pinned_helix(Helix(alpha=np.pi / 4, s3=0.3)),
    "twisted ring": lambda: twisted_ring(3.0),
    "Greenhill clamped": lambda: greenhill("clamped", 3.0),
    "Greenhill hinged": lambda: greenhill("hinged", 3.0),
    "elastica": lambda: elastica_pinned(5.0),
}


@pytest.mark.parametrize("name", BUILDERS)
def test_default_meshes_hold_the_exact_solution(name):
    """Regression: the exact helix on a builder's default mesh failed the solution checks
    (ODE residual 3e-6 at alpha = pi/4, s3 = 0.3).  Every builder's guess is its exact trivial
    solution and passes the checks as it is."""
    problem, (t, y, p) = BUILDERS[name]()
    solution = solution_from_states(problem, t, y, p)
    assert solution.converged, solution.failure


@pytest.mark.slow
def test_a_location_tolerance_out_of_reach_does_not_end_the_run():
    """Regression: locate_tol = 1e-10 killed a whole run with an uncaught RuntimeError when the
    end point needed more than max_nodes.  Now the branch ends, the points stay, and what could
    not be located is a warning."""
    problem, guess = clamped_strip(0.8, nodes=101)
    settings = ContinuationSettings(ds=0.05, ds_max=0.2, max_steps=40, bounds=(-3.0, 3.0), tol=1e-7,
                                    locate_tol=1e-13, max_nodes=1000)
    engine = Continuation(problem, "angle", settings)
    branch = engine.run(engine.start_point(guess), direction=-1.0)
    assert len(branch.points) > 10
    assert branch.stop in (Stop.BOUND, Stop.MAX_STEPS, Stop.DS_MIN)


def test_start_on_a_bound_continues():
    """A branch that starts on its bound and moves inward is not stopped at once."""
    problem, guess = elastica_pinned(1.0, nodes=101)
    engine = Continuation(problem, "P", ContinuationSettings(ds=1.0, ds_max=5.0, max_steps=3, bounds=(1.0, 50.0)))
    branch = engine.run(engine.start_point(guess))
    assert len(branch.points) == 4 and branch.stop is Stop.MAX_STEPS



def test_a_start_on_a_branch_point_leaves_along_the_helix():
    """Problem (c) at alpha = pi/4 started at s3 = 2 tau0, its double root II n = 1
    (docs/ERRATA.md E13), where the shooting matrix has a kernel plane: the branch says so and
    leaves along the helix (the direction of the plane in which s3 moves), every point with the
    helix's closed-form tension.  With the tangent any unit vector of the plane (set by round-off
    and the Runge-Kutta error) the first step turned by 0.6 rad and the branch ended at ds_min."""
    alpha = np.pi / 4
    s3 = 2 * Helix(alpha=alpha, s3=0.0).torsion
    problem, guess = force_axis_problem(Helix(alpha=alpha, s3=s3), "c")
    engine = Continuation(problem, "s3", ContinuationSettings(ds=0.1, ds_max=0.3, max_steps=6))
    branch = engine.run(engine.start_point(guess))
    assert branch.stop == Stop.MAX_STEPS, branch.stop_reason
    assert any("is a branch point" in warning for warning in branch.warnings)
    assert branch.points[-1].parameter > s3 + 0.5
    for point in branch.points:
        helix = Helix(alpha=alpha, s3=point.parameter)
        assert abs(point.solution.nu - helix.tension) <= LOADS_RTOL * max(1.0, abs(helix.tension))
    # the start's tangent is the helix's: along the first step, not 0.22 rad off it (the
    # kernel's direction of fastest change in s3)
    secant = branch.scales.scaled(branch.points[1].u - branch.points[0].u)
    assert np.arccos(min(1.0, branch.points[0].tangent @ secant / np.linalg.norm(secant))) < 0.02


def test_a_start_next_to_a_branch_point_is_a_regular_start():
    """1e-3 above the double root of test_a_start_on_a_branch_point_leaves_along_the_helix the
    smallest singular value (~1e-5 of the others) lies far above the shooting matrix's error:
    no kernel, no warning, and the tangent is the null vector, which the first step follows."""
    alpha = np.pi / 4
    s3 = 2 * Helix(alpha=alpha, s3=0.0).torsion + 1e-3
    problem, guess = force_axis_problem(Helix(alpha=alpha, s3=s3), "c")
    engine = Continuation(problem, "s3", ContinuationSettings(ds=0.1, ds_max=0.3, max_steps=2))
    branch = engine.run(engine.start_point(guess))
    assert not any("is a branch point" in warning for warning in branch.warnings)
    first, second = branch.points[:2]
    assert np.arccos(min(1.0, first.tangent @ second.tangent)) < 0.05


def test_a_kernel_keeps_the_direction_it_is_given():
    """On a kernel plane (the double root s3 = 2 tau0 of problem (c) at alpha = pi/4) the
    tangent is the projection of the previous tangent onto it: a point re-analysed from its own
    tangent (as the accuracy policy re-analyses a re-solved start) keeps it, where the null
    vector alone is any unit vector of the plane."""
    alpha = np.pi / 4
    problem, guess = force_axis_problem(Helix(alpha=alpha, s3=2 * Helix(alpha=alpha, s3=0.0).torsion), "c")
    engine = Continuation(problem, "s3", ContinuationSettings())
    start = engine.start_point(guess)
    scales = BranchScales.of(start)
    first = engine.analyse(start, None, scales)
    assert kernel_dimension(first.linearization, scales) == 1
    tilted = first.tangent + 0.3 * null_space(first, scales, 1)[:, 0]
    tilted /= np.linalg.norm(tilted)
    again = engine.analyse(start, tilted, scales)
    np.testing.assert_allclose(again.tangent, tilted, atol=1e-8)


def test_nearly_straight_helix_keeps_to_the_helix_under_the_accuracy_policy():
    """Problem (b) at alpha = pi/64 under the default settings (the accuracy policy, whose
    loosest corrector tolerance is 1e-6): ``stay_on_trivial`` holds every point to the helix
    and the branch passes family II's first seven '+' critical twists, each located to
    TRIVIAL_LOCATION_RTOL of the paper's prediction (``eq:ckappa0``): the correctors are the
    exact helices and their test functions exact exponentials.  Newton's correctors, whose
    round-off grows along the mode next to each critical twist, left them 4e-9 to 5e-8 off.
    When the trivial distance allowed was 1e3 tol (1e-3), a step landed on the bifurcated helix
    next to n = 3 (amplitude 4e-4) and the branch ended at s3 = 1.6185 with two of the seven."""
    alpha = np.pi / 64
    helix = Helix(alpha=alpha, chi3=CHI3, s3=0.0990085701647803)
    problem, guess = force_axis_problem(helix, "b")
    engine = Continuation(problem, "s3", ContinuationSettings(ds=0.1, ds_max=0.3, max_steps=80, bounds=(-10.0, 3.6),
                                                              stay_on_trivial=True))
    branch = engine.run(engine.start_point(guess))
    assert branch.stop == Stop.BOUND, branch.stop_reason
    located = np.array([pt.parameter for pt in branch.of_type("BP")])
    predicted = np.array([critical_twist("II", n, "+", alpha, chi3=CHI3).s3 for n in range(1, 8)])
    assert located.size == predicted.size
    np.testing.assert_allclose(located, predicted, rtol=TRIVIAL_LOCATION_RTOL)
    for point in branch.points:  # every stored point is the helix: its tension is the closed form's
        helix = Helix(alpha=alpha, chi3=CHI3, s3=_twist_of(problem, point.parameter))
        assert abs(point.solution.nu - helix.tension) <= LOADS_RTOL * max(1.0, abs(helix.tension))


def test_a_zoomed_fit_keeps_its_points_off_the_root():
    """Problem (b) at alpha = 3 pi / 16 from s3 = 0.512 (the helix sweep of ``rodbvp plots``):
    the degree-10 fit over the step to family II's n = 1 '-' critical twist is not trusted and
    the segment is narrowed around its root.  With 11 points the narrowed interval had its
    middle point on that root, where the corrector is noise (bc residual 1e-7 against 1e-13
    elsewhere), and the BP came out 1.1e-7 from the prediction; the zooms now lay an even
    number of points."""
    alpha = 3 * np.pi / 16
    problem, guess = force_axis_problem(Helix(alpha=alpha, chi3=CHI3, s3=0.5119397662556434), "b")
    engine = Continuation(problem, "s3", ContinuationSettings(ds=0.1, ds_max=0.3, max_steps=10, bounds=(-10.0, 0.7),
                                                              stay_on_trivial=True))
    branch = engine.run(engine.start_point(guess))
    predicted = critical_twist("II", 1, "-", alpha, chi3=CHI3).s3
    located = [pt.parameter for pt in branch.of_type("BP") if abs(pt.parameter - predicted) < 1e-3]
    assert located and abs(located[0] - predicted) <= LOCATION_RTOL * abs(predicted)


def test_trivial_linearization_refuses_a_wrong_closed_form():
    """The trivial states are checked (once): a closed form that does not solve the problem (here
    the helix of another twist given for every twist) is an error naming it, not a linearisation
    about states that solve nothing."""
    problem, guess = force_axis_problem(Helix(alpha=np.pi / 4, chi3=CHI3, s3=1.6), "a")
    wrong = problem.trivial({**problem.parameters, "s3": 2.4})
    at = trivial_linearization(replace(problem, trivial=lambda parameters: wrong), "s3", guess[0])
    with pytest.raises(CriticalLocationError, match=r"trivial solution at s3 = 1.6 does not solve it"):
        at(1.6)
    right = trivial_linearization(problem, "s3", guess[0])
    assert right(1.6).smallest > 0 and right(1.7).smallest > 0
