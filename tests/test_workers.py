"""The process pools of tables and sweeps: one BLAS thread per worker (threadpoolctl reports); the
helpers' line protocol: a line heard in time, or not (said)."""

import importlib
import subprocess
import sys
import threading
import time

import pytest

from rodbvp.workers import ended, process_pool, said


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


def _helper(code: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)


@pytest.mark.parametrize("behaviour, expected", [
    ("print('ready', flush=True); time.sleep(30)", True),
    ("print('other', flush=True); time.sleep(30)", False),
    ("pass", False),  # ends without a word
    ("time.sleep(30)", False),  # silent
    ("sys.stdout.write('rea'); sys.stdout.flush(); time.sleep(30)", False),  # half a line, then hung
])
def test_said_hears_the_line_or_gives_up_in_time(behaviour, expected, monkeypatch):
    """said() is True for the line said, False for another, for an end, and within its time limit
    for a silent process and for one that hangs after half a line (which a wait for a readable
    pipe would not catch: the read itself would block); the process is then killed and its pipes
    closed without a word on the run's stderr."""
    errors = []
    monkeypatch.setattr(threading, "excepthook", errors.append)
    before = set(threading.enumerate())
    process = _helper("import sys, time\n" + behaviour)
    start = time.perf_counter()
    assert said(process, "ready", timeout=1.0) is expected
    assert time.perf_counter() - start < 10.0  # the line, the end, or the 1 s limit: never the 30 s sleep
    process.kill()
    ended(process, timeout=5.0)
    assert process.returncode is not None
    for reader in set(threading.enumerate()) - before:  # the read ends with the killed process
        reader.join(timeout=5.0)
        assert not reader.is_alive()
    assert errors == []
