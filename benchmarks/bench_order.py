"""Nodes per accuracy: solve_bvp's collocation (order 4) against the sixth-order one (MIRK6), on
the same uniform meshes, for the buckled pinned elastica at P = 70 (issue 12: what the order buys
the buckled branches).

Both are :func:`rodbvp.bvp.collocation.newton_on_mesh` on the equations of
:mod:`rodbvp.bvp.schemes`, from the reference solution sampled on the mesh: order 4, solve_bvp's
three-stage Lobatto IIIA equations with their cubic Hermite continuous solution; order 6 (a
problem's ``collocation_order``), the MIRK6 equations with the quintic Hermite continuous
solution.  The printed orders (log2 of the error ratio per doubling of the mesh) check both
schemes on the way: they come out near 4 and 6.

Errors: the end rotation theta0 and the end height z(L/2) against the exact elastica
(sqrt(P) L = 2 K(sin(theta0/2)), z(L/2) = 2 E/K - 1), and the continuous solution against a
reference solved at REFERENCE_TOL, on the midpoints of a grid of REFERENCE_POINTS, relative to
1 + max |y| per state; the ODE residual |y' - f| / (1 + |f|) there.  Times: medians of REPEAT
Newton solves on the mesh.

    python benchmarks/bench_order.py
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from rodbvp.bvp.collocation import newton_on_mesh
from rodbvp.bvp.problem import COLLOCATION_ORDERS
from rodbvp.bvp.schemes import continuous_solution
from rodbvp.bvp.solve import solve
from rodbvp.problems.straight_rod import elastica_load, elastica_pinned

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_auto import elastica_height  # noqa: E402  (the exact end height, 2 E/K - 1)
from bench_newton import timed  # noqa: E402

LOAD = 70.0
MESHES = (21, 41, 81, 161, 321)
#: The reference continuous solution's tolerance (solve_bvp's, ~4000 nodes) and the grid it is
#: compared on.
REFERENCE_TOL = 1e-9
REFERENCE_POINTS = 4001
REPEAT = 5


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
    print("nodes |" + " |".join(f"{'order ' + str(order):^56}" for order in COLLOCATION_ORDERS))
    print("      |" + " |".join(" theta0    z(L/2)    contin.   order residual  time   " for _ in COLLOCATION_ORDERS))
    previous = None
    for m in MESHES:
        t = np.linspace(reference.t[0], reference.t[-1], m)
        start = (reference(t), reference.p)
        row, times = [], []
        for order in COLLOCATION_ORDERS:
            ordered = problem.with_collocation_order(order)
            result = newton_on_mesh(ordered, t, *start)
            values, slopes = continuous_solution(ordered, t, result.y, result.p).with_derivatives(s)
            f = problem.fun(s, values, result.p)
            row.append((abs(abs(result.y[psi, 0]) - rotation), abs(result.y[z, -1] - height),
                        float((np.abs(values - exact) / scale).max()),
                        float((np.abs(slopes - f) / (1.0 + np.abs(f))).max())))
            times.append(timed(lambda: newton_on_mesh(ordered, t, *start), REPEAT)[0])
        orders = ([np.log2(a[2] / b[2]) for a, b in zip(previous, row)] if previous is not None
                  else [np.nan] * len(row))
        cells = [f"{e[0]:.2e}  {e[1]:.2e}  {e[2]:.2e}  {o:4.2f}  {e[3]:.2e}  {1e3 * dt:5.2f} ms"
                 for e, o, dt in zip(row, orders, times)]
        print(f"{m:5d} | " + " | ".join(cells))
        previous = row
    print("contin.: the continuous solution's error; order: log2 of its ratio to the coarser mesh's")


if __name__ == "__main__":
    main()
