"""The critical twists of the helix problems, computed two ways, and what they are.

For one helix geometry (alpha, rho0, chi3) and one problem -- the force-axis problems (a)
(families I and III) and (b) (family II) on one side of s3 = tau0, or the clamped and pinned
helices -- :func:`critical_twists_of` returns every critical twist in a range,

* by **continuation** along the helix branch (:class:`~rodbvp.continuation.Continuation`,
  branch points located on the branch), and
* from the **linearised problem** about the exact helix
  (:func:`~rodbvp.bvp.critical.critical_points_along`),

each classified from the computation itself, not from the paper's formula:

* its **wavenumber** Q: the exponents of the linearised equations about the helix, which in
  the helix's Frenet frame have constant coefficients -- the eigenvalues of df/dy are
  {0, ..., +-i Q L} (docs/FAMILIES.md), so Q is the largest imaginary part over L;
* the **parity** of its null mode: delta rho(s), the change of the cylindrical radius along
  the mode, is odd in s for family I and even for family III (problem (a)); problem (b)
  gives family II, whose even and odd modes alternate;
* its **family and mode** from the family's wavenumber condition on the measured Q:
  QL = 2 pi n (I), QL = pi n (II), tan(QL/2) = QL/2 with QL/2 the n-th root (III); and
  its **root**: '+' for s3 > 2 tau0, '-' below (ckappa0's two chiralities).

A located point whose Q fits no family of its problem, or whose parity contradicts it, is
kept as an extra, with what it is.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from rodbvp.bvp.critical import critical_points_along, trivial_linearization
from rodbvp.bvp.linearized import Linearization, sign_fixed
from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem
from rodbvp.bvp.shape import positions
from rodbvp.continuation import Continuation, ContinuationSettings
from rodbvp.continuation.points import Point
from rodbvp.exact.helix import Helix
from rodbvp.exact.predictions import tan_roots
from rodbvp.problems.helix_problems import FORCE_AXIS_MARGIN, clamped_helix, force_axis_problem, pinned_helix
from rodbvp.tables.first_order import first_order_change, radius_change

#: The problem whose critical twists are each family's (SPEC section 3): problem (a) gives
#: families I and III (its odd and even modes), problems (b) and (c) family II; (c) is used,
#: being the better conditioned on the nearly straight helices (at alpha = pi/64 (b) needed
#: twice the time and located its II n = 1 points to 7e-7, (c) to 1e-12; both are tested).
FAMILY_PROBLEM = {"I": "a", "III": "a", "II": "c"}
#: The mechanical supports tabulated beside the families.
SUPPORTS = ("clamped", "pinned")
#: A measured QL fits a family's condition when it is within this (relative) of it: the
#: exponents come from an eigenvalue solve of the exact helix's Jacobian (round-off ~1e-13).
WAVENUMBER_RTOL = 1e-6
#: A null mode is odd (even) when its even (odd) part is below this fraction of it.
PARITY_RTOL = 1e-4
#: Grid spacing in s3 of the linearised scans, relative to 1/rho0 (critical twists of one
#: problem's modes tabulated lie >= 0.2/rho0 apart; two closer than a grid cell could hide
#: each other).
SCAN_SPACING = 0.05
#: Runge-Kutta steps of the variational solutions of the tables' continuations and scans,
#: extrapolated with half as many (:mod:`rodbvp.bvp.linearized`), where the Jacobians vary: the
#: exponents reach |QL| ~ 25 for the modes tabulated, and e^(QL t) over the rod comes out 5.4e-8
#: (real QL) and 5.8e-8 (imaginary) off at 500 extrapolated steps, an order inside the tables'
#: 1e-6.  On the helices, whose Jacobians are constant in their frame, the shooting matrix is
#: the exact exponential, and the steps only set the grid of the recorded variational solution
#: (the first-order shapes, interpolated from it by cubics).
VARIATIONAL_STEPS = 500
#: Mesh of the linearised scans: the helix is exact on any mesh (its states are constant in
#: the frame turning at tau0) and the variational solutions are integrated on their own
#: VARIATIONAL_STEPS grid, so the mesh only carries the trivial state -- the 41 nodes of the
#: helix problems' guesses.
SCAN_MESH = np.linspace(T_START, T_END, 41)
#: Samples of a null mode for its parity (delta rho is smooth: a few per wavelength suffice
#: for the tabulated QL <= 25; 201 give 8).
PARITY_SAMPLES = np.linspace(T_START, T_END, 201)
#: Step control of the continuations along the helix branch (scaled arclength), which stay on
#: it: near a transcritical branch point the other branch crosses at an angle that, in the
#: scaled coordinates, can be tiny (its mode lives in the small curvature rows), so a long step
#: can land on it unseen by the jump check (seen for problem (c) at alpha = pi/64 with steps of
#: 0.5 and the tangent predictor); the distance from the exact helix sees it, and the quadratic
#: predictor (exact on the helix branch) makes it rare.  The correctors run at tol = 1e-8
#: throughout: the helix is exact on any mesh in its frame, so a tight tolerance costs no nodes,
#: and it sets how closely the correctors near a branch point stay on the helix (with the
#: default 1e-6 and the accuracy policy, the family III BP at alpha = 0.02 came out 4e-7 from
#: the linearised one and at 0.04 a corrector left the helix: measured).
CONTINUATION = dict(ds=0.1, ds_max=0.4, max_steps=400, stay_on_trivial=True, tol=1e-8,
                    variational_steps=VARIATIONAL_STEPS)


@dataclass(frozen=True)
class Located:
    """A critical twist located on a helix problem, and what it is."""

    method: str  # "continuation" or "linearized"
    problem: str  # "a", "b", "clamped", "pinned"
    s3: float
    wavenumber: float
    parity: str  # "odd", "even" or "mixed" (of delta rho; "" for frame problems)
    kernel_dimension: int
    family: str = ""
    mode: int = 0
    root: str = ""
    note: str = ""


@dataclass
class ProblemRun:
    """The critical twists of one problem on one side, both ways, and the run's facts."""

    problem: str
    alpha: float
    side: float
    located: list[Located] = field(default_factory=list)
    nodes: int = 0
    steps: int = 0
    seconds: dict[str, float] = field(default_factory=dict)
    stop: str = ""
    warnings: list[str] = field(default_factory=list)


def exponent_wavenumber(problem: BoundaryValueProblem, parameters: dict) -> float:
    """Q from the exponents of the linearised equations about the problem's helix at
    ``parameters``: the largest imaginary part of the eigenvalues of df/dy (constant along the
    helix in its Frenet frame), over L."""
    trivial = problem.trivial(parameters)
    t = np.array([0.0])
    nu = trivial.unknowns["nu"]
    jac_y, _ = problem.equations.jacobian(trivial.states(t), nu, parameters["L"])
    core = problem.equations.layout.rows("kappa1", "kappa2", "kappa3", "dS1", "dS2")
    eigenvalues = np.linalg.eigvals(jac_y[np.ix_(core, core)][:, :, 0])
    return float(np.abs(eigenvalues.imag).max() / parameters["L"])


def parity(values: np.ndarray) -> str:
    """'odd' or 'even' for values on a grid symmetric about its middle, else 'mixed'."""
    mirrored = values[::-1]
    odd, even = 0.5 * (values - mirrored), 0.5 * (values + mirrored)
    size = max(np.abs(values).max(), 1e-300)
    if np.abs(even).max() <= PARITY_RTOL * size:
        return "odd"
    if np.abs(odd).max() <= PARITY_RTOL * size:
        return "even"
    return "mixed"


def family_mode(problem: str, wavenumber: float, length: float, parity_: str) -> tuple[str, int, str]:
    """(family, mode, note) of a critical twist of ``problem`` with this Q and parity."""
    x = wavenumber * length
    candidates = {"a": ("I", "III"), "b": ("II",), "c": ("II",)}.get(problem, ())
    for family in candidates:
        if family == "I":
            n = int(round(x / (2 * np.pi)))
            fits = n >= 1 and abs(x - 2 * np.pi * n) <= WAVENUMBER_RTOL * x
            expected = "odd"
        elif family == "II":
            n = int(round(x / np.pi))
            fits = n >= 1 and abs(x - np.pi * n) <= WAVENUMBER_RTOL * x
            expected = ""
        else:
            roots = tan_roots(int(x / (2 * np.pi)) + 2)
            n = int(np.argmin(np.abs(2 * roots - x))) + 1
            fits = abs(2 * roots[n - 1] - x) <= WAVENUMBER_RTOL * x
            expected = "even"
        if fits:
            if expected and parity_ != expected:
                return family, n, f"QL fits family {family} n = {n} but the null mode is {parity_}"
            return family, n, ""
    return "", 0, f"QL = {x:.8g} fits no family of problem ({problem})"


def _helix_problem(name: str, alpha: float, radius: float, chi3: float, side: float):
    """(problem, guess, parameter) of a helix problem, started on the side ``side`` of tau0
    (force-axis problems) just off the edge of its domain, or at s3 = 0 (frame problems)."""
    geometry = Helix(alpha=alpha, radius=radius, chi3=chi3)
    if name in SUPPORTS:
        builder = clamped_helix if name == "clamped" else pinned_helix
        problem, guess = builder(geometry)
        return problem, guess, "twist"
    margin = 2 * FORCE_AXIS_MARGIN / radius
    start = replace(geometry, s3=geometry.torsion + side * margin)
    problem, guess = force_axis_problem(start, name)
    return problem, guess, "s3"


def _s3(problem: BoundaryValueProblem, parameter: str, value: float) -> float:
    if parameter == "s3":
        return float(value)
    helix = problem.trivial({**problem.parameters, parameter: value})
    return float(problem.equations.intrinsic_torque(helix.states(np.array([T_START])), helix.unknowns["nu"])[2, 0])


def _classify(method: str, name: str, problem: BoundaryValueProblem, parameter: str, value: float,
              lin: Linearization, direction: np.ndarray | None, dimension: int) -> Located:
    parameters = {**problem.parameters, parameter: value}
    s3 = _s3(problem, parameter, value)
    Q = exponent_wavenumber(problem, parameters)
    if name in SUPPORTS:
        return Located(method, name, s3, Q, "", dimension, name, 0, "+" if s3 > 0 else "-")
    parity_ = (parity(radius_change(problem, parameters, PARITY_SAMPLES, lin.perturbation(direction, PARITY_SAMPLES)))
               if direction is not None else "")
    family, mode, note = family_mode(name, Q, parameters["L"], parity_)
    tau0 = problem.equations.layout.frame_rate  # the helix problems turn their frame at tau0
    root = "+" if s3 > 2 * tau0 else "-"
    return Located(method, name, s3, Q, parity_, dimension, family, mode, root, note)


def critical_twists_of(name: str, alpha: float, side: float = 1.0, radius: float = 1.0,
                       chi3: float = 2.0 / 3.0, wavenumber_limit: float = np.inf,
                       s3_limit: float = 4.0, supports_count: int = 0) -> ProblemRun:
    """Every critical twist of problem ``name`` ("a", "b", "c", "clamped", "pinned") on one
    side, by continuation along the helix branch and from the linearised problem, classified.

    Parameters
    ----------
    name : str
    alpha, radius, chi3 : float
        The helix geometry.
    side : float
        +1 or -1: the side of s3 = tau0 (force-axis problems, which are undefined there) or
        the sense of the twist from 0 (frame problems).
    wavenumber_limit : float
        A continuation stops once the helix's wavenumber Q (from its exponents) exceeds this
        while moving away from 2 tau0 (no higher mode is wanted).
    s3_limit : float
        |s3| bound of the continuation.
    supports_count : int
        Frame problems: stop after this many branch points (0: run to the bound).

    Returns
    -------
    ProblemRun
    """
    problem, guess, parameter = _helix_problem(name, alpha, radius, chi3, side)
    length = problem.parameters["L"]
    to_parameter = 1.0 if parameter == "s3" else length / chi3
    bounds = (-s3_limit * to_parameter, s3_limit * to_parameter)
    tau0 = Helix(alpha=alpha, radius=radius).torsion
    found: list[int] = [0]

    def beyond_modes(solution) -> bool:
        if name in SUPPORTS:
            return bool(supports_count) and found[0] >= supports_count
        s3 = solution.parameters["s3"]
        away = (s3 - 2 * tau0) * side > 0 or side < 0
        return away and exponent_wavenumber(problem, solution.parameters) > wavenumber_limit

    class Counter:
        def point(self, branch, point: Point, row) -> None:
            found[0] += point.type == "BP"

        started = special = marked = warning = finished = (lambda self, *args: None)

    settings = ContinuationSettings(bounds=bounds, stop_when=(beyond_modes,), **CONTINUATION)
    run = ProblemRun(name, alpha, side)
    started = time.perf_counter()
    engine = Continuation(problem, parameter, settings, observers=[Counter()])
    branch = engine.run(engine.start_point(guess), direction=side)
    run.seconds["continuation"] = time.perf_counter() - started
    run.nodes = max(pt.solution.t.size for pt in branch.points)
    run.steps = len(branch.points)
    run.stop, run.warnings = branch.stop_reason, list(branch.warnings)
    for point in branch.of_type("BP"):
        # the null mode at fixed twist: the kernel of the shooting matrix without its twist column
        _, _, vt = np.linalg.svd(point.linearization.matrix[:, :-1])
        direction = np.append(vt[-1], 0.0)
        run.located.append(_classify("continuation", name, engine.extended, parameter, point.parameter,
                                     point.linearization, direction, point.kernel_dimension))
    # the linearised problem over the same range (the start is the domain's edge)
    started = time.perf_counter()
    lower, upper = sorted((branch.points[0].parameter, branch.points[-1].parameter))
    for critical, lin, direction in _linearized_criticals(problem, parameter, lower, upper,
                                                          SCAN_SPACING / radius * to_parameter):
        if lin is None:
            run.warnings.append(f"linearized: a sign change of the BP test near {critical.value:.10g} without a zero")
            continue
        run.located.append(_classify("linearized", name, problem, parameter, critical.value, lin,
                                     direction, critical.kernel_dimension))
    run.seconds["linearized"] = time.perf_counter() - started
    return run


def _linearized_criticals(problem: BoundaryValueProblem, parameter: str, lower: float, upper: float,
                          spacing: float) -> Iterator[tuple]:
    """The critical points of the linearised problem about the helix on [lower, upper] (grid
    ``spacing``), each with its recorded linearisation and null mode (None, None for a sign
    change of the BP test without a zero)."""
    values = np.linspace(lower, upper, int((upper - lower) / spacing) + 2)
    for critical in critical_points_along(problem, parameter, values, SCAN_MESH, VARIATIONAL_STEPS):
        if critical.kind == "unconfirmed":
            yield critical, None, None
            continue
        lin = _recorded(problem, parameter, critical.value, SCAN_MESH)
        yield critical, lin, lin.null_vectors(1)[:, 0]


def _recorded(problem: BoundaryValueProblem, parameter: str, value: float, mesh: np.ndarray) -> Linearization:
    """The linearisation at ``value`` with its variational solution recorded (for the null mode)."""
    return trivial_linearization(problem, parameter, mesh, VARIATIONAL_STEPS, record=True)(value)


def first_order_mode(name: str, family: str, mode: int, alpha: float, radius: float = 1.0,
                     chi3: float = 2.0 / 3.0, wavenumber_limit: float | None = None, points: int = 201):
    """The lowest '+'-side critical twist of ``family`` n = ``mode`` of problem ``name`` at
    ``alpha`` from the linearised problem, and its null mode as a displacement of the
    centreline: (the helix's centreline (3, points), the first-order displacement (3, points)
    scaled to a largest length of 1 with its largest component positive (a null mode's sign
    is arbitrary: the figures drew some shapes mirrored between regenerations), the classified
    critical twist).  Used to draw the families' first-order shapes (the paper's Figs. 4-6):
    helix + epsilon x displacement."""
    problem, guess, parameter = _helix_problem(name, alpha, radius, chi3, 1.0)
    tau0 = Helix(alpha=alpha, radius=radius).torsion
    limit = wavenumber_limit if wavenumber_limit is not None else (mode + 1) / radius
    start = problem.parameters[parameter]
    for critical, lin, direction in _linearized_criticals(problem, parameter, start, 2 * tau0 + limit + 1.0 / radius,
                                                          SCAN_SPACING / radius):
        if lin is None:
            continue
        located = _classify("linearized", name, problem, parameter, critical.value, lin, direction,
                            critical.kernel_dimension)
        if (located.family, located.mode) != (family, mode):
            continue
        parameters = {**problem.parameters, parameter: critical.value}
        trivial = problem.trivial(parameters)
        t = np.linspace(T_START, T_END, points)
        s, nu = parameters["L"] * t, trivial.unknowns["nu"]
        y0, dy = trivial.states(t), lin.perturbation(direction, t)
        helix = positions(problem, y0, s, nu)
        moved = first_order_change(lambda y: positions(problem, y, s, nu), y0, dy)
        return helix, sign_fixed(moved / np.linalg.norm(moved, axis=0).max()), located
    raise ValueError(f"no critical twist of family {family} n = {mode} found for problem ({name}) at alpha = {alpha:.6g}")
