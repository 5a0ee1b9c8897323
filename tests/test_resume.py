"""Runs that lose nothing: a `rodbvp run` killed (SIGKILL, in a subprocess) in branch 1 and in
switched branches, then resumed, writes exactly the tables of an uninterrupted run; a finished
or interrupted folder is never written twice by accident."""

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rodbvp.runs import run_config
from rodbvp.runs.schema import ConfigError
from rodbvp.runs.state import RunState
from rodbvp.runs.summary import TIMING_PREFIX

#: Branch 1 ends by max_steps after its first two BPs; two switched branches (both senses)
#: at the first BP also end by max_steps: every way a branch is resumed is exercised.
CONFIG = """\
[problem]
kind = "elastica_pinned"
load = 1.0
nodes = 101

[continuation]
parameter = "P"
ds = 1.0
ds_max = 5.0
max_steps = 14
bounds = [0.0, 100.0]

[switch]
at = [1]
senses = [1.0, -1.0]
max_steps = 15
bounds = [0.0, 70.0]
ds = 1.0
ds_max = 3.0
"""
TABLES = ("points.csv", "special_points.csv")
ROOT = Path(__file__).resolve().parents[1]
#: Seconds a killed run may take to reach its kill point (start-up included).
KILL_TIMEOUT = 120.0


def _rows(folder: Path, name: str = "points.csv") -> list[str]:
    path = folder / name
    if not path.exists():
        return []
    return [line for line in path.read_text().split("\n")[1:] if line]


def _branch_rows(folder: Path, branch: int) -> int:
    return sum(line.startswith(f"{branch},") for line in _rows(folder))


def _command(config: Path, folder: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "rodbvp.cli", "run", str(config), "--out", str(folder), "--quiet", *extra]


def _run_until(config: Path, folder: Path, condition, sig=signal.SIGKILL, extra=()) -> subprocess.CompletedProcess:
    """Start `rodbvp run`, send ``sig`` as soon as ``condition(folder)`` holds, wait for the end."""
    process = subprocess.Popen(_command(config, folder, *extra), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    deadline = time.monotonic() + KILL_TIMEOUT
    sent = False
    while process.poll() is None and time.monotonic() < deadline:
        try:
            if condition(folder):
                process.send_signal(sig)
                sent = True
                break
        except (OSError, ValueError):
            pass
        time.sleep(0.005)
    out, err = process.communicate(timeout=KILL_TIMEOUT)
    assert sent, f"the run ended before its kill point (exit {process.returncode}): {err[-2000:]}"
    return subprocess.CompletedProcess(process.args, process.returncode, out, err)


def _summary_without_timings(folder: Path) -> str:
    return "\n".join(line for line in (folder / "summary.md").read_text().splitlines()
                     if not line.startswith(TIMING_PREFIX))


def _assert_same_run(folder: Path, whole: Path) -> None:
    for name in TABLES:
        assert (folder / name).read_bytes() == (whole / name).read_bytes(), name
    assert _summary_without_timings(folder) == _summary_without_timings(whole)
    ours, theirs = (json.loads((f / "summary.json").read_text()) for f in (folder, whole))
    for data in (ours, theirs):
        data.pop("seconds"), data.pop("sessions"), data.pop("config")
    assert ours == theirs
    assert sorted(p.name for p in (folder / "solutions").iterdir()) == \
        sorted(p.name for p in (whole / "solutions").iterdir())


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    root = tmp_path_factory.mktemp("resume")
    config = root / "elastica.toml"
    config.write_text(CONFIG)
    whole = root / "whole"
    subprocess.run(_command(config, whole), check=True, capture_output=True, text=True)
    return config, whole


@pytest.mark.slow
def test_killed_runs_resume_to_the_uninterrupted_tables(uninterrupted, tmp_path):
    """SIGKILL in branch 1 (early, and just after its first BP), in the first switched branch
    before its second point (it starts again from the BP), Ctrl-C in the second switched
    branch; each time --resume; the tables equal the uninterrupted run's byte for byte."""
    config, whole = uninterrupted
    folder = tmp_path / "cut"
    kills = [
        ("branch 1, early", lambda f: _branch_rows(f, 1) >= 4),
        ("branch 1, just after its first BP", lambda f: any(",BP," in line for line in _rows(f, "special_points.csv"))),
        ("branch 2, at the BP", lambda f: _branch_rows(f, 2) >= 1),
    ]
    first = True
    for what, condition in kills:
        result = _run_until(config, folder, condition, extra=() if first else ("--resume",))
        assert result.returncode == -signal.SIGKILL, (what, result.stderr[-2000:])
        state = RunState.load(folder)
        assert state.status == "running", what
        first = False
    # Ctrl-C in branch 3: one line that says what was kept and how to resume
    result = _run_until(config, folder, lambda f: _branch_rows(f, 3) >= 5, sig=signal.SIGINT, extra=("--resume",))
    assert result.returncode == 130, result.stderr[-2000:]
    message = result.stderr.strip().splitlines()
    assert len(message) == 1 and "--resume" in message[0] and "kept" in message[0], result.stderr
    # a plain rerun is refused, naming both ways on
    refused = subprocess.run(_command(config, folder), capture_output=True, text=True)
    assert refused.returncode == 2 and "--resume" in refused.stderr and "--overwrite" in refused.stderr
    assert "Traceback" not in refused.stderr
    done = subprocess.run(_command(config, folder, "--resume"), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    _assert_same_run(folder, whole)
    state = RunState.load(folder)
    assert state.status == "done" and state.sessions == 5
    assert [t.branch for t in state.tasks] == [1, 2, 3]


@pytest.mark.slow
def test_kill_in_a_switched_branch_after_some_points(uninterrupted, tmp_path):
    config, whole = uninterrupted
    folder = tmp_path / "cut"
    result = _run_until(config, folder, lambda f: _branch_rows(f, 2) >= 7)
    assert result.returncode == -signal.SIGKILL
    subprocess.run(_command(config, folder, "--resume"), check=True, capture_output=True, text=True)
    _assert_same_run(folder, whole)


def test_a_branch_killed_before_its_end_mark_is_closed_as_uninterrupted(uninterrupted, tmp_path):
    """The window between a max_steps branch's last point and its EP mark: the mark is written
    on resume exactly as the step loop writes it (no step is taken again)."""
    config, whole = uninterrupted
    folder = tmp_path / "cut"
    shutil.copytree(whole, folder)
    special = folder / "special_points.csv"
    lines = special.read_text().splitlines(keepends=True)
    # drop everything from branch 1's closing EP on (its mark, and the switched branches)
    for f in ("points.csv", "special_points.csv"):
        path = folder / f
        kept = [line for line in path.read_text().splitlines(keepends=True) if line[:2] not in ("2,", "3,")]
        path.write_text("".join(kept))
    kept = [line for line in special.read_text().splitlines(keepends=True)]
    assert kept[-1].startswith("1,") and ",EP," in kept[-1]
    special.write_text("".join(kept[:-1]))
    for stored in (folder / "solutions").glob("b[23]_*"):
        stored.unlink()
    state = RunState.load(folder)
    state.tasks = state.tasks[:1]
    state.tasks[0].status, state.planned, state.status = "running", False, "running"
    state.save()
    assert len(lines) > len(kept)
    run_config(config, out=folder, progress=False, resume=True)
    _assert_same_run(folder, whole)


def test_a_finished_folder_is_refused_and_resume_is_a_no_op(uninterrupted, tmp_path):
    config, whole = uninterrupted
    folder = tmp_path / "copy"
    shutil.copytree(whole, folder)
    before = {name: (folder / name).read_bytes() for name in TABLES}
    with pytest.raises(ConfigError, match=r"already holds a run \(finished\).*--resume.*--overwrite"):
        run_config(config, out=folder, progress=False)
    summary = (folder / "summary.md").read_bytes()
    run_config(config, out=folder, progress=False, resume=True)  # finished: nothing to do
    assert {name: (folder / name).read_bytes() for name in TABLES} == before
    assert (folder / "summary.md").read_bytes() == summary


def test_resume_needs_the_same_branch_sections(uninterrupted, tmp_path):
    config, whole = uninterrupted
    folder = tmp_path / "copy"
    shutil.copytree(whole, folder)
    other = tmp_path / "other.toml"
    other.write_text(CONFIG.replace("max_steps = 14", "max_steps = 15"))
    with pytest.raises(ConfigError, match=r"another \[continuation\]"):
        run_config(other, out=folder, progress=False, resume=True)
    with pytest.raises(ConfigError, match="nothing to resume"):
        run_config(config, out=tmp_path / "new", progress=False, resume=True)


def test_overwrite_starts_again(uninterrupted, tmp_path):
    config, whole = uninterrupted
    folder = tmp_path / "copy"
    shutil.copytree(whole, folder)
    (folder / "notes.txt").write_text("mine")
    (folder / "points.csv").write_text((folder / "points.csv").read_text() * 2)  # as the old reruns did
    run_config(config, out=folder, progress=False, overwrite=True)
    _assert_same_run(folder, whole)
    assert (folder / "notes.txt").read_text() == "mine"  # only the run's own files are removed


def test_line_endings_are_newlines(uninterrupted):
    _, whole = uninterrupted
    for name in TABLES:
        assert b"\r" not in (whole / name).read_bytes()


def _cut_after(folder: Path, branch: int, point: int) -> None:
    """The folder as a kill just after ``point`` of ``branch`` was written leaves it: later rows,
    their solutions and later branches dropped, the run state back to that moment."""
    import csv

    step = None
    with (folder / "points.csv").open(newline="") as handle:
        for row in csv.DictReader(handle):
            if row["branch"] == str(branch) and row["point"] == str(point):
                step = int(row["step"])
    for name in TABLES:
        lines = (folder / name).read_text().splitlines(keepends=True)
        kept = lines[:1]
        for line in lines[1:]:
            fields = next(csv.reader([line]))
            b, p, s = int(fields[0]), fields[1], int(fields[5])
            later = b > branch or (b == branch and ((p != "" and int(p) > point) or (p == "" and s > step)))
            mark = name == "special_points.csv" and b == branch and p == str(point) and ",EP," in line and point > 0
            if not later and not mark:
                kept.append(line)
        (folder / name).write_text("".join(kept))
    for stored in (folder / "solutions").glob("b*_p*.npz"):
        b, p = (int(v) for v in stored.stem[1:].split("_p"))
        if b > branch or (b == branch and p > point):
            stored.unlink()
    state = RunState.load(folder)
    for task in state.tasks:
        task.status = "done" if task.branch < branch else ("running" if task.branch == branch else "pending")
        if task.branch >= branch:
            task.stop = task.stop_reason = ""
            task.warnings = []
    state.status = "running"
    state.save()


def _resumes_as_uninterrupted(config: Path, whole: Path, folder: Path, branch: int, point: int) -> None:
    """A copy of the finished run ``whole``, cut right after ``point`` of ``branch`` and resumed,
    is the uninterrupted run."""
    shutil.copytree(whole, folder)
    _cut_after(folder, branch, point)
    run_config(config, out=folder, progress=False, resume=True)
    _assert_same_run(folder, whole)


def test_a_resumed_switched_branch_is_not_held_to_the_trivial_branch(tmp_path):
    """stay_on_trivial holds branch 1 to the straight rod, never a switched branch; a resumed
    switched branch was continued as if it were branch 1, and its first step was rejected as
    leaving the trivial branch (continuation_runs/helix_family_II.toml, killed in branch 2: the
    branch ended at ds_min with 2 of its points)."""
    config = tmp_path / "trivial.toml"
    config.write_text(CONFIG.replace("[continuation]\n", "[continuation]\nstay_on_trivial = true\n"))
    whole = tmp_path / "whole"
    run_config(config, out=whole, progress=False)
    _resumes_as_uninterrupted(config, whole, tmp_path / "cut", 2, 5)


@pytest.mark.parametrize("branch, point", [(1, 9), (2, 5)])
def test_a_sixth_order_run_resumes_as_uninterrupted(tmp_path, branch, point):
    """At collocation order 6 the stored solutions are rebuilt in the order of the run's
    problem (their quintic continuous solutions), in branch 1 and in a switched branch."""
    config = tmp_path / "order6.toml"
    config.write_text(CONFIG.replace("nodes = 101\n", "nodes = 101\ncollocation_order = 6\n"))
    whole = tmp_path / "whole"
    run_config(config, out=whole, progress=False)
    _resumes_as_uninterrupted(config, whole, tmp_path / "cut", branch, point)


def test_a_resumed_branch_measures_its_amplitude_from_its_first_point(tmp_path):
    """A problem without a trivial solution (the clamped strip) measures the amplitude from the
    branch's first point, which was set after the branch's data were written: a resumed branch
    measured it from the point it resumed at (0 there; continuation_runs/anisotropic_helix.toml,
    killed in branch 1, had 9 rows differ)."""
    config = ROOT / "continuation_runs" / "clamped_strip_fold.toml"
    whole = tmp_path / "whole"
    run_config(config, out=whole, progress=False)
    _resumes_as_uninterrupted(config, whole, tmp_path / "cut", 1, 20)


@pytest.mark.parametrize("branch, point", [(1, 1), (1, 9), (2, 1), (2, 2), (3, 1), (3, 13), (3, 14)])
def test_resume_from_every_kind_of_cut(uninterrupted, tmp_path, branch, point):
    """Deterministic cuts (the tables as a kill right after a point leaves them): a switched
    branch with exactly two points (the BP and one step) continues as if never stopped; (3, 14)
    cuts before a step that coarsens the mesh, which reads the stored interval residuals."""
    config, whole = uninterrupted
    _resumes_as_uninterrupted(config, whole, tmp_path / "cut", branch, point)
