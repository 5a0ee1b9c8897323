"""The problems a run config can name: ``[problem] kind = "..."`` plus the builder's
keyword arguments."""

from __future__ import annotations

from collections.abc import Callable

from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import (
    clamped_helix,
    force_axis_problem,
    pinned_helix,
    twisted_ring,
)
from rodbvp.problems.straight_rod import clamped_strip, elastica_pinned, greenhill


def _helix(builder: Callable, alpha: float, s3: float, radius: float = 1.0, chi3: float = 2.0 / 3.0,
           length: float | None = None, nodes: int = 101, **kwargs):
    return builder(Helix(alpha=alpha, radius=radius, chi3=chi3, s3=s3), length=length, nodes=nodes, **kwargs)


#: kind -> builder returning (BoundaryValueProblem, (t, y, p) guess)
PROBLEMS: dict[str, Callable] = {
    "elastica_pinned": elastica_pinned,
    "greenhill": greenhill,
    "clamped_strip": clamped_strip,
    "twisted_ring": twisted_ring,
    "helix_force_axis": lambda kind="a", **kw: _helix(force_axis_problem, kind=kind, **kw),
    "clamped_helix": lambda **kw: _helix(clamped_helix, **kw),
    "pinned_helix": lambda **kw: _helix(pinned_helix, **kw),
}
