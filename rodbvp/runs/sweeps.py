"""Sweeps: independent runs over a grid of config values, on any ``concurrent.futures.Executor``.

A sweep is a run config plus a grid: each key a dotted config key (``"problem.alpha"``,
``"problem.chi3"``, ``"switch.at"``, ...) with a list of values; every combination is one
independent run of :func:`~rodbvp.runs.runner.run_config`.  In a config file the grid is the
``[sweep.problem]``, ``[sweep.continuation]`` and ``[sweep.switch]`` tables::

    [problem]
    kind = "helix_force_axis"
    s3 = 0.75
    [continuation]
    parameter = "s3"
    bounds = [-10.0, 3.5]
    [sweep.problem]
    alpha = [0.3927, 0.7854]
    chi3 = [0.5, 0.6667]

Every combination is checked (and its problem built) before any run starts.  The runs go to an
executor -- a local process pool by default, or any ``concurrent.futures.Executor`` passed in,
e.g. a ``dask.distributed`` client's (``client.get_executor()``) -- each writing its own folder
``DIR/runs/NNNN`` (solutions to disk: a worker returns a few numbers, not its branches); a run
that fails is reported with its error and the others are kept.  The driver then merges the
tables: ``DIR/points.csv`` and ``DIR/special_points.csv`` with the run number and the swept
values as leading columns, and ``DIR/sweep.csv``, one row per run with its status.  Running a
sweep again into the same folder resumes each run (finished runs are not computed again).

>>> grid({"problem.alpha": [0.1, 0.2], "problem.chi3": [1.0]})
[{'problem.alpha': 0.1, 'problem.chi3': 1.0}, {'problem.alpha': 0.2, 'problem.chi3': 1.0}]
"""

from __future__ import annotations

import copy
import itertools
import sys
import time
import traceback
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from rodbvp.runs.config import DEFAULT_OUTPUT_ROOT, check_config, prepare, read_toml
from rodbvp.runs.output import FolderTables
from rodbvp.runs.schema import Checker, ConfigError, toml_repr

#: Sections whose keys a sweep may vary.
SWEPT_SECTIONS = ("problem", "continuation", "switch", "plot")
#: Where the runs of a sweep go, inside its folder.
RUNS_FOLDER = "runs"


def grid(axes: Mapping[str, Sequence]) -> list[dict]:
    """Every combination of the values of ``axes`` (dotted key -> list), in key order."""
    names = list(axes)
    return [dict(zip(names, values)) for values in itertools.product(*(list(axes[n]) for n in names))]


def _flatten(table: Mapping, prefix: str = "") -> dict:
    out = {}
    for key, value in table.items():
        if isinstance(value, Mapping):
            out.update(_flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def _with(base: Mapping, values: Mapping) -> dict:
    config = copy.deepcopy(dict(base))
    for dotted, value in values.items():
        section, key = dotted.split(".", 1)
        config.setdefault(section, {})[key] = value
    return config


@dataclass
class SweepResult(FolderTables):
    """What a sweep computed: the merged tables are in ``folder``; ``runs`` has one record per
    run (``index``, ``values``, ``status`` "done" or "failed", ``error``, ``points``,
    ``seconds``, ``peak_rss_mib`` of the worker)."""

    folder: Path
    runs: list[dict] = field(default_factory=list)

    @property
    def failures(self) -> list[dict]:
        return [r for r in self.runs if r["status"] != "done"]

    def report(self) -> str:
        done = len(self.runs) - len(self.failures)
        total = sum(r.get("points", 0) for r in self.runs)
        lines = [f"sweep: {done} of {len(self.runs)} runs done, {total} points; tables in {self.folder}"]
        for failure in self.failures:
            values = ", ".join(f"{k} = {toml_repr(v)}" for k, v in failure["values"].items())
            lines.append(f"  run {failure['index']} ({values}) failed: {failure['error']}")
        return "\n".join(lines)


def _run_one(config: dict, folder: str, index: int, values: dict) -> dict:
    """One run of a sweep, in a worker: returns a small record, never the branches."""
    import resource

    from rodbvp.runs.runner import RunError, holds_run, run_config
    from rodbvp.runs.state import RunState

    started = time.perf_counter()
    record = {"index": index, "values": values, "folder": folder, "status": "done", "error": "", "points": 0}
    try:
        path = Path(folder)
        resume = path.exists() and holds_run(path) and RunState.exists(path)
        run_config(config, out=path, progress=False, resume=resume, overwrite=path.exists() and not resume)
        points = path / "points.csv"
        record["points"] = max(sum(1 for _ in points.open()) - 1, 0) if points.exists() else 0
    except (ConfigError, RunError) as error:
        record.update(status="failed", error=str(error))
    except Exception as error:  # a worker reports every failure; the sweep keeps the other runs
        record.update(status="failed", error=f"{type(error).__name__}: {error}",
                      traceback=traceback.format_exc(limit=8))
    record["seconds"] = round(time.perf_counter() - started, 3)
    record["peak_rss_mib"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1)
    return record


def sweep(config: Mapping | Path | str, axes: Mapping[str, Sequence] | Sequence[Mapping],
          out: Path | str, executor: Executor | None = None, max_workers: int | None = None,
          progress: bool = False, overwrite: bool = False, source: str | None = None) -> SweepResult:
    """Run ``config`` once per combination of ``axes`` on ``executor`` and merge the tables.

    Parameters
    ----------
    config : mapping or path
        The base run config (tables, or a TOML file without [sweep]).
    axes : mapping or sequence of mappings
        Dotted config key -> list of values (every combination is run, :func:`grid`), or the
        list of combinations itself.
    out : path
        The sweep's folder (runs in ``out/runs/NNNN``, merged tables in ``out``).
    executor : concurrent.futures.Executor, optional
        Where the runs go; default a local process pool of ``max_workers`` processes (spawned;
        on a cold kernel cache the kernels are compiled first, :mod:`rodbvp.runs.precompile`).
        A dask.distributed client's ``client.get_executor()`` works the same.
    max_workers : int, optional
        Processes of the default pool (default: the CPU count).
    progress : bool
        A line per finished run on stderr.
    overwrite : bool
        Discard the runs in ``out`` first (default: resume them).

    Returns
    -------
    SweepResult
    """
    import pandas as pd

    base = read_toml(config) if isinstance(config, (str, Path)) else copy.deepcopy(dict(config))
    source = source or (str(config) if isinstance(config, (str, Path)) else "<sweep>")
    combinations = grid(axes) if isinstance(axes, Mapping) else [dict(c) for c in axes]
    if not combinations:
        raise ConfigError(f"{source}: [sweep]: no values to sweep over")
    checker = Checker(source)
    for dotted in combinations[0]:
        section = dotted.split(".", 1)[0]
        if "." not in dotted or section not in SWEPT_SECTIONS:
            checker.add("sweep", dotted, combinations[0][dotted],
                        f"expected a key of [{'], ['.join(SWEPT_SECTIONS)}] as section.key")
    checker.raise_if_any()
    configs = []
    for index, values in enumerate(combinations):
        shown = ", ".join(f"{k} = {toml_repr(v)}" for k, v in values.items())
        raw = _with(base, values)
        try:
            prepare(check_config(raw, f"{source} (run {index}: {shown})"))
        except ConfigError as error:
            checker.problems += error.problems
        configs.append(raw)
    checker.raise_if_any()
    folder = Path(out)
    runs_root = folder / RUNS_FOLDER
    if overwrite:
        import shutil

        shutil.rmtree(runs_root, ignore_errors=True)
        for name in ("points.csv", "special_points.csv", "sweep.csv"):
            (folder / name).unlink(missing_ok=True)
    runs_root.mkdir(parents=True, exist_ok=True)
    own = executor is None
    if own:
        from rodbvp.runs.precompile import precompile_kernels
        from rodbvp.workers import process_pool

        # on a cold cache: compiled once, on two cores, not in every worker
        precompile_kernels(announce=sys.stderr if progress else None)
        executor = process_pool(max_workers, spawn=True)
    records: list[dict] = []
    try:
        futures = {executor.submit(_run_one, raw, str(runs_root / f"{index:04d}"), index, combinations[index]): index
                   for index, raw in enumerate(configs)}
        for future in as_completed(futures):
            index = futures[future]
            try:
                record = future.result()
            except Exception as error:  # the worker itself died (e.g. killed, out of memory)
                record = {"index": index, "values": combinations[index], "folder": str(runs_root / f"{index:04d}"),
                          "status": "failed", "error": f"{type(error).__name__}: {error}", "points": 0}
            records.append(record)
            if progress:
                state = "done" if record["status"] == "done" else f"FAILED: {record['error']}"
                print(f"sweep run {index} ({len(records)}/{len(configs)}): {record.get('points', 0)} points, "
                      f"{state}", file=sys.stderr, flush=True)
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    records.sort(key=lambda r: r["index"])
    _merge(folder, records, list(combinations[0]), pd)
    return SweepResult(folder, records)


def _merge(folder: Path, records: list[dict], keys: list[str], pd) -> None:
    """The merged tables: the run number and the swept values lead each row."""
    for name in ("points.csv", "special_points.csv"):
        frames = []
        for record in records:
            path = Path(record["folder"]) / name
            if record["status"] != "done" or not path.exists():
                continue
            # as text: every cell is copied as the run wrote it
            frame = pd.read_csv(path, dtype=str, keep_default_na=False)
            lead = {"run": record["index"], **{k.split(".", 1)[1]: _cell(record["values"][k]) for k in keys}}
            for position, (column, value) in enumerate(lead.items()):
                frame.insert(position, column if column not in frame else f"sweep_{column}", value)
            frames.append(frame)
        if frames:
            pd.concat(frames, ignore_index=True).to_csv(folder / name, index=False, lineterminator="\n")
    rows = [{"run": r["index"], **{k: _cell(r["values"][k]) for k in keys}, "status": r["status"],
             "points": r.get("points", 0), "seconds": r.get("seconds", ""), "peak_rss_mib": r.get("peak_rss_mib", ""),
             "error": r.get("error", ""), "folder": r["folder"]} for r in records]
    pd.DataFrame(rows).to_csv(folder / "sweep.csv", index=False, lineterminator="\n")


def _cell(value):
    return toml_repr(value) if isinstance(value, (list, tuple, Mapping)) else value


def sweep_config(path: Path | str, out: Path | str | None = None, executor: Executor | None = None,
                 max_workers: int | None = None, progress: bool = True, overwrite: bool = False) -> SweepResult:
    """Run a sweep config: a run config with ``[sweep.SECTION]`` tables of lists (:func:`sweep`)."""
    raw = read_toml(path)
    checker = Checker(str(path))
    table = raw.pop("sweep", None)
    if not isinstance(table, Mapping) or not table:
        raise ConfigError(f"{path}: a sweep config needs [sweep.problem] (or [sweep.continuation], "
                          "[sweep.switch]) tables of lists; for a single run use `rodbvp run`")
    axes = {}
    for dotted, values in _flatten(table).items():
        if not isinstance(values, list) or not values:
            checker.add("sweep", dotted, values, "expected a non-empty list of values")
        axes[dotted] = values
    checker.raise_if_any()
    name = raw.get("run", {}).get("name", Path(path).stem) if isinstance(raw.get("run"), Mapping) else Path(path).stem
    folder = Path(out) if out is not None else DEFAULT_OUTPUT_ROOT / str(name)
    return sweep(raw, axes, folder, executor=executor, max_workers=max_workers, progress=progress,
                 overwrite=overwrite, source=str(path))


__all__ = ["SweepResult", "grid", "sweep", "sweep_config"]
