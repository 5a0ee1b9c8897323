"""The shooting matrix from the collocation's own Jacobian, against linearize's Runge-Kutta one
(issue 12, item 3: tangents and BP tests from the factored collocation Jacobian instead of a
Runge-Kutta solution of the variational equations at every point) -- a study for that design,
measured on bench_auto.py's buckled branches before it is built.

At a converged collocation solution the Jacobian's interval blocks D0_i X_i + D1_i X_i+1 +
P_i dp = 0 (:class:`rodbvp.bvp.schemes.CollocationJacobian`) are the collocation scheme applied
to the variational equations, so X_i+1 = -D1_i^-1 (D0_i X_i + P_i [0 I]) from X_0 = [I 0] is
their discrete propagator, of the scheme's order, and [Ba + Bb X_y, Bb X_p + Bp] the discrete
shooting matrix (what :func:`rodbvp.bvp.linearized.linearize` forms from its Runge-Kutta X).
Printed per branch, over its stored points:

* the error of each matrix against a reference, linearize at REFERENCE_STEPS (extrapolated
  with half as many), relative to its norm, beside linearize's own truncation estimate (an
  upper bound, orders above its extrapolated error) relative to the matrix's largest entry;
* for the collocation propagator, the estimate an implementation could use -- its difference
  from the propagator on the error estimate's coarser meshes
  (:func:`rodbvp.continuation.accuracy.coarse_meshes`, the states sampled there) over
  2^order - 1 -- and the error of its Richardson extrapolation with the first of them;
* the BP test sign(det A) sigma_min(A) of the bordered matrix from each, and the located BP of
  the branch with the root of each test between the stored points on either side (secant);
* the cost of each at the middle point: linearize (at the branch's variational steps, with and
  without the recorded solution), the collocation blocks evaluated afresh, and the propagation
  (compiled here, one LAPACK solve per interval).

The collocation propagator is as accurate as the collocation of the variational equations on
the solution's mesh, which is refined for the solution, not for them: where the branch bends
the rod far, it errs orders above the Runge-Kutta one.  The first point of a switched branch is
the straight rod's BP on its coarse mesh, where two intervals cannot resolve the bifurcation
mode at all; constant states keep the exact exponential there (linearize does).

    python benchmarks/bench_propagator.py
"""

from __future__ import annotations

import argparse
import sys
import timeit
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numba import njit

from rodbvp.bvp.linearized import linearize
from rodbvp.bvp.schemes import CollocationSystem
from rodbvp.bvp.solve import Solution
from rodbvp.continuation.accuracy import coarse_meshes
from rodbvp.continuation.analysis import bordered_tests, oriented

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_auto  # noqa: E402  (the branches)

#: Timing: the best of REPEAT runs of NUMBER calls each.
REPEAT, NUMBER = 7, 20
#: Stored points listed per branch (evenly spread), besides the labelled ones.
LISTED = 12
#: Runge-Kutta steps of the reference shooting matrix (16 times the continuation's default).
REFERENCE_STEPS = 16000


@njit(cache=False)
def propagate(D0: np.ndarray, D1: np.ndarray, P: np.ndarray) -> np.ndarray:
    """X_m (n, n + k) of the collocation's discrete propagator (module docstring)."""
    intervals, n, k = P.shape
    X = np.zeros((n, n + k))
    for i in range(n):
        X[i, i] = 1.0
    rhs = np.empty((n, n + k))
    for i in range(intervals):
        rhs[:, :] = D0[i] @ X
        rhs[:, n:] += P[i]
        X = np.ascontiguousarray(-np.linalg.solve(D1[i], rhs))
    return X


def collocation_matrix(solution) -> np.ndarray:
    """The discrete shooting matrix of ``solution`` on its own mesh."""
    system = CollocationSystem(solution.problem, solution.t)
    jacobian = system.jacobian(solution.y, solution.p, system.evaluate(solution.y, solution.p))
    n = jacobian.D0.shape[1]
    X = propagate(jacobian.D0, jacobian.D1, jacobian.P)
    return np.hstack([jacobian.Ba + jacobian.Bb @ X[:, :n], jacobian.Bb @ X[:, n:] + jacobian.Bp])


def coarse_matrices(solution) -> list[np.ndarray]:
    """The discrete shooting matrices on the error estimate's coarser meshes (the states of
    ``solution`` sampled there)."""
    return [collocation_matrix(Solution(solution.problem, mesh, solution(mesh), solution.p))
            for mesh in coarse_meshes(solution.t)]


class Row(NamedTuple):
    """One stored point's numbers (module docstring)."""

    parameter: float
    nodes: int
    error_rk: float
    error_collocation: float
    estimate_rk: float
    estimate_collocation: float
    error_extrapolated: float
    test_rk: float
    test_collocation: float
    kind: str


def bp_test(matrix: np.ndarray, weights: np.ndarray, previous: np.ndarray) -> float:
    """sign(det A) sigma_min(A) of the bordered scaled matrix, bordered by its null vector oriented
    along ``previous`` (rodbvp.continuation.analysis, away from a kernel)."""
    scaled = matrix / weights
    sign, _, sigma = bordered_tests(scaled, oriented(np.linalg.svd(scaled)[2][-1], previous))
    return float(sign * sigma[-1])


def best_ms(call) -> float:
    return min(timeit.repeat(call, number=NUMBER, repeat=REPEAT)) / NUMBER * 1e3


def study(name: str) -> None:
    engine, guess, buckled = getattr(bench_auto, f"rodbvp_{name}")(bench_auto.accuracy_settings(None))
    straight = engine.run(engine.start_point(guess))
    engine.settings = buckled
    branch = bench_auto._switched(engine, straight)
    weights, steps = branch.scales.weights, engine.settings.variational_steps
    divisor = 2.0 ** branch.points[-1].solution.problem.collocation_order - 1.0
    rows = []
    for point in branch.points:
        reference = linearize(point.solution, steps=REFERENCE_STEPS).matrix
        runge_kutta = linearize(point.solution, steps=steps)
        discrete = collocation_matrix(point.solution)
        coarse = coarse_matrices(point.solution)
        norm = np.linalg.norm(reference)
        extrapolated = discrete + (discrete - coarse[0]) / divisor
        rows.append(Row(point.parameter, point.solution.t.size, np.linalg.norm(runge_kutta.matrix - reference) / norm,
                        np.linalg.norm(discrete - reference) / norm,
                        np.abs(runge_kutta.truncation).max() / np.abs(runge_kutta.matrix).max(),
                        max(np.linalg.norm(discrete - c) for c in coarse) / divisor / norm,
                        np.linalg.norm(extrapolated - reference) / norm,
                        bp_test(runge_kutta.matrix, weights, point.tangent), bp_test(discrete, weights, point.tangent),
                        point.type))
    print(f"{name}, buckled branch: {len(rows)} stored points, variational steps {steps}; errors against "
          f"{REFERENCE_STEPS} steps")
    print(f"  {'parameter':>11} {'nodes':>5}  {'RK4 error':>10}  {'RK4 estim.':>10}  {'coll. error':>11}  "
          f"{'coll. estim.':>12}  {'extrap. err.':>12}  {'BP test RK4':>13}  {'BP test coll.':>13}  type")
    listed = sorted(set(range(0, len(rows), max(1, len(rows) // LISTED))) | {i for i, r in enumerate(rows) if r.kind})
    for row in (rows[i] for i in listed):
        print(f"  {row.parameter:11.6f} {row.nodes:5d}  {row.error_rk:10.2e}  {row.estimate_rk:10.2e}  "
              f"{row.error_collocation:11.2e}  {row.estimate_collocation:12.2e}  {row.error_extrapolated:12.2e}  "
              f"{row.test_rk:+13.6e}  {row.test_collocation:+13.6e}  {row.kind}")
    located = [r.parameter for r in rows if r.kind == "BP"]
    for which, test in (("RK4", "test_rk"), ("collocation", "test_collocation")):
        values = [(r.parameter, getattr(r, test)) for r in rows]
        roots = [x0 - f0 * (x1 - x0) / (f1 - f0) for (x0, f0), (x1, f1) in zip(values, values[1:]) if f0 * f1 < 0]
        print(f"  sign changes of the {which} BP test between stored points (secant): "
              f"{', '.join(f'{r:.10f}' for r in roots) or 'none'}")
    if located:
        print(f"  located BP of the branch: {', '.join(f'{v:.10f}' for v in located)}")
    middle = branch.points[len(branch.points) // 2].solution
    system = CollocationSystem(middle.problem, middle.t)
    jacobian = system.jacobian(middle.y, middle.p, system.evaluate(middle.y, middle.p))
    costs = {"linearize (RK4 + Richardson)": best_ms(lambda: linearize(middle, steps=steps)),
             "linearize, recorded": best_ms(lambda: linearize(middle, steps=steps, record=True)),
             "collocation blocks afresh": best_ms(lambda: system.jacobian(middle.y, middle.p,
                                                                          system.evaluate(middle.y, middle.p))),
             "propagation (compiled)": best_ms(lambda: propagate(jacobian.D0, jacobian.D1, jacobian.P))}
    print(f"  cost at the middle point ({middle.t.size} nodes, {middle.y.shape[0]} states), best of {REPEAT}: "
          + "; ".join(f"{label} {ms:.3f} ms" for label, ms in costs.items()))
    runge_kutta, propagation = costs["linearize (RK4 + Richardson)"], costs["propagation (compiled)"]
    afresh = costs["collocation blocks afresh"] + propagation
    print(f"  ratios to linearize: blocks afresh + propagation {afresh / runge_kutta:.2f}, "
          f"propagation alone (blocks reused from Newton) {propagation / runge_kutta:.2f}")


def main(argv: list[str] | None = None) -> int:
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args(argv)
    for name in ("elastica", "greenhill"):
        study(name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
