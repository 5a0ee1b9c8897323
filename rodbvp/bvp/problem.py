"""A boundary-value problem: equations, end conditions, held and unknown parameters.

The independent variable is t = s / L on [-1/2, 1/2].  The full parameter vector is
(nu, L, then every further named parameter in insertion order); ``unknowns`` are the
ones solve_bvp solves for (nu by default), the rest are held.  A problem refuses to
build unless #states + #unknowns = #conditions.  A parameter named like one of the energy's
continuable parameters (``chi2``, ``chi3``, ...: :attr:`RodEquations.energy_parameter_names`)
sets that energy parameter, with exact Jacobian columns in ``fun_jac`` and ``bc_jac``.
``collocation_order`` chooses the discretisation its solutions are computed and represented in
(:mod:`rodbvp.bvp.schemes`): 4, solve_bvp's, or 6 (the default, DEFAULT_COLLOCATION_ORDER).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
from numba import njit

from rodbvp.bc.kernels import Kind, evaluate_conditions
from rodbvp.bc.conditions import END_INDEX, Condition
from rodbvp.equations.layout import PARAMETER_NAMES
from rodbvp.equations.system import RodEquations

#: The independent variable's interval.
T_START, T_END = -0.5, 0.5
#: The collocation orders a problem's solutions can have: solve_bvp's Lobatto IIIA (4, cubic
#: continuous solution) and the sixth-order MIRK scheme (6, quintic continuous solution).
SOLVE_BVP_ORDER = 4
COLLOCATION_ORDERS = (SOLVE_BVP_ORDER, 6)
#: Sixth order: deformed rods need a fraction of the nodes at equal accuracy, and the branches
#: cost less -- benchmarks/bench_auto.py: Greenhill's straight and buckled branches 1.00 s and
#: 1.77 s at order 4, 0.64 s and 0.59 s at 6, the buckled elastica 0.265 s and 0.135 s, its
#: stored points 1.7e-9 and 6.8e-10 from the elliptic solution; ten of the eleven shipped runs
#: were faster when it became the default.  Symmetric states are exact in both, at the same cost
#: (the straight elastica: 46 against 45 ms).  solve_bvp (order 4) stays the fallback corrector: its
#: solution is brought to the sixth-order equations by Newton on its mesh
#: (:func:`~rodbvp.bvp.solve.solve`).
DEFAULT_COLLOCATION_ORDER = 6


class ProblemDefinitionError(ValueError):
    """A problem with the wrong number of conditions, unknown names or missing values."""


@dataclass(frozen=True)
class ParameterDomain:
    """The open interval (lower, upper) of a parameter on which a problem is defined, and why
    it ends there (e.g. the force axis of a helix problem is undefined at s3 = tau0)."""

    lower: float = -np.inf
    upper: float = np.inf
    reason: str = ""

    def __post_init__(self) -> None:
        if not self.lower < self.upper:
            raise ProblemDefinitionError(f"a parameter domain needs lower < upper, got ({self.lower}, {self.upper})")

    def __contains__(self, value: float) -> bool:
        return self.lower < value < self.upper


#: The message of a solution that is the problem's trivial solution (a closed form, not solved).
TRIVIAL_MESSAGE = "the problem's trivial solution"


class TrivialState(NamedTuple):
    """A known solution of a problem at given parameters (the trivial branch of a symmetric
    state: helix, straight rod, ring): its states as a function of t, and its unknowns."""

    states: Callable[[np.ndarray], np.ndarray]
    unknowns: Mapping[str, float]


@dataclass(frozen=True)
class BoundaryValueProblem:
    """Equations + conditions + parameters, with solve_bvp's callbacks."""

    equations: RodEquations
    conditions: Sequence[Condition]
    parameters: Mapping[str, float]
    unknowns: tuple[str, ...] = ("nu",)
    name: str = "problem"
    #: Free-text notes on the gauges this problem fixes (for the user and the docs).
    gauges: tuple[str, ...] = field(default=())
    #: Scalar conditions a wrapper adds (1 for pseudo-arclength continuation, whose
    #: arclength condition closes the count).
    free_dimension: int = 0
    #: The trivial branch, where the problem has one: full parameters (by name) -> the known
    #: solution there (continuation can check that it stays on it).
    trivial: Callable[[Mapping[str, float]], TrivialState] | None = field(default=None, compare=False)
    #: Where the problem is defined, per parameter (a continuation stops at the edge, saying why).
    domain: Mapping[str, ParameterDomain] = field(default_factory=dict)
    #: The order of the collocation its solutions are solved in (one of COLLOCATION_ORDERS).
    collocation_order: int = DEFAULT_COLLOCATION_ORDER

    def __post_init__(self) -> None:
        if self.collocation_order not in COLLOCATION_ORDERS:
            raise ProblemDefinitionError(f"{self.name}: collocation_order is {self.collocation_order!r}; "
                                         f"choose one of {COLLOCATION_ORDERS}")
        # the parameter order, and the held values in it (the problem is frozen: the solver's
        # callbacks read them at every call)
        names = PARAMETER_NAMES + tuple(k for k in self.parameters if k not in PARAMETER_NAMES)
        object.__setattr__(self, "_parameter_names", names)
        for required in PARAMETER_NAMES:
            if required not in self.parameters:
                raise ProblemDefinitionError(f"{self.name}: parameter {required!r} needs a value (or a guess)")
        for unknown in self.unknowns:
            if unknown not in names:
                raise ProblemDefinitionError(f"{self.name}: unknown {unknown!r} is not a parameter of {names}")
        n, k, c = self.equations.layout.n, len(self.unknowns), len(self.conditions) + self.free_dimension
        if n + k != c:
            labels = ", ".join(cond.label for cond in self.conditions)
            raise ProblemDefinitionError(
                f"{self.name}: {n} states + {k} unknown parameters {self.unknowns} need {n + k} "
                f"conditions, but {c} are given ({labels}). Add or remove conditions, or change "
                "which parameters are unknown."
            )
        object.__setattr__(self, "_unknown_index", np.array([names.index(u) for u in self.unknowns], dtype=np.int64))
        object.__setattr__(self, "_held", np.array([float(self.parameters[k]) for k in names]))
        object.__setattr__(self, "_table", self._build_table())
        # the energy parameters this problem sets: (name, position in the full vector)
        energy = tuple((name, names.index(name)) for name in self.equations.energy_parameter_names
                       if name in names)
        object.__setattr__(self, "_energy", energy)
        energy_unknowns = tuple(name for name in self.unknowns if name in dict(energy))
        columns = [index if index < len(PARAMETER_NAMES) else
                   len(PARAMETER_NAMES) + energy_unknowns.index(name) if name in energy_unknowns else -1
                   for name, index in zip(self.unknowns, self._unknown_index)]
        object.__setattr__(self, "_energy_unknowns", energy_unknowns)
        object.__setattr__(self, "_unknown_columns", np.array(columns, dtype=np.int64))
        object.__setattr__(self, "_last_conditions", None)  # (ends and parameters, evaluate_bc's result)
        object.__setattr__(self, "_bc_columns", (
            self.equations.linear_columns(tuple(name for name, _ in energy)),
            np.array([index for _, index in energy], dtype=np.int64)))

    # -- parameters ----------------------------------------------------------------
    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Names of the full parameter vector, in kernel order."""
        return self._parameter_names

    @property
    def unknown_index(self) -> np.ndarray:
        """Positions of the unknowns in the full parameter vector."""
        return self._unknown_index.copy()

    def full_parameters(self, p_unknown: np.ndarray | None = None) -> np.ndarray:
        """The full parameter vector, with the unknowns replaced by ``p_unknown``."""
        full = self._held.copy()
        if p_unknown is not None:
            full[self._unknown_index] = p_unknown
        return full

    def with_parameters(self, **values: float) -> BoundaryValueProblem:
        """The same problem with some parameter values (held values or guesses) changed."""
        unknown = set(values) - set(self.parameter_names)
        if unknown:
            raise ProblemDefinitionError(f"{self.name}: no parameters {sorted(unknown)}")
        return replace(self, parameters={**self.parameters, **values})

    def with_unknowns(self, unknowns: Sequence[str], free_dimension: int = 0) -> BoundaryValueProblem:
        """The same problem with other unknowns, leaving ``free_dimension`` conditions to a wrapper."""
        return replace(self, unknowns=tuple(unknowns), free_dimension=free_dimension)

    def with_collocation_order(self, order: int) -> BoundaryValueProblem:
        """The same problem solved in the collocation of ``order`` (one of COLLOCATION_ORDERS)."""
        return replace(self, collocation_order=order)

    def energy_values(self, full: np.ndarray) -> dict[str, float]:
        """The energy parameters this problem sets, by name, from the full parameter vector."""
        return {name: float(full[index]) for name, index in self._energy}

    def observables(self, y: np.ndarray, p_unknown: np.ndarray) -> dict[str, np.ndarray]:
        """:meth:`RodEquations.observables` at this problem's nu and energy parameters."""
        full = self.full_parameters(p_unknown)
        return self.equations.observables(y, full[0], self.energy_values(full))

    @property
    def held_parameters(self) -> tuple[str, ...]:
        """The parameters held at their values (the candidates for continuation)."""
        return tuple(name for name in self.parameter_names if name not in self.unknowns)

    # -- the compiled condition table --------------------------------------------
    def _build_table(self):
        layout = self.equations.layout
        names = self.parameter_names
        m = len(self.conditions)
        kinds = np.empty(m, dtype=np.int64)
        ends = np.empty(m, dtype=np.int64)
        index = np.empty(m, dtype=np.int64)
        target_param = np.full(m, -1, dtype=np.int64)
        target_scale = np.ones(m)
        target_offset = np.zeros(m)
        frames = np.zeros((m, 8))
        for r, cond in enumerate(self.conditions):
            kinds[r] = cond.kind
            ends[r] = END_INDEX[cond.end]
            if cond.kind in (Kind.VALUE, Kind.DIFFERENCE):
                index[r] = layout.row(cond.component)
            elif cond.kind == Kind.PARAMETER:
                if cond.component not in names:
                    raise ProblemDefinitionError(f"{self.name}: condition {cond.label}: no parameter {cond.component!r}")
                index[r] = names.index(cond.component)
            else:
                index[r] = int(cond.component)
            if cond.kind in (Kind.QUATERNION_NORM, Kind.FRAME, Kind.SPATIAL_FORCE,
                             Kind.SPATIAL_TORQUE) and not layout.frame:
                raise ProblemDefinitionError(f"{self.name}: condition {cond.label} needs a layout with frame=True")
            if (cond.kind == Kind.DIFFERENCE and layout.twist_free
                    and cond.component in ("q0", "q1", "q2", "q3")):
                raise ProblemDefinitionError(
                    f"{self.name}: condition {cond.label} compares quaternion rows, which in a "
                    "twist-free layout are those of the reference frame, not of the material "
                    "frame: close the frame with end_rotation/orientation (they turn by theta)"
                )
            if cond.kind == Kind.PLANAR_FORCE and not layout.planar:
                raise ProblemDefinitionError(f"{self.name}: condition {cond.label} needs a planar layout")
            parameter = cond.target_parameter
            if parameter is not None:
                if parameter not in names:
                    raise ProblemDefinitionError(
                        f"{self.name}: condition {cond.label} targets parameter {parameter!r}, "
                        f"which is not among {names}; add it to the parameters"
                    )
                target_param[r] = names.index(parameter)
            target_scale[r], target_offset[r] = cond.target_affine
            frames[r] = cond.frames
        return kinds, ends, index, target_param, target_scale, target_offset, frames

    # -- solve_bvp callbacks --------------------------------------------------------
    def fun(self, t: np.ndarray, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        full = self.full_parameters(p)
        return self.equations.rhs(y, full[0], full[1], self.energy_values(full))

    def fun_jac(self, t: np.ndarray, y: np.ndarray, p: np.ndarray):
        jac_y, jac_nl = self.equations.jacobian(y, *self._energy_arguments(p, self._energy_unknowns))
        return jac_y, unknown_jacobian(jac_nl, self._unknown_columns)

    def _energy_arguments(self, p: np.ndarray, columns: tuple[str, ...] = ()) -> tuple:
        """(nu, L, energy values, energy-parameter columns) at the unknowns p."""
        full = self.full_parameters(p)
        return full[0], full[1], self.energy_values(full), columns

    def rhs_arguments(self, p: np.ndarray, jacobian: bool = False) -> tuple:
        """The compiled right-hand side's arguments at the unknowns p
        (:meth:`RodEquations.rhs_arguments`), with ``jacobian`` the Jacobian columns of the
        energy parameters among the unknowns (:attr:`unknown_columns` picks df/dp from them)."""
        return self.equations.rhs_arguments(*self._energy_arguments(p, self._energy_unknowns if jacobian else ()))

    @property
    def unknown_columns(self) -> np.ndarray:
        """For each unknown, its column of the compiled Jacobian df/d(nu, L, energy unknowns)
        (:meth:`rhs_arguments` with ``jacobian``), or -1 where f does not depend on it (a
        parameter that enters the end conditions only)."""
        return self._unknown_columns

    def evaluate_bc(self, ya: np.ndarray, yb: np.ndarray, full: np.ndarray):
        """Residuals and (d/dya, d/dyb, d/dp_full) at the ends.

        In a helical layout the end states hold the rod turned back about z by Omega s; they
        are turned forward by +-Omega L / 2 first, so that every condition sees the rod in space
        (the chain rule brings the Jacobians back, the turn's dependence on L included).

        The last evaluation is kept and given again (as copies) for the same ends and
        parameters: a continuation step evaluates the conditions at one point up to four times
        (the collocation's residual and Jacobian, the solution's checks, its linearisation), 140
        of the 193 evaluations on bench_auto.py's straight elastica.
        """
        return tuple(array.copy() for array in self._conditions(ya, yb, full))

    def _conditions(self, ya: np.ndarray, yb: np.ndarray, full: np.ndarray):
        """:meth:`evaluate_bc`'s arrays as kept (not copied: for callers that copy what they use)."""
        layout = self.equations.layout
        ends = [self.equations.states(y, ndim=1) for y in (ya, yb)]
        full = np.ascontiguousarray(full, dtype=np.float64)
        key = (ends[0].tobytes(), ends[1].tobytes(), full.tobytes())
        kept = self._last_conditions
        if kept is not None and kept[0] == key:
            return kept[1]
        rate = layout.helical_rate
        if rate != 0.0:
            turns = [_turn_about_z(layout, end, rate * full[1] * t) for end, t in zip(ends, (T_START, T_END))]
            ends = [turn[0] for turn in turns]
        (pcoefs, pquad), pindex = self._bc_columns
        res, ja, jb, jp = evaluate_conditions(
            *ends, full, *self.equations.kernel_arguments(self.energy_values(full)), *self._table,
            pcoefs, pquad, pindex,
        )
        if rate != 0.0:
            (_, Ta, da), (_, Tb, db) = turns
            jp[:, 1] += rate * (T_START * ja @ da + T_END * jb @ db)
            ja, jb = ja @ Ta, jb @ Tb
        # one assignment of the key with its values: a reader sees a consistent pair
        object.__setattr__(self, "_last_conditions", (key, (res, ja, jb, jp)))
        return res, ja, jb, jp

    def bc(self, ya: np.ndarray, yb: np.ndarray, p: np.ndarray) -> np.ndarray:
        return self._conditions(ya, yb, self.full_parameters(p))[0].copy()

    def bc_jac(self, ya: np.ndarray, yb: np.ndarray, p: np.ndarray):
        _, ja, jb, jp = self._conditions(ya, yb, self.full_parameters(p))
        return ja.copy(), jb.copy(), jp[:, self._unknown_index]

    def describe(self) -> str:
        """Human-readable summary: states, unknowns, conditions, gauges."""
        lines = [f"{self.name}: states {self.equations.layout.names}",
                 f"  unknowns {self.unknowns}; held " +
                 ", ".join(f"{k}={v:.6g}" for k, v in self.parameters.items() if k not in self.unknowns),
                 "  conditions: " + ", ".join(c.label for c in self.conditions)]
        lines += [f"  gauge: {g}" for g in self.gauges]
        return "\n".join(lines)


@njit(cache=True)
def unknown_jacobian(jac_nl: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """df/dp (n, k, m) of the unknowns from the compiled df/d(nu, L, energy unknowns) (n, c, m):
    column ``columns[j]`` for the j-th unknown, zero where that is -1
    (:attr:`BoundaryValueProblem.unknown_columns`).  Compiled: NumPy's fancy indexing took three
    times as long, at every Jacobian of the collocation and of the variational equations."""
    n, _, m = jac_nl.shape
    out = np.zeros((n, columns.size, m))
    for j in range(columns.size):
        if columns[j] >= 0:
            for r in range(n):
                for s in range(m):
                    out[r, j, s] = jac_nl[r, columns[j], s]
    return out


def _turn_about_z(layout, y: np.ndarray, angle: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """End state y with its quaternion and position turned about z by ``angle``: (the turned
    state, its Jacobian with respect to y, its derivative with respect to the angle)."""
    quat, pos = layout.rows("q0", "q1", "q2", "q3"), layout.rows("X", "Y", "Z")
    c, s = np.cos(0.5 * angle), np.sin(0.5 * angle)
    # q_z(angle) (x) q as a matrix acting on q, and its derivative in the angle
    left = np.array([[c, 0, 0, -s], [0, c, -s, 0], [0, s, c, 0], [s, 0, 0, c]])
    dleft = 0.5 * np.array([[-s, 0, 0, -c], [0, -s, -c, 0], [0, c, -s, 0], [c, 0, 0, -s]])
    C, S = np.cos(angle), np.sin(angle)
    rot = np.array([[C, -S, 0.0], [S, C, 0.0], [0.0, 0.0, 1.0]])
    drot = np.array([[-S, -C, 0.0], [C, -S, 0.0], [0.0, 0.0, 0.0]])
    T = np.eye(y.size)
    T[np.ix_(quat, quat)] = left
    T[np.ix_(pos, pos)] = rot
    derivative = np.zeros(y.size)
    derivative[quat] = dleft @ y[quat]
    derivative[pos] = drot @ y[pos]
    return T @ y, T, derivative
