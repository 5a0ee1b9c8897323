"""The kernels compiled ahead on a cold cache (rodbvp.runs.precompile) are the kernels the runs
call: after ``precompile_kernels`` on an empty Numba cache, runs of shipped configs of every
layout (planar, material frame, helical frame, twist-free ring, a continued energy parameter)
compile nothing -- held against Numba's own compile events, in a fresh interpreter."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Shipped configs whose problems span the state layouts and the continued parameters.
CONFIGS = ("elastica_pinned", "greenhill_clamped", "pinned_helix", "michell_ring", "anisotropic_helix")
#: Steps of each run: enough for every kind of point (start, steps, error estimates, rows).
STEPS = 4

CHILD = textwrap.dedent("""
    import json, sys, tomllib
    from numba.core import event
    from rodbvp.runs.precompile import cache_is_cold, precompile_kernels
    from rodbvp.runs.runner import run_config

    report = {"cold_before": cache_is_cold(), "precompiled": precompile_kernels(), "cold_after": cache_is_cold()}
    compiled = []

    class Compiled(event.Listener):
        def on_start(self, ev):
            compiled.append(ev.data["dispatcher"].py_func.__qualname__ + str(ev.data["args"]))

        def on_end(self, ev):
            pass

    event.register("numba:compile", Compiled())
    root, out, steps = sys.argv[1], sys.argv[2], int(sys.argv[3])
    for name in sys.argv[4:]:
        with open(f"{root}/continuation_runs/{name}.toml", "rb") as file:
            config = tomllib.load(file)
        config["continuation"]["max_steps"] = steps
        config.pop("switch", None)
        run_config(config, out=f"{out}/{name}", progress=False)
    report["compiled"] = compiled
    print(json.dumps(report))
""")


@pytest.mark.slow
def test_runs_after_precompile_compile_nothing(tmp_path: Path) -> None:
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    result = subprocess.run([sys.executable, "-c", CHILD, str(ROOT), str(tmp_path / "runs"), str(STEPS), *CONFIGS],
                            env=environment, capture_output=True, text=True, cwd=tmp_path, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["cold_before"] and report["precompiled"] and not report["cold_after"]
    assert report["compiled"] == []
    for name in CONFIGS:
        assert (tmp_path / "runs" / name / "points.csv").exists()


def test_a_warm_cache_starts_no_worker(monkeypatch: pytest.MonkeyPatch) -> None:
    """Once the kernels are in the cache (this session's own calls put them there), the cache is
    warm and nothing is started."""
    from rodbvp.problems.straight_rod import elastica_pinned
    from rodbvp.runs import precompile

    problem, (t, y, p) = elastica_pinned(1.0, nodes=5)
    problem.fun(t, y, p)
    problem.bc(y[:, 0], y[:, -1], p)
    monkeypatch.setattr(precompile, "module_process", lambda *a, **k: pytest.fail("a worker was started"))
    assert precompile.cache_is_cold() is False
    assert precompile.precompile_kernels() is False
