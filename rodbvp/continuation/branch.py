"""Branches as data: a table of points on disk, written as they are computed.

Each point is one row (branch, point, label, type, step size, continuation parameter,
every parameter, the loads f, j, nu, energy, s3, L and amplitude measures) appended to
``points.csv`` and flushed at once; labelled points (EP, LP, BP, UZ) also go to
``special_points.csv``.  The solution at every point (mesh, states, parameters) is saved
as ``solutions/b{branch}_p{point}.npz``, so any point can be reloaded to restart a
continuation from it, as with AUTO's labels.  ``points.parquet`` is rewritten when a
branch closes (where pyarrow is present).  A crash or Ctrl-C loses nothing already
written.
"""

from __future__ import annotations

import csv
import itertools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from rodbvp.continuation.observers import Observer

#: Columns every row has, in this order; parameters and measures follow.
BASE_COLUMNS = ("branch", "point", "label", "type", "status", "step", "ds", "parameter", "value",
                "s3", "f", "j", "nu", "energy", "L")
#: Point types (AUTO's names; "" is a regular point).
POINT_TYPES = ("EP", "LP", "BP", "UZ", "")


@dataclass
class BranchWriter(Observer):
    """Appends rows and solutions of any number of branches to one output folder (an
    :class:`~rodbvp.continuation.observers.Observer` of the engine, which also numbers the
    branches and the labels)."""

    folder: Path
    columns: list[str] = field(default_factory=list)
    _next_label: int = 1

    def __post_init__(self) -> None:
        self.folder = Path(self.folder)
        (self.folder / "solutions").mkdir(parents=True, exist_ok=True)
        if self.points_path.exists() and self.points_path.stat().st_size:
            self.columns = list(pd.read_csv(self.points_path, nrows=0).columns)
        for path in (self.points_path, self.special_path):
            if path.exists() and path.stat().st_size:
                labels = pd.read_csv(path, usecols=["label"])["label"].dropna()
                if len(labels):
                    self._next_label = max(self._next_label, int(labels.max()) + 1)

    @property
    def points_path(self) -> Path:
        return self.folder / "points.csv"

    @property
    def special_path(self) -> Path:
        return self.folder / "special_points.csv"

    def solution_path(self, branch: int, point: int) -> Path:
        return solution_file(self.folder, branch, point)

    def branch_path(self, branch: int) -> Path:
        """What continuing a branch needs besides its points: its scales and amplitude reference."""
        return branch_file(self.folder, branch)

    def branch_ids(self):
        """Branch numbers after the highest one already in the folder: 1, 2, ... for a new one."""
        start = 1
        if self.points_path.exists() and self.points_path.stat().st_size:
            branches = pd.read_csv(self.points_path, usecols=["branch"])["branch"]
            if len(branches):
                start = int(branches.max()) + 1
        return itertools.count(start)

    def new_label(self) -> int:
        label = self._next_label
        self._next_label += 1
        return label

    def _append(self, path: Path, row: dict) -> None:
        if not self.columns:
            self.columns = list(BASE_COLUMNS) + [k for k in row if k not in BASE_COLUMNS]
        new = not path.exists() or path.stat().st_size == 0
        with path.open("a", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=self.columns, extrasaction="ignore", lineterminator="\n")
            if new:
                writer.writeheader()
            writer.writerow(row)
            handle.flush()

    def write(self, row: dict, t: np.ndarray, y: np.ndarray, p: np.ndarray,
              parameter_names: tuple[str, ...], unknowns: tuple[str, ...],
              state_names: tuple[str, ...] = (), residuals: np.ndarray | None = None) -> None:
        """Append a point (and its solution, with the names of its state rows and solve_bvp's
        interval residuals, which the mesh coarsening of a resumed step reads); labelled points
        also to special_points.csv."""
        extra = {} if residuals is None else {"residuals": np.asarray(residuals)}
        np.savez(self.solution_path(row["branch"], row["point"]), t=t, y=y, p=p,
                 parameter_names=np.array(parameter_names), unknowns=np.array(unknowns),
                 state_names=np.array(state_names), **extra)
        self._append(self.points_path, row)
        if row["type"]:
            self._append(self.special_path, row)

    def mark(self, row: dict) -> None:
        """A labelled row for special_points.csv only (a point already in points.csv)."""
        self._append(self.special_path, row)

    def truncate(self, branch: int, last_point: int, last_step: int) -> None:
        """Drop what branch ``branch`` wrote after its point ``last_point`` (step ``last_step``):
        later rows of points.csv and special_points.csv and their solutions -- the state of the
        tables just after that point was accepted, from which a resumed run writes them again.
        The kept lines are kept byte for byte."""
        for path in (self.points_path, self.special_path):
            if not path.exists():
                continue
            lines = path.read_text().splitlines(keepends=True)
            header = next(csv.reader(lines[:1]))
            index = {name: header.index(name) for name in ("branch", "point", "step")}
            kept = lines[:1]
            for line in lines[1:]:
                fields = next(csv.reader([line]))
                point = fields[index["point"]]
                later = fields[index["branch"]] == str(branch) and (
                    (point != "" and int(point) > last_point)
                    or (point == "" and int(fields[index["step"]]) > last_step)
                    # the EP mark of a branch that ran out of steps: it goes on now
                    or (path == self.special_path and point == str(last_point) and last_point > 0
                        and fields[header.index("type")] == "EP"))
                if not later:
                    kept.append(line)
            path.write_text("".join(kept))
        for point in stored_points(self.folder, branch):
            if point > last_point:
                solution_file(self.folder, branch, point).unlink()
        self._next_label = 1 + max([0] + [int(v) for path in (self.points_path, self.special_path)
                                          if path.exists() and path.stat().st_size
                                          for v in pd.read_csv(path, usecols=["label"])["label"].dropna()])

    # -- the observer interface ------------------------------------------------------
    def started(self, branch) -> None:
        scales = branch.scales
        np.savez(self.branch_path(branch.id), weights=scales.weights, base_nodes=scales.base_nodes,
                 reference=np.zeros((0, 0)) if branch.reference is None else branch.reference,
                 origin=np.array(branch.origin if branch.origin else (), dtype=np.int64))

    def point(self, branch, point, row: dict) -> None:
        problem = point.solution.problem
        self.write(row, point.solution.t, point.solution.y, point.solution.p, problem.parameter_names,
                   problem.unknowns, problem.equations.layout.names, point.solution.rms_residuals)

    def special(self, branch, special, row: dict) -> None:
        self.mark(row)

    def marked(self, branch, point, row: dict) -> None:
        self.mark(row)

    def finished(self, branch) -> None:
        self.close()

    def close(self) -> None:
        """Rewrite points.parquet from the CSV (where pyarrow is present)."""
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            return
        if self.points_path.exists():
            pd.read_csv(self.points_path).to_parquet(self.folder / "points.parquet")


def read_points(folder: Path | str) -> pd.DataFrame:
    """Every point of every branch in an output folder."""
    return pd.read_csv(Path(folder) / "points.csv", keep_default_na=False,
                       dtype={"type": str}, na_values={"label": [""]})


def read_special_points(folder: Path | str) -> pd.DataFrame:
    """The labelled points (EP, LP, BP, UZ) of an output folder."""
    path = Path(folder) / "special_points.csv"
    if not path.exists():
        return pd.DataFrame(columns=list(BASE_COLUMNS))
    return pd.read_csv(path, keep_default_na=False, dtype={"type": str})


def load_branch(folder: Path | str, branch: int) -> dict | None:
    """The scales, amplitude reference and origin stored for a branch (None for folders
    written before they were stored)."""
    path = branch_file(folder, branch)
    if not path.exists():
        return None
    data = np.load(path)
    return {key: data[key] for key in data.files}


def solution_file(folder: Path | str, branch: int, point: int) -> Path:
    """Where the solution at ``point`` of ``branch`` is stored."""
    return Path(folder) / "solutions" / f"b{branch}_p{point}.npz"


def branch_file(folder: Path | str, branch: int) -> Path:
    """Where a branch's scales, amplitude reference and origin are stored."""
    return Path(folder) / "solutions" / f"b{branch}_branch.npz"


def stored_points(folder: Path | str, branch: int) -> list[int]:
    """The points of ``branch`` with a stored solution, in order."""
    return sorted(int(path.stem.split("_p")[1]) for path in (Path(folder) / "solutions").glob(f"b{branch}_p*.npz"))


def load_solution(folder: Path | str, branch: int, point: int) -> dict:
    """Mesh, states and parameters stored for one point (FileNotFoundError naming the points
    that are stored when it is not one of them)."""
    path = solution_file(folder, branch, point)
    if not path.exists():
        stored = stored_points(folder, branch)
        held = f"points {stored[0]} to {stored[-1]}" if stored else "no points"
        raise FileNotFoundError(f"{folder} holds no solution for point {point} of branch {branch} (it holds {held})")
    data = np.load(path)
    return {key: data[key] for key in data.files}
