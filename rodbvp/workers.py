"""Processes beside the run's: pools for independent runs (tables, sweeps), a process per core,
each with its BLAS limited to one thread; and helpers started as ``python -m MODULE`` that talk
to the run's process on their stdin and stdout (:func:`module_process`, :func:`said`), as the
kernel precompilation and the figure worker do.

The rods' linear algebra is small -- shooting matrices of order 10 to 20, their SVDs and
exponentials -- and there OpenBLAS's threads do not help, they contend: two table workers on
two cores, each with its default threads, took about three times as long per run as with one
thread each (the critical-twist table of ``benchmarks/bench_table.py``: 24.1 s against 6.3 s
wall; one process alone is not slowed).  Each worker limits its thread pools with threadpoolctl
on start, as joblib's and dask's workers do.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import subprocess
import sys
import threading
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

#: The variables that set the thread pools of the BLAS and OpenMP libraries when they load.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def process_pool(max_workers: int | None = None, spawn: bool = False) -> ProcessPoolExecutor:
    """A pool of ``max_workers`` processes (default: one per core) whose BLAS and OpenMP pools run
    one thread; ``spawn``: start them fresh (no fork of the caller's state)."""
    context = multiprocessing.get_context("spawn") if spawn else None
    return ProcessPoolExecutor(max_workers=max_workers or os.cpu_count() or 1, mp_context=context,
                               initializer=_one_thread)


def _one_thread() -> None:
    """A worker's start: its thread pools limited to one thread for its lifetime.  A spawned
    worker has loaded no BLAS yet, and threadpoolctl limits only the libraries loaded: the
    variables are set for those that load later, and numpy and scipy's linear algebra (each
    with its own OpenBLAS) are loaded and limited now; a forked worker inherits them loaded."""
    for variable in THREAD_VARIABLES:
        os.environ[variable] = "1"
    for library in ("numpy", "scipy.linalg"):
        importlib.import_module(library)
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1)


def module_process(module: str) -> subprocess.Popen:
    """``python -m module`` in a fresh interpreter (nothing of the caller's script is run again in
    it), with the package importable from this checkout, its stdin and stdout text pipes and its
    stderr discarded.  OSError where it cannot be started."""
    package_root = str(Path(__file__).resolve().parents[1])
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, (package_root,
                                                                             os.environ.get("PYTHONPATH")))))
    return subprocess.Popen([sys.executable, "-m", module], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, env=environment, text=True)


def said(process: subprocess.Popen, line: str, timeout: float) -> bool:
    """Whether ``process`` says ``line`` on its stdout within ``timeout`` seconds: False where it
    says something else, ends first, or has not finished a line by then (a process that wrote
    half a line and hung, which a wait for the pipe to be readable would not catch).  The line is
    read by a thread, the one way to put a time limit on reading a pipe on every platform
    (Windows cannot select on pipes); after False the caller kills the process, which ends the
    thread's read."""
    heard: list[str] = []

    def read() -> None:
        try:
            heard.append(process.stdout.readline())
        except (OSError, ValueError):  # the pipe closed under the read (:func:`ended`)
            pass

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(timeout)
    return bool(heard) and heard[0].strip() == line


def ended(process: subprocess.Popen, timeout: float) -> None:
    """Let ``process`` end within ``timeout`` seconds, else kill it; then close its pipes."""
    try:
        process.wait(timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
    for stream in (process.stdin, process.stdout):
        if stream is not None:
            try:
                stream.close()
            except OSError:  # what was left in the buffer for a process that has ended
                pass
