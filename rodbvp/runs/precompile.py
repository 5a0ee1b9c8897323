"""The compiled kernels on a cold cache: compiled on two cores at once before a run.

Every kernel is compiled by Numba with ``cache=True``: the first run on a machine compiles
them, later runs load them from the on-disk cache.  Numba compiles in the process that first
calls a kernel, one kernel after another, on one core: a first ``rodbvp run`` of the README's
config took 48.8-50.6 s on a 2-core machine here, nearly all of it compiling (every share
below compiled in one process: 54.5 s of Numba compiling in 55.7 s, in slower minutes).  On a
cold cache :func:`precompile_kernels` shares that work between the run's process and one
worker process, each compiling a share into the shared cache, in two phases (the first run
then took 27.6-28.7 s in the same minutes, its own compile events none;
``benchmarks/bench_cold_start.py``):

1. the run's process the end conditions' kernel, the block elimination and the Hermite
   interpolants (14.7 s of compilation there); the worker the equations' right-hand side,
   Jacobian and observables (15.6 s), the largest kernels, which the rest need;
2. once the other's first share is on disk (loaded, not compiled again): the run's process the
   collocation's Jacobian blocks, the worker its equations (nodes, stages and residual), each
   a compiled call that links the equations in (6.5 and 3.9 s on one core); then the worker
   one linearisation (the variational equations' Runge-Kutta kernel, their exponential on a
   constant state, the recorded perturbations) and, once the worker's collocation equations
   are on disk, the run's process one Newton solve (its round-off estimate, mesh residuals and
   checks).  With the Newton solve whole in the worker, as before the two collocation kernels
   were compiled calls of their own, the run's process waited 8.4 s for it (a cold start in
   slow minutes: 29.7 s of compiling there, 38.1 s in all).

The run then finds every kernel it needs compiled or on disk.  The shares are representative
calls on a small pinned elastica, not lists of signatures: the kernels' types do not depend
on the rod's layout or size, so what these calls compile is what any run calls
(tests/test_precompile.py: runs of five shipped configs after them compile nothing).  A warm
cache (the index of the largest kernels current) starts no worker; where the cache cannot be
read, or the worker fails, the kernels are compiled as the run calls them, as before.
"""

from __future__ import annotations

import pickle
import sys
from typing import TextIO

import numpy as np

from rodbvp.workers import ended, module_process, said

#: How long one phase of the other process may take before the wait is given up (the kernels
#: are then compiled as the run calls them): a guard against a hung worker, several times the
#: slowest phase seen (about 18 s on 2 cores, the worker's start included).
PHASE_TIMEOUT = 120.0
#: What :func:`precompile_kernels` announces.
ANNOUNCEMENT = ("first start on an empty kernel cache: compiling the kernels on two cores "
                "(once: later starts load them)")
#: What the two processes tell each other, each on a line of its own.
EQUATIONS_DONE, CONDITIONS_DONE = "equations compiled", "conditions compiled"
COLLOCATION_DONE = "collocation equations compiled"
#: The elastica's compressive load and first-mode amplitude in the representative calls: a
#: bent state, so that the linearisation takes its Runge-Kutta path (on the straight rod its
#: coefficients are constant and it takes the exponential), and a straight one under the load.
LOAD, AMPLITUDE = 1.0, 0.3
#: Mesh nodes of the representative states.
NODES = 11
#: Variational steps of the representative linearisation (the kernels' types do not depend on it).
STEPS = 8


def cache_is_cold() -> bool:
    """Whether the on-disk cache lacks the current compiled equations or end conditions (their
    index is absent, of another Numba or stale against the source); False where the cache
    cannot be read (Numba's cache internals differ), so that nothing is started in vain."""
    from rodbvp.bc.kernels import evaluate_conditions
    from rodbvp.equations.kernels import evaluate_system

    try:
        return any(not kernel._cache._cache_file._load_index() for kernel in (evaluate_system, evaluate_conditions))
    except (AttributeError, OSError, EOFError, ValueError, pickle.UnpicklingError):
        return False


def precompile_kernels(force: bool = False, announce: TextIO | None = None) -> bool:
    """On a cold cache (or with ``force``), compile the kernels on two cores (module docstring);
    whether it did.  A line on the stream ``announce`` says so first (the run shows nothing
    else meanwhile).  The worker is ``python -m rodbvp.runs.precompile``, which says on its
    stdout when its first share and its collocation equations are on disk and reads on its
    stdin when the run's process has its first share there (a fresh interpreter: nothing of
    the caller's script is run again in it)."""
    if not (force or cache_is_cold()):
        return False
    if announce is not None:
        print(ANNOUNCEMENT, file=announce, flush=True)
    worker = module_process(__name__)
    try:
        _conditions_share()
        worker.stdin.write(CONDITIONS_DONE + "\n")
        worker.stdin.flush()
        if said(worker, EQUATIONS_DONE, PHASE_TIMEOUT):
            _jacobian_share()
            if said(worker, COLLOCATION_DONE, PHASE_TIMEOUT):
                _newton_share()
    except BrokenPipeError:  # the worker ended early: the run compiles what it did not
        pass
    except BaseException:  # Ctrl-C or an error here: the worker is not waited for
        worker.kill()
        raise
    finally:
        ended(worker, PHASE_TIMEOUT)
    return True


def _worker() -> None:
    """The worker: the equations' share, then (once the run's process has its share on disk)
    the collocation equations and one linearisation."""
    _equations_share()
    print(EQUATIONS_DONE, flush=True)
    if sys.stdin.readline().strip() == CONDITIONS_DONE:
        _collocation_share()
        print(COLLOCATION_DONE, flush=True)
        _variational_share()


def _elastica(amplitude: float):
    from rodbvp.problems.straight_rod import elastica_pinned

    return elastica_pinned(LOAD, amplitude=amplitude, nodes=NODES)


def _equations_share() -> None:
    """The right-hand side, its Jacobian and the observables."""
    problem, (t, y, p) = _elastica(AMPLITUDE)
    problem.fun(t, y, p)
    problem.fun_jac(t, y, p)
    problem.observables(y, p)


def _conditions_share() -> None:
    """The end conditions with their Jacobians, the block elimination and the Hermite interpolants."""
    from rodbvp.bvp.block_elimination import block_lu
    from rodbvp.bvp.hermite import HermiteInterpolant

    problem, (t, y, p) = _elastica(AMPLITUDE)
    problem.evaluate_bc(y[:, 0], y[:, -1], problem.full_parameters(p))
    n, k, intervals = y.shape[0], p.size, t.size - 1
    rng = np.random.default_rng(0)
    blocks = [rng.random(shape) for shape in ((intervals, n, n), (intervals, n, n), (intervals, n, k),
                                              (n + k, n), (n + k, n), (n + k, k))]
    block_lu(*blocks).solve(rng.random(t.size * n + k))
    slopes = np.zeros_like(y)
    for interpolant in (HermiteInterpolant(t, y, slopes), HermiteInterpolant(t, y, slopes, slopes)):
        interpolant(t)
        interpolant.with_derivatives(t)


def _collocation_share() -> None:
    """The collocation equations (nodes, stages and residual in one compiled call)."""
    from rodbvp.bvp.schemes import CollocationSystem

    problem, (t, y, p) = _elastica(0.0)
    CollocationSystem(problem, t).evaluate(y, p)


def _jacobian_share() -> None:
    """The collocation's Jacobian blocks, at stages laid on the nodes' states (their values do
    not matter to what is compiled; the collocation equations that give the true ones are the
    worker's share meanwhile)."""
    from rodbvp.bvp.schemes import CollocationState, CollocationSystem

    problem, (t, y, p) = _elastica(0.0)
    system = CollocationSystem(problem, t)
    stages = np.repeat(y[None, :, :-1], system.interior_stages, axis=0)
    state = CollocationState(np.zeros(y.size + p.size), y, stages, stages, y[:, :-1])
    system.jacobian(y, p, state)


def _newton_share() -> None:
    """One Newton solve of the collocation equations, with its round-off estimate, mesh
    residuals and checks (the equations and Jacobian blocks loaded)."""
    from rodbvp.bvp.solve import solve

    problem, guess = _elastica(0.0)
    solve(problem, guess)


def _variational_share() -> None:
    """Recorded linearisations about a bent state (Runge-Kutta) and the straight rod (exponential)."""
    from rodbvp.bvp.linearized import linearize
    from rodbvp.bvp.solve import solution_from_states

    for amplitude in (AMPLITUDE, 0.0):
        problem, (t, y, p) = _elastica(amplitude)
        linearization = linearize(solution_from_states(problem, t, y, p), steps=STEPS, record=True)
        linearization.perturbation(np.ones(y.shape[0] + p.size), t)


if __name__ == "__main__":
    _worker()
