"""Reading a run config and checking it whole before anything is computed.

:func:`load_config` reads and checks the TOML against the schema
(:mod:`rodbvp.runs.schema`, :mod:`rodbvp.runs.problems`): sections, keys, types, finite values
and ranges, every problem reported at once.  :func:`prepare` then builds the problems (which
checks what only a built problem knows: the held parameters, the start of the continuation
parameter against the bounds and the problem's domain, the columns named in ``[plot]``), still
before any solve.  Both raise :class:`~rodbvp.runs.schema.ConfigError`.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

from rodbvp.runs.schema import (
    PLOT,
    RUN,
    SWEEP_DOC,
    SWITCH_OWN,
    Checker,
    ConfigError,
    Invalid,
    check_table,
    continuation_section,
    setting_keys,
    toml_repr,
)

#: Config sections (``sweep`` only in sweep configs).
SECTION_NAMES = ("run", "problem", "continuation", "switch", "plot")
#: Default output root when neither --out nor [run] output is given.
DEFAULT_OUTPUT_ROOT = Path("runs")
#: Errors of the problem builders that mean a value the builder refuses.
BUILDER_ERRORS = (ValueError, TypeError, ZeroDivisionError, OverflowError)


@dataclass(frozen=True)
class SwitchConfig:
    at: object
    senses: tuple[float, ...]
    #: builder arguments changed on the new branches (checked values)
    problem: dict | None
    settings: object


@dataclass(frozen=True)
class RunConfig:
    """A checked config (nothing built yet)."""

    source: str
    #: the TOML as read (stored in the run state, compared on --resume)
    raw: dict
    name: str
    output: Path | None
    kind: object
    problem: dict
    parameter: str
    direction: float
    settings: object
    switch: SwitchConfig | None
    plot: dict


@dataclass
class Prepared:
    """A config with its problems built and checked, ready to run."""

    config: RunConfig
    problem: object
    guess: tuple
    switch_problem: object | None
    columns: list[str]


def read_toml(path: Path | str) -> dict:
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"{path}: the config does not exist")
    if path.is_dir():
        raise ConfigError(f"{path}: is a folder, not a TOML config")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML: {error}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file") from None


def load_config(path: Path | str) -> RunConfig:
    """Read and check a run config (:func:`check_config`)."""
    raw = read_toml(path)
    if "sweep" in raw:
        raise ConfigError(f"{path}: [sweep] belongs to sweep configs: run it with `rodbvp sweep {path}`")
    return check_config(raw, str(path), Path(path).stem)


def check_config(raw: Mapping, source: str = "<config>", default_name: str = "run") -> RunConfig:
    """Check a config given as a mapping (the TOML's tables); every problem is collected and
    reported at once in a :class:`ConfigError`."""
    from rodbvp.continuation.settings import ContinuationSettings, SettingsError
    from rodbvp.runs.problems import KINDS

    raw = copy.deepcopy(dict(raw))
    checker = Checker(source)
    for name in raw:
        if name not in SECTION_NAMES:
            hint = f"; {SWEEP_DOC}" if name == "sweep" else ""
            checker.add(name, None, None, f"unknown section; allowed: {', '.join(SECTION_NAMES)}{hint}")
    tables = {}
    for name in SECTION_NAMES:
        value = raw.get(name, {})
        if not isinstance(value, Mapping):
            checker.add(name, None, None, f"must be a table ([{name}] followed by keys), got {toml_repr(value)}")
            value = {}
        tables[name] = value
    for required in ("problem", "continuation"):
        if required not in raw:
            checker.add(required, None, None, "this section is required (see docs/CONFIG.md)")

    run = check_table(checker, "run", tables["run"], RUN.keys)
    # [problem]: the kind, then its own keys
    problem_table = dict(tables["problem"])
    kind_name = problem_table.pop("kind", None)
    kind = KINDS.get(kind_name) if isinstance(kind_name, str) else None
    problem = {}
    if kind is None and "problem" in raw:
        shown = toml_repr(kind_name) if kind_name is not None else "(missing)"
        checker.add("problem", "kind" if kind_name is not None else None, kind_name,
                    f"kind must be one of {', '.join(KINDS)}; got {shown} (`rodbvp kinds` lists them)")
    elif kind is not None:
        problem = _check_problem_keys(checker, "problem", kind, problem_table)

    # [continuation]
    cont_section = continuation_section()
    cont = check_table(checker, "continuation", tables["continuation"], cont_section.keys) \
        if "continuation" in raw else {}
    settings = None
    if cont and not _failed(checker):
        settings = _settings(checker, "continuation", ContinuationSettings, SettingsError,
                             {k: v for k, v in cont.items() if k not in ("parameter", "direction")})
    # [switch]
    switch = None
    if "switch" in raw:
        own_names = [k.name for k in SWITCH_OWN]
        overrides_keys = setting_keys()
        checker.unknown("switch", tables["switch"], own_names + [k.name for k in overrides_keys])
        own = {k.name: checker.value("switch", k, tables["switch"]) for k in SWITCH_OWN}
        overrides = {k.name: checker.value("switch", k, tables["switch"]) for k in overrides_keys
                     if k.name in tables["switch"]}
        switch_problem = None
        if own["problem"] is not None and kind is not None:
            if "kind" in own["problem"]:
                checker.add("switch", "problem", own["problem"], "the kind of the new branches is the [problem] "
                                                                  "kind; drop `kind` here")
            switch_problem = _check_problem_keys(checker, "switch", kind,
                                                 {k: v for k, v in own["problem"].items() if k != "kind"},
                                                 base=problem, prefix="problem.")
        switch_settings = None
        if settings is not None and not _failed(checker):
            switch_settings = _settings(checker, "switch", ContinuationSettings, SettingsError, overrides,
                                        base=settings)
        switch = SwitchConfig(own["at"], tuple(own["senses"] or ()), switch_problem, switch_settings)
    plot = check_table(checker, "plot", tables["plot"], PLOT.keys)
    checker.raise_if_any()
    name = run["name"] or default_name
    return RunConfig(source, raw, name, Path(run["output"]) if run["output"] else None, kind, problem,
                     cont["parameter"], float(cont["direction"]), settings, switch, plot)


def _failed(checker: Checker) -> bool:
    return bool(checker.problems)


def _check_problem_keys(checker: Checker, section: str, kind, table: Mapping, base: Mapping | None = None,
                        prefix: str = "") -> dict:
    """The checked keys of ``kind`` given in ``table`` (with defaults unless ``base``: then only
    the given keys, over ``base``)."""
    names = [k.name for k in kind.keys]
    for key in table:
        if key not in names:
            checker.add(section, prefix + key, table[key],
                        f"not a key of kind {kind.name!r}; its keys: {', '.join(names)}")
    values = {}
    for key in kind.keys:
        if key.name in table:
            try:
                values[key.name] = key.type.check(table[key.name])
            except Invalid as error:
                checker.add(section, prefix + key.name, table[key.name], f"expected {error}")
        elif base is None:
            if key.required:
                checker.add(section, None, None, f"kind {kind.name!r} needs the key {key.name!r} "
                                                 f"({key.type.allowed}: {key.doc})")
            else:
                values[key.name] = key.default
    merged = {**(base or {}), **values}
    if kind.relations is not None and not _failed(checker):
        for key, message in kind.relations(merged):
            checker.add(section, prefix + key, merged.get(key), f"expected {message}")
    return merged


def _settings(checker: Checker, section: str, cls, error_type, values: dict, base=None):
    try:
        return cls(**values) if base is None else replace(base, **values)
    except error_type as error:
        checker.add(section, None, None, f"{error}")
        return None


def prepare(config: RunConfig) -> Prepared:
    """Build the problems of a checked config and check what only they know (before any solve):
    the continuation parameter is held, the bounds and the problem's domain contain its start,
    the [switch] problem builds and holds it too, the [plot] columns exist."""
    from rodbvp.runs.columns import table_columns

    checker = Checker(config.source)
    problem, guess = _build(checker, "problem", config.kind, config.problem)
    switch_problem = None
    if config.switch is not None and config.switch.problem is not None:
        switch_problem, _ = _build(checker, "switch", config.kind, config.switch.problem, key="problem")
    checker.raise_if_any()
    parameter = config.parameter
    held = problem.held_parameters
    if parameter not in held:
        why = " (it is solved for)" if parameter in problem.unknowns else ""
        checker.add("continuation", "parameter", parameter,
                    f"{parameter!r} cannot be continued in {problem.name}{why}; choose one of its held "
                    f"parameters {', '.join(repr(h) for h in held)}")
        checker.raise_if_any()
    start = float(problem.parameters[parameter])
    lower, upper = config.settings.bounds
    if not lower <= start <= upper:
        checker.add("continuation", "bounds", list(config.settings.bounds),
                    f"must contain the start {parameter} = {start:.10g} (from [problem])")
    domain = problem.domain.get(parameter)
    if domain is not None and start not in domain:
        checker.add("problem", None, None, f"the start {parameter} = {start:.10g} lies outside the problem's "
                                           f"domain ({domain.lower:g}, {domain.upper:g}): {domain.reason}")
    if switch_problem is not None and parameter not in switch_problem.held_parameters:
        checker.add("switch", "problem", config.switch.problem,
                    f"the new branches' problem does not hold {parameter!r} (its held parameters: "
                    f"{', '.join(switch_problem.held_parameters)})")
    events = tuple(getattr(config.settings, "event_measures", {}))
    columns = table_columns(problem, events)
    if config.switch is not None:
        switch_events = tuple(getattr(config.switch.settings, "event_measures", {}))
        columns += [c for c in table_columns(switch_problem or problem, switch_events) if c not in columns]
    for key in ("x", "y"):
        if config.plot[key] not in columns:
            checker.add("plot", key, config.plot[key], f"expected a column of this run's tables: {', '.join(columns)}")
    checker.raise_if_any()
    return Prepared(config, problem, guess, switch_problem, columns)


def _build(checker: Checker, section: str, kind, values: dict, key: str | None = None):
    from rodbvp.continuation.engine import ContinuationError

    try:
        return kind.build(values)
    except BUILDER_ERRORS + (ContinuationError,) as error:
        shown = {k: v for k, v in values.items() if v is not None}
        checker.add(section, key, shown if key else None, f"kind {kind.name!r} cannot be built: {error}")
        return None, None


__all__ = ["DEFAULT_OUTPUT_ROOT", "Prepared", "RunConfig", "SwitchConfig", "check_config", "load_config",
           "prepare", "read_toml"]
