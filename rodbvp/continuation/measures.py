"""The columns of a branch table: one row per point.

A row holds the point's place (branch, point, label, type, status, step, ds), the
continuation parameter, the loads of the solution (s3, f, j, nu, energy, L), every parameter,
the amplitude, the layout's own measures (:func:`layout_measures`), the test functions and the
user events.

The **displacement** is the largest distance of the centreline from the trivial solution's at
the same parameters (a length).  The **amplitude** is the largest change of the material
curvatures (kappa_1, kappa_2, kappa_3) along the rod: from the problem's trivial solution at
the same parameters where the problem knows one (helix, straight rod, ring: 0 on the trivial
branch, growing on a bifurcated one, continuous at the branch point), otherwise from the first
point of the root branch (a switched branch keeps its parent's reference, so its amplitude
starts at the BP's).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem
from rodbvp.bvp.solve import Solution
from rodbvp.equations.layout import StateLayout

#: Points of the grid on which amplitude measures compare shapes.
AMPLITUDE_POINTS = 201
_AMPLITUDE_GRID = np.linspace(T_START, T_END, AMPLITUDE_POINTS)


@dataclass
class ShapeSamples:
    """What the shape measures of a point read (:func:`amplitude`, :func:`displacement`), each
    computed once: the solution's states on the grid of AMPLITUDE_POINTS and the same in space
    (:meth:`~rodbvp.equations.layout.StateLayout.material_states`), and where the problem knows
    its trivial solution, that solution's states there, in space, and its tension and length
    (``held``).  Each measure had turned the states into space itself: five turns of the same
    two arrays in a row of a frame layout, 60 % of its time (a row of the pinned helix took
    805 us)."""

    states: np.ndarray
    in_space: tuple[StateLayout, np.ndarray]
    trivial_states: np.ndarray | None = None
    trivial_in_space: tuple[StateLayout, np.ndarray] | None = None
    held: dict[str, float] | None = None


def shape_samples(solution: Solution, problem: BoundaryValueProblem) -> ShapeSamples:
    """The :class:`ShapeSamples` of ``solution``, a solution of the extended problem of the
    branch's ``problem`` (which gives the trivial solution)."""
    t = _AMPLITUDE_GRID
    layout = solution.problem.equations.layout
    states = solution(t)
    samples = ShapeSamples(states, layout.material_states(states, solution.length * t))
    if problem.trivial is not None:
        trivial = problem.trivial(solution.parameters)
        extended = solution.problem
        unknowns = np.array([trivial.unknowns.get(n, p) for n, p in zip(extended.unknowns, solution.p)])
        samples.held = dict(zip(extended.parameter_names, extended.full_parameters(unknowns)))
        samples.trivial_states = trivial.states(t)
        samples.trivial_in_space = layout.material_states(samples.trivial_states, samples.held["L"] * t)
    return samples


def _curvatures(in_space: tuple[StateLayout, np.ndarray]) -> np.ndarray:
    """(kappa_1, kappa_2, kappa_3) of states in space (3, m): the material frame's, whatever the
    layout (the turn into space moves no curvature, at any arclength)."""
    material, states = in_space
    return material.core(states)[:3]


def material_curvatures(solution: Solution, t: np.ndarray) -> np.ndarray:
    """(kappa_1, kappa_2, kappa_3) in the material frame at t, whatever the layout (3, m)."""
    return _curvatures(solution.problem.equations.layout.material_states(solution(t), solution.length * t))


def amplitude_reference(solution: Solution, problem: BoundaryValueProblem) -> np.ndarray | None:
    """The curvatures a root branch's amplitude is measured from when ``problem`` knows no
    trivial solution: those of its first point, ``solution`` (None where it knows one)."""
    if problem.trivial is not None:
        return None
    return material_curvatures(solution, _AMPLITUDE_GRID)


def amplitude(solution: Solution, problem: BoundaryValueProblem, reference: np.ndarray | None,
              samples: ShapeSamples | None = None) -> float:
    """The amplitude of :mod:`this module's <rodbvp.continuation.measures>` docstring
    (``samples``: the :func:`shape_samples`, where the caller has them)."""
    samples = shape_samples(solution, problem) if samples is None else samples
    core = _curvatures(samples.in_space)
    if problem.trivial is not None:
        reference = _curvatures(samples.trivial_in_space)
    if reference is None:
        return 0.0
    return float(np.abs(core - reference).max())


def displacement(solution: Solution, problem: BoundaryValueProblem, samples: ShapeSamples | None = None) -> float:
    """The largest distance of the centreline from the trivial solution's at the same
    parameters (in length units; NaN where the problem knows no trivial branch or the layout
    reconstructs no centreline): the geometric amplitude of a deformed helix, ring or rod
    (``samples``: as in :func:`amplitude`)."""
    from rodbvp.bvp.shape import positions

    if problem.trivial is None:
        return float("nan")
    samples = shape_samples(solution, problem) if samples is None else samples
    t, held, extended = _AMPLITUDE_GRID, samples.held, solution.problem
    try:
        reference = positions(extended, samples.trivial_states, held["L"] * t, held["nu"], samples.trivial_in_space)
        offset = positions(extended, samples.states, solution.length * t, solution.nu, samples.in_space) - reference
        return float(np.sqrt(np.add.reduce(offset * offset, axis=0)).max())  # np.linalg.norm's sum, undispatched
    except ValueError:
        return float("nan")


def _end_measures(layout: StateLayout) -> dict[str, tuple[str, float]]:
    """The layout's end columns: name -> (the state, in space, and the end t it is read at)."""
    measures: dict[str, tuple[str, float]] = {}
    if layout.frame:
        measures.update({f"end_{name}": (name, T_END) for name in ("X", "Y", "Z")})
    if layout.planar:
        measures.update({"end_rotation": ("psi", T_START), "end_x": ("x", T_END), "end_z": ("z", T_END)})
    return measures


def layout_measures(layout: StateLayout) -> list[str]:
    """The names of the layout's own columns: the second end's position (frame), the end
    rotation and end position (planar), the range of the cylindrical radius (cylindrical)."""
    return list(_end_measures(layout)) + (["rho_range"] if layout.cylindrical else [])


def layout_values(solution: Solution, samples: ShapeSamples | None = None) -> dict[str, float]:
    """The layout's own columns (:func:`layout_measures`) at ``solution``, from its two ends in
    space (a helical layout's rows turned forward), the first and last of the samples' grid
    (``samples``: as in :func:`amplitude`; else the two ends alone are evaluated)."""
    layout = solution.problem.equations.layout
    if samples is None:
        ends = np.array([T_START, T_END])
        in_space = layout.material_states(solution(ends), solution.length * ends)[1]
    else:
        in_space = samples.in_space[1]
    values = {name: float(in_space[layout.material.row(state), 0 if t == T_START else -1])
              for name, (state, t) in _end_measures(layout).items()}
    if layout.cylindrical:
        states = solution(_AMPLITUDE_GRID) if samples is None else samples.states
        rho = solution.problem.equations.cylindrical_radius(states, solution.nu)
        values["rho_range"] = float(rho.max() - rho.min())
    return values


def table_row(branch, point, step: int, index: int, problem: BoundaryValueProblem) -> dict:
    """The row of ``point``, the ``index``-th of ``branch`` (module docstring)."""
    sol = point.solution
    if branch.reference is None:
        branch.reference = amplitude_reference(sol, problem)
    bracket = next(((sp.bracket[0], sp.bracket[1]) for sp in branch.special
                    if sp.index == index), ("", ""))
    samples = shape_samples(sol, problem)
    return {"branch": branch.id, "point": index, "label": point.label or "", "type": point.type,
            "status": "located" if point.type else "", "step": step, "ds": point.ds,
            "parameter": branch.parameter, "value": point.parameter, **sol.loads(), **sol.parameters,
            "amplitude": amplitude(sol, problem, branch.reference, samples),
            "displacement": displacement(sol, problem, samples),
            **layout_values(sol, samples),
            "bp_test": point.bp_test, "sigma_min": point.sigma_min, "lp_test": point.lp_test,
            "kernel_dimension": point.kernel_dimension, "niter": sol.niter, "tol": point.tol,
            "error": point.error if np.isfinite(point.error) else "", **point.events,
            "bracket_low": bracket[0], "bracket_high": bracket[1]}
