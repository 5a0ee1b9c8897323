"""This working tree against another revision of rodbvp on bench_auto.py's branches: how much a
change made them faster or slower, measured in pairs (issue 12).

Two versions of the package cannot share one process, so each round runs one fresh process per
tree, one after the other -- the baseline (a git revision, checked out for the comparison in a
temporary worktree) and this tree -- and each process times every branch ``--runs`` times after
bench_auto.py's warm-up.  The ratio of a round is this tree's median over the baseline's in the
same round, so that both see the machine at one speed (on the shared 2-core machine here its
speed drifts by tens of per cent over minutes); the report gives the median of the rounds'
ratios and their range.  The branches and rodbvp's accuracy policy are bench_auto.py's, as each
tree has them; AUTO-07p is not needed.

Every process runs on one core, the same for both trees (:func:`pinning.pin_to_one_core`;
``--core`` picks it, ``--unpinned`` leaves them to the scheduler).

The baseline's first process compiles its Numba kernels into its worktree's cache (about a minute
on one core); that warm-up is not timed.

    python benchmarks/compare_revisions.py --baseline HEAD~3 [--rounds 4] [--runs 7] [--problem elastica]
        [--core N | --unpinned]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pinning import add_core_arguments, describe, pin_from_arguments

ROOT = Path(__file__).resolve().parents[1]
#: The branches of each problem, in bench_auto.py's order.
BRANCHES = {"elastica": ("straight", "buckled"), "greenhill": ("straight", "buckled")}


def time_branches(problems: list[str], runs: int) -> dict[str, list[float]]:
    """Seconds of each branch of ``problems`` over ``runs`` runs, in this process (the tree whose
    rodbvp and benchmarks/ come first on sys.path).  The branches are each tree's bench_auto.py
    builders, the clock this function's, not bench_auto.run_rodbvp_*'s: the two trees are then
    timed by one piece of code, whatever either's bench_auto.py times besides."""
    import bench_auto

    accuracy = bench_auto.accuracy_settings(None)
    bench_auto.warm_up(accuracy, 0.0)
    builders = {"elastica": lambda: bench_auto.rodbvp_elastica(accuracy),
                "greenhill": lambda: bench_auto.rodbvp_greenhill(accuracy)}
    times: dict[str, list[float]] = {f"{p} {b}": [] for p in problems for b in BRANCHES[p]}
    for _ in range(runs):
        for problem in problems:
            start = time.perf_counter()
            engine, guess, buckled = builders[problem]()
            straight = engine.run(engine.start_point(guess))
            middle = time.perf_counter()
            engine.settings = buckled
            bench_auto._switched(engine, straight)
            times[f"{problem} straight"].append(middle - start)
            times[f"{problem} buckled"].append(time.perf_counter() - middle)
    return times


def run_tree(tree: Path, problems: list[str], runs: int) -> dict[str, list[float]]:
    """:func:`time_branches` in a fresh process on the package of ``tree``."""
    environment = dict(os.environ, PYTHONPATH=str(tree))
    command = [sys.executable, str(Path(__file__).resolve()), "--child", str(tree), "--problem", ",".join(problems),
               "--runs", str(runs)]
    result = subprocess.run(command, env=environment, cwd=tree, capture_output=True, text=True)
    if result.returncode != 0:
        last = "\n".join(result.stderr.strip().splitlines()[-5:])
        raise SystemExit(f"compare_revisions: the branches failed on the tree {tree}:\n{last}")
    return json.loads(result.stdout.splitlines()[-1])


def checked_out(revision: str, folder: Path) -> Path:
    """A detached worktree of ``revision`` in ``folder``; SystemExit with git's reason when that fails."""
    tree = folder / "baseline"
    result = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), revision],
                            capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit(f"compare_revisions: cannot check out {revision!r}: {result.stderr.strip()}")
    return tree


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="HEAD", help="the git revision compared with this working tree")
    parser.add_argument("--rounds", type=int, default=4, help="pairs of processes (the ratio is their median)")
    parser.add_argument("--runs", type=int, default=7, help="runs of every branch in each process (median)")
    parser.add_argument("--problem", default="elastica,greenhill", help="elastica, greenhill or both (comma)")
    add_core_arguments(parser, "the timed processes")
    parser.add_argument("--child", type=Path, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    problems = [p.strip() for p in args.problem.split(",") if p.strip()]
    unknown = sorted(set(problems) - set(BRANCHES))
    if unknown or not problems:
        parser.error(f"--problem: unknown {unknown}; choose from {sorted(BRANCHES)}")
    if args.rounds < 1 or args.runs < 1:
        parser.error("--rounds and --runs must be at least 1")
    if args.child is not None:
        sys.path[:0] = [str(args.child), str(args.child / "benchmarks")]
        print(json.dumps(time_branches(problems, args.runs)))
        return 0

    core = pin_from_arguments(parser, args)
    with tempfile.TemporaryDirectory(prefix="compare_revisions_") as work:
        baseline = checked_out(args.baseline, Path(work))
        try:
            run_tree(baseline, problems, 1)  # compiles the baseline's kernels into its worktree
            rounds = [(run_tree(baseline, problems, args.runs), run_tree(ROOT, problems, args.runs))
                      for _ in range(args.rounds)]
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(baseline)], check=False)
    print(f"this tree ({ROOT}) against {args.baseline}: {args.rounds} rounds of one process each, "
          f"{args.runs} runs of every branch per process (medians), "
          f"all {describe(core)}, "
          "bench_auto.py's branches and accuracy policy")
    print(f"{'branch':20s} {'baseline ms':>12s} {'this ms':>9s} {'ratio':>7s}  range")
    for branch in rounds[0][0]:
        old = [statistics.median(base[branch]) for base, _ in rounds]
        new = [statistics.median(this[branch]) for _, this in rounds]
        ratios = [n / o for o, n in zip(old, new)]
        print(f"{branch:20s} {statistics.median(old) * 1e3:12.1f} {statistics.median(new) * 1e3:9.1f} "
              f"{statistics.median(ratios):7.3f}  {min(ratios):.3f}-{max(ratios):.3f}")
    print("ratio: the median over the rounds of this tree's median time over the baseline's in the same round")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
