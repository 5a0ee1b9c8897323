"""The polishing pass of every accepted corrector: Newton to NEWTON_POLISH_TOL (the default)
against Newton to round-off (NEWTON_ROUNDOFF_TOL), on shipped runs, in one process,
alternating, best of ``--repeat``; the branch points of both are compared.

    python benchmarks/bench_polish.py [--repeat 2]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import pandas as pd

import rodbvp.continuation.accuracy as accuracy
import rodbvp.continuation.step as step
from rodbvp.runs import run_config

RUNS = ("elastica_pinned", "greenhill_clamped", "helix_family_I", "anisotropic_helix")
#: Digits to which the two variants' branch points are compared.
BP_DIGITS = 10


def _set_polish_tol(tol: float) -> None:
    step.NEWTON_POLISH_TOL = accuracy.NEWTON_POLISH_TOL = tol


def _timed_run(name: str, folder: Path) -> tuple[float, tuple[float, ...]]:
    started = time.perf_counter()
    out = run_config(Path("continuation_runs") / f"{name}.toml", out=folder, progress=False, overwrite=True)
    seconds = time.perf_counter() - started
    special = pd.read_csv(out / "special_points.csv")
    return seconds, tuple(round(v, BP_DIGITS) for v in special[special["type"] == "BP"]["value"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    variants = {"round-off": step.NEWTON_ROUNDOFF_TOL, "polish": step.NEWTON_POLISH_TOL}
    results: dict[tuple[str, str], list] = {}
    with tempfile.TemporaryDirectory() as scratch:
        for _ in range(args.repeat):
            for label, tol in variants.items():
                _set_polish_tol(tol)
                for name in RUNS:
                    results.setdefault((name, label), []).append(_timed_run(name, Path(scratch) / name))
    _set_polish_tol(variants["polish"])
    print(f"best of {args.repeat}; polish = Newton to {variants['polish']:g}, round-off = {variants['round-off']:.3g}")
    for name in RUNS:
        baseline = min(t for t, _ in results[(name, "round-off")])
        polish = min(t for t, _ in results[(name, "polish")])
        same = results[(name, "round-off")][0][1] == results[(name, "polish")][0][1]
        print(f"{name:20s} round-off {baseline:6.2f} s   polish {polish:6.2f} s   ratio {baseline / polish:4.2f}   "
              f"BPs equal to {BP_DIGITS} digits: {same}")


if __name__ == "__main__":
    main()
