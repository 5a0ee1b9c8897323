"""The pseudo-arclength corrector problem.

A branch is a curve u(sigma) in the space of u = (y(-1/2), p), the initial state and the
unknown parameters with the continuation parameter lambda as the last one.  The
solution of the BVP is a smooth function of u (it is the solution of an initial-value
problem), so u is a complete coordinate on the branch, as in shooting codes.  The
arclength condition is therefore imposed on the end values (Keller's endpoint form):

    w . (u - u_ref) - ds = 0,

with w the unit direction (secant, tangent or null vector) at u_ref.  It is one more
boundary condition for solve_bvp, linear, with an exact Jacobian; unlike the integral
form it needs no extra quadrature state and keeps the system's size.  Its weakness --
a branch along which y(-1/2) and p barely change -- does not occur for the rods here,
whose initial curvatures and loads move with every deformation mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rodbvp.bvp.problem import BoundaryValueProblem


def continuation_problem(problem: BoundaryValueProblem, parameter: str) -> BoundaryValueProblem:
    """``problem`` with the held ``parameter`` made the last unknown, one condition short."""
    if parameter not in problem.parameter_names:
        raise ValueError(f"{problem.name}: no parameter {parameter!r} to continue in; "
                         f"parameters are {problem.parameter_names}")
    if parameter in problem.unknowns:
        raise ValueError(f"{problem.name}: {parameter!r} is already an unknown; continue in a held parameter")
    return problem.with_unknowns(problem.unknowns + (parameter,), free_dimension=1)


def point_vector(y: np.ndarray, p: np.ndarray) -> np.ndarray:
    """u = (y(-1/2), p) of a solution."""
    return np.concatenate([y[:, 0], p])


@dataclass(frozen=True)
class ArclengthProblem:
    """An extended problem plus the arclength condition w . (u - u_ref) = ds."""

    extended: BoundaryValueProblem
    reference: np.ndarray
    direction: np.ndarray
    ds: float

    def __getattr__(self, name):
        """The extended problem's attribute; a field or method (of a frozen problem: it never
        changes) is kept on this wrapper, so that the next lookup finds it directly (the
        collocation reads ``equations``, ``collocation_order``, ``rhs_arguments`` ... about 15
        times per corrector, at 1-2 us each through this fallback); a property is read anew."""
        value = getattr(self.extended, name)
        if not isinstance(getattr(type(self.extended), name, None), property):
            object.__setattr__(self, name, value)
        return value

    def fun(self, t, y, p):
        return self.extended.fun(t, y, p)

    def fun_jac(self, t, y, p):
        return self.extended.fun_jac(t, y, p)

    def condition(self, u: np.ndarray) -> float:
        """The arclength condition's residual w . (u - u_ref) - ds at u = (y(-1/2), p)."""
        return float(self.direction @ (u - self.reference) - self.ds)

    def bc(self, ya, yb, p):
        return _with_last(self.extended.bc(ya, yb, p), self.condition(np.concatenate([ya, p])))

    def bc_jac(self, ya, yb, p):
        ja, jb, jp = self.extended.bc_jac(ya, yb, p)
        n = ya.size
        return _with_last(ja, self.direction[:n]), _with_last(jb, 0.0), _with_last(jp, self.direction[n:])


def _with_last(rows: np.ndarray, last) -> np.ndarray:
    """``rows`` (a vector or a matrix) with ``last`` appended as its last entry or row: one
    allocation, where np.append and np.vstack cost 4-5 us each (the conditions are evaluated at
    every Newton iteration)."""
    out = np.empty((rows.shape[0] + 1, *rows.shape[1:]))
    out[:-1] = rows
    out[-1] = last
    return out
