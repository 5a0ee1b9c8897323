"""Where the critical-twist table's time goes (issue 12: the profile of what is left, on the
mission's own workload): bench_table.py's table -- the paper's five tilts, families I, II, III,
modes 1-3, both roots, and the clamped and pinned helices -- computed in this one process, one
run after another, with every stage timed as profile_branches.py times bench_auto's branches.

The times are inclusive and a stage is indented under the one that mostly calls it.  The trivial
corrector (the closed-form helix on the arclength hyperplane) and the exact helix states serve the
steps, the segments and the linearised scans alike: they are listed on their own, summed over all
their callers.  The table is computed ``--repeat`` times after a warm-up, and the fastest run is
reported.

    python benchmarks/profile_table.py [--repeat 3]
"""

from __future__ import annotations

import argparse
from concurrent.futures import Executor, Future

from profile_branches import STAGES as branch_stages, profiled, report  # first: bench_auto's one-thread setting
import numpy as np

from bench_table import SUPPORTS
from rodbvp.tables import PAPER_ALPHAS, critical_twist_runs

#: The stages of one continuation, from its steps to its table rows: profile_branches.py's, a level in.
CONTINUATION_STAGES = tuple((module, attribute, "  " + label) for module, attribute, label
                            in branch_stages[:[label for *_, label in branch_stages].index("table rows") + 1])
#: (module, attribute, label) of every timed stage, in the order of the report (profile_branches.STAGES).
STAGES = (
    ("rodbvp.tables.families", "Continuation.run", "continuation along helices"),
    *CONTINUATION_STAGES,
    ("rodbvp.tables.families", "critical_points_along", "linearised scans"),
    ("rodbvp.bvp.critical", "BoundaryValueProblem.with_parameters", "  the problem at each value"),
    ("rodbvp.bvp.critical", "solution_from_states", "  closed forms checked"),
    ("rodbvp.bvp.critical", "linearize", "  shooting matrices"),
    ("rodbvp.bvp.critical", "locate_critical", "  location"),
    ("rodbvp.tables.families", "_recorded", "recorded null modes"),
    ("rodbvp.tables.families", "_classify", "classification"),
    ("rodbvp.continuation.step", "trivial_corrector", "trivial correctors (all)"),
    ("rodbvp.continuation.step", "root_scalar", "  secant (arclength condition)"),
    ("rodbvp.continuation.step", "solution_from_states", "  checked closed forms"),
    ("rodbvp.exact.helix", "Helix.state", "exact helix states (all)"),
)


class _InProcess(Executor):
    """critical_twist_runs' executor that runs every task at once, here."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="tables computed (the fastest is reported)")
    args = parser.parse_args(argv)
    here = _InProcess()
    critical_twist_runs(["I"], [1], [np.pi / 4], executor=here)  # compiled kernels loaded, imports done

    def table() -> None:
        critical_twist_runs(alphas=PAPER_ALPHAS, supports=SUPPORTS, executor=here)

    best = min((profiled(table, STAGES) for _ in range(args.repeat)), key=lambda result: result[0])
    print(f"the critical-twist table of bench_table.py in one process, fastest of {args.repeat}; stage times are "
          "inclusive")
    report("table", *best, stages=STAGES)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
