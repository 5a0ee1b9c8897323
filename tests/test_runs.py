"""What a user touches: the public namespace, the kinds and their columns, the reference page,
progress, the summary with its predictions, the figures and sweeps on executors."""

import doctest
import importlib
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rodbvp
from rodbvp.cli import main
from rodbvp.runs import KINDS, check_config, prepare, reference_markdown, run_config, table_columns
from rodbvp.runs.schema import NOT_IN_CONFIGS, SETTING_KEYS

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ["rodbvp", "rodbvp.bc", "rodbvp.bvp", "rodbvp.energy", "rodbvp.equations", "rodbvp.exact",
            "rodbvp.problems", "rodbvp.runs", "rodbvp.plots", "rodbvp.continuation"]
ELASTICA = {"problem": {"kind": "elastica_pinned", "load": 1.0, "nodes": 41},
            "continuation": {"parameter": "P", "ds": 2.0, "ds_max": 4.0, "max_steps": 6, "bounds": [0.0, 30.0]},
            "switch": {"at": [1], "max_steps": 4, "ds": 1.0, "ds_max": 2.0},
            "plot": {"y": "end_rotation"}}


# -- the public namespace --------------------------------------------------------------------------
@pytest.mark.parametrize("package", PACKAGES)
def test_every_exported_name_resolves(package):
    module = importlib.import_module(package)
    assert module.__all__
    for name in module.__all__:
        if name == "__version__":
            continue
        assert getattr(module, name) is not None, name
        # a name that is also a submodule would be shadowed by it once that is imported
        assert importlib.util.find_spec(f"{package}.{name}") is None, name


def test_the_main_objects_are_at_the_top():
    for name in ("Helix", "Continuation", "ContinuationSettings", "run_config", "greenhill", "elastica_pinned",
                 "twisted_ring", "force_axis_problem", "clamped_helix", "pinned_helix", "sweep", "Branch",
                 "read_points", "BoundaryValueProblem", "Solution", "solve"):
        assert name in rodbvp.__all__, name
    assert rodbvp.__version__
    assert rodbvp.bc.clamped("start")


def test_import_and_help_stay_light():
    """`import rodbvp` and `rodbvp --help` load no compiled module (and not rodbvp.tables)."""
    code = ("import sys, rodbvp, rodbvp.cli; rodbvp.cli.build_parser(table_arguments=False); "
            "print(sorted(m for m in sys.modules if m.startswith(('numba', 'rodbvp.tables', 'rodbvp.continuation'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("module", ["rodbvp.runs.schema", "rodbvp.runs.sweeps", "rodbvp.runs.runner"])
def test_doctests(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


# -- kinds, columns, reference ---------------------------------------------------------------------
def test_the_reference_page_is_current():
    """docs/CONFIG.md is generated from the schema (`rodbvp reference > docs/CONFIG.md`)."""
    assert (ROOT / "docs" / "CONFIG.md").read_text() == reference_markdown()


def test_every_setting_is_described():
    from dataclasses import fields

    from rodbvp.continuation import ContinuationSettings

    names = {f.name for f in fields(ContinuationSettings)} - set(NOT_IN_CONFIGS)
    assert names == set(SETTING_KEYS), "describe the new ContinuationSettings fields in rodbvp/runs/schema.py"


def test_help_and_kinds_point_to_the_reference(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "docs/CONFIG.md" in capsys.readouterr().out
    assert main(["kinds"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in KINDS) and "docs/CONFIG.md" in out
    assert main(["kinds", "greenhill"]) == 0 and "fix_rotation" in capsys.readouterr().out
    assert main(["kinds", "noodle"]) == 2


#: A start for every kind (helices away from s3 = tau0 = 0.5 at alpha = pi/4).
STARTS = {
    "elastica_pinned": ({"load": 1.0, "nodes": 41}, "P"),
    "greenhill": ({"support": "clamped", "twist": 1.0, "nodes": 41}, "twist"),
    "clamped_strip": ({"nodes": 61}, "angle"),
    "twisted_ring": ({"twist": 1.0, "chi3": 1.0, "nodes": 101}, "twist"),
    "helix_force_axis": ({"alpha": np.pi / 4, "s3": 1.0}, "s3"),
    "clamped_helix": ({"alpha": np.pi / 4, "s3": 1.0}, "twist"),
    "pinned_helix": ({"alpha": np.pi / 4, "s3": 1.0}, "twist"),
    "anisotropic_helix": ({"alpha": np.pi / 4, "s3": 1.2, "chi2": 1.05}, "s3"),
}


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(STARTS))
def test_every_kind_builds_continues_in_its_parameters_and_writes_its_columns(kind):
    from rodbvp.continuation import Continuation, ContinuationSettings
    from rodbvp.continuation.measures import table_row
    from rodbvp.continuation.points import Branch, BranchScales

    values, parameter = STARTS[kind]
    assert kind in KINDS
    prepared = prepare(check_config({"problem": {"kind": kind, **values},
                                     "continuation": {"parameter": parameter, "tol": 1e-6}}))
    problem = prepared.problem
    assert set(KINDS[kind].continuation) & set(problem.held_parameters)
    assert parameter in KINDS[kind].continuation
    engine = Continuation(problem, parameter, ContinuationSettings(tol=1e-6))
    start = engine.start_point(prepared.guess)
    point = engine.analyse(start, None, BranchScales.of(start))
    row = table_row(Branch(1, parameter), point, 0, 0, problem)
    from rodbvp.continuation.branch import BASE_COLUMNS

    written = list(BASE_COLUMNS) + [k for k in row if k not in BASE_COLUMNS]  # as BranchWriter orders them
    assert written == table_columns(problem)


# -- a run: progress, summary, figures --------------------------------------------------------------
@pytest.fixture(scope="module")
def elastica_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("elastica")
    run_config(ELASTICA, out=folder, progress=False)
    return folder


def test_progress_is_shown_as_it_happens(tmp_path, capsys):
    run_config(ELASTICA, out=tmp_path / "run", progress=True)
    err = capsys.readouterr().err
    assert "branch 1: continuing in P" in err
    assert "branch 1: BP at P = 9.86960440" in err and "(kernel dimension 1)" in err
    assert "branch 2 from BP label 2 of branch 1" in err
    assert "branch 1: 8 points; max_steps reached: max_steps = 6 at P = " in err


def test_the_cli_prints_the_summary_and_the_folder(tmp_path, capsys):
    config = tmp_path / "e.toml"
    config.write_text('[problem]\nkind = "elastica_pinned"\nload = 1.0\nnodes = 41\n'
                      '[continuation]\nparameter = "P"\nds = 2.0\nds_max = 4.0\nmax_steps = 6\nbounds = [0.0, 12.0]\n')
    assert main(["run", str(config), "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "BP label 2 branch 1: P = 9.8696044" in out and "Euler n = 1" in out
    assert f"output folder: {tmp_path / 'o'}" in out
    assert main(["run", str(config), "--out", str(tmp_path / "q"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_summary_lists_special_points_beside_predictions(elastica_run):
    text = (elastica_run / "summary.md").read_text()
    assert "| 2 | 1 | BP | located | 9.86960440" in text and "Euler n = 1" in text
    data = json.loads((elastica_run / "summary.json").read_text())
    bp = next(p for p in data["special_points"] if p["type"] == "BP" and p["branch"] == 1)
    assert bp["relative_difference"] < 1e-8 and bp["kernel_dimension"] == "1"
    assert data["predicted_not_found"] == [{"name": "Euler n = 2: P L²/B = 4π²", "value": 4 * np.pi ** 2}] or \
        all(p["value"] <= 30 for p in data["predicted_not_found"])
    for name in ("points.csv", "special_points.csv", "summary.txt", "bifurcation.png", "shapes.png",
                 "run_state.json"):
        assert (elastica_run / name).stat().st_size > 0, name


@pytest.mark.parametrize("kind, values, parameter, expected", [
    ("greenhill", {"support": "clamped", "chi3": 1.0}, "twist", 8.986818915818),
    ("greenhill", {"support": "hinged", "length": 1.0}, "M", 2 * np.pi),
    ("twisted_ring", {"chi3": 1.0}, "twist", 2 * np.pi * np.sqrt(3.0)),
    ("helix_force_axis", {"alpha": np.pi / 4, "conditions": "a", "radius": 1.0, "chi3": 2 / 3}, "s3",
     1 + np.sqrt(3) / 2),
])
def test_predictions_of_the_classical_problems(kind, values, parameter, expected):
    from rodbvp.runs.predictions import predictions

    found = [p.value for p in predictions(kind, values, parameter, (0.0, 20.0))]
    assert min(abs(v - expected) for v in found) < 1e-10 * expected


def test_diagram_labels_and_legend(elastica_run):
    from rodbvp.plots.diagrams import bifurcation_diagram
    from rodbvp.runs import open_run

    run = open_run(elastica_run)
    figure = bifurcation_diagram(run.points, y="end_rotation", special=run.special, origins=run.origins())
    ax = figure.axes[0]
    assert ax.get_xlabel() == "compressive load $P$ [1/length^2]"
    assert ax.get_ylabel().startswith("end rotation")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["branch 1", "branch 2 (from the BP at 9.8696)", "branch point (BP)", "end point (EP)"]
    # the switched branch starts at its BP: the lines join there
    points = run.points
    bp = points[(points["branch"] == 1) & (points["type"] == "BP")].iloc[0]
    first = points[points["branch"] == 2].iloc[0]
    assert first["value"] == bp["value"] and first["amplitude"] == pytest.approx(bp["amplitude"], abs=1e-12)


def test_switched_branches_start_at_their_bps_amplitude_without_a_trivial_solution(tmp_path):
    """Without a trivial solution (the anisotropic helix) the amplitude is measured from branch
    1's first point, and a switched branch keeps that reference, so its amplitude starts at the
    BP's.  The run's switched branches read the reference from branch 1's files, which were
    written before it was set: they started at 0 against the BP's 1.25."""
    assert main(["run", str(ROOT / "continuation_runs" / "anisotropic_helix.toml"), "--out", str(tmp_path),
                 "--quiet"]) == 0
    points = pd.read_csv(tmp_path / "points.csv")
    bp = points[(points["branch"] == 1) & (points["type"] == "BP")].iloc[-1]
    for branch in (2, 3):
        first = points[points["branch"] == branch].iloc[0]
        assert first["value"] == bp["value"]
        assert first["amplitude"] == pytest.approx(bp["amplitude"], abs=1e-12) and bp["amplitude"] > 1.0


def test_shapes_of_a_run(elastica_run):
    from rodbvp.plots.shapes import centreline, shapes_figure, trivial_centreline
    from rodbvp.runs import open_run

    run = open_run(elastica_run)
    solution = run.solution(2, 4)
    curve = centreline(solution)
    assert curve.shape == (3, 301)
    assert np.abs(curve[0]).max() > 1e-4  # buckled: off the axis
    straight = trivial_centreline(solution)
    np.testing.assert_allclose(straight[0], 0.0, atol=1e-14)
    figure = shapes_figure([solution], labels=["P"])
    assert figure.axes


def test_helix_shapes_from_branch_data():
    """The shape functions take any solution with a centreline: a helix of the force-axis and
    of the frame formulations lies on its trivial helix."""
    from rodbvp.bvp.solve import solution_from_states
    from rodbvp.exact.helix import Helix
    from rodbvp.plots.shapes import centreline, shapes_figure
    from rodbvp.problems.helix_problems import clamped_helix, force_axis_problem

    helix = Helix(alpha=np.pi / 4, s3=1.0)
    for builder in (lambda h: force_axis_problem(h, "a"), clamped_helix):
        problem, (t, y, p) = builder(helix)
        solution = solution_from_states(problem, t, y, p)
        curve = centreline(solution)
        radius = np.hypot(curve[0], curve[1]) if problem.equations.layout.cylindrical else None
        if radius is not None:
            np.testing.assert_allclose(radius, 1.0, atol=1e-9)
        else:
            np.testing.assert_allclose(np.hypot(curve[0], curve[1]), 1.0, atol=1e-9)
        shapes_figure([solution])


def test_helix_loads_match_the_paper_limits():
    """Fig. 7's limits, as the paper states them: torque rho0 Q on the line and 1 on the circle;
    energy (rho0 Q)^2/chi3 on the line and 1 - 1/chi3 + (rho0 Q)^2/chi3 on the circle."""
    from rodbvp.plots.loads import family_curve, helix_loads_figure

    chi3 = 2 / 3
    alphas = np.array([0.0, np.pi / 2])
    curve = family_curve("I", 2, alphas, chi3=chi3)
    assert curve["j0"][0] == pytest.approx(2.0) and curve["j0"][1] == pytest.approx(1.0)
    assert curve["h0"][0] == pytest.approx(4 / chi3) and curve["h0"][1] == pytest.approx(1 - 1 / chi3 + 4 / chi3)
    assert curve["nu0"][0] == pytest.approx(4 / (2 * chi3))
    located = pd.DataFrame({"alpha": [np.pi / 4], "s3": [1 + np.sqrt(3) / 2], "family": ["I"]})
    figure = helix_loads_figure(located=located)
    assert len(figure.axes) == 4


# -- sweeps --------------------------------------------------------------------------------------
SWEEP_BASE = {"problem": {"kind": "elastica_pinned", "load": 1.0, "nodes": 41},
              "continuation": {"parameter": "P", "ds": 2.0, "ds_max": 4.0, "max_steps": 5, "bounds": [0.0, 30.0]},
              "plot": {"shapes": False}}


def _check_sweep(result, lengths):
    points = result.points
    assert sorted(points["run"].unique()) == list(range(len(lengths)))
    for run, length in enumerate(lengths):
        bps = result.special
        bp = bps[(bps["run"] == run) & (bps["type"] == "BP")]
        if length is not None:
            assert float(bp["value"].iloc[0]) == pytest.approx((np.pi / length) ** 2, rel=1e-8)


def test_sweep_on_the_default_pool_reports_each_run(tmp_path, capsys):
    """With progress, the default pool's sweep says on stderr how each run ended (the path that
    `rodbvp sweep` and `rodbvp plots` take)."""
    from rodbvp.runs import sweep

    result = sweep(SWEEP_BASE, {"problem.length": [1.0, 1.2]}, tmp_path / "sweep", max_workers=1, progress=True)
    _check_sweep(result, [1.0, 1.2])
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("sweep run")]
    assert len(lines) == 2 and all(line.endswith("done") for line in lines)


def test_sweep_on_the_default_pool_keeps_the_others_when_one_fails(tmp_path):
    from rodbvp.runs import sweep

    axes = [{"problem.length": 1.0, "switch.at": [1]}, {"problem.length": 1.2, "switch.at": [1]},
            {"problem.length": 0.9, "switch.at": [7]}]  # no 7th BP: that run fails after branch 1
    base = dict(SWEEP_BASE, switch={"max_steps": 2, "ds": 1.0})
    result = sweep(base, axes, tmp_path / "sweep", max_workers=1)
    assert [r["status"] for r in result.runs] == ["done", "done", "failed"]
    assert "[switch] at = [7]" in result.failures[0]["error"]
    _check_sweep(result, [1.0, 1.2])
    table = pd.read_csv(tmp_path / "sweep" / "sweep.csv")
    assert list(table["status"]) == ["done", "done", "failed"] and (table["peak_rss_mib"] > 0).all()
    # again into the same folder: the finished runs are not computed again
    again = sweep(base, axes[:2], tmp_path / "sweep", max_workers=1)
    assert [r["status"] for r in again.runs] == ["done", "done"]


def test_sweep_config_file(tmp_path, capsys):
    config = tmp_path / "sweep.toml"
    config.write_text('[problem]\nkind = "elastica_pinned"\nload = 1.0\nnodes = 41\n'
                      '[continuation]\nparameter = "P"\nds = 2.0\nds_max = 4.0\nmax_steps = 5\nbounds = [0.0, 30.0]\n'
                      '[plot]\nshapes = false\n[sweep.problem]\nlength = [1.0, 1.1]\n')
    assert main(["sweep", str(config), "--out", str(tmp_path / "s"), "--workers", "1", "--quiet"]) == 0
    assert len(pd.read_csv(tmp_path / "s" / "sweep.csv")) == 2
    config.write_text(config.read_text().replace("[1.0, 1.1]", "[1.0, -1.0]"))
    assert main(["sweep", str(config), "--out", str(tmp_path / "t"), "--quiet"]) == 2
    assert "run 1: problem.length = -1.0): [problem] length = -1.0" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()


def test_sweep_on_any_executor(tmp_path):
    """Any concurrent.futures.Executor: here threads (the runs are independent)."""
    from concurrent.futures import ThreadPoolExecutor

    from rodbvp.runs import sweep

    with ThreadPoolExecutor(max_workers=1) as executor:
        result = sweep(SWEEP_BASE, {"problem.length": [1.0, 1.3]}, tmp_path / "t", executor=executor)
    _check_sweep(result, [1.0, 1.3])


@pytest.mark.slow
def test_sweep_on_a_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    from rodbvp.runs import sweep

    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None)
    with cluster, distributed.Client(cluster) as client:
        result = sweep(SWEEP_BASE, {"problem.length": [1.0, 1.25]}, tmp_path / "d", executor=client.get_executor())
    _check_sweep(result, [1.0, 1.25])


def test_table_command_is_guarded(capsys):
    """`rodbvp table` is rodbvp.tables.cli's; the rest of the CLI works with or without it."""
    from rodbvp.cli import _tables_cli, build_parser

    parser = build_parser(table_arguments=True)
    assert "table" in parser.format_help()
    if _tables_cli() is None:
        assert main(["table"]) == 2
        assert "not available" in capsys.readouterr().err


@pytest.mark.slow
def test_the_readme_notebook_example_runs(tmp_path, monkeypatch):
    import re

    import matplotlib

    matplotlib.use("Agg")
    text = (ROOT / "README.md").read_text()
    code = re.findall(r"```python\n(.*?)```", text, re.S)[-1]
    monkeypatch.chdir(ROOT)
    code = code.replace('"runs/elastica"', repr(str(tmp_path / "elastica")))
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert (namespace["branch"].frame["type"] == "BP").sum() == 2
