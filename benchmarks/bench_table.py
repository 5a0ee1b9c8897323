"""Benchmark: the full critical-twist table on this machine.

5 tilts (the paper's pi/64 ... pi/2) x families I, II, III x modes 1-3 x both roots, plus the
clamped and pinned helices at the four tilts below pi/2 (two critical twists per side), every
critical twist computed twice (continuation along the helix branch, and the linearised
problem).  The independent runs go through a process pool of ``--workers`` processes.  Prints
the wall time, how it splits (continuation and linearised scans, summed over the runs, and the
slowest runs), the largest mesh and the worst agreement with the paper's formula.  Run warm
(the Numba kernels compiled once before: ``--warm`` runs a tiny table first).

    python benchmarks/bench_table.py [--workers 2] [--out docs/tables/critical_twists.csv]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from rodbvp.tables import PAPER_ALPHAS, critical_twist_runs, critical_twist_table, to_markdown
from rodbvp.workers import process_pool

SUPPORTS = ("clamped", "pinned")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", default=None, help="also write the table (CSV and Markdown) here")
    args = parser.parse_args()
    with process_pool(args.workers) as executor:
        # warm every worker: compiled kernels from the cache, imports done
        critical_twist_runs(["I"], [1], [np.pi / 4], executor=executor)
        started = time.perf_counter()
        runs = critical_twist_runs(alphas=PAPER_ALPHAS, supports=SUPPORTS, executor=executor)
        wall = time.perf_counter() - started
    table = critical_twist_table(alphas=PAPER_ALPHAS, supports=SUPPORTS, runs=runs)
    continuation = sum(run.seconds["continuation"] for run in runs)
    linearized = sum(run.seconds["linearized"] for run in runs)
    print(f"critical-twist table: {len(table)} rows from {len(runs)} runs on {args.workers} workers")
    print(f"  wall time           {wall:7.1f} s")
    print(f"  continuation (sum)  {continuation:7.1f} s")
    print(f"  linearised (sum)    {linearized:7.1f} s")
    print(f"  largest mesh        {max(run.nodes for run in runs)} nodes")
    slowest = sorted(runs, key=lambda r: -sum(r.seconds.values()))[:5]
    for run in slowest:
        print(f"  slow: problem ({run.problem}) alpha = {run.alpha:.4f} side {run.side:+.0f}: "
              f"{run.seconds['continuation']:.1f} s + {run.seconds['linearized']:.1f} s, {run.steps} points")
    families = table[table["family"].isin(["I", "II", "III"])]
    worst = np.nanmax(np.abs(families[["rel_linearized", "rel_continuation"]].to_numpy()))
    supports = table[table["family"].isin(SUPPORTS)]
    apart = np.nanmax(np.abs((supports["s3_continuation"] - supports["s3_linearized"]) / supports["s3_linearized"]))
    print(f"  worst |relative difference| from the paper: {worst:.1e}; supports, continuation vs linearised: "
          f"{apart:.1e}")
    if args.out:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(out, index=False, lineterminator="\n")
        out.with_suffix(".md").write_text(to_markdown(table))
        print(f"  written: {out}, {out.with_suffix('.md')}")


if __name__ == "__main__":
    main()
