"""What a compiled per-point pipeline would cost to compile (issue 12): a kernel that calls
rodbvp's compiled pieces directly, against one that calls them through a C callback.

The straight elastica's branch spends most of its time in Python glue between compiled kernels
(its Numba kernels took 7.9 ms of a ~50 ms branch, counted by cProfile); moving that glue into
compiled code means kernels that call the existing ones.  Numba compiles such a caller by
linking the callees' code into it and optimising the whole again, which costs seconds at the
first start even with the callees in the cache.  A piece compiled once as a C callback
(``numba.cfunc``, cacheable) and passed to the caller as an argument is called through its
address instead: the caller compiles in a fraction of that, and stays cacheable (the address
is an argument, not code).

The piece here is the block LU and solve of the collocation Jacobian
(:mod:`rodbvp.bvp.block_elimination`) on the straight elastica's 3-node mesh.  The times are
compile times of fresh kernels (``cache=False``) after Numba's one-time start, and per-call
times.  The solutions of the three ways are compared bit for bit.

    python benchmarks/bench_compile_links.py
"""

from __future__ import annotations

import sys
import time
import timeit

import numpy as np
from numba import carray, cfunc, njit, types

from bench_auto import accuracy_settings, rodbvp_elastica
from rodbvp.bvp.block_elimination import _factor, _solve
from rodbvp.bvp.schemes import CollocationSystem
from rodbvp.continuation.arclength import ArclengthProblem

#: Calls per timing of one call.
CALLS = 5000
#: The C signature of the callback: the six Jacobian blocks, the right-hand side and the
#: solution as pointers, then (intervals, n, k).
CALLBACK = types.void(*(types.voidptr,) * 8, types.int64, types.int64, types.int64)


def _blocks() -> tuple[tuple[np.ndarray, ...], np.ndarray]:
    """The collocation Jacobian's blocks and residual at a point of the straight elastica's branch
    (bench_auto.py's), on its 3-node mesh, and the solution of the package's own solve."""
    engine, guess, _ = rodbvp_elastica(accuracy_settings(None))
    branch = engine.run(engine.start_point(guess))
    point = branch.points[3]
    problem = ArclengthProblem(engine.extended, point.u, branch.scales.weights * point.tangent, 0.0)
    system = CollocationSystem(problem, point.solution.t)
    y, p = np.ascontiguousarray(point.solution.y), point.solution.p
    state = system.evaluate(y, p)
    jacobian = system.jacobian(y, p, state)
    arrays = tuple(np.ascontiguousarray(a) for a in (*jacobian.blocks, state.residual))
    return arrays, jacobian.factorized().solve(state.residual)


def _seconds(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def main() -> int:
    njit(cache=False)(lambda x: x + 1)(1)  # Numba's one-time start, in no timing below
    arrays, reference = _blocks()

    @njit(cache=False)
    def linked(D0, D1, P, Ba, Bb, Bp, r):
        pivots, lower, upper, final, final_pivots, _ = _factor(D0, D1, P, Ba, Bb, Bp)
        return _solve(pivots, lower, upper, final, final_pivots, r)

    linked_compile = _seconds(lambda: linked(*arrays))

    start = time.perf_counter()

    @cfunc(CALLBACK, cache=False)
    def callback(d0, d1, pp, ba, bb, bp, rr, out, intervals, n, k):
        size = intervals * n + n + k
        x = _solve(*_factor(carray(d0, (intervals, n, n), dtype=np.float64),
                            carray(d1, (intervals, n, n), dtype=np.float64),
                            carray(pp, (intervals, n, k), dtype=np.float64),
                            carray(ba, (n + k, n), dtype=np.float64),
                            carray(bb, (n + k, n), dtype=np.float64),
                            carray(bp, (n + k, k), dtype=np.float64))[:5],
                   carray(rr, (size,), dtype=np.float64))
        solution = carray(out, (size,), dtype=np.float64)
        for i in range(size):
            solution[i] = x[i]

    callback_compile = time.perf_counter() - start

    @njit(cache=False)
    def through(piece, D0, D1, P, Ba, Bb, Bp, r):
        out = np.empty(r.size)
        intervals, n, k = P.shape
        piece(D0.ctypes, D1.ctypes, P.ctypes, Ba.ctypes, Bb.ctypes, Bp.ctypes, r.ctypes, out.ctypes, intervals, n, k)
        return out

    through_compile = _seconds(lambda: through(callback, *arrays))

    same = np.array_equal(linked(*arrays), reference) and np.array_equal(through(callback, *arrays), reference)
    per_call = {
        "linked": timeit.timeit(lambda: linked(*arrays), number=CALLS) / CALLS,
        "through the callback": timeit.timeit(lambda: through(callback, *arrays), number=CALLS) / CALLS,
    }
    print("block LU and solve of the straight elastica's collocation Jacobian (3 nodes):")
    print(f"  a kernel calling them directly (links them):  compiled in {linked_compile:5.2f} s, "
          f"{per_call['linked'] * 1e6:6.1f} us a call")
    print(f"  the same as a C callback (once, cacheable):   compiled in {callback_compile:5.2f} s")
    print(f"  a kernel calling the callback it is given:    compiled in {through_compile:5.2f} s, "
          f"{per_call['through the callback'] * 1e6:6.1f} us a call from Python (which boxes the callback "
          "at every call; a compiled caller would call it through its pointer: not timed here)")
    print(f"  solutions bit-identical to the package's solve: {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
