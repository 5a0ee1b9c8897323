"""Keller pseudo-arclength continuation of rod equilibria, with test functions and
branch switching.

Along a branch every accepted point i carries

* the tangent w_i: the null vector of the shooting matrix M_i (c x (c+1)) of the
  linearised problem with the continuation parameter free, oriented along the branch;
* the fold test w_i[lambda] (the parameter component of the tangent: it changes sign at
  a fold, LP);
* the branch-point test sign(det A_i) sigma_min(A_i) of the bordered matrix
  A_i = [M_i; w_i^T], regular at folds and singular at branch points, where its sign
  changes (BP, simple kernel);
* sigma_min(A_i) itself: a minimum near zero without sign change is a symmetry-induced
  double kernel (the isotropic straight rod, the ring), also a BP.

Steps: tangent predictor u_i + ds w_i (the states predicted with the variational
solution, y_i(t) + ds X_i(t) w_i), corrector = solve_bvp with the arclength condition
(:mod:`rodbvp.continuation.arclength`).  A step is rejected, and ds halved, when the
corrector fails or the tangent turns by more than ``max_turn``; ds grows after easy steps.
Special points are located on the segment between two points by Brent's method in the
arclength, re-solving the corrector at each trial (LP, BP, UZ to <= 1e-10 in the
parameter; a double-kernel BP as the minimum of sigma_min).  Every point is written to
disk as it is accepted (:mod:`rodbvp.continuation.branch`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
from scipy.optimize import brentq, minimize_scalar

from rodbvp.bvp.linearized import linearize
from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem
from rodbvp.bvp.solve import DEFAULT_MAX_NODES, Solution, solve
from rodbvp.continuation.arclength import (
    ArclengthProblem,
    continuation_problem,
    point_vector,
)
from rodbvp.continuation.branch import BASE_COLUMNS, BranchWriter

#: Variational steps per point along a branch (see ContinuationSettings.variational_steps).
CONTINUATION_VARIATIONAL_STEPS = 1500
#: Points of the grid on which amplitude measures compare shapes.
AMPLITUDE_POINTS = 201
#: Brent's tolerance in the arclength when locating special points (relative to ds).
LOCATE_XTOL = 1e-12
#: sigma_min(A) below this fraction of its largest value on the branch at a located
#: minimum makes a (double-kernel) branch point.
DOUBLE_KERNEL_RATIO = 1e-6
#: A local minimum of sigma_min(A) along the branch is examined (located precisely) when
#: it is below this fraction of sigma_max(A) there: a dip towards a singular point.
DIP_SCREEN = 1e-2
#: A corrector may grow the mesh by at most this factor before the step is rejected.
MESH_GROWTH_LIMIT = 2
#: Growth of the collocation residual when the mesh is halved (third order), and the
#: fraction of the tolerance the coarsened residual may reach.
COARSENING_GAIN = 8.0
COARSENING_SAFETY = 0.5
#: Interior samples of sigma_min that bracket its minimum before Brent refines it.
MINIMUM_SAMPLES = 7


class ContinuationError(RuntimeError):
    """A continuation that could not start (the first point does not converge)."""


@dataclass
class ContinuationSettings:
    """Step control, stop conditions, detection switches (defaults suit unit-size rods)."""

    ds: float = 0.05
    ds_min: float = 1e-5
    ds_max: float = 0.5
    max_steps: int = 100
    bounds: tuple[float, float] = (-np.inf, np.inf)
    tol: float = 1e-8
    #: tolerance of the correctors that locate special points (None: tol); tighter than
    #: tol buys precision where it matters without paying for it at every step
    locate_tol: float | None = None
    max_nodes: int = DEFAULT_MAX_NODES
    grow: float = 1.5
    shrink: float = 0.5
    #: corrector iterations (solve_bvp's niter) at or below which ds grows
    easy_iterations: int = 2
    #: largest angle (rad) between consecutive tangents of an accepted step
    max_turn: float = 0.5
    detect_folds: bool = True
    detect_branch_points: bool = True
    detect_double_kernels: bool = True
    #: Runge-Kutta steps of the variational solution at every point (fewer than the
    #: linearised-problem default: the tests only need its sign and smoothness, and the
    #: located points keep ~1e-10 relative accuracy)
    variational_steps: int = CONTINUATION_VARIATIONAL_STEPS
    #: user events: name -> scalar measure of a solution; zeros are labelled UZ
    events: dict[str, Callable[[Solution], float]] = field(default_factory=dict)
    #: user stop predicates: a point for which one returns True ends the branch (EP)
    stop_when: Sequence[Callable[[Solution], bool]] = ()


@dataclass(eq=False)
class Point:
    """An accepted (or located) point of a branch."""

    solution: Solution
    tangent: np.ndarray
    bp_test: float
    sigma: float
    sigma_max: float
    ds: float = 0.0
    type: str = ""
    label: int | None = None
    kernel_dimension: int = 0
    events: dict[str, float] = field(default_factory=dict)
    linearization: object = None

    @property
    def u(self) -> np.ndarray:
        return point_vector(self.solution.y, self.solution.p)

    @property
    def parameter(self) -> float:
        return float(self.solution.p[-1])


@dataclass
class Branch:
    """The points of one branch; ``origin`` = (branch id, label) it was switched from."""

    id: int
    parameter: str
    points: list[Point] = field(default_factory=list)
    origin: tuple[int, int] | None = None
    stop_reason: str = ""
    #: index on disk of points[0] (non-zero for a resumed branch)
    offset: int = 0
    #: special points that were detected but could not be located, and why
    warnings: list[str] = field(default_factory=list)
    #: the table rows of ``points`` (as in points.csv, except that the last point of a
    #: branch ended by max_steps or ds_min carries its EP label here, as in special_points.csv)
    rows: list[dict] = field(default_factory=list)

    @property
    def frame(self) -> pd.DataFrame:
        """The branch as a table: one row per point, the columns of points.csv
        (:data:`~rodbvp.continuation.branch.BASE_COLUMNS`, then parameters, amplitude
        measures, test functions and events); the solutions are ``points[i].solution``."""
        table = pd.DataFrame(self.rows)
        if table.empty:
            return pd.DataFrame(columns=list(BASE_COLUMNS))
        return table[[c for c in BASE_COLUMNS if c in table] + [c for c in table if c not in BASE_COLUMNS]]

    @property
    def special_points(self) -> list[Point]:
        return [pt for pt in self.points if pt.type]

    def of_type(self, kind: str) -> list[Point]:
        return [pt for pt in self.points if pt.type == kind]


class Continuation:
    """Pseudo-arclength continuation of ``problem`` in its held parameter ``parameter``."""

    def __init__(self, problem: BoundaryValueProblem, parameter: str,
                 settings: ContinuationSettings | None = None, writer: BranchWriter | None = None,
                 progress: bool = False) -> None:
        self.problem = problem
        self.parameter = parameter
        self.settings = settings or ContinuationSettings()
        self.extended = continuation_problem(problem, parameter)
        self.writer = writer
        self.progress = progress
        self._branch_count = 0
        self._reference_core: np.ndarray | None = None
        self._base_nodes = 0
        self._weights = np.ones(0)

    # -- points ----------------------------------------------------------------
    def _solve(self, reference: np.ndarray, direction: np.ndarray, ds: float, guess,
               careful: bool = False) -> Solution:
        """Corrector: the arclength condition (W t).(W (u - u_ref)) = ds for the scaled
        unit direction t = ``direction``."""
        problem = ArclengthProblem(self.extended, reference, self._weights * direction, ds)
        # a corrector that needs many more nodes than its predictor has gone astray (the
        # predictor was too far): fail it, so that the step is retried shorter
        nodes = self.settings.max_nodes if careful else min(self.settings.max_nodes,
                                                             MESH_GROWTH_LIMIT * len(guess[0]))
        tol = self.settings.tol
        if careful and self.settings.locate_tol is not None:
            tol = self.settings.locate_tol
        solution = solve(problem, guess, tol=tol, max_nodes=nodes)
        return self._as_extended(solution)

    def _as_extended(self, solution: Solution) -> Solution:
        return replace(solution, problem=self.extended)

    def analyse(self, solution: Solution, previous_tangent: np.ndarray | None,
                orientation: float = 1.0) -> Point:
        """The point of a solution of the extended problem: its tangent (oriented along
        ``previous_tangent``, or by ``orientation`` without one), test functions, events
        and the recorded variational solution (also used to re-analyse stored points)."""
        lin = linearize(solution, steps=self.settings.variational_steps, record=True)
        scaled = lin.matrix / self._weights  # the shooting matrix in v = W u
        _, _, vt = np.linalg.svd(scaled)
        tangent = vt[-1]
        if previous_tangent is not None:
            tangent = tangent * np.sign(tangent @ previous_tangent or 1.0)
        else:
            tangent = tangent * orientation * np.sign(tangent[-1] or 1.0)
        bordered = np.vstack([scaled, tangent])
        sign, _ = np.linalg.slogdet(bordered)
        sigma = np.linalg.svd(bordered, compute_uv=False)
        events = {name: float(fn(solution)) for name, fn in self.settings.events.items()}
        return Point(solution, tangent, float(sign * sigma[-1]), float(sigma[-1]), float(sigma[0]),
                     events=events, linearization=lin)

    def _mesh(self, solution: Solution) -> np.ndarray:
        """The solution's mesh with nodes removed where the residual leaves room.

        solve_bvp only ever adds nodes; after a hard stretch of branch the mesh would stay
        dense for the rest of it.  Merging two neighbouring intervals doubles the local
        step, which multiplies their collocation residual by about 2^3; the node between
        two intervals is dropped when both their residuals stay below COARSENING_SAFETY
        x tol after that growth.  Every other node at most is dropped, so the mesh at most
        halves per step, and never below the problem's initial node count.
        """
        t = solution.t
        residuals = solution.interval_residuals
        if residuals is None or t.size <= self._base_nodes:
            return t
        room = residuals * COARSENING_GAIN < COARSENING_SAFETY * self.settings.tol
        keep = np.ones(t.size, dtype=bool)
        mergeable = np.flatnonzero(room[:-1] & room[1:]) + 1  # interior nodes between two roomy intervals
        # in each run of consecutive candidates drop every other node, from the run's first
        run_start = np.maximum.accumulate(np.where(np.diff(mergeable, prepend=-2) != 1, mergeable, 0))
        mergeable = mergeable[(mergeable - run_start) % 2 == 0]
        budget = t.size - self._base_nodes
        keep[mergeable[:budget]] = False
        return t[keep]

    def _predict(self, point: Point, direction: np.ndarray, ds: float, careful: bool = False):
        """u + ds W^-1 t, with the states predicted by the variational solution."""
        sol = point.solution
        t = sol.t if careful else self._mesh(sol)
        step = direction / self._weights
        y = sol(t) + ds * point.linearization.perturbation(step, t)
        p = sol.p + ds * step[sol.y.shape[0]:]
        return t, y, p

    def _scaled(self, u: np.ndarray) -> np.ndarray:
        """v = W u: the coordinates in which arclength and tangents are measured."""
        return self._weights * u

    def _corrected(self, origin: Point, direction: np.ndarray, ds: float, careful: bool = False) -> Solution:
        """The corrector from ``origin`` along ``direction``; ``careful`` (used when locating
        special points) keeps the full mesh and lets solve_bvp refine without limit."""
        return self._solve(origin.u, direction, ds, self._predict(origin, direction, ds, careful), careful)

    # -- rows ------------------------------------------------------------------
    def _amplitudes(self, solution: Solution) -> dict[str, float]:
        layout = self.problem.equations.layout
        t = np.linspace(T_START, T_END, AMPLITUDE_POINTS)
        # curvatures in the material frame, whatever the layout
        material, states = layout.material_states(solution(t))
        core = material.core(states)[:3]
        if self._reference_core is None:
            self._reference_core = core
        out = {"amplitude": float(np.abs(core - self._reference_core).max())}
        ends = solution(np.array([T_START, T_END]))
        if layout.frame:
            for name in ("X", "Y", "Z"):
                out[f"end_{name}"] = float(ends[layout.row(name), 1])
        if layout.planar:
            out["end_rotation"] = float(ends[layout.row("psi"), 0])
            out["end_x"] = float(ends[layout.row("x"), 1])
            out["end_z"] = float(ends[layout.row("z"), 1])
        if layout.cylindrical:
            rho = self.problem.equations.cylindrical_radius(solution(t), solution.nu)
            out["rho_range"] = float(rho.max() - rho.min())
        return out

    def _row(self, branch: Branch, point: Point, step: int, index: int) -> dict:
        sol = point.solution
        return {"branch": branch.id, "point": index, "label": point.label or "",
                "type": point.type, "step": step, "ds": point.ds, "parameter": self.parameter,
                "value": point.parameter, **sol.loads(), **sol.parameters,
                **self._amplitudes(sol), "bp_test": point.bp_test, "sigma_min": point.sigma,
                "lp_test": float(point.tangent[-1]), "kernel_dimension": point.kernel_dimension,
                **point.events}

    def _record(self, branch: Branch, point: Point, step: int) -> None:
        branch.points.append(point)
        row = self._row(branch, point, step, branch.offset + len(branch.points) - 1)
        branch.rows.append(row)
        if self.writer is not None:
            sol = point.solution
            self.writer.write(row, sol.t, sol.y, sol.p, self.extended.parameter_names, self.extended.unknowns,
                              self.extended.equations.layout.names)

    def _mark_endpoint(self, branch: Branch, step: int) -> None:
        """Label the last stored point EP (its row in points.csv stays as written; the
        labelled copy goes to special_points.csv and replaces the in-memory row)."""
        point = self._label(branch.points[-1], "EP")
        row = self._row(branch, point, step, branch.offset + len(branch.points) - 1)
        branch.rows[-1] = row
        if self.writer is not None:
            self.writer.mark(row)

    def _label(self, point: Point, kind: str) -> Point:
        point.type = kind
        point.label = self.writer.new_label() if self.writer else None
        return point

    # -- locating special points -------------------------------------------------
    def _segment_point(self, origin: Point, delta: float, cache: dict[float, Point]) -> Point:
        """The analysed point at arclength ``delta`` from ``origin`` along its tangent (a
        careful corrector), remembered in ``cache``; RuntimeError when it does not converge."""
        if delta not in cache:
            solution = self._corrected(origin, origin.tangent, delta, careful=True)
            if not solution.converged:
                raise RuntimeError(solution.failure)
            cache[delta] = self.analyse(solution, origin.tangent)
        return cache[delta]

    def _locate_root(self, origin: Point, ds: float, measure: Callable[[Point], float]) -> Point:
        cache: dict[float, Point] = {}
        delta = brentq(lambda d: measure(self._segment_point(origin, d, cache)), 0.0, ds,
                       xtol=LOCATE_XTOL * max(ds, 1.0), rtol=4 * np.finfo(float).eps)
        point = self._segment_point(origin, delta, cache)
        point.ds = delta
        return point

    def _locate_minimum(self, origin: Point, span: float) -> Point:
        cache: dict[float, Point] = {}

        def at(delta: float) -> float:
            try:
                return self._segment_point(origin, delta, cache).sigma
            except RuntimeError:
                return np.inf

        grid = np.linspace(0.0, span, MINIMUM_SAMPLES + 2)
        values = [origin.sigma] + [at(d) for d in grid[1:-1]] + [np.inf]
        best = int(np.clip(np.argmin(values), 1, MINIMUM_SAMPLES))
        result = minimize_scalar(at, bracket=(grid[best - 1], grid[best], grid[best + 1]),
                                 method="brent", tol=LOCATE_XTOL)
        delta = float(result.x)
        point = self._segment_point(origin, delta, cache)
        point.ds = delta
        return point

    def _special_points_between(self, branch: Branch, previous: Point, new: Point, ds: float) -> list[Point]:
        s = self.settings
        searches: list[tuple[str, Callable[[], Point]]] = []
        if s.detect_folds and previous.tangent[-1] * new.tangent[-1] < 0:
            searches.append(("LP", lambda: self._locate_root(previous, ds, lambda pt: pt.tangent[-1])))
        if s.detect_branch_points and previous.bp_test * new.bp_test < 0:
            searches.append(("BP", lambda: self._locate_root(previous, ds, lambda pt: pt.bp_test)))
        for name in s.events:
            if previous.events[name] * new.events[name] < 0:
                searches.append(("UZ", lambda n=name: self._locate_root(previous, ds, lambda pt: pt.events[n])))
        if s.detect_double_kernels and len(branch.points) >= 2:
            before = branch.points[-2]
            if (previous.sigma < before.sigma and previous.sigma < new.sigma
                    and previous.sigma < DIP_SCREEN * previous.sigma_max
                    and previous.bp_test * new.bp_test > 0 and before.bp_test * previous.bp_test > 0):
                span = float(before.tangent @ self._scaled(new.u - before.u))
                searches.append(("BP2", lambda: self._locate_minimum(before, span)))
        found: list[Point] = []
        for kind, search in searches:
            try:
                point = search()
            except (RuntimeError, ValueError) as error:
                branch.warnings.append(f"{kind} between {self.parameter} = {previous.parameter:.10g} and "
                                       f"{new.parameter:.10g} not located: {error}")
                continue
            if kind == "BP2":
                sigma = np.linalg.svd(np.vstack([point.linearization.matrix / self._weights, point.tangent]),
                                      compute_uv=False)
                if point.sigma >= DOUBLE_KERNEL_RATIO * point.sigma_max:
                    continue
                point.kernel_dimension = int(np.sum(sigma < DOUBLE_KERNEL_RATIO * sigma[0]))
                kind = "BP"
            elif kind == "BP":
                point.kernel_dimension = 1
            found.append(self._label(point, kind))
        return sorted(found, key=lambda pt: float(previous.tangent @ self._scaled(pt.u - previous.u)))

    # -- running a branch --------------------------------------------------------
    def start_point(self, guess) -> Solution:
        """Solve the held problem at the start and return it as an extended solution."""
        solution = solve(self.problem, guess, tol=self.settings.tol, max_nodes=self.settings.max_nodes)
        if not solution.converged:
            raise ContinuationError(f"the first point does not converge: {solution.failure}")
        value = self.problem.parameters[self.parameter]
        return Solution(self.extended, solution.t, solution.y, np.append(solution.p, value),
                        diagnostics=solution.diagnostics)

    def run(self, start: Solution, direction: float = 1.0, initial_tangent: np.ndarray | None = None,
            origin: tuple[int, int] | None = None, branch_id: int | None = None) -> Branch:
        """Continue from ``start`` (an extended solution) in the sense ``direction`` of the
        parameter, or along ``initial_tangent`` (branch switching)."""
        branch = Branch(self._next_branch_id() if branch_id is None else branch_id, self.parameter, origin=origin)
        self._set_scales(start, keep=initial_tangent is not None)
        first = self.analyse(start, initial_tangent, orientation=direction)
        if initial_tangent is not None:
            first.tangent = initial_tangent / np.linalg.norm(initial_tangent)
        self._record(branch, self._label(first, "EP"), 0)
        return self._continue(branch, first, step=0, switched=initial_tangent is not None)

    def resume(self, folder, branch_id: int | None = None) -> Branch:
        """Restart the last (or the given) branch stored in ``folder`` from its last point,
        in the direction it was going, appending to the same tables."""
        from rodbvp.continuation.branch import load_solution, read_points

        rows = read_points(folder)
        branch_id = int(rows["branch"].max()) if branch_id is None else branch_id
        rows = rows[rows["branch"] == branch_id].sort_values("point")
        if len(rows) < 2:
            raise ContinuationError(f"branch {branch_id} in {folder} has fewer than two points to resume from")
        stored = [load_solution(folder, branch_id, int(i)) for i in (rows["point"].iloc[0],
                                                                      rows["point"].iloc[-2], rows["point"].iloc[-1])]
        self.check_stored(stored[0], folder)
        first, before, last = (Solution(self.extended, d["t"], d["y"], d["p"]) for d in stored)
        self._set_scales(first, keep=False)
        hint = self._scaled(point_vector(last.y, last.p) - point_vector(before.y, before.p))
        branch = Branch(branch_id, self.parameter, offset=int(rows["point"].iloc[-1]) + 1)
        self._branch_count = max(self._branch_count, branch_id)
        current = self.analyse(last, hint)
        current.ds = float(rows["ds"].iloc[-1])
        return self._continue(branch, current, step=int(rows["step"].iloc[-1]), switched=False)

    def check_stored(self, data: dict, folder) -> None:
        """Refuse a stored solution whose states do not fit this problem's layout (a run
        folder written by another formulation), naming both."""
        names = self.extended.equations.layout.names
        stored = tuple(str(n) for n in data.get("state_names", ()))
        if data["y"].shape[0] != len(names) or (stored and stored != names):
            raise ContinuationError(
                f"the solutions stored in {folder} have the states {stored or data['y'].shape[0]}, "
                f"this problem has {names}: resume with the problem as it was built (e.g. "
                "twist_free = false for folders from before it became the default) or start a "
                "new output folder"
            )

    def _set_scales(self, start: Solution, keep: bool) -> None:
        self._reference_core = None
        self._base_nodes = start.t.size
        if not keep or self._weights.size == 0:
            # scale each coordinate of u by the size of its state along the first solution
            # (at least 1), so that no state dominates the arclength (switched branches
            # keep their parent's scales)
            size = np.concatenate([np.abs(start.y).max(axis=1), np.abs(start.p)])
            self._weights = 1.0 / np.maximum(size, 1.0)

    def _continue(self, branch: Branch, current: Point, step: int, switched: bool) -> Branch:
        s = self.settings
        ds = current.ds or s.ds
        last_step = step + s.max_steps
        bar = _progress(s.max_steps, f"branch {branch.id}") if self.progress else None
        try:
            while step < last_step:
                solution = self._corrected(current, current.tangent, ds)
                new = self.analyse(solution, current.tangent) if solution.converged else None
                turned = new is not None and float(new.tangent @ current.tangent) < np.cos(s.max_turn)
                if new is None or turned:
                    ds *= s.shrink
                    if ds < s.ds_min:
                        branch.stop_reason = (f"step size below ds_min = {s.ds_min:g} at "
                                              f"{self.parameter} = {current.parameter:.10g}: "
                                              + (solution.failure or "the tangent turns too fast"))
                        if branch.points:
                            self._mark_endpoint(branch, step)
                        break
                    continue
                step += 1
                new.ds = ds
                # the first segment of a switched branch starts at the singular BP itself:
                # its test functions are not defined there
                if not (switched and len(branch.points) == 1):
                    for special in self._special_points_between(branch, current, new, ds):
                        self._record(branch, special, step)
                lo, hi = s.bounds
                if not lo <= new.parameter <= hi:
                    bound = hi if new.parameter > hi else lo
                    end = self._locate_root(current, ds, lambda pt, bound=bound: pt.parameter - bound)
                    self._record(branch, self._label(end, "EP"), step)
                    branch.stop_reason = f"{self.parameter} reached the bound {bound:g}"
                    break
                if any(stop(new.solution) for stop in s.stop_when):
                    self._record(branch, self._label(new, "EP"), step)
                    branch.stop_reason = "a stop condition holds"
                    break
                self._record(branch, new, step)
                current = new
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix({self.parameter: f"{current.parameter:.6g}", "ds": f"{ds:.3g}"})
                if solution.niter <= s.easy_iterations:
                    ds = min(ds * s.grow, s.ds_max)
            else:
                branch.stop_reason = f"max_steps = {s.max_steps} reached"
                if branch.points:
                    self._mark_endpoint(branch, step)
        finally:
            if bar is not None:
                bar.close()
            if self.writer is not None:
                self.writer.close()
        return branch

    def _next_branch_id(self) -> int:
        self._branch_count += 1
        return self._branch_count

    # -- branch switching --------------------------------------------------------
    def switch(self, branch: Branch, point: Point, senses: Sequence[float] = (1.0, -1.0),
               problem: BoundaryValueProblem | None = None) -> list[Branch]:
        """Continue the bifurcated branch(es) at the branch point ``point`` of ``branch``.

        The kernel of the shooting matrix at a BP contains the branch tangent; its part
        transverse to the tangent is the direction of the new branch.  For a double kernel
        (rotational symmetry) the transverse part is two-dimensional and both directions
        are copies of each other under the symmetry: we switch along the first.  Each
        sense in ``senses`` starts one new branch.

        ``problem`` continues the new branch in another formulation of the same states and
        parameters -- one whose phase condition fixes the symmetry that makes every point of
        a bifurcated branch singular (e.g. :func:`~rodbvp.problems.straight_rod.greenhill`
        with ``fix_rotation``); the direction is then taken from its kernel at the BP.
        """
        if problem is not None:
            other = Continuation(problem, self.parameter, self.settings, self.writer, self.progress)
            other._branch_count, other._weights = self._branch_count, self._weights
            other._base_nodes = self._base_nodes
            start = Solution(other.extended, point.solution.t, point.solution.y, point.solution.p,
                             diagnostics=point.solution.diagnostics)
            bp = other.analyse(start, point.tangent)
            bp.type, bp.label = point.type, point.label
            branches = other._switch_at(branch, point, bp, senses)
            self._branch_count = other._branch_count
            return branches
        return self._switch_at(branch, point, point, senses)

    def _switch_at(self, branch: Branch, point: Point, bp: Point, senses: Sequence[float]) -> list[Branch]:
        """Switch at ``point`` of ``branch``, with ``bp`` its analysis in this formulation."""
        index = next(i for i, pt in enumerate(branch.points) if pt is point)
        neighbours = [pt for pt in branch.points[max(index - 1, 0):index + 2] if pt is not point]
        tangent = self._scaled(neighbours[-1].u - neighbours[0].u)
        tangent /= np.linalg.norm(tangent)
        _, sigma, vt = np.linalg.svd(bp.linearization.matrix / self._weights)
        singular = int(np.sum(sigma < DOUBLE_KERNEL_RATIO * sigma[0]))
        kernel = vt[-(1 + max(singular, 1)):].T
        transverse = kernel - np.outer(tangent, tangent @ kernel)
        u, _, _ = np.linalg.svd(transverse, full_matrices=False)
        normal = u[:, 0]
        branches = []
        for sense in senses:
            direction = sense * normal
            ds = self.settings.ds
            solution = self._corrected(bp, direction, ds)
            while not solution.converged and ds >= self.settings.ds_min:
                ds *= self.settings.shrink
                solution = self._corrected(bp, direction, ds)
            if not solution.converged:
                continue
            start = Solution(self.extended, bp.solution.t, bp.solution.y, bp.solution.p,
                             diagnostics=bp.solution.diagnostics)
            new_branch = self.run(start, initial_tangent=direction, origin=(branch.id, point.label))
            branches.append(new_branch)
        return branches


def _progress(total: int, description: str):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=description, leave=False)
