"""Cold start: the README's default run on an empty Numba cache, its kernels compiled on two
cores first (rodbvp.runs.precompile, what ``rodbvp run`` does) against compiled one after
another as the run calls them (the baseline), in the same invocation.

Each run is a fresh interpreter with an empty cache of its own (NUMBA_CACHE_DIR), run as
``rodbvp run`` runs it and timed from its start to its end (imports, compilation, the run, its
tables and figures, the exit); the two ways alternate, so that both see the machine at the
same speed, and the ratio is the median of the repeats' paired ratios.  Warm runs (on the cache
the last parallel one left) are timed too, ``--warm`` of them, their median reported: one alone
read 3.8 s where the five after it read 2.47-2.58 s.

The machine's speed is probed before and after the runs: the seconds that compiling one of
rodbvp's kernels (the block elimination's factorisation) takes in a fresh interpreter on an
empty cache.  On the 2-core VM here the compile speed wandered by half again within a quarter
of an hour (the default run's kernels compiled one after another in 39.8 s, then 58.2 s), and
two probes back to back read 2.90 and 4.67 s; the absolute times above are to be read with it,
the parallel / one-core ratio less so.

    python benchmarks/bench_cold_start.py [--repeat 2] [--warm 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "continuation_runs" / "elastica_pinned.toml"
#: One run as ``rodbvp run CONFIG --out OUT --quiet`` runs it (the console script, its exit
#: included); the baseline with the two-core precompile switched off.  Nothing of rodbvp is
#: imported before the console script in the runs timed as a user's: it starts the figure
#: worker first, to import matplotlib beside the run's own imports (rodbvp.runs.figures).
RUN = ("import sys\n"
       "if sys.argv[3] == 'serial':\n"
       "    import rodbvp.runs.runner as runner\n"
       "    runner.precompile_kernels = lambda **options: False\n"
       "from rodbvp.cli import console\n"
       "sys.argv = ['rodbvp', 'run', sys.argv[1], '--out', sys.argv[2], '--quiet']\n"
       "console()\n")


#: The probe of the machine's compile speed: one kernel compiled on an empty cache, in seconds.
PROBE = ("import time\n"
         "import numpy as np\n"
         "from numba import njit\n"
         "from rodbvp.bvp.block_elimination import _factor\n"
         "njit(lambda x: x + 1)(1)  # Numba's one-time start, not timed\n"
         "intervals, n, k = 2, 3, 1\n"
         "blocks = (np.ones((intervals, n, n)), np.eye(n)[None].repeat(intervals, 0), np.ones((intervals, n, k)),\n"
         "          np.eye(n + k, n), np.eye(n + k, n), np.ones((n + k, k)))\n"
         "start = time.perf_counter()\n"
         "_factor(*blocks)\n"
         "print(time.perf_counter() - start)\n")


#: Probes before and after the runs (their median reported: one alone read 2.90 s and the next 4.67 s).
PROBES = 3


def _fresh(code: str, cache: Path, *arguments: str, capture: bool = False) -> subprocess.CompletedProcess:
    """``code`` run with ``arguments`` in a fresh interpreter, in this tree, on the Numba cache ``cache``."""
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-c", code, *arguments], env=environment, check=True, cwd=ROOT,
                          capture_output=capture, text=True)


def compile_probe(cache: Path) -> float:
    """Seconds that compiling the probe's kernel took in a fresh interpreter on the empty cache ``cache``."""
    return float(_fresh(PROBE, cache, capture=True).stdout.strip().splitlines()[-1])


def timed_run(cache: Path, out: Path, mode: str) -> float:
    """Seconds of one run in a fresh interpreter on the cache ``cache``."""
    start = time.perf_counter()
    _fresh(RUN, cache, str(CONFIG), str(out), mode)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2, help="cold runs of each way (default 2)")
    parser.add_argument("--warm", type=int, default=3, help="warm runs after them (default 3; the median is reported)")
    args = parser.parse_args(argv)
    if args.repeat < 1 or args.warm < 1:
        parser.error("--repeat and --warm must be at least 1")
    times: dict[str, list[float]] = {"one core": [], "parallel": []}
    with tempfile.TemporaryDirectory(prefix="bench_cold_") as work:
        work = Path(work)
        probes = {"before": [compile_probe(work / f"probe_before{i}") for i in range(PROBES)]}
        for repeat in range(args.repeat):
            for label, mode in (("one core", "serial"), ("parallel", "parallel")):
                folder = work / f"{mode}{repeat}"
                times[label].append(timed_run(folder / "cache", folder / "run", mode))
        warm = [timed_run(folder / "cache", folder / f"warm{run}", "parallel") for run in range(args.warm)]
        probes["after"] = [compile_probe(work / f"probe_after{i}") for i in range(PROBES)]
    ratios = [parallel / serial for serial, parallel in zip(times["one core"], times["parallel"])]
    print(f"the default run ({CONFIG.name}) on an empty kernel cache, {args.repeat} times each way, alternating:")
    for label, values in times.items():
        print(f"  {label:<9} {statistics.median(values):6.1f} s  (runs: {', '.join(f'{v:.1f}' for v in values)})")
    print(f"  ratio parallel / one core: {statistics.median(ratios):.2f}  (paired: "
          f"{', '.join(f'{r:.2f}' for r in ratios)})")
    runs = ", ".join(f"{v:.2f}" for v in warm)
    print(f"warm (the last cache, loaded): {statistics.median(warm):.1f} s  (runs: {runs})")
    print("machine speed: one kernel (block_elimination._factor) compiled, on an empty cache, in "
          + "; ".join(f"{statistics.median(v):.2f} s {when} the runs ({', '.join(f'{x:.2f}' for x in v)})"
                      for when, v in probes.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
