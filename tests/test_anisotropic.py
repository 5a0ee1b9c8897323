"""Anisotropic rods (``Sec:Anisorods``): chi2 = k2/k1 as a continuable parameter with exact
Jacobian columns, the anisotropic force-axis helix problems, and the convergence of their
located special points as eps = chi2 - 1 -> 0 (docs/ANISOTROPIC.md)."""

import numpy as np
import pytest

from rodbvp.bc import conditions as C
from rodbvp.bvp.problem import BoundaryValueProblem
from rodbvp.bvp.solve import solve
from rodbvp.continuation import Continuation, ContinuationSettings
from rodbvp.energy.models import anisotropic_kirchhoff, isotropic_kirchhoff
from rodbvp.equations.layout import StateLayout
from rodbvp.equations.system import RodEquations
from rodbvp.exact.helix import Helix
from rodbvp.exact.predictions import anisotropic_critical_twist, critical_twist
from rodbvp.problems.anisotropic_helix import (
    CHI2,
    anisotropic_force_axis_problem,
    phase_degenerate_twist,
    solve_isotropic_start,
    switch_on_anisotropy,
)

FD_STEP = 1e-6
JAC_RTOL = 1e-6
ALPHA = np.pi / 4
CHI3 = 2.0 / 3.0


def _energy_kinds_problem(twist_free: bool) -> BoundaryValueProblem:
    """Every condition kind that measures loads (torques, forces, |F|, J, rho, rho', spatial
    force and torque), with the energy parameters as unknowns (counts need not be physical)."""
    if twist_free:
        energy, unknowns = isotropic_kirchhoff(chi3=0.8, c3=0.2), ("nu", "chi3")
    else:
        energy, unknowns = anisotropic_kirchhoff(chi2=1.3, chi3=0.8, c2=0.1, chi13=0.1), ("nu", "chi2", "chi3", "chi13")
    layout = StateLayout(cylindrical=True, frame=True, twist_free=twist_free)
    conditions = (C.axial_twist("s3") + C.intrinsic_torque(1, "end", 0.2)
                  + C.force_magnitude(C.Linear("s3", 0.7, -0.2), "end") + C.axial_torque("s3")
                  + C.radius("end", 1.0) + C.radial_rate("start") + C.quaternion_norm("end")
                  + C.spatial_force("x", 0.1, "end") + C.spatial_torque("z", "start", "s3")
                  + C.spatial_torque("y", "end", C.Linear("s3", -1.1, 0.3)) + C.value("kappa1", "start", 0.1)
                  + C.difference("phi", 0.3) + C.position("end", (0.0, 1.0, 2.0)))
    conditions += C.value("theta", "start", 0.0) if twist_free else C.value("kappa2", "end", 0.4)
    padding = iter(layout.names)
    while len(conditions) < layout.n + len(unknowns):
        conditions += C.value(next(padding), "end", 0.1)
    parameters = {"nu": 0.3, "L": 2.0, "s3": 0.4, **{name: energy.linear[name].value + 0.1 for name in unknowns[1:]}}
    return BoundaryValueProblem(RodEquations(energy, layout), conditions, parameters, unknowns=unknowns)


@pytest.mark.parametrize("twist_free", [False, True])
def test_bc_jacobian_in_energy_parameters(twist_free, rng):
    """The end conditions that see the loads depend on the energy parameters (S_2 = chi2 kappa_2,
    ...): their exact columns against central differences, with the states' columns."""
    problem = _energy_kinds_problem(twist_free)
    n, k = problem.equations.layout.n, len(problem.unknowns)
    ya, yb = rng.normal(scale=0.7, size=n), rng.normal(scale=0.7, size=n)
    p = problem.full_parameters()[problem.unknown_index]
    ja, jb, jp = problem.bc_jac(ya, yb, p)
    fa = np.array([(problem.bc(ya + FD_STEP * e, yb, p) - problem.bc(ya - FD_STEP * e, yb, p)) / (2 * FD_STEP)
                   for e in np.eye(n)]).T
    fp = np.array([(problem.bc(ya, yb, p + FD_STEP * e) - problem.bc(ya, yb, p - FD_STEP * e)) / (2 * FD_STEP)
                   for e in np.eye(k)]).T
    assert np.abs(fp[:, 1:]).max() > 1e-2, "the loads must depend on the energy parameters"
    for analytic, fd in ((ja, fa), (jp, fp)):
        np.testing.assert_allclose(analytic, fd, rtol=JAC_RTOL, atol=JAC_RTOL * max(1.0, np.abs(fd).max()))


def test_fun_jac_column_of_chi2(rng):
    """The problem's df/dp has the exact column of chi2 when it is an unknown (as in a
    continuation in chi2), and the rhs is evaluated at the problem's chi2."""
    problem, (t, y, p) = anisotropic_force_axis_problem(Helix(alpha=ALPHA, chi3=CHI3, s3=1.2), "a", chi2=1.3)
    extended = problem.with_unknowns(("nu", CHI2), free_dimension=1)
    y = y + 0.05 * rng.normal(size=y.shape)
    pu = np.array([p[0], 1.3])
    _, jac_p = extended.fun_jac(t, y, pu)
    for col in range(2):
        step = np.zeros(2)
        step[col] = FD_STEP
        fd = (extended.fun(t, y, pu + step) - extended.fun(t, y, pu - step)) / (2 * FD_STEP)
        np.testing.assert_allclose(jac_p[:, col], fd, rtol=JAC_RTOL, atol=JAC_RTOL * np.abs(fd).max())
    assert np.abs(extended.fun(t, y, pu) - extended.fun(t, y, np.array([p[0], 1.0]))).max() > 1e-3


@pytest.mark.parametrize("kind", ["a", "b", "c"])
@pytest.mark.parametrize("phase", ["start", "symmetric"])
def test_isotropic_limit_is_the_helix(kind, phase):
    """At chi2 = 1 the anisotropic problem is the isotropic one in the material frame: the
    phased helix solves it, its linearisation is regular away from the critical twists."""
    helix = Helix(alpha=ALPHA, chi3=CHI3, s3=1.2)
    problem, guess = anisotropic_force_axis_problem(helix, kind, phase=phase)
    solution = solve_isotropic_start(problem, guess, tol=1e-8)
    assert abs(solution.nu - helix.tension) < 1e-8
    obs = solution.check_grid_observables()
    np.testing.assert_allclose(obs["S3"], helix.s3, atol=1e-9)


def test_continuation_in_chi2_leaves_the_helix():
    """Continue problem (a) in chi2 from the isotropic helix at fixed s3(-L/2): s3 is no longer
    constant along the rod (eq:k3paniso), the first integrals still are, and every point
    passes the solution checks at its own chi2."""
    problem, guess = anisotropic_force_axis_problem(Helix(alpha=ALPHA, chi3=CHI3, s3=1.2), "a")
    settings = ContinuationSettings(ds=0.1, ds_max=0.2, max_steps=10, bounds=(0.5, 1.2), tol=1e-7)
    engine = Continuation(problem, CHI2, settings)
    branch = engine.run(engine.start_point(guess))
    assert branch.points[-1].parameter == pytest.approx(1.2, abs=1e-9)
    assert not branch.of_type("BP") and not branch.of_type("LP")
    last = branch.points[-1].solution
    assert last.converged
    obs = last.check_grid_observables()
    eps = 0.2
    s3_range = obs["S3"].max() - obs["S3"].min()
    # s3' = -eps kappa1 kappa2 with |kappa| ~ kappa0: the range is O(eps kappa0^2 / q)
    assert 1e-3 < s3_range < eps
    assert obs["S3"][0] == pytest.approx(1.2, abs=1e-8)
    residual = solve(problem.with_parameters(chi2=1.2), (last.t, last.y, last.p[:1]), tol=1e-7)
    assert residual.converged and residual.nu == pytest.approx(last.nu, abs=1e-7)


# -- convergence as eps -> 0 (docs/ANISOTROPIC.md, docs/derivations/anisotropic_table.py) ---------
#: The two smallest eps of the table: the pairwise order between them is the one checked.
ORDER_EPSILONS = (0.01, 0.002)
#: How far a pairwise order may be from its asymptotic value at these eps.
ORDER_ATOL = 0.05


def _first_special_point(kind, phase, start, eps, bound, types):
    problem, guess = switch_on_anisotropy(Helix(alpha=ALPHA, chi3=CHI3, s3=start), kind, 1.0 + eps, phase)
    lower, upper = sorted((start, bound))
    settings = ContinuationSettings(ds=0.03, ds_max=0.08, max_steps=100, bounds=(lower - 1e-9, upper + 1e-9),
                                    tol=1e-7, stop_at=types)
    engine = Continuation(problem, "s3", settings)
    branch = engine.run(engine.start_point(guess), direction=np.sign(bound - start))
    found = [p for p in branch.points[1:] if p.type in types]
    assert found, f"no {types} from s3 = {start} towards {bound}: {branch.stop_detail}"
    return found[0]


ISO_I1 = critical_twist("I", 1, "+", ALPHA, chi3=CHI3).s3
ISO_II1 = critical_twist("II", 1, "+", ALPHA, chi3=CHI3).s3


@pytest.mark.parametrize("kind, phase, start, bound, types, limit, order", [
    # the symmetry-protected pitchfork of family I (odd mode) in problem (a), Delta kappa2 = 0:
    # a simple root of the isotropic determinant moved by an O(eps) perturbation
    ("a", "symmetric", 1.75, 2.2, ("BP",), ISO_I1, 1.0),
    # the BP where Delta kappa2 = 0 is no gauge (q rho0 = 1): the paper's family I n = 2 twist
    ("a", "symmetric", 0.9, 1.3, ("BP",), "phase", 1.0),
    # the fold into which the double root of family II n = 1 of problem (c) unfolds: a double
    # root perturbed by O(eps) moves by O(eps^(1/2))
    ("c", "start", 1.2, 0.8, ("BP", "LP"), ISO_II1, 0.5),
])
def test_measured_order_in_eps(kind, phase, start, bound, types, limit, order):
    """The located special point converges to its isotropic limit (the closed-form critical
    twist, or the twist where the phase condition degenerates) with the order the perturbation
    theory gives it (pairwise order between eps = 0.01 and 0.002; docs/ANISOTROPIC.md)."""
    if limit == "phase":
        limit = phase_degenerate_twist(Helix(alpha=ALPHA, chi3=CHI3), 1)
        paper = anisotropic_critical_twist("I", 2, "+", ALPHA, chi3=CHI3).s3
        assert limit == pytest.approx(paper, rel=1e-12)
    values = [_first_special_point(kind, phase, start, eps, bound, types) for eps in ORDER_EPSILONS]
    assert all(v.type == types[-1] for v in values)
    located = np.array([v.parameter for v in values])
    shifts = np.abs(located - limit)
    measured = np.log(shifts[0] / shifts[1]) / np.log(ORDER_EPSILONS[0] / ORDER_EPSILONS[1])
    assert abs(measured - order) < ORDER_ATOL, measured


# -- the run kind (continuation_runs/anisotropic_helix.toml) ---------------------------------------
ANISOTROPIC_RUN = """\
[problem]
kind = "anisotropic_helix"
conditions = "a"
phase = "symmetric"
chi2 = {chi2}
alpha = 0.7853981633974483
s3 = {s3}

[continuation]
parameter = "s3"
ds = 0.05
max_steps = 2
bounds = [0.6, 2.2]
"""


@pytest.mark.parametrize("chi2, s3, expected", [
    ("-0.5", "1.2", "expected a positive finite number, got -0.5"),
    ('"two"', "1.2", "expected a positive finite number, got a string"),
    # the isotropic helix carries no force at s3 = tau0 = 1/2: there is no force axis
    ("1.2", "0.5", "carries a force"),
])
def test_a_bad_anisotropic_config_is_refused(capsys, tmp_path, chi2, s3, expected):
    """Bad values of the kind's keys end in exit 2 naming the key, before any continuation."""
    from rodbvp.cli import main

    config = tmp_path / "bad.toml"
    config.write_text(ANISOTROPIC_RUN.format(chi2=chi2, s3=s3))
    code = main(["run", str(config), "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and expected in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_the_shipped_anisotropic_run(tmp_path):
    """continuation_runs/anisotropic_helix.toml: its first point is the anisotropic branch at
    chi2 = 1.2 (s3 varies along the rod, eq:k3paniso), its BPs sit near their isotropic limits
    (within the O(eps) shift of the convergence table), both senses of the bifurcated branches
    end explained, and every stored point of them is a checked solution."""
    import json

    from rodbvp.bvp.solve import CHECK_FACTOR, check
    from rodbvp.runs import open_run, run_config

    folder = run_config("continuation_runs/anisotropic_helix.toml", out=tmp_path / "out", progress=False)
    run = open_run(folder)
    first = run.solution(1, 0)
    assert first.parameters[CHI2] == pytest.approx(1.2)
    obs = first.check_grid_observables()
    assert obs["S3"][0] == pytest.approx(1.2, abs=1e-8) and np.ptp(obs["S3"]) > 1e-3
    summary = json.loads((folder / "summary.json").read_text())
    bps = [p["value"] for p in summary["special_points"] if p["type"] == "BP" and p["branch"] == 1]
    eps = 0.2
    limits = (phase_degenerate_twist(Helix(alpha=ALPHA, chi3=CHI3), 2), ISO_I1)
    assert len(bps) == 2 and all(0 < bp - limit < eps for bp, limit in zip(sorted(bps), limits))
    switched = [b for b in summary["branches"] if b["origin"]]
    assert len(switched) == 2
    points = run.points
    for branch in switched:
        assert branch["stop"] in ("BOUND", "SPECIAL", "EVENT", "CONDITION"), branch
        rows = points[points["branch"] == branch["branch"]]
        assert rows["rho_range"].max() > 0.5  # far into the nonlinear regime (rho0 = 1)
        for point in rows["point"]:
            solution = run.solution(branch["branch"], int(point))
            tol = float(rows.loc[rows["point"] == point, "tol"].iloc[0])
            measures = check(solution, tol)
            assert max(measures.values()) <= CHECK_FACTOR * tol, (branch["branch"], point, measures)
    text = (folder / "summary.md").read_text()
    assert "anisotropic family I n = 4 (q + 0)" in text and "family I n = 1 (+ root)" in text
