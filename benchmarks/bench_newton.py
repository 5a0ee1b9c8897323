"""Solving to round-off on a fixed mesh: rodbvp's collocation Newton against solve_bvp, in
one process, on the same equations and the same meshes.

For each case a converged solution (solve_bvp at tol) is brought to round-off on its own
mesh, as the continuation does with every corrector: by solve_bvp asked for its smallest
tolerance (100 eps, ``max_nodes`` = the mesh) and by :func:`rodbvp.bvp.collocation.newton_on_mesh`.
Prints the times (median of REPEAT), the ratio, the factorisations Newton needed and how far
apart the two results are; then, for the converged Jacobian of each case, one factorisation
and one solve by SuperLU as solve_bvp calls it (``splu``, COLAMD order) against the structured
elimination (:mod:`rodbvp.bvp.block_elimination`), with both solutions' backward errors; and
the solution's cubic Hermite interpolant built and evaluated (values and slopes at the 2000
midpoints of a uniform grid of INTERPOLANT_POINTS) by scipy's ``CubicHermiteSpline`` and by
:class:`rodbvp.bvp.hermite.HermiteInterpolant`.

    python benchmarks/bench_newton.py
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy.integrate import solve_bvp
from scipy.interpolate import CubicHermiteSpline
from scipy.sparse.linalg import splu

from rodbvp.bvp.collocation import newton_on_mesh
from rodbvp.bvp.hermite import HermiteInterpolant
from rodbvp.bvp.problem import T_END, T_START
from rodbvp.bvp.schemes import CollocationSystem
from rodbvp.bvp.solve import SOLVE_BVP_ROUNDOFF_TOL, solve
from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import clamped_helix
from rodbvp.problems.straight_rod import elastica_load, elastica_pinned, greenhill

REPEAT = 7
TOL = 1e-8
#: Points at which the interpolants are evaluated (the size of the fixed check grid of earlier versions)
INTERPOLANT_POINTS = 2001


def cases():
    problem, guess = elastica_pinned(elastica_load(2.5), amplitude=2.2)
    yield "buckled elastica", problem, guess
    problem, (t, y, p) = greenhill("clamped", twist=9.5)
    yield "buckled Greenhill rod (13 states)", problem, (t, y + 0.3 * np.cos(np.pi * t), p)
    yield "clamped helix", *clamped_helix(Helix(alpha=0.6, radius=1.3, chi3=2 / 3, s3=1.2))


def timed(function, repeat: int = REPEAT) -> tuple[float, object]:
    """(the median wall time of ``repeat`` calls of ``function``, its last result)."""
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> None:
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    print(f"round-off on a fixed mesh from a solution at tol = {TOL:g}; median of {REPEAT}")
    for name, problem, guess in cases():
        solution = solve(problem, guess, tol=TOL)
        t, y, p = solution.t, solution.y, solution.p

        def scipy_polish():
            return solve_bvp(problem.fun, problem.bc, t, y, p, fun_jac=problem.fun_jac, bc_jac=problem.bc_jac,
                             tol=SOLVE_BVP_ROUNDOFF_TOL, bc_tol=SOLVE_BVP_ROUNDOFF_TOL, max_nodes=t.size)

        newton_on_mesh(problem, t, y, p)  # compile
        scipy_time, reference = timed(scipy_polish)
        newton_time, result = timed(lambda: newton_on_mesh(problem, t, y, p))
        apart = np.max(np.abs(result.y - reference.y) / (1 + np.abs(reference.y)))
        print(f"  {name}: {t.size} nodes, solve_bvp {scipy_time * 1e3:.1f} ms ({reference.niter} pass), "
              f"Newton {newton_time * 1e3:.1f} ms ({result.factorizations} factorisation(s), "
              f"{result.iterations} iterations): ratio {scipy_time / newton_time:.1f}; results {apart:.1e} apart")
        factorisations(result.system, result)
        interpolants(solution.t, solution.y, problem.fun(solution.t, solution.y, solution.p))


def backward_error(matrix, x, b) -> float:
    """||A x - b|| / (||A|| ||x|| + ||b||), infinity norms."""
    norm = abs(matrix).sum(axis=1).max()
    return float(np.abs(matrix @ x - b).max() / (norm * np.abs(x).max() + np.abs(b).max()))


def factorisations(system: CollocationSystem, result) -> None:
    jac = system.jacobian(result.y, result.p, result.state)
    matrix = jac.tocsc()
    b = np.random.default_rng(0).standard_normal(matrix.shape[0])
    superlu_time, superlu = timed(lambda: splu(matrix))
    block_time, block = timed(jac.factorized)
    solve_superlu, x_superlu = timed(lambda: superlu.solve(b))
    solve_block, x_block = timed(lambda: block.solve(b))
    print(f"    LU of the {matrix.shape[0]}-unknown Jacobian: SuperLU {superlu_time * 1e3:.2f} ms, "
          f"block elimination {block_time * 1e3:.2f} ms (ratio {superlu_time / block_time:.1f}); solve "
          f"{solve_superlu * 1e3:.3f} / {solve_block * 1e3:.3f} ms; backward errors "
          f"{backward_error(matrix, x_superlu, b):.1e} / {backward_error(matrix, x_block, b):.1e}")


def interpolants(t: np.ndarray, y: np.ndarray, slopes: np.ndarray) -> None:
    grid = np.linspace(T_START, T_END, INTERPOLANT_POINTS)
    mid = 0.5 * (grid[1:] + grid[:-1])
    scipy_build, spline = timed(lambda: CubicHermiteSpline(t, y, slopes, axis=1))
    own_build, own = timed(lambda: HermiteInterpolant(t, y, slopes))
    scipy_eval, (values, derivatives) = timed(lambda: (spline(mid), spline(mid, 1)))
    own_eval, (own_values, own_derivatives) = timed(lambda: own.with_derivatives(mid))
    apart = max(np.abs(own_values - values).max() / (1 + np.abs(values).max()),
                np.abs(own_derivatives - derivatives).max() / (1 + np.abs(derivatives).max()))
    print(f"    Hermite interpolant, {y.shape[0]} states: build CubicHermiteSpline {scipy_build * 1e6:.0f} us, "
          f"HermiteInterpolant {own_build * 1e6:.0f} us; values and slopes at {mid.size} points "
          f"{scipy_eval * 1e6:.0f} / {own_eval * 1e6:.0f} us (ratio {scipy_eval / own_eval:.1f}); {apart:.1e} apart")


if __name__ == "__main__":
    main()
