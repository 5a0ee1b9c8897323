"""Scripted runs: the config schema, runs that resume, summaries, sweeps on an executor."""

from rodbvp import _lazy

__getattr__, __dir__, __all__ = _lazy(__name__, {
    "run_config": "rodbvp.runs.runner",
    "open_run": "rodbvp.runs.runner",
    "RunFolder": "rodbvp.runs.runner",
    "RunError": "rodbvp.runs.runner",
    "RunInterrupted": "rodbvp.runs.runner",
    "holds_run": "rodbvp.runs.runner",
    "ConfigError": "rodbvp.runs.schema",
    "reference_markdown": "rodbvp.runs.schema",
    "RunConfig": "rodbvp.runs.config",
    "Prepared": "rodbvp.runs.config",
    "load_config": "rodbvp.runs.config",
    "check_config": "rodbvp.runs.config",
    "prepare": "rodbvp.runs.config",
    "KINDS": "rodbvp.runs.problems",
    "ProblemKind": "rodbvp.runs.problems",
    "kinds_listing": "rodbvp.runs.problems",
    "COLUMNS": "rodbvp.runs.columns",
    "Column": "rodbvp.runs.columns",
    "axis_label": "rodbvp.runs.columns",
    "table_columns": "rodbvp.runs.columns",
    "RunState": "rodbvp.runs.state",
    "Task": "rodbvp.runs.state",
    "RunProgress": "rodbvp.runs.progress",
    "sweep": "rodbvp.runs.sweeps",
    "sweep_config": "rodbvp.runs.sweeps",
    "SweepResult": "rodbvp.runs.sweeps",
    "grid": "rodbvp.runs.sweeps",
})
