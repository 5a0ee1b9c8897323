"""One core for a timed comparison: the benchmarks that time two codes, or two trees, against
each other run them on the same core (bench_auto.py, compare_revisions.py).

On the 2-core machine here a process's speed jumps with where the scheduler places it:
unpinned, AUTO's straight elastica (bench_auto.py) took 16-20 ms in some repeats and 29-33 ms in
others; pinned to either of the two cores, 16-18 ms.
"""

from __future__ import annotations

import argparse
import os


def pin_to_one_core(core: int | None = None) -> int | None:
    """Run this process, and every process it starts from now on (they inherit it), on one
    core: ``core``, or by default the last this process may run on.  The core, or None where the
    platform cannot pin (no ``os.sched_setaffinity``: the scheduler then places the processes as
    it likes)."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    allowed = sorted(os.sched_getaffinity(0))
    if core is None:
        core = allowed[-1]
    elif core not in allowed:
        raise ValueError(f"core {core} is not among the cores this process may run on, {allowed}")
    os.sched_setaffinity(0, {core})
    return core


def add_core_arguments(parser: argparse.ArgumentParser, processes: str) -> None:
    """``--core N`` and ``--unpinned`` for a benchmark whose timed ``processes`` (e.g. "both
    codes") share one core."""
    parser.add_argument("--core", type=int, default=None,
                        help=f"the core {processes} run on (default: the last this process may use)")
    parser.add_argument("--unpinned", action="store_true",
                        help=f"leave {processes} to the scheduler (timings then jump from one run to the next)")


def pin_from_arguments(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int | None:
    """Pin as ``--core`` and ``--unpinned`` say (:func:`add_core_arguments`); the core, or None.
    A core this process may not use is the parser's error (exit 2)."""
    if args.unpinned:
        return None
    try:
        return pin_to_one_core(args.core)
    except ValueError as error:
        parser.error(f"--core: {error}")


def describe(core: int | None) -> str:
    """Where the timed processes ran, for a report's header."""
    return f"on core {core}" if core is not None else "on the cores the scheduler chose"
