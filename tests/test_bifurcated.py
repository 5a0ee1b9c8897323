"""The bifurcated helices: switched onto at the branch points of families I, II, III and of the
clamped and pinned helices (alpha = pi/4), followed into the nonlinear regime until half a
radius off the helix, a further branch point, or self-contact; every stored point is a checked
solution, and no branch ends unexplained (issue: bifurcated helices)."""

import json

import numpy as np
import pytest

from rodbvp.bvp.solve import CHECK_FACTOR, check
from rodbvp.continuation import Continuation, ContinuationSettings, Stop
from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import clamped_helix, pinned_helix
from rodbvp.runs.runner import open_run, run_config

CHI3 = 2 / 3
LENGTH = 2 * np.pi
#: The issue's bar: the bifurcated branch is followed to at least this displacement (in rho0),
#: or to a located fold, branch point or contact.
MIN_DISPLACEMENT = 0.3
#: How a followed branch may end (a step-size collapse or running out of steps is a failure).
EXPLAINED = {"CONDITION", "SPECIAL", "EVENT", "BOUND"}
RUNS = ("helix_family_I", "helix_family_II", "helix_family_III", "clamped_helix", "pinned_helix")


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    """Every shipped helix run, run once."""
    return {name: run_config(f"continuation_runs/{name}.toml", out=tmp_path_factory.mktemp(name), progress=False)
            for name in RUNS}


@pytest.mark.slow
@pytest.mark.parametrize("name", RUNS)
def test_shipped_runs_follow_the_bifurcated_helices(shipped, name):
    folder = shipped[name]
    summary = json.loads((folder / "summary.json").read_text())
    run = open_run(folder)
    points = run.points
    switched = [b for b in summary["branches"] if b["origin"]]
    assert len(switched) == 2  # both senses
    tol = 1e-7  # the [switch] tolerance of these configs
    for branch in switched:
        assert branch["stop"] in EXPLAINED, branch["stop_reason"]
        rows = points[points["branch"] == branch["branch"]]
        assert rows["displacement"].max() >= MIN_DISPLACEMENT or branch["stop"] in ("SPECIAL", "EVENT"), branch
        for point in rows["point"]:
            solution = run.solution(branch["branch"], int(point))
            measures = check(solution, tol)
            assert max(measures.values()) <= CHECK_FACTOR * tol, (branch["branch"], point, measures)
    assert (folder / "shapes.png").stat().st_size > 0 and (folder / "bifurcation.png").stat().st_size > 0


def _first_bifurcated(builder, direction):
    """From s3 = 0 the helix branch in the sense ``direction`` to its first BP, and the
    bifurcated branches there."""
    problem, guess = builder(Helix(alpha=np.pi / 4, chi3=CHI3, s3=0.0))
    bound = 3.0 * LENGTH / CHI3
    engine = Continuation(problem, "twist", ContinuationSettings(ds=0.1, ds_max=0.3, max_steps=150,
                                                                 bounds=(-bound, bound), stay_on_trivial=True,
                                                                 stop_at=("BP",)))
    branch = engine.run(engine.start_point(guess), direction=direction)
    assert branch.stop is Stop.SPECIAL
    settings = ContinuationSettings(ds=0.05, ds_max=0.3, max_steps=60, bounds=(-2 * bound, 2 * bound), tol=1e-7,
                                    max_displacement=0.5, contact_thickness=0.05, stop_at=("BP",))
    return branch.points[-1], engine.switch(branch, branch.points[-1], senses=(1.0, -1.0), settings=settings)


@pytest.mark.slow
@pytest.mark.parametrize("builder", [clamped_helix, pinned_helix], ids=["clamped", "pinned"])
def test_supports_below_zero_twist(builder):
    """The nearest critical twist below zero of the clamped and pinned helices: both senses of
    the bifurcated branch are followed (the shipped runs take the one above)."""
    bp, branches = _first_bifurcated(builder, -1.0)
    assert bp.parameter < 0
    for branch in branches:
        assert branch.stop.name in EXPLAINED, branch.stop_reason
        reached = max(row["displacement"] for row in branch.rows)
        assert reached >= MIN_DISPLACEMENT or branch.stop in (Stop.SPECIAL, Stop.EVENT)
