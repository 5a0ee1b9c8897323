"""What a run found, written at its end: summary.md (every branch and special point with its
parameter, loads and kernel dimension beside the classical or linearised prediction),
summary.txt (the short text printed at the end), summary.json (the same as data) and the
figures.  Everything comes from the tables on disk and the run state, so a resumed run's
summary equals an uninterrupted one's (except the line with the timings).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rodbvp.runs.predictions import MATCH_RTOL, nearest, predictions

if TYPE_CHECKING:
    import pandas as pd

    from rodbvp.runs.figures import FigureWorker

#: The summary.md line that carries the timings starts with this (the rest is reproducible).
TIMING_PREFIX = "Computed in "


def _number(value, digits: int = 10) -> str:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return ""
    if not math.isfinite(number):
        return ""
    return f"{number:.{digits}g}"


def _integer(value) -> str:
    try:
        return str(int(float(value)))
    except (TypeError, ValueError):
        return ""


def read_tables(folder: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(points.csv, special_points.csv) of the run in ``folder``, as the summary and the figures read them."""
    from rodbvp.continuation.branch import read_points, read_special_points

    return read_points(folder), read_special_points(folder)


def summary_data(folder: Path, prepared, state, tables: tuple[pd.DataFrame, pd.DataFrame] | None = None) -> dict:
    """The summary as data (the contents of summary.json); ``tables``: the :func:`read_tables` of
    ``folder``, where the caller has them."""
    config = prepared.config
    points, special = read_tables(folder) if tables is None else tables
    domain = prepared.problem.domain.get(config.parameter)
    predicted = predictions(config.kind.name, config.problem, config.parameter, config.settings.bounds, domain)
    branches = []
    for task in state.tasks:
        rows = points[points["branch"] == task.branch]
        origin = None if task.kind == "root" else {"branch": task.parent, "bp": task.bp, "label": task.label,
                                                    "sense": task.sense}
        branches.append({
            "branch": task.branch, "origin": origin, "status": task.status, "points": int(len(rows)),
            "from": float(rows["value"].min()) if len(rows) else None,
            "to": float(rows["value"].max()) if len(rows) else None,
            "stop": task.stop, "stop_reason": task.stop_reason, "warnings": state.warnings(task),
        })
    found = []
    matched = set()
    for _, row in special.iterrows():
        entry = {"label": _integer(row.get("label")), "branch": int(row["branch"]), "point": _integer(row.get("point")),
                 "type": row["type"], "status": row.get("status", "located"), "value": float(row["value"])}
        for key in ("s3", "f", "j", "nu", "energy", "L"):
            entry[key] = float(row[key]) if _number(row.get(key)) else None
        entry["kernel_dimension"] = _integer(row.get("kernel_dimension"))
        entry["prediction"] = entry["predicted"] = entry["relative_difference"] = None
        if row["type"] == "BP" and int(row["branch"]) == 1:
            best, difference = nearest(entry["value"], predicted)
            if best is not None:
                entry.update(prediction=best.name, predicted=best.value, relative_difference=difference)
                if difference <= MATCH_RTOL:
                    matched.add(best.name)
        found.append(entry)
    missing = [{"name": p.name, "value": p.value} for p in predicted if p.name not in matched]
    return {"name": config.name, "config": config.source, "kind": config.kind.name,
            "problem": prepared.problem.name, "parameter": config.parameter,
            "bounds": list(config.settings.bounds), "branches": branches, "special_points": found,
            "predicted_not_found": missing, "seconds": round(state.seconds, 2), "sessions": state.sessions}


def markdown(data: dict) -> str:
    """summary.md."""
    parameter = data["parameter"]
    lines = [f"# {data['name']}", "",
             f"{data['problem']} (kind `{data['kind']}`, config `{data['config']}`), continued in `{parameter}` "
             f"within [{_number(data['bounds'][0])}, {_number(data['bounds'][1])}].", "",
             "## Branches", "",
             "| branch | from | points | " + parameter + " range | how it ended |", "|---|---|---|---|---|"]
    for b in data["branches"]:
        origin = "start" if b["origin"] is None else \
            f"BP {b['origin']['bp']} (label {b['origin']['label']}) of branch {b['origin']['branch']}, " \
            f"sense {b['origin']['sense']:+g}"
        span = f"{_number(b['from'], 8)} … {_number(b['to'], 8)}" if b["points"] else ""
        reason = b["stop_reason"] if b["status"] == "done" else f"({b['status']})"
        lines.append(f"| {b['branch']} | {origin} | {b['points']} | {span} | {reason} |")
    lines += ["", "## Special points", "",
              "EP end point, LP fold, BP branch point, UZ user event; `status` located, or bracketed (detected "
              "between two points, not located: the value is the bracket's middle).  Loads scaled by the bending "
              "stiffness: f = |F|, j = J the axial torque, ν the intrinsic tension, h the energy.", "",
              f"| label | branch | type | status | {parameter} | s3 | f | j | ν | h | kernel | prediction | "
              "predicted | rel. difference |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in data["special_points"]:
        cells = [p["label"], str(p["branch"]), p["type"], p["status"], _number(p["value"], 12)]
        cells += [_number(p[k], 8) for k in ("s3", "f", "j", "nu", "energy")]
        cells += [p["kernel_dimension"] if p["type"] == "BP" else "", p["prediction"] or "",
                  _number(p["predicted"], 12), f"{p['relative_difference']:.1e}" if p["relative_difference"]
                  is not None else ""]
        lines.append("| " + " | ".join(cells) + " |")
    if data["predicted_not_found"]:
        lines += ["", "## Predicted in the range, not located on branch 1", ""]
        lines += [f"- {m['name']}: {parameter} = {_number(m['value'], 12)}" for m in data["predicted_not_found"]]
    warnings = [(b["branch"], w) for b in data["branches"] for w in b["warnings"]]
    lines += ["", "## Warnings", ""]
    lines += [f"- branch {b}: {w}" for b, w in warnings] or ["none"]
    lines += ["", "## Files", "",
              "`points.csv` (every point), `special_points.csv`, `solutions/` (the solution at every point), "
              "`bifurcation.png`; the columns are described in docs/CONFIG.md.", "",
              f"{TIMING_PREFIX}{data['seconds']:.1f} s ({data['sessions']} session"
              f"{'s' if data['sessions'] != 1 else ''}).", ""]
    return "\n".join(lines)


def text(data: dict) -> str:
    """summary.txt: what the CLI prints at the end."""
    parameter = data["parameter"]
    total = sum(b["points"] for b in data["branches"])
    lines = [f"run {data['name']}: {data['problem']}, continued in {parameter}; "
             f"{len(data['branches'])} branch{'es' if len(data['branches']) != 1 else ''}, {total} points"]
    for b in data["branches"]:
        origin = "" if b["origin"] is None else \
            f" from BP label {b['origin']['label']} of branch {b['origin']['branch']}"
        lines.append(f"  branch {b['branch']}{origin}: {b['points']} points; {b['stop_reason']}")
        lines += [f"    warning: {w}" for w in b["warnings"]]
    shown = [p for p in data["special_points"] if p["type"] != "EP"]
    lines.append("special points:" if shown else "special points: none besides the end points")
    for p in shown:
        where = f"label {p['label']}" if p["label"] else p["status"]
        kernel = f", kernel dimension {p['kernel_dimension']}" if p["type"] == "BP" else ""
        prediction = ""
        if p["prediction"] and p["relative_difference"] is not None and p["relative_difference"] < 0.05:
            prediction = f"  [{p['prediction']}: {_number(p['predicted'], 10)}, rel. {p['relative_difference']:.1e}]"
        lines.append(f"  {p['type']:>2} {where} branch {p['branch']}: {parameter} = {_number(p['value'], 12)}"
                     f"{kernel}{prediction}")
    return "\n".join(lines) + "\n"


def write_summary(folder: Path, prepared, state, figures: FigureWorker | None = None) -> dict:
    """Write summary.md, summary.txt, summary.json and the figures (by the run's figure worker
    ``figures`` while the summary files are written, where there is one and it draws them;
    else here, :mod:`rodbvp.runs.figures`); returns the data."""
    from rodbvp.runs.figures import draw, figure_data

    tables = read_tables(folder)  # once, for the summary and the figures
    data = summary_data(folder, prepared, state, tables)
    shown = figure_data(folder, prepared, state, tables)
    submitted = figures is not None and figures.submit(shown)
    (folder / "summary.md").write_text(markdown(data))
    (folder / "summary.txt").write_text(text(data))
    (folder / "summary.json").write_text(json.dumps(data, indent=2, default=_plain) + "\n")
    if not (submitted and figures.drawn()):
        draw(shown)
    return data


def _plain(value):
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return str(value)


__all__ = ["TIMING_PREFIX", "markdown", "read_tables", "summary_data", "text", "write_summary"]
