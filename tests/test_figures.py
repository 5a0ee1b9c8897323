"""The figure worker (rodbvp.runs.figures): the figures it draws for a run are the files the run's
process draws itself, byte for byte, and a worker that cannot draw them leaves them to the run."""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from rodbvp.runs import figures as figures_module
from rodbvp.runs.figures import FigureWorker
from rodbvp.runs.runner import run_config

#: A short run whose folder has both figures: the pinned elastica through its first BP.
CONFIG = {"problem": {"kind": "elastica_pinned", "load": 1.0, "nodes": 41},
          "continuation": {"parameter": "P", "ds": 2.0, "ds_max": 4.0, "max_steps": 6}}
FIGURES = ("bifurcation.png", "shapes.png")


@pytest.fixture(scope="module")
def drawn_here(tmp_path_factory) -> Path:
    """The run with its figures drawn in this process."""
    return run_config(CONFIG, out=tmp_path_factory.mktemp("here") / "run", progress=False)


def _refuse(*args, **kwargs):
    raise AssertionError("the figures were drawn in the run's process, not by the worker")


def test_the_worker_draws_the_run_s_own_figures(drawn_here: Path, tmp_path: Path, monkeypatch) -> None:
    worker = FigureWorker.start()
    assert worker is not None
    # drawing in this process fails the run: the figures below are the worker's
    monkeypatch.setattr(figures_module, "draw", _refuse)
    try:
        folder = run_config(CONFIG, out=tmp_path / "run", progress=False, figures=worker)
    finally:
        worker.close()
    assert worker.process.returncode == 0
    for name in FIGURES:
        assert (folder / name).read_bytes() == (drawn_here / name).read_bytes(), name


def test_a_worker_that_ended_leaves_the_figures_to_the_run(drawn_here: Path, tmp_path: Path) -> None:
    worker = FigureWorker.start()
    worker.process.kill()
    worker.process.wait()
    try:
        folder = run_config(CONFIG, out=tmp_path / "run", progress=False, figures=worker)
    finally:
        worker.close()
    for name in FIGURES:
        assert (folder / name).read_bytes() == (drawn_here / name).read_bytes(), name


def test_a_worker_that_does_not_answer_is_killed_and_the_run_draws(drawn_here: Path, tmp_path: Path,
                                                                   monkeypatch) -> None:
    # a worker that neither reads its stdin nor answers (hung): the run gives it up after
    # DRAW_TIMEOUT, kills it and draws the figures itself
    hung = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)
    worker = FigureWorker(hung)
    monkeypatch.setattr(figures_module, "DRAW_TIMEOUT", 1.0)
    data_files = set(Path(tempfile.gettempdir()).glob("rodbvp-figures-*"))
    try:
        folder = run_config(CONFIG, out=tmp_path / "run", progress=False, figures=worker)
        assert hung.wait(timeout=5) != 0  # killed (it would sleep on), before the run drew the figures
    finally:
        worker.close()
    for name in FIGURES:
        assert (folder / name).read_bytes() == (drawn_here / name).read_bytes(), name
    assert set(Path(tempfile.gettempdir()).glob("rodbvp-figures-*")) == data_files  # its data file removed


def test_a_worker_given_nothing_ends_at_once_when_closed() -> None:
    worker = FigureWorker.start()
    worker.close()  # a run that failed before its figures: nothing to wait for
    assert worker.process.returncode is not None
