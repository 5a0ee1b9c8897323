"""Scripted continuation runs from TOML configs (``rodbvp run CONFIG.toml``).

A config names a problem, the parameter to continue in, step control and bounds, and
optionally branch switching at the branch points found::

    [problem]
    kind = "elastica_pinned"       # see rodbvp.runs.problems.PROBLEMS
    load = 1.0

    [continuation]
    parameter = "P"
    ds = 1.0
    max_steps = 60
    bounds = [0.0, 100.0]

    [switch]                       # optional
    at = [1]                       # which BPs of branch 1 (1-based), or "all"
    max_steps = 40
    bounds = [0.0, 70.0]
    problem = {fix_rotation = true}  # optional: builder arguments changed on new branches

The output folder gets points.csv, special_points.csv, solutions/, points.parquet,
summary.json, summary.txt and bifurcation.png.  A run interrupted before summary.json
was written resumes from the last stored point when started again on the same folder.
"""

from __future__ import annotations

import inspect
import json
import time
import tomllib
from dataclasses import fields
from pathlib import Path

import numpy as np

from rodbvp.continuation.branch import BranchWriter, read_points, read_special_points
from rodbvp.continuation.engine import Continuation, ContinuationError
from rodbvp.continuation.points import Branch, BranchScales
from rodbvp.continuation.settings import ContinuationSettings, SettingsError
from rodbvp.runs.problems import PROBLEMS

#: Config sections and the keys each may hold (besides problem builder arguments).
SECTIONS = {"run", "problem", "continuation", "switch", "plot"}
SWITCH_KEYS = {"at", "senses", "max_steps", "bounds", "ds", "ds_max", "problem"}
RUN_KEYS = {"name", "output"}
PLOT_KEYS = {"x", "y"}
#: Default output root when neither --out nor [run] output is given.
DEFAULT_OUTPUT_ROOT = Path("runs")


class ConfigError(ValueError):
    """A config that cannot be run; the message names the key and what to change."""


def load_config(path: Path | str) -> dict:
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"config {path} does not exist")
    try:
        config = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"config {path} is not valid TOML: {error}") from None
    unknown = set(config) - SECTIONS
    if unknown:
        raise ConfigError(f"config {path}: unknown sections {sorted(unknown)}; allowed: {sorted(SECTIONS)}")
    for section in ("problem", "continuation"):
        if section not in config:
            raise ConfigError(f"config {path}: a [{section}] section is required")
    return config


def _check_keys(section: str, table: dict, allowed: set[str]) -> None:
    unknown = set(table) - allowed
    if unknown:
        raise ConfigError(f"[{section}]: unknown keys {sorted(unknown)}; allowed: {sorted(allowed)}")


def settings_from(table: dict, section: str = "continuation") -> ContinuationSettings:
    """ContinuationSettings from a config table (``parameter`` and ``direction`` excluded)."""
    allowed = {f.name for f in fields(ContinuationSettings)} - {"events", "stop_when"}
    values = {k: v for k, v in table.items() if k not in ("parameter", "direction")}
    _check_keys(section, values, allowed)
    try:
        return ContinuationSettings(**values)
    except SettingsError as error:
        raise ConfigError(f"[{section}] {error}") from None


def build_problem(table: dict):
    table = dict(table)
    kind = table.pop("kind", None)
    if kind not in PROBLEMS:
        raise ConfigError(f"[problem] kind must be one of {sorted(PROBLEMS)}, got {kind!r}")
    try:
        return PROBLEMS[kind](**table)
    except TypeError as error:
        named = [p.name for p in inspect.signature(PROBLEMS[kind]).parameters.values()
                 if p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)]
        accepted = f" (its keys: {', '.join(named)})" if named else ""
        raise ConfigError(f"[problem] kind {kind!r}: {error}{accepted}") from None
    except ValueError as error:
        raise ConfigError(f"[problem] kind {kind!r}: {error}") from None


def _switch_targets(branch: Branch, at) -> list:
    points = branch.of_type("BP")
    if at == "all":
        return points
    try:
        return [points[i - 1] for i in at if 1 <= i <= len(points)]
    except TypeError:
        raise ConfigError(f'[switch] at must be "all" or a list of BP numbers, got {at!r}') from None


def run_config(path: Path | str, out: Path | str | None = None, progress: bool = True) -> Path:
    """Run a config; returns the output folder."""
    config = load_config(path)
    run_table = config.get("run", {})
    _check_keys("run", run_table, RUN_KEYS)
    name = run_table.get("name", Path(path).stem)
    folder = Path(out) if out is not None else Path(run_table.get("output", DEFAULT_OUTPUT_ROOT / name))
    cont = dict(config["continuation"])
    if "parameter" not in cont:
        raise ConfigError("[continuation] parameter is required (the held parameter to continue in)")
    parameter = cont["parameter"]
    direction = float(cont.get("direction", 1.0))
    settings = settings_from(cont)
    problem, guess = build_problem(config["problem"])
    if parameter not in problem.held_parameters:
        raise ConfigError(f"[continuation] parameter {parameter!r} cannot be continued in {problem.name}; "
                          f"choose one of its held parameters {problem.held_parameters}")
    switch = dict(config.get("switch", {}))
    _check_keys("switch", switch, SWITCH_KEYS)
    started = time.perf_counter()
    resuming = (folder / "points.csv").exists() and not (folder / "summary.json").exists()
    writer = BranchWriter(folder)
    try:
        engine = Continuation(problem, parameter, settings, writer, progress=progress)
        if resuming:
            primary = engine.resume(folder, branch_id=1)
            primary.points, primary.rows = _reload_points(engine, folder, 1)
            primary.scales = BranchScales.of(primary.points[0].solution)
        else:
            primary = engine.run(engine.start_point(guess), direction=direction)
    except ContinuationError as error:
        raise ConfigError(f"{name}: {error}") from None
    branches = [primary]
    if switch:
        switch_settings = dict(cont)
        switch_settings.update({k: v for k, v in switch.items() if k not in ("at", "senses", "problem")})
        new_settings = settings_from(switch_settings, "switch")
        other = None
        if "problem" in switch:
            other, _ = build_problem({**config["problem"], **switch["problem"]})
        for bp in _switch_targets(primary, switch.get("at", [1])):
            branches += engine.switch(primary, bp, senses=tuple(switch.get("senses", (1.0,))), problem=other,
                                      settings=new_settings)
    elapsed = time.perf_counter() - started
    _summarise(folder, name, parameter, branches, elapsed, config.get("plot", {}))
    return folder


def _reload_points(engine: Continuation, folder: Path, branch_id: int) -> tuple[list, list[dict]]:
    """Points of a stored branch, re-analysed (for switching after a resumed run), and
    their table rows."""
    from rodbvp.bvp.solve import Solution
    from rodbvp.continuation.branch import load_solution

    rows = read_points(folder)
    rows = rows[rows["branch"] == branch_id].sort_values("point")
    points, previous, scales = [], None, None
    for _, row in rows.iterrows():
        data = load_solution(folder, branch_id, int(row["point"]))
        engine.check_stored(data, folder)
        solution = Solution(engine.extended, data["t"], data["y"], data["p"])
        scales = BranchScales.of(solution) if scales is None else scales
        point = engine.analyse(solution, previous, scales)
        point.type, point.label = row["type"], row["label"] if row["type"] else None
        point.kernel_dimension = int(row.get("kernel_dimension", 0) or 0)
        previous = point.tangent
        points.append(point)
    return points, rows.to_dict("records")


def _summarise(folder: Path, name: str, parameter: str, branches: list[Branch], elapsed: float,
               plot: dict) -> None:
    special = read_special_points(folder)
    summary = {
        "name": name,
        "parameter": parameter,
        "seconds": round(elapsed, 2),
        "branches": [{"id": b.id, "points": len(b.points), "origin": b.origin, "stop": b.stop_reason,
                      "warnings": b.warnings} for b in branches],
        "special_points": special[["branch", "point", "label", "type", "value"]].to_dict("records"),
    }
    lines = [f"run {name}: continuation in {parameter}, {elapsed:.1f} s"]
    for b in summary["branches"]:
        origin = f" from BP label {b['origin'][1]} of branch {b['origin'][0]}" if b["origin"] else ""
        lines.append(f"  branch {b['id']}{origin}: {b['points']} points; {b['stop']}")
        lines += [f"    warning: {w}" for w in b["warnings"]]
    lines.append("special points:")
    for row in summary["special_points"]:
        lines.append(f"  {row['type']:>2} label {row['label']} branch {row['branch']} point {row['point']}: "
                     f"{parameter} = {row['value']:.12g}")
    (folder / "summary.txt").write_text("\n".join(lines) + "\n")
    _plot(folder, parameter, plot)
    (folder / "summary.json").write_text(json.dumps(summary, indent=2, default=_jsonable))


def _jsonable(value):
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating,)):
        return float(value)
    return str(value)


def _plot(folder: Path, parameter: str, plot: dict) -> None:
    _check_keys("plot", plot, PLOT_KEYS)
    from rodbvp.plots.diagrams import bifurcation_diagram

    bifurcation_diagram(read_points(folder), x=plot.get("x", "value"), y=plot.get("y", "amplitude"),
                        xlabel=parameter, path=folder / "bifurcation.png")
