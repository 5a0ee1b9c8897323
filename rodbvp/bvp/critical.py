"""Critical parameter values where the linearised BVP becomes singular.

For a family of solutions u(lambda) (e.g. the helix branch in the twist), the smallest
singular value of the shooting matrix vanishes at branch points and folds.  A simple zero
changes the sign of sign(det M) sigma_min and is found as a root; a double root -- a
symmetry-induced kernel of dimension two (the isotropic straight rod, the ring), or a
determinant that touches zero (the double roots of docs/ERRATA.md E13) -- leaves the sign
unchanged, and det M ~ (lambda - lambda*)^2 there: it is found as the root of the derivative
of det M's Chebyshev interpolant, else as the minimum of sigma_min (which is V-shaped at a
double kernel but quadratic at a touching determinant, where a minimum is only located to the
square root of the measure's precision: 8.1e-8 at the II n = 1 double root of problem (c) at
alpha = pi/4, against 2.1e-13 from the interpolant).  Both go through the one locator of
:mod:`rodbvp.bvp.locate`, and a located point is confirmed, and its kernel dimension counted,
by the singular values that vanish against their values at the bracket's ends
(:func:`~rodbvp.bvp.locate.vanishing`) -- a scale of the problem itself, not sigma_max.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rodbvp.bvp.linearized import DEFAULT_STEPS, Linearization, check_steps, linearize
from rodbvp.bvp.locate import (
    CONFIRM_RATIO,
    DIP_DEPTH,
    Located,
    LocationError,
    double_root,
    minimum_on,
    root_on,
    vanishing,
)
from rodbvp.bvp.problem import T_END, T_START, TRIVIAL_MESSAGE, BoundaryValueProblem
from rodbvp.bvp.solve import Solution, solution_from_states

#: Relative tolerance in the parameter of the critical-point location.
LOCATION_RTOL = 1e-12
#: Samples of sigma_min that bracket a minimum before Brent's minimiser refines it.
BRACKET_SAMPLES = 9
#: Degree of the Chebyshev interpolant of det M whose derivative's root is a double root (the
#: linearised determinant is analytic in the parameter; two degrees above the continuation's
#: BP_DEGREE, since a derivative's root is less well determined than a simple one's).
DOUBLE_ROOT_DEGREE = 10
#: Mesh of the trivial solutions linearised by :func:`critical_points_along` (they are exact on
#: any mesh in the layouts that fit their symmetry; the linearisation has its own fine grid).
DEFAULT_MESH = 41
#: Runge-Kutta steps of the scan in :func:`critical_points_along` where the trivial state's
#: Jacobians vary along the rod: it needs the sign of the determinant and the dips of sigma_min
#: only; 400 steps (extrapolated) leave e^(QL t) over the rod 1.8e-7 off for |QL| = 25 (3.2e-6
#: plain; modes up to QL/2 = 10.9 of the helix tables).  The helices and straight rods in their
#: frames have constant Jacobians, and their shooting matrices are exact exponentials
#: (:mod:`rodbvp.bvp.linearized`); rings and twisted rods in the material frame do not.
SCAN_STEPS = 400


class CriticalLocationError(ValueError):
    """No critical point could be located in a bracket; the message says why and what to change."""


@dataclass(frozen=True)
class CriticalPoint:
    """A located singular point of the linearised problem."""

    value: float
    smallest: float
    kernel_dimension: int
    kind: str  # "simple" (sign change), "double" (a double root, no sign change) or "unconfirmed"


def locate_critical(linearization_at: Callable[[float], Linearization], lower: float, upper: float,
                    kernel_dimension: int | None = None) -> CriticalPoint:
    """Locate the singular point of ``linearization_at`` inside [lower, upper].

    Parameters
    ----------
    linearization_at : callable
        parameter -> :class:`~rodbvp.bvp.linearized.Linearization` of the family at it.
    lower, upper : float
        The bracket.
    kernel_dimension : int, optional
        1: a simple zero is expected (a sign change of sign(det M) sigma_min is required);
        2 or more: a double root (no sign change); None: whichever the bracket shows.

    Returns
    -------
    CriticalPoint

    Raises
    ------
    CriticalLocationError
        When the bracket holds no singular point (a simple zero requested on a bracket without
        a sign change; a minimum of sigma_min that is not a zero), or when the linearisation
        fails at a trial (e.g. a force-axis problem at s3 = tau0, where the force vanishes).
    """

    def at(x: float) -> Linearization:
        try:
            lin = linearization_at(x)
            sigma = lin.singular_values  # its SVD, which may fail too
        except (np.linalg.LinAlgError, ValueError, FloatingPointError) as error:
            raise CriticalLocationError(
                f"the linearised problem cannot be evaluated at {x:.12g} ({error}): the family is "
                "singular or undefined there (e.g. the force vanishes, so the force axis is undefined); "
                f"move the bracket [{lower:.12g}, {upper:.12g}] away from it") from None
        if not np.isfinite(sigma).all():
            raise CriticalLocationError(f"the linearised problem at {x:.12g} is not finite; move the bracket "
                                        f"[{lower:.12g}, {upper:.12g}] away from it")
        return lin

    lo, hi = at(lower), at(upper)
    xtol = LOCATION_RTOL * max(abs(lower), abs(upper), 1.0)
    sign_change = lo.signed_smallest * hi.signed_smallest < 0
    if kernel_dimension == 1 and not sign_change:
        raise CriticalLocationError(
            f"no sign change of sign(det M) sigma_min on [{lower:.12g}, {upper:.12g}] "
            f"({lo.signed_smallest:.3g} and {hi.signed_smallest:.3g}): a simple critical point is not "
            "bracketed; move or widen the bracket, or ask for kernel_dimension=None to search a minimum")
    try:
        if sign_change and kernel_dimension in (None, 1):
            found = root_on(lambda x: at(x).signed_smallest, lower, upper, xtol,
                            fa=lo.signed_smallest, fb=hi.signed_smallest)
            kind = "simple"
        else:
            found = _double_root(at, lower, upper, lo)
            if found is None:
                found = minimum_on(lambda x: at(x).smallest, lower, upper, BRACKET_SAMPLES, xtol)
            kind = "double"
    except LocationError as error:
        raise CriticalLocationError(f"{error}; move or widen the bracket") from None
    lin = at(found.x)
    references = [lo.singular_values, hi.singular_values]
    dimension = vanishing(lin.singular_values, references)
    if dimension == 0:
        ratio = lin.smallest / max(lo.smallest, hi.smallest)
        raise CriticalLocationError(
            f"no singular point in [{lower:.12g}, {upper:.12g}]: the smallest singular value "
            f"{lin.smallest:.3e} at {found.x:.12g} is {ratio:.2e} of its values at the ends "
            f"(a zero is below {CONFIRM_RATIO:g}); widen or move the bracket")
    return CriticalPoint(found.x, lin.smallest, dimension, kind)


def _determinant(lin: Linearization, log_scale: float) -> float:
    """det M / exp(log_scale) of a square shooting matrix."""
    sign, log_det = np.linalg.slogdet(lin.matrix)
    return float(sign * np.exp(log_det - log_scale))


def _double_root(at: Callable[[float], Linearization], lower: float, upper: float,
                 reference: Linearization) -> Located | None:
    """The double root of det M on [lower, upper] (module docstring,
    :func:`~rodbvp.bvp.locate.double_root`), or None (none found there, or a matrix that is not
    square)."""
    if reference.matrix.shape[0] != reference.matrix.shape[1]:
        return None
    sign, scale = np.linalg.slogdet(reference.matrix)
    try:
        found = double_root(lambda x: _determinant(at(x), scale), lower, upper, DOUBLE_ROOT_DEGREE, sign)
    except LocationError:
        return None
    if found is None or found[0].size != 1:  # none, or two simple roots: the minimum is searched
        return None
    x = float(found[0][0])
    return Located(x, at(x).smallest, (lower, upper))


def trivial_linearization(problem: BoundaryValueProblem, parameter: str, mesh: np.ndarray,
                          steps: int = DEFAULT_STEPS, record: bool = False) -> Callable[[float], Linearization]:
    """parameter value -> the linearised problem about ``problem``'s trivial solution there
    (``problem.trivial``: the helix, straight rod or ring of that twist), on ``mesh``, with the
    variational solution recorded where ``record`` asks for it.

    The trivial solution is a closed form: it is checked until it passes once
    (:func:`~rodbvp.bvp.solve.solution_from_states`; CriticalLocationError, a ValueError, at a
    value where it does not solve the problem: a wrong closed form, or a problem singular
    there) and taken as it is at the other values, where a check cost more than the
    linearisation itself (a scan linearises at every grid point, a location at every trial).
    The check's verdict used to be computed at every value and never read."""
    if problem.trivial is None:
        raise CriticalLocationError(f"{problem.name} knows no trivial branch to linearise about")
    check_steps(steps)  # here, not at every trial (whose ValueErrors mean "undefined there")
    checked = False

    def at(value: float) -> Linearization:
        nonlocal checked
        held = problem.with_parameters(**{parameter: value})
        trivial = problem.trivial(held.parameters)
        unknowns = np.array([trivial.unknowns[name] for name in problem.unknowns])
        states = trivial.states(mesh)
        if checked:
            solution = Solution(held, mesh, states, unknowns, message=TRIVIAL_MESSAGE)
        else:
            solution = solution_from_states(held, mesh, states, unknowns)
            if not solution.converged:
                raise CriticalLocationError(f"{problem.name}: its trivial solution at {parameter} = {value:.12g} "
                                            f"does not solve it ({solution.failure}): a wrong closed form, or "
                                            "a problem singular there")
            checked = True
        return linearize(solution, steps=steps, record=record)

    return at


def critical_points_along(problem: BoundaryValueProblem, parameter: str, values: np.ndarray,
                          mesh: np.ndarray | None = None, steps: int = DEFAULT_STEPS,
                          scan_steps: int = SCAN_STEPS) -> list[CriticalPoint]:
    """Every critical point of the linearised problem about the trivial branch over the grid
    ``values`` of ``parameter``: the simple ones where sign(det M) sigma_min changes sign
    between neighbours, the double ones at V-shaped dips of sigma_min without a sign change
    (a minimum below DIP_DEPTH of its larger neighbour, the screen of
    :class:`rodbvp.continuation.events.DoubleKernel`), each located and confirmed by
    :func:`locate_critical`.  Dips that are not zeros are dropped; a sign change that is no
    zero is kept with kernel_dimension 0 and kind "unconfirmed"; grid points where the
    problem is undefined are skipped.  Two critical points closer than the grid spacing can
    hide each other: choose the grid finer than their distance.  The grid is scanned with
    ``scan_steps`` Runge-Kutta steps (a sign and a dip need no more), the points located with
    ``steps``."""
    mesh = np.linspace(T_START, T_END, DEFAULT_MESH) if mesh is None else mesh
    at = trivial_linearization(problem, parameter, mesh, steps)
    scan = trivial_linearization(problem, parameter, mesh, min(scan_steps, steps))
    values = np.asarray(values, dtype=float)
    lins: list[Linearization | None] = []
    for value in values:
        try:
            lin = scan(value)
            lin.singular_values  # its SVD, which may fail too
            lins.append(lin)
        except (ValueError, np.linalg.LinAlgError):
            lins.append(None)
    found: list[CriticalPoint] = []
    for i in range(len(values) - 1):
        a, b = lins[i], lins[i + 1]
        if a is None or b is None:
            continue
        if a.signed_smallest * b.signed_smallest < 0:
            try:
                found.append(locate_critical(at, values[i], values[i + 1], kernel_dimension=1))
            except CriticalLocationError:
                # a sign change without a zero (e.g. where the determinant's sign is ill-defined
                # because the problem is singular all along): no critical point, but not dropped
                found.append(CriticalPoint(0.5 * (values[i] + values[i + 1]), min(a.smallest, b.smallest), 0,
                                           "unconfirmed"))
        elif 0 < i and lins[i - 1] is not None and _dip(lins[i - 1], a, b):
            try:
                found.append(locate_critical(at, values[i - 1], values[i + 1], kernel_dimension=2))
            except CriticalLocationError:
                continue
    return found


def _dip(before: Linearization, middle: Linearization, after: Linearization) -> bool:
    """A V-shaped dip of sigma_min at ``middle`` without a sign change on either side."""
    no_sign_change = (before.signed_smallest * middle.signed_smallest > 0
                      and middle.signed_smallest * after.signed_smallest > 0)
    return (no_sign_change and middle.smallest < min(before.smallest, after.smallest)
            and middle.smallest <= DIP_DEPTH * max(before.smallest, after.smallest))
