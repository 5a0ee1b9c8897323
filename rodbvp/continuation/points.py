"""Branches and their points as plain data.

* :class:`Point`: an accepted or located point of a branch -- its solution, tangent and test
  functions (the analysis of :mod:`rodbvp.continuation.analysis`);
* :class:`SpecialPoint`: a frozen record of a special point (AUTO's types EP, LP, BP, UZ),
  located, or only bracketed, or located but not confirmed -- nothing detected is dropped;
* :class:`Stop`: why a branch ended (the codes, in the spirit of scipy's ``status``);
* :class:`BranchScales`: the coordinate scales a branch measures arclength in (kept by a
  switched branch, so that switching needs nothing from another engine);
* :class:`Branch`: the points, special points, table rows and stop of one branch.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np
import pandas as pd

from rodbvp.bvp.linearized import Linearization
from rodbvp.bvp.solve import Solution
from rodbvp.continuation.arclength import point_vector
from rodbvp.continuation.branch import BASE_COLUMNS

#: Status of a special point: located and confirmed; detected (a sign change between two
#: points) but not located, with its bracket; located but the test function is not small
#: there (a sign change without a zero: not a singular point).
LOCATED, BRACKETED, UNCONFIRMED = "located", "bracketed", "unconfirmed"


@dataclass(eq=False)
class Point:
    """An accepted (or located) point of a branch."""

    solution: Solution
    #: unit tangent in the scaled coordinates v = W u, oriented along the branch
    tangent: np.ndarray
    #: sign(det A) sigma_min(A), A the bordered matrix [M; tangent] (BP test)
    bp_test: float
    #: singular values of A, largest first
    singular_values: np.ndarray
    #: log |det A| (det A is analytic along a branch, unlike sigma_min where singular values cross)
    log_determinant: float = 0.0
    ds: float = 0.0
    type: str = ""
    label: int | None = None
    kernel_dimension: int = 0
    events: dict[str, float] = field(default_factory=dict)
    linearization: Linearization | None = None
    #: the tolerance its corrector was solved at
    tol: float = np.nan
    #: its estimated relative error in the loads and parameters (with ``accuracy``;
    #: :mod:`rodbvp.continuation.accuracy`), else nan
    error: float = np.nan

    @property
    def u(self) -> np.ndarray:
        return point_vector(self.solution.y, self.solution.p)

    @property
    def parameter(self) -> float:
        """The continuation parameter (the last unknown)."""
        return float(self.solution.p[-1])

    @property
    def sigma_min(self) -> float:
        return float(self.singular_values[-1])

    def determinant(self, log_scale: float) -> float:
        """det A / exp(log_scale): the BP test's analytic form (the same sign)."""
        return float(np.sign(self.bp_test) * np.exp(self.log_determinant - log_scale))

    @property
    def lp_test(self) -> float:
        """The parameter component of the tangent (LP test)."""
        return float(self.tangent[-1])

    @property
    def symmetric(self) -> bool:
        """Whether its analysis found a state exact on every mesh: constant Jacobians and an
        affine interpolant (:attr:`~rodbvp.bvp.linearized.Linearization.constant_coefficients`:
        the straight rod, the helix in its frame), whose shooting matrix is an exponential."""
        return self.linearization is not None and self.linearization.constant_coefficients


@dataclass(frozen=True)
class SpecialPoint:
    """A special point of a branch (BifurcationKit's ``SpecialPoint``).

    ``value`` is the continuation parameter (the bracket's midpoint when not located),
    ``test`` the test function there (0 at an exactly located zero), ``bracket`` the
    parameter values of the two points between which it was detected.
    """

    kind: str
    index: int | None
    value: float
    label: int | None = None
    kernel_dimension: int = 0
    event: str = ""
    status: str = LOCATED
    bracket: tuple[float, float] = (np.nan, np.nan)
    test: float = np.nan
    message: str = ""


class Stop(Enum):
    """Why a branch ended; the value is the message."""

    BOUND = "the parameter reached a bound"
    DOMAIN = "the parameter reached the edge of the problem's domain"
    MAX_STEPS = "max_steps reached"
    DS_MIN = "the step size fell below ds_min"
    CONDITION = "a stop condition holds"
    EVENT = "a terminal event was reached"
    SPECIAL = "a special point ends the branch"


@dataclass(frozen=True)
class BranchScales:
    """The scales of the coordinates u = (y(-1/2), p): v = weights * u is where arclength,
    tangents and jumps are measured; ``base_nodes`` is the mesh size the coarsening keeps."""

    weights: np.ndarray
    base_nodes: int

    @classmethod
    def of(cls, solution: Solution) -> BranchScales:
        """Each coordinate scaled by its size on ``solution`` (at least 1), so that no state
        dominates the arclength."""
        size = np.concatenate([np.abs(solution.y).max(axis=1), np.abs(solution.p)])
        return cls(1.0 / np.maximum(size, 1.0), solution.t.size)

    def scaled(self, u: np.ndarray) -> np.ndarray:
        return self.weights * u


@dataclass
class Branch:
    """The points of one branch; ``origin`` = (branch id, label) it was switched from."""

    id: int
    parameter: str
    scales: BranchScales | None = None
    points: list[Point] = field(default_factory=list)
    origin: tuple[int, int] | None = None
    stop: Stop | None = None
    #: the stop's circumstances (where, and the failure that caused it)
    stop_detail: str = ""
    #: index on disk of points[0] (non-zero for a resumed branch)
    offset: int = 0
    #: special points, located or not (the located ones are also in ``points``)
    special: list[SpecialPoint] = field(default_factory=list)
    #: what went wrong on the way (special points not located or not confirmed, jumps)
    warnings: list[str] = field(default_factory=list)
    #: the table rows of ``points`` (as in points.csv, except that the last point of a
    #: branch ended by max_steps or ds_min carries its EP label here, as in special_points.csv)
    rows: list[dict] = field(default_factory=list)
    #: material curvatures the amplitude is measured from, when the problem knows no
    #: trivial branch (:mod:`rodbvp.continuation.measures`; a switched branch keeps its parent's)
    reference: np.ndarray | None = None

    @property
    def stop_reason(self) -> str:
        """The stop as a sentence."""
        if self.stop is None:
            return ""
        return f"{self.stop.value}: {self.stop_detail}" if self.stop_detail else self.stop.value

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
        """The points with a type (EP, LP, BP, UZ), in branch order."""
        return [pt for pt in self.points if pt.type]

    def of_type(self, kind: str) -> list[Point]:
        return [pt for pt in self.points if pt.type == kind]

    def index_of(self, point: Point) -> int:
        """Position of ``point`` in ``points``."""
        return next(i for i, pt in enumerate(self.points) if pt is point)
