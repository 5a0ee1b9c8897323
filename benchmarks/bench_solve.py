"""One solve of the clamped helix: compiled right-hand side and Jacobians (rodbvp) against
the same problem with a NumPy right-hand side and solve_bvp's finite-difference
Jacobians (what a user writes by hand).  Both run here, from the same perturbed guess;
the ratio of their times is printed.

    python benchmarks/bench_solve.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import solve_bvp

from rodbvp.bvp.solve import solve
from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import clamped_helix

REPEATS = 3
TOL = 1e-8


def numpy_rhs(chi3: float, c3: float, length: float):
    """Hand-written NumPy version of the equations for the isotropic Kirchhoff rod in the
    frame layout (kappa1..3, S1', S2', q0..q3, X, Y, Z), unknown parameter nu."""

    def fun(t, y, p):
        nu = p[0]
        k1, k2, k3, P1, P2 = y[:5]
        w, x, yq, z = y[5:9]
        S1, S2, S3 = k1, k2, chi3 * (k3 - c3)
        T = k2 * S1 - k1 * S2
        u1, u2, u3 = P1, P2, T / chi3
        energy = 0.5 * (k1 ** 2 + k2 ** 2) + 0.5 * chi3 * (k3 - c3) ** 2
        W = k1 * S1 + k2 * S2 + k3 * S3 - energy - nu
        A = W + k3 * S3
        dP1 = S2 * u3 + 2 * k3 * P2 - u2 * S3 - k2 * T - k1 * A + k3 ** 2 * S1
        dP2 = -S1 * u3 - 2 * k3 * P1 + u1 * S3 + k1 * T - k2 * A + k3 ** 2 * S2
        dq = 0.5 * np.array([-(x * k1 + yq * k2 + z * k3), w * k1 + yq * k3 - z * k2,
                             w * k2 + z * k1 - x * k3, w * k3 + x * k2 - yq * k1])
        dY = np.array([2 * (x * z + w * yq), 2 * (yq * z - w * x), w * w - x * x - yq * yq + z * z])
        return length * np.vstack([u1, u2, u3, dP1, dP2, dq, dY])

    return fun


def main() -> None:
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    helix = Helix(alpha=0.7, radius=1.0, chi3=2 / 3, s3=1.0)
    problem, (t, y, p) = clamped_helix(helix, nodes=101)
    guess = y.copy()
    guess[:5] *= 1.15
    handwritten = numpy_rhs(helix.chi3, helix.c3, problem.parameters["L"])
    solve(problem, (t, guess, 1.1 * p), tol=TOL)  # compile / load the cache
    compiled_times, naive_times = [], []
    for _ in range(REPEATS):
        start = time.perf_counter()
        fast = solve(problem, (t, guess, 1.1 * p), tol=TOL)
        compiled_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        slow = solve_bvp(handwritten, problem.bc, t, guess, 1.1 * p, tol=TOL, max_nodes=20000)
        naive_times.append(time.perf_counter() - start)
    assert fast.converged and slow.success
    difference = np.abs(fast(slow.x) - slow.y).max()
    compiled, naive = min(compiled_times), min(naive_times)
    print(f"clamped helix, {problem.equations.layout.n} states, tol {TOL:g}, best of {REPEATS}")
    print(f"  compiled rhs + analytic Jacobians : {compiled * 1e3:8.1f} ms ({fast.t.size} nodes, {fast.niter} iterations)")
    print(f"  NumPy rhs + finite differences    : {naive * 1e3:8.1f} ms ({slow.x.size} nodes, {slow.niter} iterations)")
    print(f"  speed-up                          : {naive / compiled:8.1f} x   (max state difference {difference:.1e})")


if __name__ == "__main__":
    main()
