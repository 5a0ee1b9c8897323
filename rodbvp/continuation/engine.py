"""Keller pseudo-arclength continuation of rod equilibria: the step loop.

A branch is a curve of solutions of the extended problem (the continuation parameter an
unknown, the arclength condition closing the count).  The loop reads like the method:

1. **predict and correct** (:mod:`rodbvp.continuation.step`): the tangent predictor, solve_bvp
   with the arclength condition (on a branch held to the problem's trivial branch,
   ``stay_on_trivial``, the closed-form trivial solution on the arclength hyperplane);
2. **reject and halve**: a corrector that fails, whose tangent turns by more than
   ``max_turn``, that lands off the tangent line by more than ds tan(max_turn) (a jump to
   another branch), or that leaves the known trivial branch (``stay_on_trivial``) is
   retried at half the step; below ``ds_min`` the branch ends, saying why;
3. **analyse** (:mod:`rodbvp.continuation.analysis`): tangent and test functions;
4. **detect and locate** (:mod:`rodbvp.continuation.events`): every detector whose test
   crossed on the segment is located on it with correctors on a frozen mesh
   (:mod:`rodbvp.continuation.segment`) and confirmed; what cannot be located is kept with
   its bracket;
5. **stop** at a bound or the edge of the problem's domain (located), or a stop condition;
6. **record** the point (:mod:`rodbvp.continuation.branch` writes it to disk at once) and
   grow ds after an easy step.

Branch switching is :mod:`rodbvp.continuation.switching`.

References
----------
H. B. Keller, "Numerical solution of bifurcation and nonlinear eigenvalue problems", in
Applications of Bifurcation Theory (1977) -- pseudo-arclength continuation.
E. J. Doedel et al., AUTO-07p manual -- the point types EP, LP, BP, UZ and labelled restarts.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import replace

import numpy as np

from rodbvp.bvp.problem import BoundaryValueProblem
from rodbvp.bvp.solve import Solution, solve
from rodbvp.continuation.accuracy import meet_accuracy, next_tolerance
from rodbvp.continuation.analysis import analyse, kernel_dimension, null_space
from rodbvp.continuation.arclength import ArclengthProblem, continuation_problem, point_vector
from rodbvp.continuation.branch import BranchWriter, load_branch, load_solution, read_points
from rodbvp.continuation.events import Bound, BranchPoint, DoubleKernel, Finding, Fold, user_events
from rodbvp.continuation.measures import amplitude_reference, displacement, table_row
from rodbvp.continuation.observers import Observer, ProgressBar
from rodbvp.continuation.points import (
    LOCATED,
    Branch,
    BranchScales,
    Point,
    SpecialPoint,
    Stop,
)
from rodbvp.continuation.segment import Segment
from rodbvp.continuation.settings import ContinuationSettings
from rodbvp.continuation.step import correct, step_offset, trivial_offset, trivial_tangent

#: Points at the end of a branch that keep their variational solutions (a few MB each for a
#: frame layout): the step loop predicts from the last and the one before, locates on segments
#: from the last two or (double kernels) three.  Special points keep theirs, for switching.
KEPT_HISTORIES = 3
#: A corrector is off the trivial branch when its distance from it (scaled states and
#: unknowns) exceeds this multiple of the error allowed to a point: ``accuracy`` under the
#: accuracy policy, else ``tol`` (the solution checks allow the same factor).  Not of ``tol``
#: under the policy: there ``tol`` is the loosest corrector tolerance, 1e-6 by default, and a
#: distance of 1e-3 let the helix of problem (b) at alpha = pi/64 step onto the bifurcated
#: helix next to family II's n = 3 BP (amplitude 4e-4) and follow it, which lost five of
#: the family's seven BPs there (the helix sweep of ``rodbvp plots``).
TRIVIAL_FACTOR = 1e3


class ContinuationError(RuntimeError):
    """A continuation that cannot start: a parameter that is not held, a first point that
    does not converge, a stored branch that does not fit."""


class Continuation:
    """Pseudo-arclength continuation of ``problem`` in its held parameter ``parameter``.

    Parameters
    ----------
    problem : BoundaryValueProblem
    parameter : str
        A held parameter of ``problem`` (``problem.held_parameters``).
    settings : ContinuationSettings, optional
    writer : BranchWriter, optional
        Writes every point to disk as it is accepted (and numbers branches and labels).
    progress : bool
        Show a progress bar per branch (:class:`~rodbvp.continuation.observers.ProgressBar`).
    ids : iterator of int, optional
        Where branch numbers come from (shared with the engines of switched formulations);
        by default the writer's, else 1, 2, ...
    observers : sequence of Observer, optional
        Told of every point, special point, warning and branch end
        (:mod:`rodbvp.continuation.observers`).
    """

    def __init__(self, problem: BoundaryValueProblem, parameter: str,
                 settings: ContinuationSettings | None = None, writer: BranchWriter | None = None,
                 progress: bool = False, ids: Iterator[int] | None = None,
                 observers: Sequence[Observer] = ()) -> None:
        if parameter not in problem.held_parameters:
            held = ", ".join(repr(p) for p in problem.held_parameters)
            why = " (it is solved for)" if parameter in problem.unknowns else ""
            raise ContinuationError(f"{problem.name}: {parameter!r} cannot be continued in{why}; its held "
                                    f"parameters are {held}")
        self.problem = problem
        self.parameter = parameter
        self.settings = settings or ContinuationSettings()
        self.extended = continuation_problem(problem, parameter)
        self.writer = writer
        if ids is None:
            ids = writer.branch_ids() if writer is not None else itertools.count(1)
        self.ids = ids
        self.observers = list(observers)
        if progress and not any(isinstance(o, ProgressBar) for o in self.observers):
            self.observers.append(ProgressBar(self.settings.max_steps))

    @property
    def _watchers(self) -> list[Observer]:
        return ([self.writer] if self.writer is not None else []) + self.observers

    # -- points ----------------------------------------------------------------
    def analyse(self, solution: Solution, previous_tangent: np.ndarray | None, scales: BranchScales,
                orientation: float = 1.0, steps: int | None = None) -> Point:
        """The point of a solution of the extended problem (its tangent oriented along
        ``previous_tangent``, or by ``orientation`` without one), test functions and events,
        with ``steps`` Runge-Kutta steps of the variational solution (default:
        variational_steps)."""
        steps = self.settings.variational_steps if steps is None else steps
        return analyse(solution, scales, steps, previous_tangent, orientation, self.settings.event_measures)

    def start_point(self, guess) -> Solution:
        """Solve the held problem at the start and return it as an extended solution."""
        solution = solve(self.problem, guess, tol=self.settings.tol, max_nodes=self.settings.max_nodes)
        if not solution.converged:
            raise ContinuationError(f"the first point does not converge: {solution.failure}")
        value = self.problem.parameters[self.parameter]
        domain = self.problem.domain.get(self.parameter)
        if domain is not None and value not in domain:
            raise ContinuationError(f"{self.problem.name}: the start {self.parameter} = {value:g} lies outside "
                                    f"the problem's domain ({domain.lower:g}, {domain.upper:g}): {domain.reason}")
        return Solution(self.extended, solution.t, solution.y, np.append(solution.p, value),
                        diagnostics=solution.diagnostics)

    def _limits(self) -> tuple[Bound, dict[float, tuple[Stop, str]]]:
        """Where the branch ends: the bounds intersected with the problem's domain, and for
        each edge the stop it means and why."""
        lower, upper = self.settings.bounds
        why = {lower: (Stop.BOUND, f"{self.parameter} reached the bound {lower:g}"),
               upper: (Stop.BOUND, f"{self.parameter} reached the bound {upper:g}")}
        domain = self.problem.domain.get(self.parameter)
        if domain is not None:
            if domain.lower > lower:
                lower = domain.lower
                why[lower] = (Stop.DOMAIN, f"{self.parameter} = {lower:.6g}: {domain.reason}")
            if domain.upper < upper:
                upper = domain.upper
                why[upper] = (Stop.DOMAIN, f"{self.parameter} = {upper:.6g}: {domain.reason}")
        return Bound(lower, upper), why

    # -- running a branch --------------------------------------------------------
    def run(self, start: Solution, direction: float = 1.0, initial_tangent: np.ndarray | None = None,
            origin: tuple[int, int] | None = None, branch_id: int | None = None,
            parent: Branch | None = None) -> Branch:
        """Continue from ``start`` (an extended solution, :meth:`start_point`).

        Parameters
        ----------
        start : Solution
        direction : float
            The sense of the parameter at the start (+1 or -1).
        initial_tangent : ndarray, optional
            Start along this scaled direction instead (branch switching).
        origin : (branch id, label), optional
            The BP a switched branch comes from.
        branch_id : int, optional
        parent : Branch, optional
            The branch a switched branch comes from: the new one keeps its coordinate scales
            and amplitude reference (default: those of ``start``).

        Returns
        -------
        Branch
        """
        if parent is None:
            scales, reference = BranchScales.of(start), None
        else:
            # a BP of a symmetric state lies on its few nodes (step_mesh): the switched branch
            # keeps at least the parent's base mesh
            base = max(start.t.size, parent.scales.base_nodes)
            scales, reference = replace(parent.scales, base_nodes=base), parent.reference
        branch = Branch(next(self.ids) if branch_id is None else branch_id, self.parameter, scales, origin=origin,
                        reference=reference)
        first = self.analyse(start, initial_tangent if initial_tangent is not None else
                             self._trivial_reference(start, scales, direction), scales, orientation=direction)
        first.tol = self.settings.tol
        kernel = kernel_dimension(first.linearization, scales) if initial_tangent is None else 0
        if initial_tangent is not None:
            # a switched branch starts at its BP, where no corrector is regular (its error is not
            # estimated: the branch's first step is)
            first.tangent = initial_tangent / np.linalg.norm(initial_tangent)
        else:
            first = self._accurate(first, first, 0.0, scales, self.settings.variational_steps)
        if branch.reference is None:
            # before the branch's data are written (started): a switched branch started from them
            # (a run's next task) keeps it, and a resumed branch reads it
            branch.reference = amplitude_reference(first.solution, self.problem)
        for watcher in self._watchers:
            watcher.started(branch)
        if kernel:
            self.warn(branch, f"the start {self.parameter} = {first.parameter:.10g} is a branch point (the linearised "
                              f"problem has a kernel of dimension {kernel + 1} there): the branch leaves along the "
                              "direction of the kernel nearest the trivial branch (without one: the direction in "
                              "which the parameter moves fastest); start a little away from it to locate it and "
                              "switch there")
        self._record(branch, self._labelled(first, "EP"), 0)
        return self._continue(branch, first, step=0, switched=initial_tangent is not None)

    def _trivial_reference(self, start: Solution, scales: BranchScales, direction: float) -> np.ndarray | None:
        """The trivial branch's tangent at a start that lies on it (within TRIVIAL_FACTOR x tol),
        its parameter moving in ``direction``: the start's tangent is the null vector nearest it,
        and on a kernel (a start on one of the branch's bifurcations) the trivial branch's own
        direction, not the kernel's direction of fastest parameter change (0.22 rad from the helix
        at problem (c)'s double root s3 = 2 tau0 at alpha = pi/4); None otherwise."""
        if self.problem.trivial is None:
            return None
        try:
            if trivial_offset(start, scales) > TRIVIAL_FACTOR * self.settings.tol:
                return None
        except (KeyError, ValueError, ArithmeticError):
            return None
        tangent = trivial_tangent(start, scales)
        return None if tangent is None else tangent * direction * np.sign(tangent[-1] or 1.0)

    def resume(self, folder, branch_id: int | None = None) -> Branch:
        """Continue the last (or the given) branch stored in ``folder`` as if it had not stopped.

        The branch restarts from its last regular point: what was written after it (special
        points located on the next segment) is dropped and written again, so no row is
        duplicated; the two last points are re-analysed from their stored solutions, the step
        size is the one the engine would have taken next, and the scales and amplitude reference
        are the stored ones -- so the continued tables equal an uninterrupted run's.

        Raises
        ------
        ContinuationError
            When the branch has fewer than two points to continue from (restart it instead),
            or its solutions do not fit this problem.
        """
        writer = self.writer if self.writer is not None else BranchWriter(folder)
        rows = read_points(folder)
        branch_id = int(rows["branch"].max()) if branch_id is None else branch_id
        rows = rows[rows["branch"] == branch_id].sort_values("point").reset_index(drop=True)
        regular = rows.index[(rows["type"] == "") | (rows["point"] == 0)]
        if len(regular) == 0 or regular[-1] < 1:
            raise ContinuationError(f"branch {branch_id} in {folder} has fewer than two points to continue "
                                    "from; start it again")
        last_index = int(regular[-1])
        last_row, before_row = rows.iloc[last_index], rows.iloc[last_index - 1]
        writer.truncate(branch_id, int(last_row["point"]), int(last_row["step"]))
        stored = {int(r["point"]): load_solution(folder, branch_id, int(r["point"])) for r in (before_row, last_row)}
        self.check_stored(next(iter(stored.values())), folder)
        before, last = (Solution(self.extended, d["t"], d["y"], d["p"], interval_residuals=d.get("residuals"))
                        for d in stored.values())
        meta = load_branch(folder, branch_id)

        def first_point() -> Solution:
            data = load_solution(folder, branch_id, int(rows["point"].iloc[0]))
            return Solution(self.extended, data["t"], data["y"], data["p"])

        if meta is not None:
            scales = BranchScales(meta["weights"], int(meta["base_nodes"]))
            reference = meta["reference"] if meta["reference"].size else None
            origin = tuple(int(v) for v in meta["origin"]) or None
        else:
            scales, reference, origin = BranchScales.of(first_point()), None, None
        if reference is None and self.problem.trivial is None:
            # folders written before the reference was stored with the branch: measured from the
            # branch's first point, as its rows were, not from the point the branch resumes at
            reference = amplitude_reference(first_point(), self.problem)
        secant = scales.scaled(point_vector(last.y, last.p) - point_vector(before.y, before.p))
        # as they were analysed: the last point is an accepted one; the point before it may be
        # the first point or a located special point (variational_steps)
        accepted = before_row["type"] == "" and int(before_row["point"]) != 0
        steps = self.settings.detection_steps if accepted else self.settings.variational_steps
        before_point = self.analyse(before, secant, scales, steps=steps)
        current = self.analyse(last, secant, scales, steps=self.settings.detection_steps)
        before_point.ds, current.ds = float(before_row["ds"] or 0.0), float(last_row["ds"])
        for point, row in ((before_point, before_row), (current, last_row)):
            point.solution.niter = int(row.get("niter", 0) or 0)  # as the corrector reported it
            point.type = row["type"]
            point.label = int(row["label"]) if row["type"] else None
            point.kernel_dimension = int(row.get("kernel_dimension", 0) or 0)
            point.tol = _stored_float(row.get("tol"), self.settings.tol)
            point.error = _stored_float(row.get("error"), np.nan)
        branch = Branch(branch_id, self.parameter, scales, [before_point, current], origin=origin,
                        offset=int(before_row["point"]), reference=reference,
                        rows=[before_row.to_dict(), last_row.to_dict()])
        ds = current.ds
        if int(last_row.get("niter", self.settings.easy_iterations + 1)) <= self.settings.easy_iterations:
            ds = min(ds * self.settings.grow, self.settings.ds_max)  # as the step loop would have
        for watcher in self._watchers:
            watcher.started(branch)
        # a switched branch (one with an origin) stays exempt from stay_on_trivial
        return self._continue(branch, current, step=int(last_row["step"]), switched=origin is not None, ds=ds)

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

    def switch(self, branch: Branch, point: Point, senses: Sequence[float] = (1.0, -1.0),
               problem: BoundaryValueProblem | None = None,
               settings: ContinuationSettings | None = None) -> list[Branch]:
        """Continue the bifurcated branch(es) at the branch point ``point`` of ``branch``
        (:func:`rodbvp.continuation.switching.switch`)."""
        from rodbvp.continuation.switching import switch

        return switch(self, branch, point, senses, problem, settings)

    # -- the step loop -------------------------------------------------------------
    def _continue(self, branch: Branch, current: Point, step: int, switched: bool,
                  ds: float | None = None) -> Branch:
        """The step loop from ``current`` (the branch's step ``step``; ``max_steps`` counts from
        the branch's start, so a resumed branch takes the steps it had left) with step size
        ``ds`` (default: the current point's, or the settings')."""
        s = self.settings
        scales = branch.scales
        ds = ds or current.ds or s.ds
        tol = self._next_tol(current)
        last_step = s.max_steps
        bound, stops = self._limits()
        try:
            while step < last_step:
                # 1-3: predict, correct, reject and halve, analyse
                previous = branch.points[-2] if len(branch.points) >= 2 and branch.points[-1] is current else None
                new, rejection = self._step(current, ds, scales, previous, switched, tol)
                if new is None:
                    ds *= s.shrink
                    if ds < s.ds_min:
                        self._end(branch, Stop.DS_MIN, f"ds < ds_min = {s.ds_min:g} at {self.parameter} = "
                                                       f"{current.parameter:.10g}: {rejection}", step)
                        break
                    continue
                step += 1
                new.ds = ds
                # 4: a bound or the domain's edge crossed: the segment ends there, at the
                # located end point (the special points beyond it belong to a wider run)
                edge = bound.edge(current, new)
                length = ds
                if edge is not None:
                    segment = Segment(self.extended, scales, s, current, new, ds, self._held_to_trivial(switched))
                    end = bound.locate(segment, None, current, new)[0]
                    if end.point is not None:
                        new, length = end.point, end.point.ds
                # 5: special points on the segment (a switched branch's first segment starts at
                # the singular BP itself, where the test functions are not defined)
                before = branch.points[-2] if len(branch.points) >= 2 else None
                terminal = None
                if not (switched and len(branch.points) == 1):
                    for finding in self._special_points(branch, before, current, new, length):
                        self._record_finding(branch, finding, step)
                        if finding.point is not None and (finding.special.event in s.terminal_event_names
                                                          or finding.special.kind in s.stop_at):
                            terminal = finding
                            break
                if terminal is not None:
                    branch.stop = Stop.EVENT if terminal.special.event else Stop.SPECIAL
                    branch.stop_detail = (f"{terminal.special.event or terminal.special.kind} at {self.parameter} = "
                                          f"{terminal.special.value:.10g}")
                    break
                # 6: stops
                if edge is not None:
                    self._stop_at(branch, new if end.point is not None else None, stops[edge], step, edge, end)
                    break
                far = s.max_displacement is not None and displacement(new.solution, self.extended) > s.max_displacement
                if far or any(stop(new.solution) for stop in s.stop_when):
                    self._record(branch, self._labelled(new, "EP"), step)
                    branch.stop = Stop.CONDITION
                    where = f"{self.parameter} = {new.parameter:.10g}"
                    branch.stop_detail = (f"the displacement from the trivial solution exceeds max_displacement = "
                                          f"{s.max_displacement:g} at {where}" if far
                                          else f"a stop_when condition at {where}")
                    break
                # 7: record, grow (the step and, with accuracy, the tolerance)
                if s.adapt_tol and not new.error <= s.accuracy:
                    self.warn(branch, f"the point at {self.parameter} = {new.parameter:.10g} has an estimated error "
                                      f"{new.error:.2g} > accuracy = {s.accuracy:g} at tol = {new.tol:.2g}: raise "
                                      "max_nodes, or ask for less")
                self._record(branch, new, step)
                current = new
                tol = self._next_tol(new)
                if new.solution.niter <= s.easy_iterations:
                    ds = min(ds * s.grow, s.ds_max)
            else:
                self._end(branch, Stop.MAX_STEPS, f"max_steps = {s.max_steps} at {self.parameter} = "
                                                  f"{current.parameter:.10g}", step)
        finally:
            for watcher in self._watchers:
                watcher.finished(branch)
        return branch

    def _next_tol(self, point: Point) -> float:
        """The corrector tolerance of the step after ``point``: with adapt_tol the one its
        estimated error asks for, else tol (:func:`~rodbvp.continuation.accuracy.next_tolerance`)."""
        s = self.settings
        if not s.adapt_tol:
            return s.tol
        tol = point.tol if np.isfinite(point.tol) else s.tol
        if not np.isfinite(point.error):
            return tol
        return next_tolerance(tol, point.error, s.accuracy, s.tol, self.extended.collocation_order)

    def _accurate(self, new: Point, origin: Point, ds: float, scales: BranchScales, steps: int) -> Point:
        """``new`` (the corrector at ``ds`` along ``origin``'s tangent) with adapt_tol: with its
        estimated error, corrected again at a tighter tolerance where that exceeds the accuracy
        (and re-analysed with ``steps`` Runge-Kutta steps, as ``new`` was).  A trivial solution
        (:func:`~rodbvp.continuation.step.trivial_corrector`) and a state with constant
        Jacobians and an affine interpolant (the straight rod and the helix in their frames:
        :attr:`~rodbvp.bvp.linearized.Linearization.constant_coefficients`, which its analysis
        found) are exact on every mesh, which the coarse-mesh estimate would only confirm: their
        error is 0."""
        s = self.settings
        if not s.adapt_tol:
            return new
        if new.solution.closed_form or new.symmetric:
            new.error = 0.0
            return new
        problem = ArclengthProblem(self.extended, origin.u, scales.weights * origin.tangent, ds)
        solution, tol, error = meet_accuracy(problem, new.solution, new.tol, scales, s.accuracy, s.max_nodes)
        if solution is not new.solution:
            solution.problem = self.extended
            refined = self.analyse(solution, new.tangent, scales, steps=steps)
            refined.ds, refined.type, refined.label = new.ds, new.type, new.label
            new = refined
        new.tol, new.error = tol, error
        return new

    def _step(self, current: Point, ds: float, scales: BranchScales, previous: Point | None,
              switched: bool = False, tol: float | None = None) -> tuple[Point | None, str]:
        """One predictor-corrector step at the corrector tolerance ``tol`` (default: tol):
        (the analysed new point, "") or (None, why not).  A switched branch has left the trivial
        branch by construction: ``stay_on_trivial`` is not applied to it."""
        s = self.settings
        tol = s.tol if tol is None else tol
        # the first step of a switched branch starts at its BP, on a mesh the parent branch
        # refined for its own states (at least its base mesh, step_mesh), which may not resolve
        # the bifurcation mode at all: its corrector refines as far as max_nodes
        first_switched = switched and current.type == "EP" and current.ds == 0.0
        solution = correct(self.extended, current, current.tangent, ds, scales, tol, s.max_nodes,
                           previous=previous, trivial=self._held_to_trivial(switched),
                           bounded_growth=not first_switched)
        if not solution.converged:
            return None, solution.failure
        new = self.analyse(solution, current.tangent, scales, steps=s.detection_steps)
        new.tol = tol
        if first_switched:
            # the first step of a switched branch starts along the kernel direction transverse to
            # the parent branch, which is the new branch's tangent only at a pitchfork (at a
            # transcritical point the new tangent leans along the parent's, by an angle set by
            # second derivatives): the corrector on the hyperplane across that direction lands
            # on the new branch, and the turn check starts from its own tangent.  It lands within
            # O(ds) of the plane the BP's kernel spans (the parent's tangent and the bifurcation
            # direction), a corrector that jumped to another branch far off it (a higher buckling
            # mode of the pinned elastica, at ds = 20 from the first BP)
            kernel = null_space(current, scales)
            offset = step_offset(current, new, kernel, ds, scales)
            if offset > np.tan(s.max_turn):
                return None, (f"the first step landed {offset:.3g} ds off the plane of the BP's kernel (> "
                              f"tan(max_turn) = {np.tan(s.max_turn):.3g}): a jump to another branch")
            return self._accurate(new, current, ds, scales, s.detection_steps), ""
        turn = np.arccos(np.clip(new.tangent @ current.tangent, -1.0, 1.0))
        if turn > s.max_turn:
            return None, f"the tangent turns by {turn:.3g} rad > max_turn = {s.max_turn:g} in one step"
        offset = step_offset(current, new, current.tangent, ds, scales)
        if offset > np.tan(s.max_turn):
            return None, (f"the corrector landed {offset:.3g} ds off the tangent line (> tan(max_turn) = "
                          f"{np.tan(s.max_turn):.3g}): a jump to another branch")
        if self._held_to_trivial(switched) and not solution.closed_form:  # a closed form is at distance 0
            distance = trivial_offset(solution, scales)
            limit = TRIVIAL_FACTOR * (s.accuracy if s.adapt_tol else s.tol)
            if distance > limit:
                return None, f"the corrector left the trivial branch (distance {distance:.3g} > {limit:.3g})"
        return self._accurate(new, current, ds, scales, s.detection_steps), ""

    def _held_to_trivial(self, switched: bool) -> bool:
        """Whether a branch's correctors are held to the problem's trivial branch: with
        ``stay_on_trivial``, where the problem knows it, on a branch that is not switched (they are
        then the trivial solutions themselves, :func:`~rodbvp.continuation.step.trivial_corrector`)."""
        return self.settings.stay_on_trivial and self.problem.trivial is not None and not switched

    def _detectors(self) -> list:
        s = self.settings
        detectors = []
        if s.detect_folds:
            detectors.append(Fold())
        if s.detect_branch_points:
            detectors.append(BranchPoint())
        if s.detect_double_kernels:
            detectors.append(DoubleKernel())
        return detectors + user_events(s.event_measures)

    def _special_points(self, branch: Branch, before: Point | None, previous: Point, new: Point,
                        ds: float) -> list[Finding]:
        """Locate every detector that crossed between ``previous`` and ``new``, in arclength order."""
        segments: dict[bool, Segment] = {}
        findings = []
        for detector in self._detectors():
            if not detector.crossed(before, previous, new):
                continue
            from_before = detector.starts_before
            if from_before not in segments:
                origin = before if from_before else previous
                length = ds if not from_before else float(
                    before.tangent @ branch.scales.scaled(new.u - before.u))
                segments[from_before] = Segment(self.extended, branch.scales, self.settings, origin, new, length,
                                                self._held_to_trivial(branch.origin is not None))
            findings += detector.locate(segments[from_before], before, previous, new)
        if branch.origin is not None:
            # a switched branch starts at its BP, where the bifurcated branch is tangent to the
            # parameter level (a pitchfork) or nearly so, and its fold test vanishes: a special
            # point within the requested first step of the BP is the BP's own, not a new one
            start = branch.points[0].u
            findings = [f for f in findings if f.point is None or np.linalg.norm(
                branch.scales.scaled(f.point.u - start)) > self.settings.ds]
        reference = previous.tangent
        return sorted(findings, key=lambda f: float(reference @ branch.scales.scaled(
            (f.point.u if f.point is not None else new.u) - previous.u)))

    def _stop_at(self, branch: Branch, end: Point | None, stop: tuple[Stop, str], step: int, edge: float,
                 finding: Finding) -> None:
        """End the branch at a bound or the domain's edge: at the located end point (or, when it
        could not be located, at the last point, with a warning: the run goes on)."""
        if end is not None:
            self._record(branch, self._labelled(end, "EP"), step)
        else:
            self.warn(branch, f"the end at {self.parameter} = {edge:g} was not located "
                               f"({finding.special.message}); the branch ends at its last point")
            self._mark_endpoint(branch, step)
        branch.stop, branch.stop_detail = stop

    def _end(self, branch: Branch, stop: Stop, detail: str, step: int) -> None:
        branch.stop, branch.stop_detail = stop, detail
        if branch.points:
            self._mark_endpoint(branch, step)

    # -- recording ---------------------------------------------------------------
    def _labelled(self, point: Point, kind: str) -> Point:
        point.type = kind
        point.label = self.writer.new_label() if self.writer else None
        return point

    def _record_finding(self, branch: Branch, finding: Finding, step: int) -> None:
        special = finding.special
        if finding.point is not None and special.status == LOCATED:
            point = self._labelled(finding.point, special.kind)
            branch.special.append(replace(special, index=branch.offset + len(branch.points), label=point.label))
            self._record(branch, point, step)
            return
        branch.special.append(special)
        self.warn(branch, f"{special.kind} between {self.parameter} = {special.bracket[0]:.10g} and "
                           f"{special.bracket[1]:.10g} {special.message}")
        row = self._special_row(branch, special, step)
        for watcher in self._watchers:
            watcher.special(branch, special, row)

    def warn(self, branch: Branch, message: str) -> None:
        """Record a warning on ``branch`` and tell the observers as it happens."""
        branch.warnings.append(message)
        for watcher in self._watchers:
            watcher.warning(branch, message)

    def _record(self, branch: Branch, point: Point, step: int) -> None:
        branch.points.append(point)
        if len(branch.points) > KEPT_HISTORIES:
            old = branch.points[-KEPT_HISTORIES - 1]
            if not old.type and old.linearization is not None and old.linearization.history is not None:
                old.linearization = replace(old.linearization, history=None, t=None)
        row = table_row(branch, point, step, branch.offset + len(branch.points) - 1, self.problem)
        branch.rows.append(row)
        for watcher in self._watchers:
            watcher.point(branch, point, row)

    def _special_row(self, branch: Branch, special: SpecialPoint, step: int) -> dict:
        """A special_points.csv row for a special point that has no solution (not located or
        not confirmed)."""
        return {"branch": branch.id, "point": "", "label": "", "type": special.kind, "status": special.status,
                "step": step, "ds": "", "parameter": self.parameter, "value": special.value,
                "bracket_low": special.bracket[0], "bracket_high": special.bracket[1], "test": special.test}

    def _mark_endpoint(self, branch: Branch, step: int) -> None:
        """Label the last stored point EP (its row in points.csv stays as written; the
        labelled copy goes to special_points.csv and replaces the in-memory row)."""
        point = self._labelled(branch.points[-1], "EP")
        row = table_row(branch, point, step, branch.offset + len(branch.points) - 1, self.problem)
        branch.rows[-1] = row
        for watcher in self._watchers:
            watcher.marked(branch, point, row)


def _stored_float(value, default: float) -> float:
    """A number read back from a points.csv row ("" or missing: ``default``)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return default
    return number if np.isfinite(number) else default
