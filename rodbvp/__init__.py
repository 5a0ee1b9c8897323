"""rodbvp: boundary-value-problem continuation of elastic-rod equilibria in the material frame.

The names a script or a notebook needs, importable from here (each is loaded on first use,
so ``import rodbvp`` and ``rodbvp --help`` stay fast)::

    import rodbvp
    problem, guess = rodbvp.elastica_pinned(1.0)
    engine = rodbvp.Continuation(problem, "P", rodbvp.ContinuationSettings(ds=1.0, bounds=(0, 50)))
    branch = engine.run(engine.start_point(guess))
    branch.frame                      # the branch as a pandas DataFrame

Subpackages export their own names the same way (``rodbvp.bc.clamped("start")``).
"""

from __future__ import annotations

import importlib
import sys
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("rodbvp")
except PackageNotFoundError:  # pragma: no cover - not installed (a source checkout on sys.path)
    __version__ = "0+unknown"


def _lazy(package: str, exports: dict[str, str], optional: dict[str, str] | None = None):
    """A module ``__getattr__``, ``__dir__`` and ``__all__`` that load ``exports`` (name ->
    module) on first use (PEP 562); ``optional`` names are exported only where their module's
    file exists (looked up without importing anything)."""
    from pathlib import Path

    names = dict(exports)
    root = Path(__file__).parent
    for name, module in (optional or {}).items():
        relative = Path(*module.split(".")[1:])
        if (root / relative).with_suffix(".py").exists() or (root / relative / "__init__.py").exists():
            names[name] = module

    def __getattr__(name: str):
        if name not in names:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(names[name]), name)
        sys.modules[package].__dict__[name] = value
        return value

    def __dir__():
        return sorted(set(sys.modules[package].__dict__) | set(names))

    return __getattr__, __dir__, sorted(names)


__getattr__, __dir__, _names = _lazy(__name__, {
    # models and exact solutions
    "Helix": "rodbvp.exact.helix",
    "HelixGeometryError": "rodbvp.exact.helix",
    "EnergyModel": "rodbvp.energy.models",
    "isotropic_kirchhoff": "rodbvp.energy.models",
    "anisotropic_kirchhoff": "rodbvp.energy.models",
    # problems
    "BoundaryValueProblem": "rodbvp.bvp.problem",
    "Solution": "rodbvp.bvp.solve",
    "solve": "rodbvp.bvp.solve",
    "linearize": "rodbvp.bvp.linearized",
    "locate_critical": "rodbvp.bvp.critical",
    "elastica_pinned": "rodbvp.problems.straight_rod",
    "greenhill": "rodbvp.problems.straight_rod",
    "clamped_strip": "rodbvp.problems.straight_rod",
    "twisted_ring": "rodbvp.problems.helix_problems",
    "force_axis_problem": "rodbvp.problems.helix_problems",
    "clamped_helix": "rodbvp.problems.helix_problems",
    "pinned_helix": "rodbvp.problems.helix_problems",
    # continuation
    "Continuation": "rodbvp.continuation",
    "ContinuationSettings": "rodbvp.continuation",
    "ContinuationError": "rodbvp.continuation",
    "Branch": "rodbvp.continuation",
    "BranchWriter": "rodbvp.continuation",
    "read_points": "rodbvp.continuation",
    "read_special_points": "rodbvp.continuation",
    "load_solution": "rodbvp.continuation",
    # runs, sweeps, figures
    "run_config": "rodbvp.runs.runner",
    "open_run": "rodbvp.runs.runner",
    "RunFolder": "rodbvp.runs.runner",
    "ConfigError": "rodbvp.runs.schema",
    "RunError": "rodbvp.runs.runner",
    "sweep": "rodbvp.runs.sweeps",
    "sweep_config": "rodbvp.runs.sweeps",
    "bifurcation_diagram": "rodbvp.plots.diagrams",
    "shapes_figure": "rodbvp.plots.shapes",
    "helix_loads_figure": "rodbvp.plots.loads",
}, optional={
    "critical_twist": "rodbvp.exact.predictions",
    "critical_twist_table": "rodbvp.tables.critical_twists",
})
__all__ = ["__version__", *_names]
