"""Process pools for independent runs (tables, sweeps): a process per core, each with its BLAS
limited to one thread.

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
from concurrent.futures import ProcessPoolExecutor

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
