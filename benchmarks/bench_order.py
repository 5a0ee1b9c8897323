"""Nodes per accuracy: solve_bvp's collocation (order 4) against a sixth-order one, on the same
uniform meshes, for the buckled pinned elastica at P = 70 (issue 12: what a higher-order
collocation would buy the buckled branches, measured before it is built).

Order 4 is rodbvp's corrector today: solve_bvp's three-stage Lobatto IIIA equations solved by
:func:`rodbvp.bvp.collocation.newton_on_mesh`, with their cubic Hermite interpolant as the
continuous solution.  Order 6 is a study, not a toolkit path:

* the nodal values solve the equations of the five-stage mono-implicit Runge-Kutta scheme of
  order 6 (MIRK6; J. R. Cash and A. Singhal, IMA J. Numer. Anal. 2 (1982) 211-227, the scheme
  of Enright and Muir's MIRKDC), whose stages are explicit in the two nodal values of an
  interval, with Boole's weights.  They are found by the defect iteration
  y <- y - J4^-1 phi6(y), J4 the order-4 collocation Jacobian (factorised every
  REFACTORISE_EVERY iterations), from the order-4 solution;
* the continuous solution is the quintic Hermite interpolant of the values, slopes f and second
  derivatives (df/dy) f at the nodes, of order 6 like them (the cubic interpolant of sixth-order
  values would keep the error of order 4 between the nodes).

The printed orders (log2 of the error ratio per doubling of the mesh) check both schemes on the
way: they come out near 4 and 6.  Errors: the end rotation theta0 and the end height z(L/2)
against the exact elastica (sqrt(P) L = 2 K(sin(theta0/2)), z(L/2) = 2 E/K - 1), and the
continuous solution against a reference solved at REFERENCE_TOL, on the midpoints of a grid of
REFERENCE_POINTS, relative to 1 + max |y| per state; the ODE residual |y' - f| / (1 + |f|)
there.  Times: medians of REPEAT solves from the order-4 solution's neighbourhood (the order-6
iteration is NumPy, not compiled: an upper bound on what a compiled one would take).

    python benchmarks/bench_order.py
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from rodbvp.bvp.collocation import CollocationSystem, newton_on_mesh
from rodbvp.bvp.hermite import HermiteInterpolant
from rodbvp.bvp.solve import solve
from rodbvp.problems.straight_rod import elastica_load, elastica_pinned

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_auto import elastica_height  # noqa: E402  (the exact end height, 2 E/K - 1)

LOAD = 70.0
MESHES = (21, 41, 81, 161, 321)
#: The reference continuous solution's tolerance and the grid it is compared on.
REFERENCE_TOL = 1e-9
REFERENCE_POINTS = 4001
REPEAT = 5
#: MIRK6 (c, v, b, X): stage r is Y_r = (1 - v_r) y_i + v_r y_i+1 + h sum_s X_rs f(Y_s) at
#: t_i + c_r h; the step is y_i+1 = y_i + h sum_r b_r f(Y_r).
MIRK6_C = np.array([0.0, 1.0, 0.25, 0.75, 0.5])
MIRK6_V = np.array([0.0, 1.0, 5 / 32, 27 / 32, 0.5])
MIRK6_B = np.array([7 / 90, 7 / 90, 16 / 45, 16 / 45, 2 / 15])
MIRK6_X = np.array([[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [9 / 64, -3 / 64, 0, 0, 0], [3 / 64, -9 / 64, 0, 0, 0],
                    [-5 / 24, 5 / 24, 2 / 3, -2 / 3, 0]])
#: The defect iteration refactorises J4 every this many iterations, and stops at corrections
#: below DEFECT_RTOL (1 + |y|) or after DEFECT_ITERATIONS.
REFACTORISE_EVERY = 3
DEFECT_RTOL = 1e-14
DEFECT_ITERATIONS = 30


def mirk6_residual(problem, t: np.ndarray, y: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The MIRK6 equations on mesh t, ordered as the collocation residual (intervals node by
    node, then the end conditions)."""
    h = np.diff(t)
    at_nodes = problem.fun(t, y, p)
    stages = [at_nodes[:, :-1], at_nodes[:, 1:]]
    for r in range(2, MIRK6_C.size):
        states = ((1 - MIRK6_V[r]) * y[:, :-1] + MIRK6_V[r] * y[:, 1:]
                  + h * sum(MIRK6_X[r, s] * stages[s] for s in range(r)))
        stages.append(problem.fun(t[:-1] + MIRK6_C[r] * h, states, p))
    steps = y[:, 1:] - y[:, :-1] - h * sum(b * f for b, f in zip(MIRK6_B, stages))
    return np.concatenate([steps.T.ravel(), problem.bc(y[:, 0], y[:, -1], p)])


def mirk6_solve(problem, t: np.ndarray, y: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The MIRK6 solution on mesh t by the defect iteration from (y, p) (module docstring)."""
    system = CollocationSystem(problem, t)
    n, m = y.shape
    lu = None
    for iteration in range(DEFECT_ITERATIONS):
        if iteration % REFACTORISE_EVERY == 0:
            lu = system.jacobian(y, p, system.evaluate(y, p)).factorized()
        step = -lu.solve(mirk6_residual(problem, t, y, p))
        y, p = y + step[:n * m].reshape((n, m), order="F"), p + step[n * m:]
        if np.abs(step).max() <= DEFECT_RTOL * (1.0 + np.abs(y).max()):
            return y, p
    raise RuntimeError(f"the defect iteration did not converge in {DEFECT_ITERATIONS} iterations on {t.size} nodes")


def order_six(problem, t: np.ndarray, y: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The order-4 solution on mesh t from (y, p) (Newton to round-off), then MIRK6's from it."""
    four = newton_on_mesh(problem, t, y, p)
    return mirk6_solve(problem, t, four.y, four.p)


def quintic_hermite(problem, t: np.ndarray, y: np.ndarray, p: np.ndarray, s: np.ndarray):
    """(values, derivatives) at s of the quintic Hermite interpolant of y, f and (df/dy) f."""
    f = problem.fun(t, y, p)
    second = np.einsum("ijm,jm->im", problem.fun_jac(t, y, p)[0], f)
    i = np.clip(np.searchsorted(t, s) - 1, 0, t.size - 2)
    h = t[i + 1] - t[i]
    x = (s - t[i]) / h
    basis = [1 - 10 * x**3 + 15 * x**4 - 6 * x**5, x - 6 * x**3 + 8 * x**4 - 3 * x**5,
             0.5 * x**2 - 1.5 * x**3 + 1.5 * x**4 - 0.5 * x**5, 10 * x**3 - 15 * x**4 + 6 * x**5,
             -4 * x**3 + 7 * x**4 - 3 * x**5, 0.5 * x**3 - x**4 + 0.5 * x**5]
    slopes = [-30 * x**2 + 60 * x**3 - 30 * x**4, 1 - 18 * x**2 + 32 * x**3 - 15 * x**4,
              x - 4.5 * x**2 + 6 * x**3 - 2.5 * x**4, 30 * x**2 - 60 * x**3 + 30 * x**4,
              -12 * x**2 + 28 * x**3 - 15 * x**4, 1.5 * x**2 - 4 * x**3 + 2.5 * x**4]
    data = [(y[:, i], 1.0), (f[:, i], h), (second[:, i], h * h), (y[:, i + 1], 1.0), (f[:, i + 1], h),
            (second[:, i + 1], h * h)]
    values = sum(w * d * scale for w, (d, scale) in zip(basis, data))
    derivatives = sum(w * d * scale for w, (d, scale) in zip(slopes, data)) / h
    return values, derivatives


def median_time(function) -> float:
    times = []
    for _ in range(REPEAT):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    rotation = brentq(lambda theta: elastica_load(theta) - LOAD, 1e-3, np.pi - 1e-3)
    height = float(elastica_height(np.array([rotation]))[0])
    problem, guess = elastica_pinned(LOAD, amplitude=0.9 * rotation)
    reference = solve(problem, guess, tol=REFERENCE_TOL)
    if not reference.converged:
        raise SystemExit(f"the reference did not converge: {reference.failure}")
    grid = np.linspace(reference.t[0], reference.t[-1], REFERENCE_POINTS)
    s = 0.5 * (grid[1:] + grid[:-1])
    exact = reference(s)
    scale = 1.0 + np.abs(exact).max(axis=1)[:, None]
    layout = problem.equations.layout
    psi, z = layout.row("psi"), layout.row("z")
    print(f"buckled pinned elastica at P = {LOAD:g}: theta0 = {rotation:.12f}, z(L/2) = {height:.12f}; "
          f"reference {reference.t.size} nodes at tol {REFERENCE_TOL:g}")
    print("nodes |       order 4 (solve_bvp's collocation, cubic)        |       order 6 (MIRK6, quintic)")
    print("      | theta0    z(L/2)    contin.   order residual  time    | "
          "theta0    z(L/2)    contin.   order residual  time")
    previous = None
    for m in MESHES:
        t = np.linspace(reference.t[0], reference.t[-1], m)
        start = (reference(t), reference.p)
        four = newton_on_mesh(problem, t, *start)
        y6, p6 = order_six(problem, t, *start)
        cubic = HermiteInterpolant(t, four.y, problem.fun(t, four.y, four.p)).with_derivatives(s)
        quintic = quintic_hermite(problem, t, y6, p6, s)
        row = []
        for (y, pp), (values, slopes) in (((four.y, four.p), cubic), ((y6, p6), quintic)):
            f = problem.fun(s, values, pp)
            row.append((abs(abs(y[psi, 0]) - rotation), abs(y[z, -1] - height),
                        float((np.abs(values - exact) / scale).max()),
                        float((np.abs(slopes - f) / (1.0 + np.abs(f))).max())))
        times = (median_time(lambda: newton_on_mesh(problem, t, *start)),
                 median_time(lambda: order_six(problem, t, *start)))
        orders = ([np.log2(a[2] / b[2]) for a, b in zip(previous, row)] if previous is not None
                  else [np.nan, np.nan])
        cells = [f"{e[0]:.2e}  {e[1]:.2e}  {e[2]:.2e}  {o:4.2f}  {e[3]:.2e}  {1e3 * dt:5.2f} ms"
                 for e, o, dt in zip(row, orders, times)]
        print(f"{m:5d} | {cells[0]} | {cells[1]}")
        previous = row
    print("contin.: the continuous solution's error; order: log2 of its ratio to the coarser mesh's")

if __name__ == "__main__":
    main()
