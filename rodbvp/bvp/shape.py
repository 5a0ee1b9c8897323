"""The centreline of a solution in space, whatever the layout that carries it.

Frame layouts carry the position (helical layouts turned back into space by the arclength),
planar ones (x, z) in the plane y = 0, cylindrical ones (phi, z) about the force axis with the
radius from the first integrals (``eq:rhocyl``).  One function serves self-contact, the
displacement measure and the figures.
"""

from __future__ import annotations

import numpy as np

from rodbvp.bvp.problem import BoundaryValueProblem
from rodbvp.bvp.solve import Solution
from rodbvp.equations.layout import StateLayout


def has_centreline(problem: BoundaryValueProblem) -> bool:
    """Whether solutions of ``problem`` carry a centreline (frame, planar or cylindrical states)."""
    layout = problem.equations.layout
    return bool(layout.frame or layout.planar or layout.cylindrical)


def positions(problem: BoundaryValueProblem, y: np.ndarray, s: np.ndarray, nu: float,
              in_space: tuple[StateLayout, np.ndarray] | None = None) -> np.ndarray:
    """The centreline (3, m) of states ``y`` (n, m) of ``problem`` at arclengths ``s``;
    ``in_space``: their :meth:`~rodbvp.equations.layout.StateLayout.material_states` at ``s``,
    where the caller has them."""
    layout, equations = problem.equations.layout, problem.equations
    s = np.asarray(s, dtype=float)
    material, states = layout.material_states(y, s) if in_space is None else in_space
    if layout.frame:
        return states[material.rows("X", "Y", "Z")]
    # filled in place: np.vstack of the three rows cost more than the rest of the function
    centre = np.zeros((3, s.size))
    if layout.planar:
        centre[0], centre[2] = states[material.row("x")], states[material.row("z")]
        return centre
    if layout.cylindrical:
        rho = equations.cylindrical_radius(y, nu)
        phi = states[material.row("phi")]
        centre[0], centre[1], centre[2] = rho * np.cos(phi), rho * np.sin(phi), states[material.row("z")]
        return centre
    raise ValueError(f"{problem.name}: the layout {layout.names} does not reconstruct the centreline; "
                     "add frame, planar or cylindrical states")


def centreline(solution: Solution, t: np.ndarray, states: np.ndarray | None = None) -> np.ndarray:
    """Positions (3, m) of the solution's centreline at t in [-1/2, 1/2] (``states``: the
    solution's at t, where the caller has them)."""
    t = np.asarray(t, dtype=float)
    return positions(solution.problem, solution(t) if states is None else states, solution.length * t, solution.nu)
