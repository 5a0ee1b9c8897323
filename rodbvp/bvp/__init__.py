"""Boundary-value problems: the problem, the checked solve, the linearised problem and critical
points.

``solve`` itself is ``rodbvp.solve`` (here the name is its module, :mod:`rodbvp.bvp.solve`)."""

from rodbvp import _lazy

__getattr__, __dir__, __all__ = _lazy(__name__, {
    "BoundaryValueProblem": "rodbvp.bvp.problem",
    "ParameterDomain": "rodbvp.bvp.problem",
    "ProblemDefinitionError": "rodbvp.bvp.problem",
    "TrivialState": "rodbvp.bvp.problem",
    "T_START": "rodbvp.bvp.problem",
    "T_END": "rodbvp.bvp.problem",
    "Solution": "rodbvp.bvp.solve",
    "check": "rodbvp.bvp.solve",
    "ConvergenceError": "rodbvp.bvp.solve",
    "solution_from_states": "rodbvp.bvp.solve",
    "DEFAULT_TOL": "rodbvp.bvp.solve",
    "DEFAULT_MAX_NODES": "rodbvp.bvp.solve",
    "Linearization": "rodbvp.bvp.linearized",
    "linearize": "rodbvp.bvp.linearized",
    "CriticalLocationError": "rodbvp.bvp.critical",
    "CriticalPoint": "rodbvp.bvp.critical",
    "locate_critical": "rodbvp.bvp.critical",
    "trivial_linearization": "rodbvp.bvp.critical",
    "critical_points_along": "rodbvp.bvp.critical",
    "LocationError": "rodbvp.bvp.locate",
    "root_on": "rodbvp.bvp.locate",
    "minimum_on": "rodbvp.bvp.locate",
})
