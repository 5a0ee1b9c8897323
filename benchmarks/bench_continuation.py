"""Greenhill's clamped rod: the straight branch through its first branch point and 60
steps along the buckled branch, by rodbvp (compiled kernels, analytic Jacobians,
pseudo-arclength, test functions, switching) against a naive baseline run here on the
same branch: solve_bvp with a NumPy right-hand side and finite-difference Jacobians,
natural-parameter steps in the twist through the same parameter values, no test
functions.  Prints both times, the ratio and the time per step.

    python benchmarks/bench_continuation.py
"""

from __future__ import annotations

import time

from scipy.integrate import solve_bvp

from bench_solve import numpy_rhs
from rodbvp.continuation.engine import Continuation, ContinuationSettings
from rodbvp.problems.straight_rod import greenhill

BUCKLED_STEPS = 60
TOL = 1e-8


def rodbvp_branch():
    problem, guess = greenhill("clamped", 1.0, chi3=1.0, nodes=101)
    phase_fixed, _ = greenhill("clamped", 1.0, chi3=1.0, nodes=101, fix_rotation=True)
    engine = Continuation(problem, "twist", ContinuationSettings(ds=0.5, ds_max=1.0, max_steps=60,
                                                                bounds=(0.0, 9.2), tol=TOL))
    trivial = engine.run(engine.start_point(guess))
    bp = trivial.of_type("BP")[0]
    engine.settings = ContinuationSettings(ds=0.1, ds_max=1.0, max_steps=BUCKLED_STEPS, bounds=(0.0, 20.0), tol=TOL)
    buckled = engine.switch(trivial, bp, senses=(1.0,), problem=phase_fixed)[0]
    return trivial, buckled


def naive_branch(trivial, buckled):
    """Natural-parameter steps through the twists rodbvp visited, warm-started, with the
    phase-fixed conditions on the buckled branch (the baseline gets the same help)."""
    steps = 0
    for branch, fix in ((trivial, False), (buckled, True)):
        problem, _ = greenhill("clamped", 1.0, chi3=1.0, nodes=101, fix_rotation=fix)
        fun = numpy_rhs(1.0, 0.0, 1.0)
        first = branch.points[0].solution
        t, y, p = first.t, first.y, first.p[:1]
        for point in branch.points[1:]:
            twist = point.parameter
            step = problem.with_parameters(twist=twist)
            result = solve_bvp(fun, step.bc, t, y, p, tol=TOL, max_nodes=20000)
            t, y, p = result.x, result.y, result.p
            steps += 1
    return steps


def main() -> None:
    rodbvp_branch()  # compile / load the cache
    start = time.perf_counter()
    trivial, buckled = rodbvp_branch()
    fast = time.perf_counter() - start
    fast_steps = len(trivial.points) + len(buckled.points) - 2
    start = time.perf_counter()
    naive_steps = naive_branch(trivial, buckled)
    slow = time.perf_counter() - start
    bp = trivial.of_type("BP")[0].parameter
    print(f"Greenhill clamped: BP at twist {bp:.12f} (2 x 4.493409457909 = {2 * 4.493409457909064:.12f}); "
          f"{len(buckled.points) - 1} steps on the buckled branch")
    print(f"  rodbvp (pseudo-arclength, tests, location, switching): {fast:7.2f} s, "
          f"{fast_steps} steps, {fast / fast_steps * 1e3:6.1f} ms/step")
    print(f"  naive (NumPy rhs, FD Jacobians, natural steps, no tests): {slow:7.2f} s, "
          f"{naive_steps} steps, {slow / naive_steps * 1e3:6.1f} ms/step")
    print(f"  ratio naive / rodbvp: {slow / fast:.2f}")


if __name__ == "__main__":
    main()
