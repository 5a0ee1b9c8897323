"""The force-axis helix problems (a), (b), (c) for an anisotropic rod, chi2 = k2/k1 = 1 + eps
(``Sec:Anisorods``, ``eq:ABendEnDens`` with c_i = 0), continuable in chi2 and in the twist.

Formulation.  The energy is :func:`~rodbvp.energy.models.anisotropic_kirchhoff`; its chi2 is a
problem parameter (a continuable energy parameter with an exact Jacobian column).  The states
are those of the material-frame layout with the cylindrical reconstruction about the force axis
(``eq:rhocyl``, ``eq:phipzp``): kappa_1, kappa_2, kappa_3, S_1', S_2', phi, z; the unknown is nu.
The twist-free and Frenet layouts of :mod:`rodbvp.problems.helix_problems` need a rotationally
symmetric energy and are not available: for chi2 != 1 the equations are not equivariant under
rotations of the cross section.

What changes with chi2 != 1, and how the count closes (7 states + 1 unknown = 8 conditions):

* ``eq:k3paniso``: s3' = (1 - chi2) kappa_1 kappa_2, so s3 is **not** constant along the rod; the
  twist control is the axial intrinsic torque at the first end, s3(-L/2) = ``s3`` (as in the
  isotropic problems, where it is the same everywhere).  The paper's kappa3_(0) is the mean of
  kappa_3 (its s3_(1) ~ cos 2q(s - s0) has no constant part); the two differ by O(eps).
* The rotation of the cross section about the tangent is no longer a symmetry, so the isotropic
  gauge kappa_1(-L/2) = 0 is now a **physical** end condition: it says how the first end's cross
  section is turned relative to its curvature vector (the stiffer principal axis e2 along the
  principal normal there).  It is kept (``phase="start"``) or replaced (``phase="symmetric"``)
  by Delta kappa_2 = kappa_2(L/2) - kappa_2(-L/2) = 0.  In the isotropic limit either is the
  phase gauge: ``"start"`` picks the helix with theta(-L/2) = 0 (s0 = -L/2), ``"symmetric"`` the
  helix with theta(0) = 0 (s0 = 0), whose kappa_1 is odd and kappa_2 even about the middle.  The
  paper fixes this phase by choice, q s0 = pi/4 (I), mod(n, 2) pi/4 (II), s0 = 0 (III).
  ``"symmetric"`` is a gauge only where d Delta kappa_2/d s0 = 2 kappa0 q sin(qL/2) != 0: it
  degenerates at q L = 2 pi m (and q = 0), where every phase has Delta kappa_2 = 0.
* phi(-L/2), z(-L/2) remain gauges: rotation about and translation along the force axis are
  symmetries for every chi2.  The rotation of the cross section by pi, (kappa_1, kappa_2) ->
  (-kappa_1, -kappa_2), is a discrete symmetry and needs no condition.
* The four physical conditions of (a), (b), (c) are those of the isotropic problems
  (:func:`rodbvp.problems.helix_problems.force_axis_problem`), held at the zeroth-order helix's
  values: (a) rho(+-L/2) = rho0, Delta phi, Delta z; (b) rho(+-L/2) = rho0, |F| = |f0(s3)|,
  J = j0(s3); (c) Delta phi, Delta z, rho'(+-L/2) = 0.

So at chi2 = 1 each problem *is* the isotropic one (in the material frame), the helix is its
solution, and continuing in chi2 from it at a twist where the isotropic problem is regular is
regular (implicit function theorem).  For chi2 != 1 the circular helix is no solution (except at
q = 0, kappa_1 = 0): the branch continued from it is the paper's "deformed anisotropic helix".

Reversal symmetry.  With c_i = 0 the energy is even in kappa_1 and in kappa_2, and the problems'
physical conditions are invariant under reading the rod backwards (turned by pi about a radial
axis): solutions with kappa_1 odd and kappa_2 even about the middle map to themselves.
``phase="symmetric"`` admits such solutions (Delta kappa_2 = 0 is invariant), ``"start"`` does not
(kappa_1(-L/2) = 0 maps to kappa_1(L/2) = 0), so under ``"start"`` no symmetry protects the
isotropic branch points.  The twist control s3(-L/2) is not invariant either, but it agrees with
s3(L/2) on symmetric solutions, which is enough to keep a symmetric branch.

The force axis is undefined where the force vanishes; as for the isotropic problems, a problem
lives on the side of s3 = tau0 of the helix it is built from (to zeroth order in eps; its
domain in s3 says so), and chi2 > 0.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rodbvp.bc import conditions as C
from rodbvp.bvp.problem import T_END, T_START, BoundaryValueProblem, ParameterDomain, ProblemDefinitionError
from rodbvp.bvp.solve import Solution, solve
from rodbvp.energy.models import anisotropic_kirchhoff
from rodbvp.equations.layout import StateLayout
from rodbvp.equations.system import RodEquations
from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import (FORCE_AXIS_KINDS, checked_length, force_axis_conditions,
                                            force_axis_domain)

#: The phase conditions that replace the isotropic gauge (module docstring).
PHASES = ("start", "symmetric")
#: Default mesh of the guess: in the material frame the helix's curvature turns at the rate q,
#: so it is no longer exact on any mesh; 81 nodes over L = 2 pi rho0 resolve |q| rho0 <= 2 to the
#: collocation tolerance, and solve_bvp refines where the deformed branches need it.
ANISOTROPIC_NODES = 81
#: The anisotropic problems' name of k2/k1 (the energy's continuable parameter).
CHI2 = "chi2"


def _phase_condition(phase: str) -> list:
    if phase == "start":
        return C.value("kappa1", "start", 0.0)
    if phase == "symmetric":
        return C.difference("kappa2", 0.0)
    raise ProblemDefinitionError(f"phase must be one of {PHASES}, got {phase!r}")


def anisotropic_force_axis_problem(helix: Helix, kind: str = "a", chi2: float = 1.0, phase: str = "start",
                                   length: float | None = None,
                                   nodes: int = ANISOTROPIC_NODES) -> tuple[BoundaryValueProblem, tuple]:
    """Problem (a), (b) or (c) of an anisotropic rod about ``helix``, in the material frame.

    Parameters
    ----------
    helix : Helix
        The zeroth-order (isotropic) helix: its alpha, rho0, chi3 and c3 fix the geometry and the
        energy, its s3 the starting twist.  It must carry a force (s3 != tau0, alpha > 0).
    kind : {"a", "b", "c"}
        The physical end conditions (module docstring), as in
        :func:`~rodbvp.problems.helix_problems.force_axis_problem`.
    chi2 : float
        k2/k1, the problem parameter ``"chi2"`` (continue in it from 1 to reach an anisotropic
        rod: the guess is the isotropic helix, a solution only at chi2 = 1).
    phase : {"start", "symmetric"}
        The end condition that replaces the isotropic phase gauge: kappa_1(-L/2) = 0, or
        Delta kappa_2 = 0 (module docstring).
    length : float, optional
        L (default 2 pi rho0).
    nodes : int
        Mesh nodes of the guess.

    Returns
    -------
    problem, (t, y, p)
        The problem (parameters nu, L, s3, chi2; unknown nu) and the isotropic helix, phased as
        the phase condition requires, on the mesh.
    """
    if kind not in FORCE_AXIS_KINDS:
        raise ProblemDefinitionError(f"force-axis problem kind must be one of {FORCE_AXIS_KINDS}, got {kind!r}")
    length = checked_length(helix, length)
    if not np.isfinite(chi2) or chi2 <= 0.0:
        raise ProblemDefinitionError(f"chi2 = k2/k1 must be positive, got {chi2}")
    condition = _phase_condition(phase)
    helix = replace(helix, s0=-length / 2 if phase == "start" else 0.0)
    tau0 = helix.torsion
    reason = (f"at s3 = tau0 = {tau0:.6g} the zeroth-order helix carries no force: the force axis, and with "
              "it the cylindrical coordinates of this problem, are undefined")
    s3_domain = force_axis_domain(helix, reason)
    layout = StateLayout(cylindrical=True)
    energy = anisotropic_kirchhoff(chi2=1.0, chi3=helix.chi3, c3=helix.c3)
    equations = RodEquations(energy, layout)
    t = np.linspace(T_START, T_END, nodes)
    y = helix.state(length * t, layout)
    phi, z = y[layout.row("phi")], y[layout.row("z")]
    conditions = (condition + C.axial_twist("s3")
                  + C.value("phi", "start", float(phi[0])) + C.value("z", "start", float(z[0])))
    conditions += force_axis_conditions(helix, kind, phi, z)
    gauges = (
        ("kappa1(-L/2) = 0" if phase == "start" else "Delta kappa2 = 0")
        + ": the phase of the cross section; a gauge at chi2 = 1, a physical end condition for chi2 != 1",
        "s3(-L/2) = s3: the twist control at the first end (s3 varies along the rod for chi2 != 1)",
        "phi(-L/2): rotation about the force axis", "z(-L/2): translation along it",
    )
    problem = BoundaryValueProblem(
        equations, conditions, {"nu": helix.tension, "L": length, "s3": helix.s3, CHI2: float(chi2)},
        name=f"anisotropic helix problem ({kind}, phase {phase})", gauges=gauges,
        domain={"s3": s3_domain,
                CHI2: ParameterDomain(0.0, np.inf, "chi2 = k2/k1 must stay positive (dS/dkappa invertible)")},
    )
    return problem, (t, y, np.array([helix.tension]))


#: Tolerance of the continuation in chi2 that switches the anisotropy on, and its steps (scaled
#: arclength; chi2 is of order 1 and the branch is regular off the isotropic critical twists).
SWITCH_TOL = 1e-7
SWITCH_DS, SWITCH_DS_MAX, SWITCH_MAX_STEPS = 0.05, 0.25, 100
#: The lower bound of a continuation in chi2 from 1 upwards (any value below 1 and above 0).
SWITCH_LOWER_BOUND = 0.5


def switch_on_anisotropy(helix: Helix, kind: str = "a", chi2: float = 1.05, phase: str = "start",
                         length: float | None = None, nodes: int = ANISOTROPIC_NODES,
                         tol: float = SWITCH_TOL) -> tuple[BoundaryValueProblem, tuple]:
    """The anisotropic problem at ``chi2`` and its solution at the twist ``helix.s3``: the
    isotropic helix continued in chi2 from 1 at fixed s3(-L/2) (exact Jacobian column of chi2).

    Returns
    -------
    problem, (t, y, p)
        The problem with chi2 held at ``chi2`` (continue it in ``"s3"``), and its solution as a
        guess.

    Raises
    ------
    ContinuationError
        When the continuation in chi2 does not reach ``chi2`` (a fold or the edge of the domain on
        the way, e.g. from a twist too close to an isotropic critical twist).
    """
    from rodbvp.continuation import Continuation, ContinuationSettings
    from rodbvp.continuation.engine import ContinuationError

    problem, guess = anisotropic_force_axis_problem(helix, kind, phase=phase, length=length, nodes=nodes)
    # towards chi2 > 1 the lower bound only keeps the start (chi2 = 1) off a bound
    lower, upper = (chi2, 1.0) if chi2 < 1.0 else (SWITCH_LOWER_BOUND, chi2)
    settings = ContinuationSettings(ds=SWITCH_DS, ds_max=SWITCH_DS_MAX, max_steps=SWITCH_MAX_STEPS,
                                    bounds=(lower, upper), tol=tol)
    engine = Continuation(problem, CHI2, settings)
    branch = engine.run(engine.start_point(guess), direction=1.0 if chi2 >= 1.0 else -1.0)
    end = branch.points[-1]
    if chi2 != 1.0 and abs(end.parameter - chi2) > SWITCH_TOL * abs(chi2):
        raise ContinuationError(f"{problem.name}: the continuation in chi2 at s3 = {helix.s3:g} ended at chi2 = "
                                f"{end.parameter:.8g}, not {chi2:g} ({branch.stop_detail}); start at a twist "
                                "further from the isotropic critical twists, or ask for a chi2 nearer 1")
    solution = end.solution
    return problem.with_parameters(chi2=float(chi2)), (solution.t, solution.y, solution.p[:1])


def phase_degenerate_twist(helix: Helix, m: int, length: float | None = None) -> float:
    """s3 where q L = 2 pi m (q = kappa3 - tau0): there every phase of the helix has
    Delta kappa2 = 0, so ``phase="symmetric"`` fixes no gauge in the isotropic limit (module
    docstring); for L = 2 pi rho0 this is q rho0 = m, the paper's family I twist of mode 2m."""
    length = helix.default_length if length is None else float(length)
    return float(helix.chi3 * (helix.torsion + 2.0 * np.pi * m / length - helix.c3))


def solve_isotropic_start(problem: BoundaryValueProblem, guess: tuple, tol: float = 1e-10) -> Solution:
    """The isotropic helix of ``guess`` solved in ``problem`` at chi2 = 1 (it is exact there; the
    solve only polishes the mesh representation)."""
    solution = solve(problem.with_parameters(**{CHI2: 1.0}), guess, tol=tol)
    if not solution.converged:
        raise RuntimeError(f"the isotropic helix does not solve {problem.name}: {solution.failure}")
    return solution
