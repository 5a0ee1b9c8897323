"""Where rodbvp's time goes on the branches of bench_auto.py (issue 12: "the profile of what is
left"): the wall time spent inside each stage of the continuation, per branch, without AUTO.

Each stage is a function of the package, wrapped for the run by a timer at the place its
callers look it up (:data:`STAGES`); the times are inclusive (a stage contains the stages it
calls: the corrector contains Newton, Newton its evaluations) and the timers' own cost, about
a microsecond a call, is in them.  A stage is indented under the one that mostly calls it, not
only under it: segment correctors also give the end point at a bound, outside the special
points, and Newton serves every corrector.  Every branch is run ``--repeat`` times after the same
warm-up as bench_auto.py, and the fastest run is reported, stage by stage.  The branches, their
settings and rodbvp's accuracy policy are bench_auto.py's own.

    python benchmarks/profile_branches.py [--repeat 7] [--branch elastica] [--order 4]
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from collections.abc import Callable
from contextlib import ExitStack
from importlib import import_module
from unittest import mock

import bench_auto  # first: it sets the single-thread environment before numpy loads
from rodbvp.bvp.problem import COLLOCATION_ORDERS, DEFAULT_COLLOCATION_ORDER

#: (module, attribute, label) of every timed stage, in the order of the report: the attribute
#: is where the callers look the function up (a name imported into a module is timed there).
STAGES = (
    ("rodbvp.continuation.engine", "Continuation._step", "step"),
    ("rodbvp.continuation.engine", "correct", "  corrector"),
    ("rodbvp.continuation.engine", "meet_accuracy", "  error estimate"),
    ("rodbvp.continuation.engine", "analyse", "  analysis"),
    ("rodbvp.continuation.engine", "step_offset", "  step offset"),
    ("rodbvp.continuation.engine", "Continuation._special_points", "special points"),
    ("rodbvp.continuation.events", "chebyshev_roots", "  located on a segment"),
    ("rodbvp.continuation.segment", "correct", "    segment correctors"),
    ("rodbvp.continuation.segment", "analyse", "    segment analyses"),
    ("rodbvp.continuation.segment", "Segment.interpolated", "    the located point"),
    ("rodbvp.continuation.engine", "Continuation._record", "table rows"),
    ("rodbvp.bvp.solve", "_solve_on_mesh", "Newton to round-off, checked"),
    ("rodbvp.bvp.solve", "newton_on_mesh", "  Newton"),
    ("rodbvp.bvp.solve", "check", "  checks"),
    ("rodbvp.continuation.analysis", "linearize", "shooting matrix"),
)


def _owner(module: str, attribute: str):
    """The object that holds ``attribute``'s last component (a module or a class in it)."""
    owner = import_module(module)
    for part in attribute.split(".")[:-1]:
        owner = getattr(owner, part)
    return owner


def _timed(function: Callable, totals: dict, calls: dict, label: str) -> Callable:
    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            totals[label] += time.perf_counter() - start
            calls[label] += 1
    return timed


def profiled(run: Callable[[], None], stages=STAGES) -> tuple[float, dict[str, float], dict[str, int]]:
    """(wall time, seconds per stage, calls per stage) of ``run()`` with every stage of ``stages``
    ((module, attribute, label) as :data:`STAGES`) timed."""
    totals: dict[str, float] = defaultdict(float)
    calls: dict[str, int] = defaultdict(int)
    with ExitStack() as stack:
        for module, attribute, label in stages:
            owner, name = _owner(module, attribute), attribute.rsplit(".", 1)[-1]
            if not hasattr(owner, name):
                raise SystemExit(f"{module}.{attribute} is gone; update the benchmark's stages")
            wrapper = _timed(getattr(owner, name), totals, calls, label)
            stack.enter_context(mock.patch.object(owner, name, wrapper))
        start = time.perf_counter()
        run()
        wall = time.perf_counter() - start
    return wall, dict(totals), dict(calls)


def branches(name: str, accuracy: dict, order: int) -> dict[str, Callable[[], None]]:
    """The straight and the buckled branch of bench_auto.py's ``name`` as runs of their own (the
    buckled one switched from a straight branch computed once, untimed)."""
    setup = {"elastica": bench_auto.rodbvp_elastica, "greenhill": bench_auto.rodbvp_greenhill}[name]
    engine, guess, buckled_settings = setup(accuracy, order=order)
    straight_settings = engine.settings
    parent = engine.run(engine.start_point(guess))

    def straight() -> None:
        engine.settings = straight_settings
        engine.run(engine.start_point(guess))

    def buckled() -> None:
        engine.settings = buckled_settings
        bench_auto._switched(engine, parent)

    return {"straight": straight, "buckled": buckled}


def report(label: str, wall: float, totals: dict[str, float], calls: dict[str, int], stages=STAGES) -> None:
    print(f"\n{label}: {wall * 1e3:.1f} ms")
    for _, _, stage in stages:
        if calls.get(stage):
            seconds = totals[stage]
            print(f"  {stage:<32} {seconds * 1e3:8.2f} ms {100 * seconds / wall:5.1f} %  {calls[stage]:5d} calls "
                  f"{seconds / calls[stage] * 1e3:7.3f} ms/call")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="runs per branch (the fastest is reported)")
    parser.add_argument("--branch", choices=("elastica", "greenhill"), action="append",
                        help="the problem whose two branches are profiled (default: both)")
    parser.add_argument("--order", type=int, choices=COLLOCATION_ORDERS, default=DEFAULT_COLLOCATION_ORDER,
                        help="rodbvp's collocation order")
    args = parser.parse_args(argv)
    accuracy = bench_auto.accuracy_settings(None)
    bench_auto.warm_up(accuracy, 0.0, order=args.order)
    print(f"rodbvp on bench_auto.py's branches, collocation order {args.order}, fastest of {args.repeat} runs; "
          "stage times are inclusive")
    for name in args.branch or ("elastica", "greenhill"):
        for kind, run in branches(name, accuracy, args.order).items():
            best = min((profiled(run) for _ in range(args.repeat)), key=lambda result: result[0])
            report(f"{name} {kind}", *best)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
