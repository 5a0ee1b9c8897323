"""Memory of a sweep: 10 000 points stay under 1 GiB resident.

By default a sweep of the pinned elastica over a grid of lengths and starting loads (100 runs
of ~100 points, each through its branch points); with ``--problem helix`` the force-axis helix
problem (a), continued in s3 through its critical twists, over a grid of tilts alpha and
stiffness ratios chi3 (slower per point: ~0.15 s on one core).  The runs go through a local
process pool (or, with --dask, a dask.distributed local cluster); each writes its solutions to
disk and returns a few numbers.  Printed: the points computed, the wall time, the driver's peak
resident memory, each worker's (the largest), and their sum for the pool as a whole -- nothing
is asserted (a benchmark, not a test).

    python benchmarks/bench_sweep.py                          # 10 000 elastica points, 2 processes
    python benchmarks/bench_sweep.py --problem helix --alphas 4 --chi3s 2 --workers 1
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

#: The budget the issue sets for a sweep of 10 000 points.
BUDGET_MIB = 1024.0


#: Seconds between two samples of the process tree's memory.
SAMPLE_SECONDS = 0.5


def _children(pid: int) -> list[int]:
    found = []
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children") as handle:
                found += [int(c) for c in handle.read().split()]
    except OSError:
        return []
    return found + [g for c in found for g in _children(c)]


def _memory_kib(pid: int, field: str) -> int:
    """A field (Pss, Rss) of /proc/PID/smaps_rollup, in KiB (0 when the process is gone)."""
    try:
        with open(f"/proc/{pid}/smaps_rollup") as handle:
            for line in handle:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


class TreeSampler(threading.Thread):
    """The largest total proportional set size (PSS: shared pages split between the processes
    that share them, so the sum is the memory the sweep really holds) and resident set size of
    this process and all its descendants, sampled while the sweep runs."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.stop = threading.Event()
        self.peak_pss = self.peak_rss = 0
        self.processes = 0

    def run(self) -> None:
        while not self.stop.is_set():
            tree = [os.getpid(), *_children(os.getpid())]
            self.processes = max(self.processes, len(tree))
            self.peak_pss = max(self.peak_pss, sum(_memory_kib(p, "Pss") for p in tree))
            self.peak_rss = max(self.peak_rss, sum(_memory_kib(p, "Rss") for p in tree))
            self.stop.wait(SAMPLE_SECONDS)


def elastica_config(max_steps: int) -> dict:
    return {
        "problem": {"kind": "elastica_pinned", "load": 1.0, "nodes": 41},
        "continuation": {"parameter": "P", "ds": 1.0, "ds_max": 1.0, "max_steps": max_steps,
                         "bounds": [0.0, 1e4]},
        "plot": {"shapes": False},
    }


def elastica_grid(lengths: int, loads: int) -> list[dict]:
    return [{"problem.length": float(length), "problem.load": float(load)}
            for length in np.linspace(0.8, 1.2, lengths) for load in np.linspace(0.5, 2.0, loads)]


def base_config(ds_max: float, max_steps: int) -> dict:
    return {
        "problem": {"kind": "helix_force_axis", "conditions": "a", "alpha": 0.5, "s3": 1.0},
        "continuation": {"parameter": "s3", "ds": ds_max, "ds_max": ds_max, "max_steps": max_steps,
                         "bounds": [-10.0, 6.0], "stay_on_trivial": True},
        "plot": {"shapes": False},
    }


def combinations(alphas: int, chi3s: int) -> list[dict]:
    out = []
    for alpha in np.linspace(np.pi / 32, np.pi / 2, alphas):
        for chi3 in np.linspace(0.5, 1.5, chi3s):
            out.append({"problem.alpha": float(alpha), "problem.chi3": float(chi3),
                        "problem.s3": float(np.sin(2 * alpha) / 2 + 0.05)})
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--problem", choices=("elastica", "helix"), default="elastica")
    parser.add_argument("--runs", type=int, default=100, help="elastica: runs (lengths x 4 loads)")
    parser.add_argument("--alphas", type=int, default=20)
    parser.add_argument("--chi3s", type=int, default=5)
    parser.add_argument("--ds-max", type=float, default=0.06, help="step (sets the points per run)")
    parser.add_argument("--max-steps", type=int, default=None, help="steps per run (elastica 99, helix 120)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--dask", action="store_true", help="a dask.distributed LocalCluster instead of the pool")
    parser.add_argument("--out", default=None, help="sweep folder (default: a temporary one)")
    args = parser.parse_args()

    from rodbvp.runs import sweep

    out = Path(args.out or tempfile.mkdtemp(prefix="bench_sweep_"))
    if args.problem == "elastica":
        config, grid = elastica_config(args.max_steps or 99), elastica_grid(max(args.runs // 4, 1), 4)
    else:
        config, grid = base_config(args.ds_max, args.max_steps or 120), combinations(args.alphas, args.chi3s)
    sampler = TreeSampler()
    sampler.start()
    started = time.perf_counter()
    if args.dask:
        from dask.distributed import Client, LocalCluster

        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            result = sweep(config, grid, out, executor=client.get_executor())
    else:
        result = sweep(config, grid, out, max_workers=args.workers)
    seconds = time.perf_counter() - started
    sampler.stop.set()
    sampler.join()
    points = sum(r.get("points", 0) for r in result.runs)
    merged = len(result.points)
    driver = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    worker = max((r.get("peak_rss_mib", 0.0) for r in result.runs), default=0.0)
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    pool = driver + args.workers * max(worker, children if not args.dask else 0.0)
    print(f"sweep of {len(grid)} runs ({len(result.failures)} failed), {points} points ({merged} merged rows) "
          f"in {seconds:.0f} s on {args.workers} {'dask workers' if args.dask else 'processes'}")
    print(f"peak resident memory: driver {driver:.0f} MiB, largest worker {worker:.0f} MiB "
          f"(children's maximum {children:.0f} MiB); driver + {args.workers} workers <= {pool:.0f} MiB "
          f"(budget {BUDGET_MIB:.0f} MiB: {'within' if pool < BUDGET_MIB else 'OVER'})")
    print(f"sampled every {SAMPLE_SECONDS} s over the process tree (up to {sampler.processes} processes): peak "
          f"total PSS {sampler.peak_pss / 1024:.0f} MiB, peak total RSS {sampler.peak_rss / 1024:.0f} MiB "
          f"(RSS counts the shared libraries once per process)")
    print(f"solutions on disk: {sum(1 for _ in out.glob('runs/*/solutions/*.npz'))} files in {out}")


if __name__ == "__main__":
    main()
