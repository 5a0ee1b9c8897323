"""The process pools of tables and sweeps: one BLAS thread per worker (threadpoolctl reports)."""

import importlib

import pytest

from rodbvp.workers import process_pool


def _blas_threads() -> list[int]:
    for library in ("numpy", "scipy.linalg"):
        importlib.import_module(library)
    from threadpoolctl import threadpool_info

    return [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]


@pytest.mark.parametrize("spawn", [False, True])
def test_workers_run_one_blas_thread(spawn):
    """Forked workers inherit numpy's BLAS loaded, spawned ones load it after the initializer's
    limit: both run it at one thread (the parent keeps its own)."""
    with process_pool(1, spawn=spawn) as pool:
        threads = pool.submit(_blas_threads).result()
    assert threads and all(count == 1 for count in threads)
