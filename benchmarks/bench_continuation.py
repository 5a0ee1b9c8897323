"""Greenhill's clamped rod: the straight branch through its first branch point and 60
steps along the buckled branch, by rodbvp (compiled kernels, analytic Jacobians,
pseudo-arclength, test functions, switching) against a naive baseline run here on the
same branch: solve_bvp with a NumPy right-hand side and finite-difference Jacobians,
natural-parameter steps in the twist through the same parameter values, no test
functions.  Prints both times, the ratio and the time per step.  rodbvp runs as a user runs it,
under its accuracy policy (``accuracy`` = TOL, the corrector tolerance chosen along the branch
from the default ``tol``); the baseline's solve_bvp runs at tol = TOL.

    python benchmarks/bench_continuation.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from bench_solve import numpy_rhs
from scipy.integrate import solve_bvp

from rodbvp.continuation.engine import Continuation, ContinuationSettings
from rodbvp.problems.straight_rod import greenhill

BUCKLED_STEPS = 60
TOL = 1e-8
#: The baseline starts its buckled branch where max |kappa_1, kappa_2| L exceeds this.
BUCKLED_AMPLITUDE = 1.0
#: Largest curvature difference at which the baseline counts as on rodbvp's branch.
SAME_BRANCH = 1e-5
#: The baseline's mesh limit and how often it may halve a failed natural step.
MAX_NODES = 20000
MAX_HALVINGS = 6


def rodbvp_branch(twist_free: bool = True):
    problem, guess = greenhill("clamped", 1.0, chi3=1.0, nodes=101, twist_free=twist_free)
    phase_fixed, _ = greenhill("clamped", 1.0, chi3=1.0, nodes=101, fix_rotation=True, twist_free=twist_free)
    engine = Continuation(problem, "twist", ContinuationSettings(ds=0.5, ds_max=1.0, max_steps=60,
                                                                bounds=(0.0, 9.2), accuracy=TOL))
    trivial = engine.run(engine.start_point(guess))
    bp = trivial.of_type("BP")[0]
    engine.settings = ContinuationSettings(ds=0.1, ds_max=1.0, max_steps=BUCKLED_STEPS, bounds=(0.0, 20.0),
                                           accuracy=TOL)
    buckled = engine.switch(trivial, bp, senses=(1.0,), problem=phase_fixed)[0]
    return trivial, buckled


def _natural_step(fun, problem, guess, twist_from, twist_to, depth=0):
    """solve_bvp at twist_to from the solution at twist_from; a failed solve is retried
    through the midpoint (natural continuation with step halving).  Returns the result and
    the number of solves."""
    t, y, p = guess
    result = solve_bvp(fun, problem.with_parameters(twist=twist_to).bc, t, y, p, tol=TOL, max_nodes=MAX_NODES)
    if result.success or depth == MAX_HALVINGS:
        return result, 1
    middle = 0.5 * (twist_from + twist_to)
    half, first = _natural_step(fun, problem, guess, twist_from, middle, depth + 1)
    result, second = _natural_step(fun, problem, (half.x, half.y, half.p), middle, twist_to, depth + 1)
    return result, first + second


def naive_branch(trivial, buckled):
    """Natural-parameter steps through the twists rodbvp visited (halved where solve_bvp
    fails), warm-started, in the material frame, with the phase-fixed conditions on the
    buckled branch (the baseline gets the same help).  Natural steps cannot leave the
    branch point: started there they fall back onto the straight rod, which coexists at
    every twist.  So the baseline's buckled branch starts from rodbvp's first point with
    curvatures above BUCKLED_AMPLITUDE, and every point is checked to be on rodbvp's
    branch.  Returns the number of solves."""
    solves = 0
    start = next(i for i, pt in enumerate(buckled.points) if np.abs(pt.solution.y[:2]).max() > BUCKLED_AMPLITUDE)
    for points, fix in ((trivial.points, False), (buckled.points[start:], True)):
        problem, _ = greenhill("clamped", 1.0, chi3=1.0, nodes=101, fix_rotation=fix, twist_free=False)
        fun = numpy_rhs(1.0, 0.0, 1.0)
        layout = points[0].solution.problem.equations.layout
        _, y = layout.material_states(points[0].solution.y)
        guess = (points[0].solution.t, y, points[0].solution.p[:1])
        for previous, point in zip(points[:-1], points[1:]):
            result, count = _natural_step(fun, problem, guess, previous.parameter, point.parameter)
            solves += count
            guess = (result.x, result.y, result.p)
            _, ours = layout.material_states(point.solution(result.x))
            difference = np.abs(result.y[:5] - ours[:5]).max()
            if not result.success or difference > SAME_BRANCH:
                raise RuntimeError(f"the baseline left rodbvp's branch at twist {point.parameter:.6g} "
                                   f"(difference {difference:.1e}, {result.message})")
    return solves


def _timed(fn, *args):
    start = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - start


def main() -> None:
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    rodbvp_branch()  # compile / load the cache
    (trivial, buckled), fast = _timed(rodbvp_branch)
    (m_trivial, m_buckled), material = _timed(rodbvp_branch, False)
    naive_steps, slow = _timed(naive_branch, trivial, buckled)
    fast_steps = len(trivial.points) + len(buckled.points) - 2
    material_steps = len(m_trivial.points) + len(m_buckled.points) - 2
    bp = trivial.of_type("BP")[0].parameter
    nodes = max(pt.solution.t.size for pt in buckled.points)
    m_nodes = max(pt.solution.t.size for pt in m_buckled.points)
    print(f"Greenhill clamped: BP at twist {bp:.12f} (2 x 4.493409457909 = {2 * 4.493409457909064:.12f}); "
          f"{len(buckled.points) - 1} steps on the buckled branch")
    print(f"  rodbvp, twist-free frame (pseudo-arclength, tests, location, switching): {fast:7.2f} s, "
          f"{fast_steps} steps, {fast / fast_steps * 1e3:6.1f} ms/step, <= {nodes} nodes")
    print(f"  rodbvp, material frame (the same run):                                  {material:7.2f} s, "
          f"{material_steps} steps, {material / material_steps * 1e3:6.1f} ms/step, <= {m_nodes} nodes")
    print(f"  naive (material frame, NumPy rhs, FD Jacobians, natural steps, no tests): {slow:7.2f} s, "
          f"{naive_steps} solves, {slow / naive_steps * 1e3:6.1f} ms/solve")
    print(f"  ratio naive / rodbvp: {slow / fast:.2f} (material frame: {slow / material:.2f})")


if __name__ == "__main__":
    main()
