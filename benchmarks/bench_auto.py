"""rodbvp against AUTO-07p on the same branches, in one process run (issue 12, item 5).

Branches (L = 1):

* Greenhill clamped, straight: twist 0 -> 10 through its branch points (M L / B = 8.98682 for
  the isotropic rod; split in two by the anisotropy chi2 = 1 + EPS, exact values from the
  linearised problem below);
* Greenhill clamped, buckled: from the first branch point down to twist 3.778;
* pinned elastica, straight: P 0 -> 100 through pi^2, 4 pi^2, 9 pi^2;
* pinned elastica, buckled: from pi^2 to P = 70 (exact: sqrt(P) L = 2 K(sin(theta0/2)),
  z(L/2) = 2 E/K - 1).

AUTO-07p runs the project's own problem files in ``benchmarks/auto/`` (Fortran equations,
end conditions and analytic Jacobians, AUTO constants files) at NTST 40, NCOL 4, through its
Python interface, in a temporary directory.  It is found through the environment variable
AUTO_DIR; without it the benchmark says how to get AUTO and exits (status 0).

Timing: every branch is run ``--repeat`` times (default 5) by each code, serially, one
thread (OMP_NUM_THREADS etc. = 1, set below before numpy and numba load), the two codes
alternating branch by branch; the median times are reported, and as the ratio the median of
the ratios of the two runs of each repeat, timed one right after the other (the machine's
speed drifts over minutes; ratios of medians taken minutes apart moved by up to 1.5 times
between invocations).  Both codes run on one core (:func:`pinning.pin_to_one_core`: this process and
AUTO's, which inherits it; ``--core`` picks it, ``--unpinned`` leaves the scheduler free): on
the 2-core machine here, unpinned, AUTO's straight elastica took 16-20 ms in some repeats and
29-33 ms in others and rodbvp's 48-82 ms, each code's time jumping from one repeat to the next,
so that the ratios of ten repeats spread over 1.8-4.6 (median 2.4); pinned to either core,
16-18 ms and 48-54 ms in twelve repeats, their ratios 2.8-3.2 (AUTO prints two digits of
these times).  AUTO's time is its own "Total Time" (omp_get_wtime around reading the constants
and starting solution, the continuation and writing fort.7/fort.8, inside the executable;
printed by AUTO to 3 digits); the wall time of the Python-interface call (process start,
constants and solution through a pipe, parsing the output) is given beside it.  rodbvp's
time is the wall time of its calls (start point and run, or the switch at the BP), after a
short warm-up that loads the compiled kernels.

Accuracy: rodbvp runs under its accuracy policy with the target ACCURACY = 1e-8, the 1e-8 that
the targets below ask of both codes (ContinuationSettings' defaults: each point's relative
error in the loads, end states and parameters is estimated by Richardson, and the corrector
tolerance is chosen from it, starting from the loosest, tol = 1e-6).  AUTO runs at NTST 40,
NCOL 4 with EPSL = EPSU = EPSS = 1e-10 (its constants files).  The BP errors and the
stored-point agreement show what each code reaches. ``--tol`` runs rodbvp at one fixed
corrector tolerance instead, with no error estimate, for comparison.

Agreement: the BPs are compared with their exact values.  The shared observable is the end
height, Z(L/2) (Greenhill) and z(L/2) (elastica).  On the buckled branches AUTO is rerun
(untimed) with user points (UZR) at exactly rodbvp's stored parameter values; the table gives
the largest difference there.  It also gives the difference with one code's branch
interpolated (quintic spline) at the other's parameters, with an estimate of the
interpolation error.  At AUTO's step lengths that estimate is 1e-8 to 1e-6, too coarse for a
1e-8 test by itself.

Greenhill's isotropic rod has a double branch point, which AUTO's sign-change test cannot
see.  So both codes run the same slightly anisotropic rod, chi2 = 1 + EPS: rodbvp's
``greenhill(..., twist_free=False, energy=anisotropic_kirchhoff(chi2=1 + EPS))``, in the
material-frame layout.

rodbvp's problems are solved in its default collocation, of order 6 (MIRK6 with a quintic
continuous solution, :mod:`rodbvp.bvp.schemes`); ``--order 4`` runs them in solve_bvp's.

``--trivial`` holds rodbvp's straight branches to the problems' closed-form trivial branches
(``stay_on_trivial``), as a user who knows them would; AUTO has no such option.  The elastica's
straight rod is then its own corrector; Greenhill's twisted rod, in the material frame, turns
along the rod, its closed form's interpolant is not exact between the nodes, and beyond the
first small twists (ODE residual 3e-11 at twist 0.5, 4e-8 at 3) Newton corrects it as without
the option.

    AUTO_DIR=/path/to/auto-07p python benchmarks/bench_auto.py [--repeat 5] [--tol 1e-8] [--trivial] [--order 4]
        [--core N | --unpinned]
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_variable] = "1"

import argparse  # noqa: E402
import contextlib  # noqa: E402
import io  # noqa: E402
import re  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.interpolate import make_interp_spline  # noqa: E402
from scipy.optimize import brentq  # noqa: E402
from scipy.special import ellipe, ellipk  # noqa: E402

from pinning import add_core_arguments, describe, pin_from_arguments  # noqa: E402

# rodbvp entry points: the only ones this benchmark uses (keep them in this block)
from rodbvp.bvp.problem import COLLOCATION_ORDERS, DEFAULT_COLLOCATION_ORDER  # noqa: E402
from rodbvp.continuation.engine import Continuation, ContinuationSettings  # noqa: E402
from rodbvp.energy.models import anisotropic_kirchhoff  # noqa: E402
from rodbvp.problems.straight_rod import elastica_load, elastica_pinned, greenhill  # noqa: E402

#: chi2 = 1 + EPS for Greenhill's rod in both codes.  The anisotropy splits the isotropic
#: double BP into two simple ones at twist 8.98682 (1 + 0.0236 EPS) and 8.98682 (1 + 0.9764 EPS)
#: (linearised problem, to first order): 8.98892 and 9.07448 for EPS = 1e-2, 0.086 apart.
#: A sign-change test sees a BP only if no step straddles both, so the straight branch is run
#: with twist steps below that gap near 9 (AUTO: DSMAX = 0.1, about 0.07 a step; rodbvp:
#: ds_max = 0.5, about 0.05); EPS = 1e-3 would need steps ten times shorter (about 1500
#: AUTO steps on 0 -> 10).  1 % keeps the rod slightly anisotropic: its buckled branch is
#: within about 1e-3 of the isotropic one.
EPS = 1e-2
CHI3 = 1.0
#: The isotropic rod's double BP (chi3 = 1, L = 1): twist M L / B = 2 x1, x1 = 4.4934... the first
#: positive root of tan x = x; the split BPs are searched for near it.
GREENHILL_ISOTROPIC = 2 * 4.493409457909064
TWIST_END = 3.778
ELASTICA_END = 70.0
#: rodbvp's target relative error of the loads, the end states and the parameters of every
#: point (its accuracy policy, ContinuationSettings' default), the 1e-8 of issue 12's targets; AUTO's tolerances
#: are in its constants files: EPSL = EPSU = 1e-10, EPSS = 1e-10.
ACCURACY = 1e-8
#: Issue 12's speed target: rodbvp's time on each branch at most this many times AUTO's.
TARGET_RATIO = 2.0
#: Shared observables: the end height Z(L/2) (Greenhill) and z(L/2) (elastica).
OBSERVABLE = {"greenhill": ("Zend", "end_Z"), "elastica": ("zend", "end_z")}
PARAMETER = {"greenhill": "twist", "elastica": "P"}
END = {"greenhill": TWIST_END, "elastica": ELASTICA_END}
PROBLEM_FILES = Path(__file__).resolve().parent / "auto"

AUTO_HELP = """\
AUTO-07p was not found: set AUTO_DIR to the top directory of an AUTO-07p build.

To get and build it (serially; gfortran from the system packages, e.g. `apt-get install
gfortran` on Debian): clone AUTO-07p's public source repository (auto-07p/auto-07p), then in
its top directory run

    ./configure --disable-plaut --disable-plaut04 --disable-gui && make

and rerun this benchmark with AUTO_DIR set to that directory.  The benchmark uses AUTO's
Python interface (AUTO_DIR/python) and compiles the problem files of benchmarks/auto/ with
gfortran against AUTO_DIR/lib.
"""


# -- exact values -------------------------------------------------------------------
def anisotropic_greenhill_bps(eps: float, chi3: float = 1.0) -> list[float]:
    """Twists of the straight rod's branch points for chi2 = 1 + eps (chi3 = 1, L = 1), from
    the linearised problem.  About the straight rod (kappa = (0, 0, tau), m = (0, 0, chi3 tau),
    no force) the perturbations a = kappa1, b = kappa2, the material force components n1, n2,
    the frame rotation psi1, psi2 and the position rho1, rho2 (both in the material frame)
    obey constant-coefficient equations; the clamps fix psi and rho at s = 0 and psi,
    rho1,2 at s = L (end on the axis; rho3, n3 and the twist perturbation decouple), so a BP
    is a zero of det(rows psi, rho of exp(A L), columns a, b, n1, n2), found in 30 digits."""
    try:
        import mpmath as mp
    except ImportError:  # pragma: no cover - mpmath comes with sympy (the test extras)
        mp = None
    tau_iso = GREENHILL_ISOTROPIC

    def matrix(tau, ring):
        chi2 = 1 + ring(eps)
        A = [[ring(0)] * 8 for _ in range(8)]
        # rows: a' b' n1' n2' psi1' psi2' rho1' rho2' (moment balance, force n' = -kappa x n,
        # psi' = delta kappa - kappa x psi, rho' = delta e3 - kappa x rho)
        A[0][3], A[0][1] = 1, tau * (chi2 - chi3)
        A[1][2], A[1][0] = -1 / chi2, -tau * (1 - chi3) / chi2
        A[2][3], A[3][2] = tau, -tau
        A[4][0], A[4][5] = 1, tau
        A[5][1], A[5][4] = 1, -tau
        A[6][5], A[6][7] = 1, tau
        A[7][4], A[7][6] = -1, -tau
        return A

    if mp is not None:
        mp.mp.dps = 30

        def det(tau):
            tau = mp.mpf(tau)
            phi = mp.expm(mp.matrix(matrix(tau, mp.mpf)))
            return mp.det(phi[4:8, 0:4])
    else:  # double precision: the roots to about 1e-11 relative for eps = 1e-2
        from scipy.linalg import expm

        def det(tau):
            phi = expm(np.array(matrix(float(tau), float), dtype=float))
            return np.linalg.det(phi[4:8, 0:4])

    grid = np.linspace(tau_iso * (1 - 0.5 * eps), tau_iso * (1 + 1.5 * eps), 81)
    values = [det(t) for t in grid]
    roots = []
    for lo, hi, f_lo, f_hi in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if f_lo * f_hi < 0:
            if mp is not None:
                roots.append(float(mp.findroot(det, (mp.mpf(lo), mp.mpf(hi)), solver="anderson")))
            else:
                roots.append(brentq(lambda t: float(det(t)), lo, hi, xtol=1e-15, rtol=1e-15))
    return roots


def elastica_contact_load() -> float:
    """P L^2/B on the first buckled branch where the ends touch, z(L/2) = 2E/K - 1 = 0."""
    m = brentq(lambda m: 2 * ellipe(m) - ellipk(m), 0.5, 0.99, xtol=1e-16, rtol=1e-15)
    return float((2 * ellipk(m)) ** 2)


def elastica_height(end_rotation: np.ndarray) -> np.ndarray:
    m = np.sin(np.asarray(end_rotation) / 2) ** 2
    return 2 * ellipe(m) / ellipk(m) - 1


# -- AUTO-07p -----------------------------------------------------------------------
class AutoError(RuntimeError):
    pass


def find_auto() -> Path | None:
    value = os.environ.get("AUTO_DIR")
    if not value:
        return None
    root = Path(value)
    if not (root / "python" / "auto").is_dir() or not list((root / "lib").glob("*.o")):
        return None
    return root


class Auto:
    """AUTO-07p through its Python interface, in its own work directory."""

    def __init__(self, root: Path, workdir: Path) -> None:
        self.workdir = workdir
        for source in PROBLEM_FILES.iterdir():
            if source.suffix == ".f90" or source.name.startswith("c."):
                shutil.copy(source, workdir / source.name)
        sys.path.insert(0, str(root / "python"))
        with self._here(), contextlib.redirect_stdout(io.StringIO()):
            import auto  # AUTO's Python interface
        self.auto = auto

    @contextlib.contextmanager
    def _here(self):
        with contextlib.chdir(self.workdir):
            yield

    def run(self, *args, **kwargs):
        """One AUTO run: (result, AUTO's Total Time, wall time of the interface call)."""
        log = io.StringIO()
        start = time.perf_counter()
        try:
            with self._here(), contextlib.redirect_stdout(log):
                result = self.auto.run(*args, **kwargs)
        except Exception as error:
            raise AutoError(f"AUTO failed ({error}); its output ends with:\n{log.getvalue()[-2000:]}") from None
        wall = time.perf_counter() - start
        times = re.findall(r"Total Time\s+([0-9.Ee+-]+)", log.getvalue())
        if not times:
            raise AutoError(f"AUTO printed no Total Time; its output ends with:\n{log.getvalue()[-2000:]}")
        return result, float(times[-1]), wall


@dataclass
class Run:
    """One branch by one code: its times over the repeats and its last result."""

    times: list[float] = field(default_factory=list)
    walls: list[float] = field(default_factory=list)
    steps: int = 0
    parameter: np.ndarray | None = None
    observable: np.ndarray | None = None
    bps: list[float] = field(default_factory=list)
    extra: dict = field(default_factory=dict)
    #: why the branch could not be computed (rodbvp), else ""
    failed: str = ""

    @property
    def time(self) -> float:
        return statistics.median(self.times)

    def ratios(self, other: Run) -> list[float]:
        """This run's time over ``other``'s, repeat by repeat."""
        return [mine / theirs for mine, theirs in zip(self.times, other.times)]

    @property
    def wall(self) -> float:
        return statistics.median(self.walls) if self.walls else float("nan")


def _auto_branch(run: Run, result, name: str, total: float, wall: float) -> None:
    branch = result[0]
    run.times.append(total)
    run.walls.append(wall)
    run.steps = len(branch) - 1
    run.parameter = np.array(branch[PARAMETER[name]], dtype=float)
    run.observable = np.array(branch[OBSERVABLE[name][0]], dtype=float)
    run.bps = [float(pt[PARAMETER[name]]) for pt in result("BP")]
    if name == "elastica":
        run.extra["end_rotation"] = np.array(branch["rot"], dtype=float)


def run_auto(auto: Auto, name: str, runs: dict[str, Run], uzr: dict | None = None):
    """The straight and the buckled branch of ``name``; returns AUTO's buckled result."""
    straight, total, wall = auto.run(e=name, c=f"{name}.straight")
    _auto_branch(runs["straight"], straight, name, total, wall)
    options = {"UZR": uzr} if uzr else {}
    buckled, total, wall = auto.run(straight("BP1"), c=f"{name}.buckled", **options)
    _auto_branch(runs["buckled"], buckled, name, total, wall)
    return buckled


# -- rodbvp -------------------------------------------------------------------------
def _rodbvp_branch(run: Run, branch, seconds: float, observable: str) -> None:
    if branch is None or len(branch.points) < 2:
        run.failed = ((branch.stop_reason or "; ".join(branch.warnings)) if branch is not None
                      else "no BP on the straight branch, or the switch started no branch")
        run.times.append(seconds)
        return
    frame = branch.frame
    run.times.append(seconds)
    run.steps = int(frame["step"].iloc[-1])
    run.parameter = frame["value"].to_numpy(dtype=float)
    run.observable = frame[observable].to_numpy(dtype=float)
    run.bps = [pt.parameter for pt in branch.of_type("BP")]
    run.extra["kernels"] = [pt.kernel_dimension for pt in branch.of_type("BP")]
    if "end_rotation" in frame:
        run.extra["end_rotation"] = frame["end_rotation"].to_numpy(dtype=float)


def _switched(engine, straight):
    """The branch switched onto at the first BP (None if there is no BP or no branch)."""
    bps = straight.of_type("BP")
    if not bps:
        return None
    branches = engine.switch(straight, bps[0], senses=(1.0,))
    if not branches:
        return None
    return branches[0]


def accuracy_settings(fixed_tol: float | None) -> dict:
    """rodbvp's accuracy settings: the accuracy policy at ACCURACY, with the first and loosest
    corrector tolerance left at ContinuationSettings' default, or else every corrector at
    ``fixed_tol`` with no error estimate."""
    if fixed_tol is None:
        return {"accuracy": ACCURACY, "adapt_tol": True}
    return {"tol": fixed_tol, "adapt_tol": False}


def rodbvp_greenhill(accuracy: dict, max_steps: int = 2000, start_twist: float = 0.0, trivial: bool = False,
                     order: int = DEFAULT_COLLOCATION_ORDER) -> tuple[Continuation, tuple, ContinuationSettings]:
    """rodbvp's Greenhill branches: the engine of the straight one, its start guess and the buckled
    one's settings."""
    problem, guess = greenhill("clamped", start_twist, chi3=CHI3, nodes=101, twist_free=False,
                               energy=anisotropic_kirchhoff(chi2=1 + EPS, chi3=CHI3))
    problem = problem.with_collocation_order(order)
    # no step straddles both split BPs: ds_max = 0.5 moves the twist by about 0.05 near them
    # in rodbvp's scaled arclength (AUTO's DSMAX = 0.1 by about 0.07); the lower bound is
    # below the start (a start on a bound would be an end point)
    straight = ContinuationSettings(ds=0.5, ds_max=0.5, max_steps=max_steps, bounds=(-1.0, 10.0),
                                    stay_on_trivial=trivial, **accuracy)
    buckled = ContinuationSettings(ds=0.1, ds_max=1.0, max_steps=max_steps, bounds=(TWIST_END, 20.0), **accuracy)
    return Continuation(problem, "twist", straight), guess, buckled


def run_rodbvp_greenhill(runs: dict[str, Run] | None, accuracy: dict, max_steps: int = 2000, start_twist: float = 0.0,
                         trivial: bool = False, order: int = DEFAULT_COLLOCATION_ORDER):
    start = time.perf_counter()
    engine, guess, buckled = rodbvp_greenhill(accuracy, max_steps, start_twist, trivial, order)
    _run_rodbvp(runs, start, engine, guess, buckled, "end_Z")


def rodbvp_elastica(accuracy: dict, max_steps: int = 2000, trivial: bool = False,
                    order: int = DEFAULT_COLLOCATION_ORDER) -> tuple[Continuation, tuple, ContinuationSettings]:
    """rodbvp's elastica branches, as :func:`rodbvp_greenhill`."""
    problem, guess = elastica_pinned(0.0, nodes=101)
    problem = problem.with_collocation_order(order)
    # the straight rod's steps as long in P as AUTO's (DS = 1, DSMAX = 5): there nu = -P moves
    # with P, so a step ds of rodbvp's arclength in u = (y(-L/2), nu, P) moves P by ds / sqrt(2)
    # (AUTO's parameters P, rot, zend: only P moves)
    straight = ContinuationSettings(ds=np.sqrt(2.0), ds_max=5.0 * np.sqrt(2.0), max_steps=max_steps,
                                    bounds=(-1.0, 100.0), stay_on_trivial=trivial, **accuracy)
    buckled = ContinuationSettings(ds=1.0, ds_max=3.0, max_steps=max_steps, bounds=(0.0, ELASTICA_END), **accuracy)
    return Continuation(problem, "P", straight), guess, buckled


def run_rodbvp_elastica(runs: dict[str, Run] | None, accuracy: dict, max_steps: int = 2000, trivial: bool = False,
                        order: int = DEFAULT_COLLOCATION_ORDER):
    start = time.perf_counter()
    engine, guess, buckled = rodbvp_elastica(accuracy, max_steps, trivial, order)
    _run_rodbvp(runs, start, engine, guess, buckled, "end_z")


def _run_rodbvp(runs: dict[str, Run] | None, start: float, engine: Continuation, guess,
                buckled_settings: ContinuationSettings, observable: str) -> None:
    """The straight branch from ``guess`` and, switched onto at its first BP, the buckled one
    under ``buckled_settings``, each timed (from ``start``) into ``runs`` (None: warm-up only)."""
    straight = engine.run(engine.start_point(guess))
    seconds = time.perf_counter() - start
    if runs is None:
        return
    _rodbvp_branch(runs["straight"], straight, seconds, observable)
    start = time.perf_counter()  # not before: the straight branch's bookkeeping (a DataFrame) is neither's time
    engine.settings = buckled_settings
    buckled = _switched(engine, straight)
    _rodbvp_branch(runs["buckled"], buckled, time.perf_counter() - start, observable)


def warm_up(accuracy: dict, start_twist: float, trivial: bool = False, order: int = DEFAULT_COLLOCATION_ORDER) -> None:
    """Load rodbvp's compiled kernels (numba's cache) before timing."""
    run_rodbvp_greenhill(None, accuracy, max_steps=3, start_twist=start_twist, trivial=trivial, order=order)
    run_rodbvp_elastica(None, accuracy, max_steps=3, trivial=trivial, order=order)


# -- comparisons --------------------------------------------------------------------
def agreement(a: Run, b: Run) -> tuple[float, float, int]:
    """Max |observable difference| at equal parameter: the branch with more points
    (monotone in its parameter) is interpolated by a quintic spline at the other's parameters
    inside its range.  Returns (difference, interpolation-error estimate = max |quintic -
    cubic|, number of points compared)."""
    dense, sparse = (a, b) if len(a.parameter) >= len(b.parameter) else (b, a)
    x, y = dense.parameter, dense.observable
    order = np.argsort(x)
    x, y = x[order], y[order]
    keep = np.concatenate([[True], np.diff(x) > 1e-12 * max(1.0, np.abs(x).max())])
    x, y = x[keep], y[keep]
    if not np.all(np.diff(x) > 0) or x.size < 6:
        return float("nan"), float("nan"), 0
    inside = (sparse.parameter >= x[0]) & (sparse.parameter <= x[-1])
    at = sparse.parameter[inside]
    quintic = make_interp_spline(x, y, k=5)(at)
    cubic = make_interp_spline(x, y, k=3)(at)
    difference = float(np.abs(quintic - sparse.observable[inside]).max())
    return difference, float(np.abs(quintic - cubic).max()), int(inside.sum())


def auto_at_parameters(auto: Auto, name: str, other: Run) -> tuple[float, int]:
    """Max |observable difference| at exactly ``other``'s parameters on the buckled branch:
    AUTO rerun (untimed) with user points (UZR) at them.  Returns (difference, points)."""
    # not the start (the BP) nor the end, where the constants file stops the run (UZSTOP): a
    # user point on the stop value turns the stop into a plain user point
    start, end = other.parameter[0], END[name]
    values = [float(v) for v in other.parameter
              if abs(v - start) > 1e-6 * max(1.0, abs(start)) and abs(v - end) > 1e-8 * abs(end)]
    if not values:
        return float("nan"), 0
    straight, _, _ = auto.run(e=name, c=f"{name}.straight")
    buckled, _, _ = auto.run(straight("BP1"), c=f"{name}.buckled", UZR={PARAMETER[name]: values})
    differences = []
    for point in buckled("UZ"):
        value, observed = float(point[PARAMETER[name]]), float(point[OBSERVABLE[name][0]])
        i = int(np.argmin(np.abs(other.parameter - value)))
        if abs(other.parameter[i] - value) <= 1e-9 * max(1.0, abs(value)):
            differences.append(abs(observed - other.observable[i]))
    return (max(differences) if differences else float("nan")), len(differences)


def bp_error(found: list[float], exact: list[float]) -> float:
    """Max relative error of the located BPs against the exact ones (each exact BP matched
    by the nearest located one; inf if fewer were found)."""
    if len(found) < len(exact):
        return float("inf")
    return max(min(abs(f - e) for f in found) / abs(e) for e in exact)


# -- report -------------------------------------------------------------------------
def _fmt(value: float, spec: str = ".1e") -> str:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "—"
    if np.isinf(value):
        return "missed"
    return format(value, spec)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5,
                        help="runs per branch and code (median times, median of the paired ratios reported)")
    parser.add_argument("--greenhill-start", type=float, default=0.0,
                        help="twist at which rodbvp's straight Greenhill branch starts (AUTO's starts at 0)")
    parser.add_argument("--keep", type=Path, default=None, help="keep AUTO's work directory here")
    parser.add_argument("--tol", type=float, default=None,
                        help="run rodbvp at this fixed corrector tolerance, with no error estimate "
                             f"(default: the accuracy policy at {ACCURACY:g})")
    parser.add_argument("--trivial", action="store_true",
                        help="hold rodbvp's straight branches to the problem's trivial branch (stay_on_trivial: "
                             "the correctors are the closed-form straight rods; AUTO knows no such thing)")
    parser.add_argument("--order", type=int, choices=COLLOCATION_ORDERS, default=DEFAULT_COLLOCATION_ORDER,
                        help=f"rodbvp's collocation order: 4, solve_bvp's, or 6 (MIRK6, quintic continuous solution; "
                             f"AUTO's NCOL 4 is of order 8 at its mesh points); default {DEFAULT_COLLOCATION_ORDER}, "
                             "rodbvp's")
    add_core_arguments(parser, "both codes")
    args = parser.parse_args(argv)
    core = pin_from_arguments(parser, args)
    # solve_bvp's note when a tolerance is clipped to its floor: noise in this table
    warnings.filterwarnings("ignore", message="`tol` is too low")

    root = find_auto()
    if root is None or shutil.which("gfortran") is None:
        print(AUTO_HELP)
        reason = "gfortran not found" if root is not None else "AUTO_DIR unset or not an AUTO-07p build"
        print(f"SKIP: bench_auto needs AUTO-07p ({reason}).")
        return 0

    accuracy = accuracy_settings(args.tol)
    workdir = Path(tempfile.mkdtemp(prefix="bench_auto_")) if args.keep is None else args.keep
    workdir.mkdir(parents=True, exist_ok=True)
    auto = Auto(root, workdir)
    names = ("greenhill", "elastica")
    auto_runs = {n: {"straight": Run(), "buckled": Run()} for n in names}
    rodbvp_runs = {n: {"straight": Run(), "buckled": Run()} for n in names}

    # warm-up (compiles AUTO's executables, loads rodbvp's kernels), then the timed repeats
    for name in names:
        run_auto(auto, name, {"straight": Run(), "buckled": Run()})
    warm_up(accuracy, args.greenhill_start, args.trivial, args.order)
    # each code's run of a branch right after the other's, so that the ratio of each pair sees
    # the machine at one speed (on a shared 2-core machine its speed drifts by tens of per cent
    # over minutes; AUTO's straight elastica took 0.024-0.035 s in three invocations)
    for _ in range(args.repeat):
        run_auto(auto, "greenhill", auto_runs["greenhill"])
        run_rodbvp_greenhill(rodbvp_runs["greenhill"], accuracy, start_twist=args.greenhill_start,
                             trivial=args.trivial, order=args.order)
        run_auto(auto, "elastica", auto_runs["elastica"])
        run_rodbvp_elastica(rodbvp_runs["elastica"], accuracy, trivial=args.trivial, order=args.order)

    exact_aniso = anisotropic_greenhill_bps(EPS)
    exact_elastica = [np.pi ** 2 * n * n for n in (1, 2, 3)]
    exact_bps = {"greenhill": exact_aniso, "elastica": exact_elastica}

    print(f"AUTO-07p at {root}: NTST 40, NCOL 4, EPSL = EPSU = EPSS = 1e-10, analytic Jacobians (JAC = 1)")
    if args.tol is None:
        loosest = ContinuationSettings().tol
        print(f"rodbvp: accuracy policy, target relative error {ACCURACY:g} of the loads, end states and "
              f"parameters of every point (Richardson estimate), corrector tolerance adapted from {loosest:g} "
              "(adapt_tol)")
    else:
        print(f"rodbvp: fixed corrector tolerance {args.tol:g} (adapt_tol off, no error estimate)")
    print(f"times: median of {args.repeat}, serial, one thread, both {describe(core)}, the two codes alternating "
          "branch by branch; "
          "AUTO = its own Total Time "
          "(wall, inside the executable), rodbvp = wall time of its calls")
    print(f"Greenhill: the same rod in both codes, chi2 = 1 + {EPS:g}, chi3 = {CHI3:g} "
          "(rodbvp: greenhill(energy=anisotropic_kirchhoff(...)), material-frame layout)")
    if args.greenhill_start != 0.0:
        print(f"rodbvp's straight Greenhill branch starts at twist {args.greenhill_start:g} (AUTO's at 0)")
    print(f"rodbvp's collocation: order {args.order} "
          + ("(solve_bvp's Lobatto IIIA, cubic continuous solution)" if args.order == 4
             else "(MIRK6, quintic continuous solution)"))
    if args.trivial:
        print("rodbvp's straight branches are held to the trivial branch (stay_on_trivial): their correctors are "
              "the closed-form straight rods")
    print()
    header = (f"{'branch':<20}{'AUTO s':>7}{'steps':>6}{'BP err':>9} |{'rodbvp s':>9}{'steps':>6}{'BP err':>9}"
              f" |{'ratio':>6}{'/step':>7} |{'dobs =par':>10}{'pts':>4} |{'interp':>9}{'i.err':>8}{'pts':>4}")
    print(header)
    print("-" * len(header))
    rows = []
    failures = []
    spreads = []
    for name in names:
        for kind in ("straight", "buckled"):
            a, r = auto_runs[name][kind], rodbvp_runs[name][kind]
            label = f"{name} {kind}"
            ea = bp_error(a.bps, exact_bps[name]) if kind == "straight" else float("nan")
            if r.failed:
                failures.append(f"{label}: rodbvp failed after {r.time:.2f} s: {r.failed}")
                rows.append((label, float("inf"), ea, float("inf") if kind == "straight" else float("nan"),
                             float("inf")))
                print(f"{label:<20}{a.time:7.3f}{a.steps:6d}{_fmt(ea):>9} |{'failed (below)':>24} |")
                continue
            er = bp_error(r.bps, exact_bps[name]) if kind == "straight" else float("nan")
            # the repeats' ratios, each of two runs timed one right after the other
            ratios = r.ratios(a)
            ratio = statistics.median(ratios)
            spreads.append(f"{label} {min(ratios):.2f}-{max(ratios):.2f} "
                           f"(of the best times {min(r.times) / min(a.times):.2f})")
            per_step = ratio * max(a.steps, 1) / max(r.steps, 1)
            diff, interp, points = agreement(a, r)
            exact_diff, exact_points = auto_at_parameters(auto, name, r) if kind == "buckled" else (float("nan"), 0)
            best = exact_diff if kind == "buckled" else diff
            rows.append((label, ratio, ea, er, best))
            print(f"{label:<20}{a.time:7.3f}{a.steps:6d}{_fmt(ea):>9} |{r.time:9.3f}{r.steps:6d}{_fmt(er):>9}"
                  f" |{ratio:6.1f}{per_step:7.1f} |{_fmt(exact_diff):>10}{exact_points:4d}"
                  f" |{_fmt(diff):>9}{_fmt(interp):>8}{points:4d}")
    for failure in failures:
        print(failure)
    print(f"ratio: the median over the {args.repeat} repeats of rodbvp's time over AUTO's in the same repeat "
          f"(times: each code's median); their range, and the ratio of each code's best time: {'; '.join(spreads)}")
    print()
    print("obs: the shared observable, Z(L/2) (Greenhill) and z(L/2) (elastica), against rodbvp's stored points: "
          "'dobs =par' at exactly rodbvp's parameters (AUTO rerun, untimed, with user points UZR there), "
          "'interp' with the branch that has more points interpolated (quintic spline) at the other's "
          "parameters, 'i.err' = |quintic - cubic| there (an estimate of the interpolation error); "
          "straight branches: Z = L throughout.")
    print()
    print("AUTO wall time of the Python-interface calls (s, median): " + ", ".join(
        f"{n} {k} {auto_runs[n][k].wall:.3f}" for n in names for k in ("straight", "buckled")))
    print("branch points, twist (Greenhill) and P (elastica):")
    print(f"  Greenhill exact, chi2 = 1 + {EPS:g}: " + ", ".join(f"{b:.12f}" for b in exact_aniso)
          + f";  isotropic: {GREENHILL_ISOTROPIC:.12f}")
    print("  AUTO:   " + ", ".join(f"{b:.10f}" for b in auto_runs["greenhill"]["straight"].bps)
          + "  (AUTO prints 11 digits: about 1e-11 relative)")
    kernels = rodbvp_runs["greenhill"]["straight"].extra.get("kernels", [])
    print("  rodbvp: " + ", ".join(f"{b:.12f} (kernel {k})" for b, k in
                                   zip(rodbvp_runs["greenhill"]["straight"].bps, kernels)))
    print("  elastica exact: " + ", ".join(f"{b:.12f}" for b in exact_elastica))
    print("  AUTO:   " + ", ".join(f"{b:.10f}" for b in auto_runs["elastica"]["straight"].bps))
    print("  rodbvp: " + ", ".join(f"{b:.12f}" for b in rodbvp_runs["elastica"]["straight"].bps))
    contact = elastica_contact_load()
    found = [b for b in rodbvp_runs["elastica"]["buckled"].bps if abs(b - contact) < 1.0]
    found_auto = [b for b in auto_runs["elastica"]["buckled"].bps if abs(b - contact) < 1.0]
    print(f"  buckled elastica, ends touching (exact {contact:.10f}): rodbvp "
          + (f"{found[0]:.10f} ({abs(found[0] - contact) / contact:.1e})" if found else "not found")
          + ", AUTO " + (f"{found_auto[0]:.10f}" if found_auto else "not detected"))

    print("accuracy against the exact buckled elastica (max over stored points, relative):")
    for code, run in (("AUTO", auto_runs["elastica"]["buckled"]), ("rodbvp", rodbvp_runs["elastica"]["buckled"])):
        if run.failed:
            print(f"  {code:<7} failed")
            continue
        rotation = np.abs(run.extra["end_rotation"])
        moved = rotation > 1e-3
        load = np.array([elastica_load(t) for t in rotation[moved]])
        print(f"  {code:<7} P against sqrt(P) L = 2K(sin(theta0/2)): "
              f"{np.abs(run.parameter[moved] - load).max() / ELASTICA_END:.1e};  "
              f"z(L/2) against 2E/K - 1: {np.abs(run.observable[moved] - elastica_height(rotation[moved])).max():.1e}")

    print()
    ratios = [r for _, r, _, _, _ in rows]
    bps = [e for _, _, ea, er, _ in rows for e in (ea, er) if not np.isnan(e)]
    diffs = [d for _, _, _, _, d in rows if not np.isnan(d)]
    print("issue 12 targets:")
    print(f"  rodbvp/AUTO <= {TARGET_RATIO:g} per branch: {'yes' if max(ratios) <= TARGET_RATIO else 'no'} "
          f"(worst {max(ratios):.1f})")
    print(f"  BP errors <= {ACCURACY:g} in both codes: {'yes' if max(bps) <= ACCURACY else 'no'} "
          f"(worst {max(bps):.1e})")
    print(f"  stored points agree to <= {ACCURACY:g}: {'yes' if max(diffs) <= ACCURACY else 'no'} "
          f"(worst {max(diffs):.1e})")
    if args.keep is None:
        shutil.rmtree(workdir, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
