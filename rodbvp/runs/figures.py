"""The figures of a run, bifurcation.png and shapes.png, drawn by a process of their own.

Drawn in the run's process, they were a third of a warm ``rodbvp run`` of the README's config
(1.1-1.6 s of 4.3 s on the 2-core machine here): matplotlib's import (0.43-0.64 s), the
first figure's fonts, mathtext and PNG writer, and the two figures.  The run's second core is
idle meanwhile.  So ``rodbvp run`` starts a figure worker, ``python -m rodbvp.runs.figures``,
first of all (:class:`FigureWorker`): while the run imports its own modules, loads its kernels
and computes, it imports matplotlib, draws a small figure of every kind of element the run's
figures have, and waits (on a cold kernel cache, before the kernels are compiled on both cores:
by then it is waiting).  At the end the run's process gathers what the figures show
(:func:`figure_data`: the tables, and the shapes' centrelines, computed with the kernels it has
loaded), hands it to the worker, writes the summary files and waits for the worker's figures
(:func:`rodbvp.runs.summary.write_summary`).  Warm runs of the README's config took 2.53-2.56 s
against 3.19-3.88 s without the worker (three alternating pairs; 2.47-2.94 s in five runs of
``benchmarks/bench_cold_start.py``), and cold ones 23.2-27.0 s against 25.5-27.9 s.

Where the worker cannot be started, ends early, fails or takes longer than DRAW_TIMEOUT, the
run's process draws the figures itself (:func:`draw`, the worker's own code): the same files,
byte for byte (tests/test_figures.py).
"""

from __future__ import annotations

import importlib
import io
import os
import pickle
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from rodbvp.workers import ended, module_process, said

if TYPE_CHECKING:
    import pandas as pd

    from rodbvp.plots.shapes import ShapePanels

#: What the worker says on its stdout once it has drawn the figures.
DRAWN = "figures drawn"
#: How long the run's process waits for the worker's figures before drawing them itself, and
#: for the worker to end: a guard against a hung worker, many times the 0.3-0.5 s it takes.
DRAW_TIMEOUT = 60.0
#: The modules that draw a run's figures (:func:`draw`).
FIGURE_MODULES = ("rodbvp.plots.diagrams", "rodbvp.plots.shapes")


@dataclass
class FigureData:
    """What a run's figures show: the tables (points.csv and special_points.csv as read), the
    axes and title of the bifurcation diagram with the branches' origins, and the shapes'
    panels (None: no shapes figure); ``folder`` is where they are written."""

    folder: Path
    points: pd.DataFrame
    special: pd.DataFrame
    x: str
    y: str
    title: str
    origins: dict[int, tuple[int, int]]
    shapes: ShapePanels | None


def figure_data(folder: Path, prepared, state, tables: tuple[pd.DataFrame, pd.DataFrame]) -> FigureData:
    """The :class:`FigureData` of the run in ``folder`` (its prepared config and state, and its
    tables as read, :func:`rodbvp.runs.summary.read_tables`)."""
    from rodbvp.bvp.shape import has_centreline

    config = prepared.config
    shapes = None
    if config.plot["shapes"] and has_centreline(prepared.problem):
        from rodbvp.plots.shapes import run_shape_panels

        shapes = run_shape_panels(folder)
    origins = {t.branch: (t.parent, t.label) for t in state.tasks if t.kind == "switch"}
    points, special = tables
    # the folder absolute: the worker may not share the caller's working directory
    return FigureData(Path(folder).resolve(), points, special, config.plot["x"], config.plot["y"], config.name,
                      origins, shapes)


def draw(data: FigureData) -> None:
    """Draw bifurcation.png and, with panels, shapes.png into ``data.folder``."""
    from rodbvp.plots.diagrams import bifurcation_diagram
    from rodbvp.plots.shapes import draw_shapes

    bifurcation_diagram(data.points, x=data.x, y=data.y, special=data.special, origins=data.origins,
                        title=data.title, path=data.folder / "bifurcation.png")
    if data.shapes is not None:
        draw_shapes(data.shapes, path=data.folder / "shapes.png")


class FigureWorker:
    """The figure worker of a run (module docstring): :meth:`start` it, :meth:`submit` the
    figures' data to it, ask whether it has :meth:`drawn` them, :meth:`close` it."""

    def __init__(self, process: subprocess.Popen) -> None:
        self.process = process
        self._drawn = False
        self._data: Path | None = None

    @classmethod
    def start(cls) -> FigureWorker | None:
        """A worker started, or None where it cannot be."""
        try:
            return cls(module_process(__name__))
        except OSError:
            return None

    def submit(self, data: FigureData) -> bool:
        """Hand ``data`` to the worker; whether it took it (False: it has ended, or no temporary
        file can be written).  The data goes into a temporary file whose name is the one line
        written to the worker: a line never fills the pipe, so that a worker that does not read
        (still importing, or hung) cannot hold the run up here (the tables and centrelines of a
        run pickle to 70 kB and more, a pipe holds 64 kB)."""
        try:
            handle, name = tempfile.mkstemp(prefix="rodbvp-figures-", suffix=".pickle")
            self._data = Path(name)
            with open(handle, "wb") as file:
                pickle.dump(data, file, protocol=pickle.HIGHEST_PROTOCOL)
            self.process.stdin.write(name + "\n")
            self.process.stdin.close()
        except (OSError, ValueError, pickle.PicklingError):
            return False
        return True

    def drawn(self) -> bool:
        """Whether the worker, given its data, says within DRAW_TIMEOUT that it has drawn the
        figures; one that does not is killed, so that it writes none of them any more."""
        self._drawn = said(self.process, DRAWN, DRAW_TIMEOUT)
        if not self._drawn:
            self.process.kill()
        return self._drawn

    def close(self) -> None:
        """End the worker: at once where it has drawn no figures (a run that failed or did not
        start, or a worker that did not answer: nothing of it is waited for), else as it ends;
        and remove the data file."""
        if not self._drawn:
            self.process.kill()
        ended(self.process, DRAW_TIMEOUT)
        if self._data is not None:
            self._data.unlink(missing_ok=True)


def _warm_up() -> None:
    """Draw, into memory, a small figure with every kind of element of a run's figures: mathtext
    labels, a legend, titles, a 3D panel with an arrow, constrained layout, a PNG.  matplotlib
    loads what each needs on its first use (0.3-0.6 s on the first figure of a process)."""
    from matplotlib.figure import Figure
    import numpy as np

    from rodbvp.plots import FIGURE_DPI

    figure = Figure(figsize=(4.0, 2.0), layout="constrained")
    ax = figure.add_subplot(1, 2, 1)
    ax.plot([0.0, 1.0], [0.0, 1.0], "o-", label="$P$")
    ax.set_xlabel("$P L^2 / B$")
    ax.legend(fontsize="small")
    ax.set_title("warm-up")
    panel = figure.add_subplot(1, 2, 2, projection="3d")
    panel.plot(*np.eye(3), "--")
    panel.quiver(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, arrow_length_ratio=0.1)
    panel.set_axis_off()
    figure.suptitle("warm-up")
    figure.savefig(io.BytesIO(), format="png", dpi=FIGURE_DPI)


def _worker() -> None:
    """The worker: matplotlib imported and warmed up, then the figures of the FigureData in the
    file named on stdin; it ends silently when stdin closes without a name (the run failed or
    was interrupted)."""
    for module in FIGURE_MODULES:  # imported while the run computes
        importlib.import_module(module)
    _warm_up()
    name = sys.stdin.readline().strip()
    if not name:
        return
    file = Path(name)
    data = pickle.loads(file.read_bytes())
    file.unlink(missing_ok=True)  # read; the run's process removes it where a worker ends before this
    draw(data)
    print(DRAWN, flush=True)
    # the figures are written and closed: the interpreter's teardown (matplotlib, pandas) took
    # 0.1-0.3 s more, which the run's process would wait for
    os._exit(0)


__all__ = ["FigureData", "FigureWorker", "draw", "figure_data"]


if __name__ == "__main__":
    try:
        _worker()
    except KeyboardInterrupt:  # Ctrl-C reaches the run's whole process group: the run reports it
        sys.exit(130)
