"""The columns of a branch table: one row per point.

A row holds the point's place (branch, point, label, type, status, step, ds), the
continuation parameter, the loads of the solution (s3, f, j, nu, energy, L), every parameter,
the amplitude, the layout's own measures (:func:`layout_measures`), the test functions and the
user events.

The **displacement** is the largest distance of the centreline from the trivial solution's at
the same parameters (a length).  The **amplitude** is the largest change of the material curvatures (kappa_1, kappa_2, kappa_3)
along the rod: from the problem's trivial solution at the same parameters where the problem
knows one (helix, straight rod, ring: 0 on the trivial branch, growing on a bifurcated one,
continuous at the branch point), otherwise from the first point of the root branch (a
switched branch keeps its parent's reference, so its amplitude starts at the BP's).
"""

from __future__ import annotations

import numpy as np

from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem, TrivialState
from rodbvp.bvp.solve import Solution
from rodbvp.equations.layout import StateLayout

#: Points of the grid on which amplitude measures compare shapes.
AMPLITUDE_POINTS = 201
_AMPLITUDE_GRID = np.linspace(T_START, T_END, AMPLITUDE_POINTS)


def material_curvatures(solution: Solution, t: np.ndarray, states: np.ndarray | None = None) -> np.ndarray:
    """(kappa_1, kappa_2, kappa_3) in the material frame at t, whatever the layout (3, m);
    ``states``: the solution's at t, where the caller has them."""
    states = solution(t) if states is None else states
    material, states = solution.problem.equations.layout.material_states(states, solution.length * t)
    return material.core(states)[:3]


def amplitude_reference(solution: Solution, problem: BoundaryValueProblem) -> np.ndarray | None:
    """The curvatures a root branch's amplitude is measured from when ``problem`` knows no
    trivial solution: those of its first point, ``solution`` (None where it knows one)."""
    if problem.trivial is not None:
        return None
    return material_curvatures(solution, _AMPLITUDE_GRID)


def trivial_on_grid(solution: Solution, problem: BoundaryValueProblem) -> tuple[TrivialState, np.ndarray] | None:
    """The problem's trivial solution at the parameters of ``solution`` and its states on the
    grid of AMPLITUDE_POINTS (what :func:`amplitude` and :func:`displacement` compare with);
    None where the problem knows none."""
    if problem.trivial is None:
        return None
    trivial = problem.trivial(solution.parameters)
    return trivial, trivial.states(_AMPLITUDE_GRID)


def amplitude(solution: Solution, problem: BoundaryValueProblem, reference: np.ndarray | None,
              states: np.ndarray | None = None, trivial: tuple[TrivialState, np.ndarray] | None = None) -> float:
    """The amplitude of :mod:`this module's <rodbvp.continuation.measures>` docstring
    (``states``: the solution's on the grid of AMPLITUDE_POINTS, ``trivial``: the
    :func:`trivial_on_grid`, where the caller has them)."""
    t = _AMPLITUDE_GRID
    core = material_curvatures(solution, t, states)
    if problem.trivial is not None:
        _, trivial_states = trivial_on_grid(solution, problem) if trivial is None else trivial
        layout = problem.equations.layout
        material, states = layout.material_states(trivial_states, solution.length * t)
        reference = material.core(states)[:3]
    if reference is None:
        return 0.0
    return float(np.abs(core - reference).max())


def displacement(solution: Solution, problem: BoundaryValueProblem, states: np.ndarray | None = None,
                 trivial: tuple[TrivialState, np.ndarray] | None = None) -> float:
    """The largest distance of the centreline from the trivial solution's at the same
    parameters (in length units; NaN where the problem knows no trivial branch or the layout
    reconstructs no centreline): the geometric amplitude of a deformed helix, ring or rod
    (``states``, ``trivial``: as in :func:`amplitude`)."""
    from rodbvp.bvp.shape import centreline, positions

    if problem.trivial is None:
        return float("nan")
    t = _AMPLITUDE_GRID
    trivial, trivial_states = trivial_on_grid(solution, problem) if trivial is None else trivial
    extended = solution.problem
    unknowns = np.array([trivial.unknowns.get(n, p) for n, p in zip(extended.unknowns, solution.p)])
    held = dict(zip(extended.parameter_names, extended.full_parameters(unknowns)))  # the trivial state's
    try:
        reference = positions(extended, trivial_states, held["L"] * t, held["nu"])
        offset = centreline(solution, t, states) - reference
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


def layout_values(solution: Solution, states: np.ndarray | None = None) -> dict[str, float]:
    """The layout's own columns (:func:`layout_measures`) at ``solution``, from one evaluation of
    its two ends in space (a helical layout's rows turned forward); ``states``: as in
    :func:`amplitude`."""
    layout = solution.problem.equations.layout
    ends = np.array([T_START, T_END])
    in_space = layout.material_states(solution(ends), solution.length * ends)[1]
    values = {name: float(in_space[layout.material.row(state), 0 if t == T_START else 1])
              for name, (state, t) in _end_measures(layout).items()}
    if layout.cylindrical:
        states = solution(_AMPLITUDE_GRID) if states is None else states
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
    states, trivial = sol(_AMPLITUDE_GRID), trivial_on_grid(sol, problem)  # the shape measures' samples
    return {"branch": branch.id, "point": index, "label": point.label or "", "type": point.type,
            "status": "located" if point.type else "", "step": step, "ds": point.ds,
            "parameter": branch.parameter, "value": point.parameter, **sol.loads(), **sol.parameters,
            "amplitude": amplitude(sol, problem, branch.reference, states, trivial),
            "displacement": displacement(sol, problem, states, trivial),
            **layout_values(sol, states),
            "bp_test": point.bp_test, "sigma_min": point.sigma_min, "lp_test": point.lp_test,
            "kernel_dimension": point.kernel_dimension, "niter": sol.niter, "tol": point.tol,
            "error": point.error if np.isfinite(point.error) else "", **point.events,
            "bracket_low": bracket[0], "bracket_high": bracket[1]}
