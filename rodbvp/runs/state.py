"""The run state: every branch and switch of a config run, done, running or pending.

``run_state.json`` in the output folder holds the config the run was started with and one
:class:`Task` per branch, in the order the run computes them: branch 1, then one task per
switch (BP, sense), planned as soon as branch 1 ends.  A task is marked ``running`` before its
first point is computed and ``done`` (with its stop and warnings) when its branch ends, and the
file is replaced atomically each time, so a run killed at any moment leaves a state from which
``--resume`` continues the unfinished branch, then every pending switch, in the same order and
with the same branch numbers and labels.

Warnings are logged as they happen, with the last point of their branch written before them:
a resumed branch drops those of the part it computes again (they come again) and keeps the rest.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

from rodbvp.continuation.observers import Observer

STATE_FILE = "run_state.json"
#: Version of the state file's layout.
STATE_VERSION = 1
PENDING, RUNNING, DONE = "pending", "running", "done"


@dataclass
class Task:
    """One branch of a run: the root (branch 1) or a switch at a BP of it, in one sense."""

    branch: int
    kind: str  # "root" or "switch"
    status: str = PENDING
    parent: int | None = None
    #: the BP's number on the parent (1 = its first located BP) and its label
    bp: int | None = None
    label: int | None = None
    sense: float | None = None
    stop: str = ""
    stop_reason: str = ""
    #: [{"after": last point written before it, "message": ...}]
    warnings: list = field(default_factory=list)

    def describe(self) -> str:
        if self.kind == "root":
            return f"branch {self.branch}"
        return f"branch {self.branch} (switch at BP {self.bp}, label {self.label}, of branch {self.parent}, " \
               f"sense {self.sense:+g})"


@dataclass
class RunState:
    """The state file of one output folder."""

    folder: Path
    config: dict
    source: str
    status: str = RUNNING
    tasks: list[Task] = field(default_factory=list)
    #: the switch tasks have been planned (branch 1 has ended)
    planned: bool = False
    #: seconds spent computing, over every session of the run
    seconds: float = 0.0
    sessions: int = 0
    version: int = STATE_VERSION

    @property
    def path(self) -> Path:
        return Path(self.folder) / STATE_FILE

    @classmethod
    def create(cls, folder: Path, config: dict, source: str) -> RunState:
        state = cls(Path(folder), config, source, tasks=[Task(1, "root")])
        state.save()
        return state

    @classmethod
    def load(cls, folder: Path) -> RunState:
        data = json.loads((Path(folder) / STATE_FILE).read_text())
        tasks = [Task(**task) for task in data.pop("tasks")]
        data.pop("folder", None)
        return cls(Path(folder), tasks=tasks, **data)

    @staticmethod
    def exists(folder: Path) -> bool:
        return (Path(folder) / STATE_FILE).exists()

    def save(self) -> None:
        """Replace the file atomically (a kill leaves the old or the new state, never half)."""
        data = asdict(self)
        data.pop("folder")
        temporary = self.path.with_suffix(".json.tmp")
        temporary.write_text(json.dumps(data, indent=1, default=_plain) + "\n")
        os.replace(temporary, self.path)

    # -- tasks -----------------------------------------------------------------------
    def task(self, branch: int) -> Task | None:
        return next((t for t in self.tasks if t.branch == branch), None)

    def next_unfinished(self) -> Task | None:
        return next((t for t in self.tasks if t.status != DONE), None)

    def mark(self, task: Task, status: str) -> None:
        task.status = status
        self.save()

    def finish(self, task: Task, stop: str, stop_reason: str, warnings: list[str]) -> None:
        """The branch of ``task`` ended: keep its stop and its warnings (those logged before an
        interruption and kept, then the new ones)."""
        kept = [w for w in task.warnings if w.get("kept")]
        task.warnings = kept + [{"after": None, "message": m, "kept": True} for m in warnings]
        task.stop, task.stop_reason, task.status = stop, stop_reason, DONE
        self.save()

    def log_warning(self, branch: int, after: int, message: str) -> None:
        task = self.task(branch)
        if task is not None and task.status != DONE:
            task.warnings.append({"after": after, "message": message})
            self.save()

    def keep_warnings_before(self, branch: int, point: int) -> None:
        """A branch resumes from its point ``point``: the warnings logged after it will come
        again; those before it are kept."""
        task = self.task(branch)
        task.warnings = [dict(w, kept=True) for w in task.warnings
                         if w.get("kept") or (w["after"] is not None and w["after"] < point)]
        self.save()

    def forget_warnings(self, branch: int) -> None:
        """A branch starts again from its first point."""
        self.task(branch).warnings = []
        self.save()

    def warnings(self, task: Task) -> list[str]:
        return [w["message"] for w in task.warnings]


def _plain(value):
    import numpy as np

    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot store {type(value).__name__} in the run state")


class StateRecorder(Observer):
    """Logs warnings into the run state as they happen, with the last point of their branch."""

    def __init__(self, state: RunState) -> None:
        self.state = state
        self._last: dict[int, int] = {}

    def started(self, branch) -> None:
        self._last[branch.id] = branch.offset + len(branch.points) - 1

    def point(self, branch, point, row: dict) -> None:
        self._last[branch.id] = int(row["point"])

    def warning(self, branch, message: str) -> None:
        self.state.log_warning(branch.id, self._last.get(branch.id, -1), message)


__all__ = ["DONE", "PENDING", "RUNNING", "STATE_FILE", "RunState", "StateRecorder", "Task"]
