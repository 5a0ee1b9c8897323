"""Scripted continuation runs from TOML configs (``rodbvp run CONFIG.toml --out DIR``).

A config names a problem kind and its parameters, the parameter to continue in, step control
and bounds, and optionally branch switching at the branch points found (the schema:
docs/CONFIG.md, :mod:`rodbvp.runs.schema`)::

    [problem]
    kind = "elastica_pinned"
    load = 1.0

    [continuation]
    parameter = "P"
    ds = 1.0
    max_steps = 60
    bounds = [0.0, 100.0]

    [switch]                       # optional
    at = [1]                       # which BPs of branch 1 (1-based), or "all"
    senses = [1.0]
    max_steps = 40

A run is checked whole before anything is computed (:func:`rodbvp.runs.config.prepare`), then
computes branch 1 and every switch in order, recording each in the run state
(:mod:`rodbvp.runs.state`).  Every point goes to disk as it is computed
(:class:`~rodbvp.continuation.branch.BranchWriter`), so a run killed at any moment resumes with
``--resume``: the unfinished branch continues from its last regular point (or starts again from
its origin when it has fewer than two), then the pending switches run, and the final tables
equal an uninterrupted run's byte for byte.  The folder then gets summary.md, summary.txt,
summary.json, bifurcation.png and (for problems with a centreline) shapes.png.
"""

from __future__ import annotations

import itertools
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from rodbvp.continuation.observers import Observer
from rodbvp.runs.config import DEFAULT_OUTPUT_ROOT, Prepared, RunConfig, check_config, load_config, prepare
from rodbvp.runs.figures import FigureWorker
from rodbvp.runs.output import FolderTables
from rodbvp.runs.precompile import precompile_kernels
from rodbvp.runs.schema import ConfigError, toml_repr
from rodbvp.runs.state import DONE, PENDING, RUNNING, STATE_FILE, RunState, StateRecorder, Task

#: Files and folders a run writes (the only ones --overwrite removes).
RUN_FILES = ("points.csv", "special_points.csv", "points.parquet", "summary.md", "summary.txt", "summary.json",
             "bifurcation.png", "shapes.png", STATE_FILE)
#: Sections that fix branch 1: a resumed run must have them unchanged.
BRANCH_SECTIONS = ("problem", "continuation")


class RunError(RuntimeError):
    """A run that started but cannot go on (a first point that does not converge, a stored
    branch that does not fit); the message says what was kept."""


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during a run: ``message`` says what was kept and how to resume."""

    def __init__(self, folder: Path, message: str) -> None:
        super().__init__(message)
        self.folder = folder
        self.message = message


def run_config(config: Path | str | Mapping, out: Path | str | None = None, progress: bool = True, *,
               resume: bool = False, overwrite: bool = False, observers: Sequence = (),
               precompile: bool = False, figures: FigureWorker | None = None) -> Path:
    """Run a config: check it, compute branch 1 and the switches, write the tables, summary and
    figures.

    Parameters
    ----------
    config : path or mapping
        A TOML file, or its tables as a mapping (``{"problem": {...}, "continuation": {...}}``).
    out : path, optional
        The output folder (default ``[run] output``, else ``runs/NAME``).  A new or empty folder,
        or one holding a run together with ``resume`` or ``overwrite``.
    progress : bool
        Show progress on stderr (:class:`~rodbvp.runs.progress.RunProgress`).
    resume : bool
        Continue the run in ``out``: its unfinished branch, then every pending switch.
    overwrite : bool
        Discard the run in ``out`` and start again.
    observers : sequence of Observer
        Told of every point, special point, warning and branch end, besides the progress.
    precompile : bool
        On a cold kernel cache, compile the kernels on two cores before computing
        (:func:`~rodbvp.runs.precompile.precompile_kernels`; ``rodbvp run`` does).
    figures : FigureWorker, optional
        A figure worker to draw the figures (:mod:`rodbvp.runs.figures`), started by the caller
        before its imports, so that it imports matplotlib on the other core meanwhile
        (``rodbvp run`` does), and closed by the caller.  The figures are the same either way.

    Returns
    -------
    Path
        The output folder.

    Raises
    ------
    ConfigError
        The config, or the output folder, cannot be used (nothing is computed).
    RunError
        The run cannot go on (what was computed is kept).
    RunInterrupted
        Ctrl-C; what was computed is kept and ``resume=True`` continues it.

    Examples
    --------
    >>> import tempfile
    >>> config = {"problem": {"kind": "elastica_pinned", "load": 1.0, "nodes": 41},
    ...           "continuation": {"parameter": "P", "ds": 2.0, "ds_max": 4.0, "max_steps": 3}}
    >>> folder = run_config(config, out=tempfile.mkdtemp(), progress=False)
    >>> sorted(p.name for p in folder.glob("*.csv"))
    ['points.csv', 'special_points.csv']
    """
    checked = _checked(config)
    prepared = prepare(checked)
    folder, named = _folder_of(checked, out)
    state = _open_folder(folder, named, prepared, resume, overwrite)
    if state.status == DONE:
        return folder
    run = _Run(prepared, folder, state, progress, observers)
    try:
        if precompile:
            precompile_kernels(announce=sys.stderr if progress else None)
        with _GentleInterrupt() as gentle:
            run.observers.append(gentle)
            run.execute(figures)
    except KeyboardInterrupt:
        raise RunInterrupted(folder, _interrupted(folder, checked, out)) from None
    except SystemError as error:  # Ctrl-C inside a compiled kernel surfaces as a SystemError
        if isinstance(error.__cause__ or error.__context__, KeyboardInterrupt):
            raise RunInterrupted(folder, _interrupted(folder, checked, out)) from None
        raise
    return folder


class _GentleInterrupt(Observer):
    """Ctrl-C ends a run at the next point written, not inside a compiled kernel or a file
    write (a second Ctrl-C stops at once).  Only where signals can be handled (the main thread)."""

    def __init__(self) -> None:
        self.requested = False
        self._previous = None

    def __enter__(self):
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        import signal

        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
        return None

    def _handle(self, signum, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def _check(self, *args) -> None:
        if self.requested:
            raise KeyboardInterrupt

    started = point = special = marked = warning = _check


def _checked(config) -> RunConfig:
    if isinstance(config, RunConfig):
        return config
    if isinstance(config, Mapping):
        return check_config(config)
    return load_config(config)


def _folder_of(config: RunConfig, out) -> tuple[Path, str]:
    if out is not None:
        return Path(out), "--out"
    if config.output is not None:
        return config.output, "[run] output"
    return DEFAULT_OUTPUT_ROOT / config.name, "the default output folder"


def holds_run(folder: Path) -> bool:
    """Whether ``folder`` holds (part of) a run."""
    return any((folder / name).exists() for name in (STATE_FILE, "points.csv", "special_points.csv", "solutions"))


def _open_folder(folder: Path, named: str, prepared: Prepared, resume: bool, overwrite: bool) -> RunState:
    """Check the output folder against the flags and return the run state to continue."""
    config = prepared.config
    where = f"{named} {folder}"
    if resume and overwrite:
        raise ConfigError(f"{where}: choose one of --resume and --overwrite")
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"{where}: is a file; name a folder (new, empty, or holding a run)")
    for parent in folder.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ConfigError(f"{where}: {parent} is a file, so the folder cannot be created")
            break
    existing = folder.exists() and holds_run(folder)
    if existing and not overwrite:
        _check_formulation(folder, prepared)
    if existing and overwrite:
        _remove_run(folder)
        existing = False
    if existing and not resume:
        status = _status_text(folder)
        raise ConfigError(f"{where} already holds a run ({status}). Add --resume to continue it, or --overwrite "
                          "to discard it and start again (or name another folder)")
    if not existing:
        if resume:
            raise ConfigError(f"{where}: nothing to resume (no run there); run without --resume")
        if folder.exists() and any(folder.iterdir()) and not overwrite:
            raise ConfigError(f"{where}: is not empty and holds no run; name a new or empty folder "
                              "(or add --overwrite to write the run beside what is there)")
        _writable(folder, where)
        return RunState.create(folder, config.raw, config.source)
    if not RunState.exists(folder):
        raise ConfigError(f"{where} holds tables without a run state ({STATE_FILE}), written by an older "
                          "rodbvp: it cannot be resumed exactly; start again with --overwrite")
    state = RunState.load(folder)
    _check_resumable(state, config, where)
    return state


def _writable(folder: Path, where: str) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".rodbvp-probe-"):
            pass
    except OSError as error:
        raise ConfigError(f"{where}: cannot write there ({error.strerror or error})") from None


def _status_text(folder: Path) -> str:
    if not RunState.exists(folder):
        return "tables without a run state"
    state = RunState.load(folder)
    if state.status == DONE:
        return "finished"
    done = sum(t.status == DONE for t in state.tasks)
    return f"interrupted: {done} of {len(state.tasks)} planned branches done"


def _check_formulation(folder: Path, prepared: Prepared) -> None:
    """A folder written by another formulation of the problem (other state rows) is refused
    with what to change, whatever the flags."""
    from rodbvp.continuation.branch import load_solution
    from rodbvp.continuation.engine import Continuation, ContinuationError

    if not (folder / "solutions" / "b1_p0.npz").exists():
        return
    try:
        data = load_solution(folder, 1, 0)
        Continuation(prepared.problem, prepared.config.parameter, prepared.config.settings).check_stored(data, folder)
    except ContinuationError as error:
        raise ConfigError(f"{prepared.config.source}: {error}") from None
    except (OSError, ValueError, KeyError):
        return


def _check_resumable(state: RunState, config: RunConfig, where: str) -> None:
    """A run resumes with the sections that fixed what it computed; a [switch] section may change
    while no switch has started (the switches are planned again from it)."""
    changed = [f"[{name}]" for name in BRANCH_SECTIONS if state.config.get(name, {}) != config.raw.get(name, {})]
    if changed:
        raise ConfigError(f"{where}: the run there was started with another {' and '.join(changed)} "
                          f"({state.source}); resume it with that config, or start again with --overwrite")
    if state.config.get("switch", {}) != config.raw.get("switch", {}):
        started = [t for t in state.tasks if t.kind == "switch" and t.status != PENDING]
        if started:
            raise ConfigError(f"{where}: the run there has started switching with another [switch] section; "
                              "resume it with that config, or start again with --overwrite")
        state.tasks = [t for t in state.tasks if t.kind != "switch"]
        state.planned = False
        state.status = RUNNING
    elif state.status == DONE:
        return  # finished, and nothing asks for more: nothing to do
    state.config = config.raw
    state.status = RUNNING
    state.save()


def _remove_run(folder: Path) -> None:
    for name in RUN_FILES:
        path = folder / name
        if path.exists():
            path.unlink()
    solutions = folder / "solutions"
    if solutions.is_dir():
        for stored in solutions.glob("b*_*.npz"):
            stored.unlink()
        try:
            solutions.rmdir()
        except OSError:
            pass


def _interrupted(folder: Path, config: RunConfig, out) -> str:
    from rodbvp.continuation.branch import read_points

    try:
        rows = read_points(folder)
        counts = rows.groupby("branch").size()
        kept = ", ".join(f"branch {b}: {n} points" for b, n in counts.items()) or "no points"
    except (OSError, ValueError, KeyError):
        kept = "no points"
    source = config.source if config.source != "<config>" else "CONFIG"
    return (f"interrupted: kept {kept} in {folder}; continue with: "
            f"rodbvp run {source} --out {folder} --resume")


# -- executing a run ---------------------------------------------------------------------------

@dataclass
class _Result:
    """How a branch ended (what the summary needs)."""

    stop: str
    reason: str
    warnings: list[str]


class _Run:
    """Branch 1 and the switches of one run, each recorded in the run state."""

    def __init__(self, prepared: Prepared, folder: Path, state: RunState, progress: bool,
                 observers: Sequence) -> None:
        from rodbvp.continuation.branch import BranchWriter
        from rodbvp.runs.progress import RunProgress

        self.prepared, self.config, self.folder, self.state = prepared, prepared.config, folder, state
        self.writer = BranchWriter(folder)
        self.progress = RunProgress() if progress else None
        self.observers = [StateRecorder(state), *([self.progress] if self.progress else []),
                          *observers]

    def execute(self, figures: FigureWorker | None = None) -> None:
        """Compute every unfinished task, then write the summary and the figures (by ``figures``,
        the run's figure worker, where there is one)."""
        started = time.perf_counter()
        self.state.sessions += 1
        self.state.save()
        try:
            while True:
                if not self.state.planned and all(t.status == DONE for t in self.state.tasks if t.kind == "root"):
                    self._plan_switches()
                task = self.state.next_unfinished()
                if task is None:
                    break
                self._do(task)
        finally:
            self.state.seconds += time.perf_counter() - started
            self.state.save()
        from rodbvp.runs.summary import write_summary

        write_summary(self.folder, self.prepared, self.state, figures)
        self.state.status = DONE
        self.state.save()

    # -- tasks -----------------------------------------------------------------------
    def _settings(self, task: Task):
        if task.kind == "switch":
            return self.config.switch.settings
        return self.config.settings

    def _problem(self, task: Task):
        if task.kind == "switch" and self.prepared.switch_problem is not None:
            return self.prepared.switch_problem
        return self.prepared.problem

    def _engine(self, task: Task, settings=None):
        from rodbvp.continuation.engine import Continuation

        return Continuation(self.prepared.problem, self.config.parameter, settings or self._settings(task), self.writer,
                            ids=iter([task.branch]), observers=self.observers)

    def _do(self, task: Task) -> None:
        from rodbvp.continuation.engine import ContinuationError

        settings = self._settings(task)
        rows = self._rows(task.branch)
        try:
            if task.status == RUNNING and self._continuable(rows):
                result = self._resume(task, rows, settings)
            else:
                if len(rows):  # a branch stopped before its second point: start it again
                    self.writer.truncate(task.branch, -1, -1)
                    self.state.forget_warnings(task.branch)
                self.state.mark(task, RUNNING)
                result = self._start(task, settings)
        except ContinuationError as error:
            raise RunError(f"{self.config.source}: {task.describe()}: {error} (the points computed so far are "
                           f"kept in {self.folder})") from None
        self.state.finish(task, result.stop, result.reason, result.warnings)

    def _rows(self, branch: int):
        from rodbvp.continuation.branch import read_points

        if not (self.folder / "points.csv").exists():
            import pandas as pd

            return pd.DataFrame(columns=["branch", "point", "type", "step"])
        rows = read_points(self.folder)
        return rows[rows["branch"] == branch].sort_values("point").reset_index(drop=True)

    @staticmethod
    def _regular(rows) -> list[int]:
        return list(rows.index[(rows["type"] == "") | (rows["point"] == 0)])

    def _continuable(self, rows) -> bool:
        regular = self._regular(rows)
        return bool(regular) and regular[-1] >= 1

    def _start(self, task: Task, settings) -> _Result:
        from rodbvp.runs.progress import stop_reason

        if self.progress:
            self.progress.expect(task.branch, settings.max_steps)
        if task.kind == "root":
            engine = self._engine(task)
            branch = engine.run(engine.start_point(self.prepared.guess), direction=self.config.direction,
                                branch_id=task.branch)
        else:
            parent, bp = self._parent(task)
            engine = self._engine(task, self.config.settings)
            engine.ids = iter([task.branch])
            (branch,) = engine.switch(parent, bp, senses=(task.sense,), problem=self.prepared.switch_problem,
                                      settings=settings)
        return _Result(branch.stop.name if branch.stop else "", stop_reason(branch, settings.max_steps),
                       list(branch.warnings))

    def _resume(self, task: Task, rows, settings) -> _Result:
        from rodbvp.continuation.engine import Continuation
        from rodbvp.runs.progress import stop_reason

        last = rows.iloc[self._regular(rows)[-1]]
        done, point = int(last["step"]), int(last["point"])
        self.state.keep_warnings_before(task.branch, point)
        if self.progress:
            self.progress.expect(task.branch, settings.max_steps, done)
        engine = Continuation(self._problem(task), self.config.parameter, settings, self.writer,
                              observers=self.observers)
        branch = engine.resume(self.folder, task.branch)
        return _Result(branch.stop.name if branch.stop else "", stop_reason(branch, settings.max_steps),
                       list(branch.warnings))

    # -- switching --------------------------------------------------------------------
    def _located_bps(self, branch: int):
        from rodbvp.continuation.branch import read_special_points

        special = read_special_points(self.folder)
        if special.empty:
            return special
        special = special[(special["branch"].astype(str) == str(branch)) & (special["type"] == "BP")
                          & (special["status"] == "located")]
        return special.reset_index(drop=True)

    def _plan_switches(self) -> None:
        switch = self.config.switch
        if switch is not None:
            bps = self._located_bps(1)
            found = ", ".join(f"{i + 1} at {self.config.parameter} = {float(v):.10g}"
                              for i, v in enumerate(bps["value"])) or "none"
            numbers = list(range(1, len(bps) + 1)) if switch.at == "all" else list(switch.at)
            missing = [n for n in numbers if n > len(bps)]
            if missing:
                raise ConfigError(
                    f"{self.config.source}: [switch] at = {toml_repr(list(switch.at))}: branch 1 has "
                    f"{len(bps)} located BP{'s' if len(bps) != 1 else ''} ({found}), so BP "
                    f"{', '.join(map(str, missing))} does not exist. Branch 1 is kept in {self.folder}: change "
                    "`at` and add --resume to switch without computing it again")
            ids = itertools.count(max(t.branch for t in self.state.tasks) + 1)
            for number in numbers:
                row = bps.iloc[number - 1]
                for sense in switch.senses:
                    self.state.tasks.append(Task(next(ids), "switch", parent=1, bp=number,
                                                 label=int(row["label"]), sense=float(sense)))
        self.state.planned = True
        self.state.save()

    def _parent(self, task: Task):
        """The parent branch as switching needs it, from its files: its scales and amplitude
        reference, and the BP (analysed again from its stored solution) between its neighbours."""
        from rodbvp.bvp.solve import Solution
        from rodbvp.continuation.branch import load_branch, load_solution
        from rodbvp.continuation.points import Branch, BranchScales

        engine = self._engine(Task(task.parent, "root"))
        meta = load_branch(self.folder, task.parent)
        if meta is None:
            raise RunError(f"{self.folder}: branch {task.parent} has no stored scales (solutions/"
                           f"b{task.parent}_branch.npz); start the run again with --overwrite")
        scales = BranchScales(meta["weights"], int(meta["base_nodes"]))
        reference = meta["reference"] if meta["reference"].size else None
        rows = self._rows(task.parent)
        index = int(rows.index[(rows["type"] == "BP") & (rows["label"] == task.label)][0])
        points = []
        for i in range(max(index - 1, 0), min(index + 2, len(rows))):
            row = rows.iloc[i]
            data = load_solution(self.folder, task.parent, int(row["point"]))
            engine.check_stored(data, self.folder)
            solution = Solution(engine.extended, data["t"], data["y"], data["p"])
            point = engine.analyse(solution, None, scales)
            point.type = row["type"]
            point.label = int(row["label"]) if row["type"] else None
            point.kernel_dimension = int(row.get("kernel_dimension", 0) or 0)
            points.append(point)
            if i == index:
                bp = point
        parent = Branch(task.parent, self.config.parameter, scales, points, offset=max(index - 1, 0),
                        reference=reference)
        return parent, bp


# -- reading a run back ------------------------------------------------------------------------
class RunFolder(FolderTables):
    """A run's output folder, read back: its tables, its config and problems, and the solution
    at any stored point (for figures and notebooks).

    >>> run = RunFolder("runs/elastica_pinned")  # doctest: +SKIP
    >>> run.points.groupby("branch").size()      # doctest: +SKIP
    """

    def __init__(self, folder: Path | str) -> None:
        self.folder = Path(folder)
        if not RunState.exists(self.folder):
            raise ConfigError(f"{self.folder}: holds no run ({STATE_FILE} is missing)")
        self.state = RunState.load(self.folder)
        self._prepared: Prepared | None = None

    @property
    def prepared(self) -> Prepared:
        if self._prepared is None:
            self._prepared = prepare(check_config(self.state.config, self.state.source))
        return self._prepared

    @property
    def parameter(self) -> str:
        return self.prepared.config.parameter

    def origins(self) -> dict[int, tuple[int, int]]:
        """branch -> (parent branch, BP label) of the switched branches."""
        return {t.branch: (t.parent, t.label) for t in self.state.tasks if t.kind == "switch"}

    def problem(self, branch: int):
        task = self.state.task(branch)
        if task is not None and task.kind == "switch" and self.prepared.switch_problem is not None:
            return self.prepared.switch_problem
        return self.prepared.problem

    def solution(self, branch: int, point: int):
        """The stored solution at ``point`` of ``branch`` (a :class:`~rodbvp.bvp.solve.Solution`
        of the extended problem: every parameter, the continuation one included, is known)."""
        from rodbvp.bvp.solve import Solution
        from rodbvp.continuation.arclength import continuation_problem
        from rodbvp.continuation.branch import load_solution

        data = load_solution(self.folder, branch, point)
        extended = continuation_problem(self.problem(branch), self.parameter)
        return Solution(extended, data["t"], data["y"], data["p"])


def open_run(folder: Path | str) -> RunFolder:
    """A run's output folder, read back (:class:`RunFolder`)."""
    return RunFolder(folder)


__all__ = ["ConfigError", "RunError", "RunFolder", "RunInterrupted", "holds_run", "open_run", "run_config"]
