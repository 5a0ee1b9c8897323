"""The config schema of ``rodbvp run``: sections, keys, their types and ranges, checked before
any computation.

A small declarative schema (no third-party library): each key is a :class:`Key` with a
:class:`ValueType` that checks and normalises one TOML value and says in words what it allows.
The same declarations produce the error messages (file, section, key, value, what is allowed),
the reference page ``docs/CONFIG.md`` (:func:`reference_markdown`, so the page cannot drift
from the checks) and the ``rodbvp kinds`` listing.

Why our own and not a library: the checks that matter here are physical ranges that depend on
the problem kind (``length > 0``, ``0 < end_distance < length``, bounds that contain the start
of the continuation parameter, a BP number that exists), the messages must name the TOML file,
section and key in the user's terms, and the same table must print as documentation.  pydantic
or jsonschema would add a dependency and still need all three written by hand on top; TOML
parsing itself is :mod:`tomllib`, in the standard library.

>>> NUMBER.check(0.5)
0.5
>>> POSITIVE.check("0.5")
Traceback (most recent call last):
...
rodbvp.runs.schema.Invalid: a positive finite number, got a string
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import MISSING, dataclass, fields

#: Marks a key without a default (it must be given).
REQUIRED = object()


class ConfigError(ValueError):
    """A config that cannot be run; the message names the file, the section, the key, the
    value and what is allowed (one line per problem found)."""

    def __init__(self, message: str, problems: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.problems = list(problems) or [message]


class Invalid(ValueError):
    """One value that a :class:`ValueType` refuses; the message says what is allowed."""


def toml_repr(value) -> str:
    """A value as it would be written in TOML (for messages)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace('"', '\\"') + '"'
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_repr(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k} = {toml_repr(v)}" for k, v in value.items()) + "}"
    return repr(value)


def _kind_of(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, Mapping):
        return "a table"
    return type(value).__name__


# -- value types ------------------------------------------------------------------------------
class ValueType:
    """Checks and normalises one TOML value; ``allowed`` says in words what passes."""

    allowed = "any value"

    def check(self, value):
        return value

    def refuse(self, value, why: str | None = None):
        detail = why if why is not None else f"got {_kind_of(value)}"
        raise Invalid(f"{self.allowed}, {detail}")


@dataclass(frozen=True)
class Number(ValueType):
    """A real number (TOML integer or float), finite unless ``infinite`` allows +-inf, within
    optional limits; ``integer`` asks for a whole number."""

    lower: float | None = None
    upper: float | None = None
    lower_open: bool = False
    upper_open: bool = False
    integer: bool = False
    infinite: bool = False
    words: str = ""

    @property
    def allowed(self) -> str:
        if self.words:
            return self.words
        what = "a whole number" if self.integer else ("a number" if self.infinite else "a finite number")
        limits = []
        if self.lower is not None:
            limits.append(f"{'>' if self.lower_open else '>='} {self.lower:g}")
        if self.upper is not None:
            limits.append(f"{'<' if self.upper_open else '<='} {self.upper:g}")
        return what + (" " + " and ".join(limits) if limits else "")

    def check(self, value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.refuse(value)
        if self.integer:
            if isinstance(value, float):
                self.refuse(value, f"got {toml_repr(value)}")
            number = int(value)
        else:
            number = float(value)
            if math.isnan(number) or (math.isinf(number) and not self.infinite):
                self.refuse(value, f"got {toml_repr(value)}")
        if self.lower is not None and (number < self.lower or (self.lower_open and number == self.lower)):
            self.refuse(value, f"got {toml_repr(value)}")
        if self.upper is not None and (number > self.upper or (self.upper_open and number == self.upper)):
            self.refuse(value, f"got {toml_repr(value)}")
        return number


@dataclass(frozen=True)
class Boolean(ValueType):
    allowed = "true or false"

    def check(self, value):
        if not isinstance(value, bool):
            self.refuse(value, f"got {toml_repr(value)}")
        return value


@dataclass(frozen=True)
class Text(ValueType):
    """A non-empty string."""

    allowed = "a non-empty string"

    def check(self, value):
        if not isinstance(value, str) or not value.strip():
            self.refuse(value, f"got {toml_repr(value)}")
        return value


@dataclass(frozen=True)
class Choice(ValueType):
    """One of a fixed set of values."""

    options: tuple = ()

    @property
    def allowed(self) -> str:
        return "one of " + ", ".join(toml_repr(o) for o in self.options)

    def check(self, value):
        for option in self.options:
            if type(value) is type(option) and value == option:
                return value
            if isinstance(option, float) and isinstance(value, int) and not isinstance(value, bool) \
                    and float(value) == option:
                return option
        self.refuse(value, f"got {toml_repr(value)}")


@dataclass(frozen=True)
class Interval(ValueType):
    """[lower, upper] with lower < upper; each a number, +-inf allowed (no limit)."""

    allowed = "a list [lower, upper] of two numbers with lower < upper (inf and -inf allowed)"

    def check(self, value):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            self.refuse(value, f"got {toml_repr(value)}")
        ends = []
        for end in value:
            if isinstance(end, bool) or not isinstance(end, (int, float)) or math.isnan(end):
                self.refuse(value, f"got {toml_repr(value)}")
            ends.append(float(end))
        if not ends[0] < ends[1]:
            self.refuse(value, f"got {toml_repr(value)}")
        return tuple(ends)


@dataclass(frozen=True)
class Senses(ValueType):
    allowed = "a non-empty list of 1 and/or -1 (the senses along the bifurcation direction)"

    def check(self, value):
        if not isinstance(value, (list, tuple)) or not value:
            self.refuse(value, f"got {toml_repr(value)}")
        out = []
        for sense in value:
            if isinstance(sense, bool) or not isinstance(sense, (int, float)) or float(sense) not in (1.0, -1.0):
                self.refuse(value, f"got {toml_repr(value)}")
            out.append(float(sense))
        if len(set(out)) != len(out):
            self.refuse(value, "got a sense twice")
        return tuple(out)


@dataclass(frozen=True)
class BranchPoints(ValueType):
    allowed = ('"all", or a non-empty list of BP numbers of branch 1 (1 = its first located BP, '
               "in the order they were found)")

    def check(self, value):
        if value == "all":
            return value
        if not isinstance(value, (list, tuple)) or not value:
            self.refuse(value, f"got {toml_repr(value)}")
        for number in value:
            if isinstance(number, bool) or not isinstance(number, int) or number < 1:
                self.refuse(value, f"got {toml_repr(value)}")
        if len(set(value)) != len(value):
            self.refuse(value, "got a BP number twice")
        return tuple(int(v) for v in value)


@dataclass(frozen=True)
class Subset(ValueType):
    """A list of distinct values out of a fixed set (possibly empty)."""

    options: tuple = ()

    @property
    def allowed(self) -> str:
        return "a list of " + ", ".join(toml_repr(o) for o in self.options) + " (each at most once)"

    def check(self, value):
        if not isinstance(value, (list, tuple)) or any(v not in self.options for v in value) \
                or len(set(value)) != len(value):
            self.refuse(value, f"got {toml_repr(value)}")
        return tuple(value)


@dataclass(frozen=True)
class Table(ValueType):
    allowed = "a table of keys and values"

    def check(self, value):
        if not isinstance(value, Mapping):
            self.refuse(value, f"got {toml_repr(value)}")
        return dict(value)


NUMBER = Number()
POSITIVE = Number(lower=0.0, lower_open=True, words="a positive finite number")
WHOLE = Number(lower=1, integer=True)
NODES = Number(lower=5, integer=True, words="a whole number of mesh nodes >= 5")


@dataclass(frozen=True)
class Key:
    """One config key: its type, default and meaning."""

    name: str
    type: ValueType
    doc: str
    default: object = REQUIRED

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def default_text(self) -> str:
        if self.required:
            return "required"
        if self.default is None:
            return "-"
        if callable(self.default):
            return getattr(self.default, "__doc__", "") or "computed"
        return toml_repr(self.default)


@dataclass(frozen=True)
class Section:
    """A config section: its keys, and whether it must be present."""

    name: str
    doc: str
    keys: tuple[Key, ...] = ()
    required: bool = False

    def key(self, name: str) -> Key | None:
        return next((k for k in self.keys if k.name == name), None)


class Checker:
    """Collects the problems of one config file, each in the form
    ``FILE: [section] key = value: what is allowed``."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.problems: list[str] = []

    def add(self, section: str, key: str | None, value, allowed: str) -> None:
        where = f"[{section}]" + (f" {key} = {toml_repr(value)}" if key is not None else "")
        self.problems.append(f"{self.source}: {where}: {allowed}")

    def value(self, section: str, key: Key, table: Mapping, fallback=None):
        """The checked value of ``key`` in ``table`` (its default when absent)."""
        if key.name not in table:
            if key.required:
                self.add(section, None, None, f"the key {key.name!r} is required ({key.type.allowed}: {key.doc})")
                return fallback
            return key.default
        try:
            return key.type.check(table[key.name])
        except Invalid as error:
            self.add(section, key.name, table[key.name], f"expected {error}")
            return fallback

    def unknown(self, section: str, table: Mapping, allowed: Sequence[str], hint: str = "") -> None:
        for name in table:
            if name not in allowed:
                self.add(section, name, table[name],
                         f"unknown key; allowed: {', '.join(allowed)}" + (f" ({hint})" if hint else ""))

    def raise_if_any(self) -> None:
        if self.problems:
            count = len(self.problems)
            head = "" if count == 1 else f"{count} problems in the config:\n"
            raise ConfigError(head + "\n".join(self.problems), self.problems)


# -- the continuation settings as config keys ---------------------------------------------------
#: The meaning of each ContinuationSettings field in a config (its type comes from here; the
#: dataclass checks the relations between fields, e.g. ds_min <= ds <= ds_max).
SETTING_KEYS: dict[str, tuple[ValueType, str]] = {
    "ds": (POSITIVE, "first step (arclength in the branch's scaled coordinates)"),
    "ds_min": (POSITIVE, "smallest step: a branch whose step falls below it ends (DS_MIN)"),
    "ds_max": (POSITIVE, "largest step"),
    "max_steps": (WHOLE, "steps of the branch at most (MAX_STEPS ends it with an EP)"),
    "bounds": (Interval(), "the parameter range; a branch ends at a bound with a located EP. "
                           "It must contain the start of the continuation parameter"),
    "tol": (POSITIVE, "collocation tolerance of solve_bvp: the first corrector's and the loosest (with "
                      "adapt_tol = false: every corrector's)"),
    "locate_tol": (POSITIVE, "tolerance of the correctors that locate special points (default: the tightest of "
                             "the segment's points' and tol)"),
    "accuracy": (POSITIVE, "relative error of the loads, the end states and the parameters of every point "
                           "(the `error` column): the tolerance is chosen along the branch to meet it"),
    "adapt_tol": (Boolean(), "choose the tolerance from each point's estimated error to meet `accuracy` "
                             "(false: `tol` throughout)"),
    "max_nodes": (Number(lower=5, integer=True), "mesh nodes at most"),
    "grow": (Number(lower=1.0, lower_open=True, words="a finite number > 1"), "step growth after an easy step"),
    "shrink": (Number(lower=0.0, upper=1.0, lower_open=True, upper_open=True, words="a number in (0, 1)"),
               "step reduction after a failed step"),
    "easy_iterations": (Number(lower=0, integer=True), "corrector iterations at or below which the step grows"),
    "max_turn": (Number(lower=0.0, upper=math.pi / 2, lower_open=True, upper_open=True,
                        words="a number in (0, pi/2)"),
                 "largest turn of the tangent in one step (rad); larger is rejected as a jump"),
    "detect_folds": (Boolean(), "locate folds (LP)"),
    "detect_branch_points": (Boolean(), "locate simple branch points (BP, sign change of det)"),
    "detect_double_kernels": (Boolean(), "locate symmetry-induced double kernels (BP, minimum of sigma_min)"),
    "stay_on_trivial": (Boolean(), "hold the branch to the problem's trivial branch (helices, straight rods, "
                                   "rings): its correctors are the closed-form solutions, checked; steps that "
                                   "leave it are rejected"),
    "variational_steps": (WHOLE, "Runge-Kutta steps (even, >= 4) of the linearised problem at the first point, "
                                 "the located points and switching"),
    "detection_steps": (WHOLE, "Runge-Kutta steps (even, >= 4) of the linearised problem at the accepted points "
                               "(their test functions bracket special points)"),
    "stop_at": (Subset(("LP", "BP")), "end the branch at its first located special point of these types"),
    "contact_thickness": (POSITIVE, "the rod's thickness: self-contact is located (the event column `contact`, "
                                    "the gap less the thickness) and ends the branch (default: not watched)"),
    "max_displacement": (POSITIVE, "end the branch once the centreline is this far from the trivial solution "
                                   "(the `displacement` column; problems that know their trivial branch)"),
}
#: Settings fields a config cannot set: callables, and the names of user events (which only the
#: Python API defines).
NOT_IN_CONFIGS = ("events", "stop_when", "terminal_events")


def setting_keys() -> tuple[Key, ...]:
    """The config keys of :class:`~rodbvp.continuation.settings.ContinuationSettings`, with its
    defaults (a field not described above gets a type from its default)."""
    from rodbvp.continuation.settings import ContinuationSettings

    keys = []
    for item in fields(ContinuationSettings):
        if item.name in NOT_IN_CONFIGS:
            continue
        default = item.default if item.default is not MISSING else None
        kind, doc = SETTING_KEYS.get(item.name, (None, "see rodbvp.continuation.ContinuationSettings"))
        if kind is None:
            kind = Boolean() if isinstance(default, bool) else (
                Number(integer=True) if isinstance(default, int) else NUMBER)
        if isinstance(default, tuple):
            default = list(default)
        keys.append(Key(item.name, kind, doc, None if default is None else default))
    return tuple(keys)


# -- the sections ------------------------------------------------------------------------------
RUN = Section("run", "What the run is called and where it writes.", (
    Key("name", Text(), "the run's name (summary, figure titles)", None),
    Key("output", Text(), "output folder when --out is not given (default runs/NAME)", None),
))
PLOT_COLUMNS_DOC = "a column of points.csv (see Output columns)"
PLOT = Section("plot", "The run's bifurcation diagram (bifurcation.png).", (
    Key("x", Text(), f"horizontal axis: {PLOT_COLUMNS_DOC}", "value"),
    Key("y", Text(), f"vertical axis: {PLOT_COLUMNS_DOC}", "amplitude"),
    Key("shapes", Boolean(), "also draw shapes.png: the rod at points of the last branch beside the "
                             "trivial solution (for problems with a centreline)", True),
))
SWITCH_OWN = (
    Key("at", BranchPoints(), "the located BPs of branch 1 to switch at; a number that does not exist "
                              "is an error as soon as branch 1 ends (before any switching)", [1]),
    Key("senses", Senses(), "the senses along the bifurcation direction (oriented with its largest "
                            "scaled component positive); one new branch each", [1.0]),
    Key("problem", Table(), "builder arguments changed on the new branches (keys of the [problem] "
                            "kind, e.g. {fix_rotation = true}); the kind cannot change", None),
)


def continuation_section() -> Section:
    own = (
        Key("parameter", Text(), "the held parameter to continue in (the kind's continuation parameters)"),
        Key("direction", Choice((1.0, -1.0)), "the sense of the parameter at the start", 1.0),
    )
    return Section("continuation", "The continuation of branch 1 (keys of ContinuationSettings).",
                   own + setting_keys(), required=True)


def switch_section() -> Section:
    overrides = tuple(Key(k.name, k.type, "as in [continuation] (default: its value there)", None)
                      for k in setting_keys())
    return Section("switch", "Optional: branch switching at the BPs of branch 1.", SWITCH_OWN + overrides)


def problem_section() -> Section:
    from rodbvp.runs.problems import KINDS

    return Section("problem", "The problem: `kind` and that kind's parameters (see Problem kinds).",
                   (Key("kind", Choice(tuple(KINDS)), "the problem kind"),), required=True)


SWEEP_DOC = ("Sweep configs only (`rodbvp sweep`): sub-tables [sweep.problem], [sweep.continuation], "
             "[sweep.switch] map keys of those sections to lists of values; every combination is one "
             "independent run.")


def sections() -> tuple[Section, ...]:
    return (RUN, problem_section(), continuation_section(), switch_section(), PLOT)


# -- the reference page --------------------------------------------------------------------------
def _table(rows: Sequence[Sequence[str]], header: Sequence[str]) -> list[str]:
    def cell(text: str) -> str:
        return str(text).replace("|", "\\|").replace("\n", " ")

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return lines


def reference_markdown() -> str:
    """The text of docs/CONFIG.md: every section and key, every problem kind, the output files
    and columns (regenerate with ``rodbvp reference > docs/CONFIG.md``)."""
    from rodbvp.runs.columns import COLUMNS, OUTPUT_FILES
    from rodbvp.runs.problems import KINDS

    out = ["# Run configs, problem kinds and output columns", "",
           "<!-- generated by `rodbvp reference > docs/CONFIG.md` from rodbvp/runs/schema.py, "
           "rodbvp/runs/problems.py and rodbvp/runs/columns.py; a test checks it is current -->", "",
           "`rodbvp run CONFIG.toml --out DIR` runs a scripted continuation: branch 1 from the start "
           "given by `[problem]`, continued as `[continuation]` says, then optionally the branches "
           "switched at its branch points (`[switch]`).  The config is checked whole before anything is "
           "computed: every problem is reported with the file, the section, the key, the value and what "
           "is allowed, and the run exits with status 2.", "",
           "```toml",
           "[run]",
           'name = "greenhill_clamped"',
           "",
           "[problem]",
           'kind = "greenhill"',
           'support = "clamped"',
           "twist = 1.0",
           "",
           "[continuation]",
           'parameter = "twist"',
           "ds = 0.5",
           "max_steps = 80",
           "bounds = [0.0, 10.0]",
           "",
           "[switch]",
           "at = [1]",
           "problem = {fix_rotation = true}",
           "```", "",
           "Numbers are TOML integers or floats; `nan` is never allowed and `inf` only in `bounds`.  "
           "A folder that already holds a run is refused unless `--resume` (continue it: the "
           "unfinished branch, then every pending switch) or `--overwrite` (start again) is given.", ""]
    for section in sections():
        out += [f"## [{section.name}]" + (" (required)" if section.required else ""), "", section.doc, ""]
        if section.name == "problem":
            out += ["`kind` picks one of the problem kinds below; the other keys are that kind's "
                    "parameters.", ""]
            continue
        out += _table([(f"`{k.name}`", k.type.allowed, k.default_text(), k.doc) for k in section.keys],
                      ("key", "allowed", "default", "meaning"))
        out.append("")
    out += ["## [sweep]", "", SWEEP_DOC, "",
            "```toml", "[sweep.problem]", "alpha = [0.3927, 0.7854]", "chi3 = [0.5, 0.6667, 1.0]", "```", "",
            "The runs go through a `concurrent.futures.Executor` (a local process pool by default, any "
            "executor from the Python API, e.g. a dask.distributed client's).  Each run writes its own "
            "folder `DIR/runs/NNNN/`; `DIR/points.csv` and `DIR/special_points.csv` merge their tables "
            "with the swept values as leading columns, and `DIR/sweep.csv` lists every run with its "
            "status (a failed run is reported there and the others are kept).", ""]
    out += ["## Problem kinds", "", "`rodbvp kinds` prints this list.", ""]
    for kind in KINDS.values():
        out += [f"### `{kind.name}`", "", kind.summary, "",
                f"Continuation parameters: {kind.continuation_text}.  Layout: {kind.layout}.  "
                f"Prediction: {kind.prediction_text}", ""]
        out += _table([(f"`{k.name}`", k.type.allowed, k.default_text(), k.doc) for k in kind.keys],
                      ("key", "allowed", "default", "meaning"))
        out.append("")
    out += ["## Output files", ""]
    out += _table([(f"`{name}`", text) for name, text in OUTPUT_FILES], ("file", "contents"))
    out += ["", "## Output columns", "",
            "One row per point in `points.csv` (`special_points.csv` has the same columns, one row per "
            "special point).  All quantities are scaled by the bending stiffness k (B): forces by k/length², "
            "moments and intrinsic torques by k/length, energies by k/length; lengths are in the units of "
            "the config's lengths.  A kind's own parameters (e.g. `P`, `twist`, `M`, `s3`) follow `L`; user "
            "events add one column each.", ""]
    out += _table([(f"`{c.name}`", f"${c.symbol}$" if c.symbol else "", c.unit, c.description)
                   for c in COLUMNS.values()], ("column", "symbol", "unit", "meaning"))
    out.append("")
    return "\n".join(out)


def check_table(checker: Checker, section: str, table: Mapping, keys: Sequence[Key],
                extra: Sequence[str] = ()) -> dict:
    """The checked values of every key of ``keys`` in ``table`` (defaults filled in), unknown
    keys reported; ``extra`` names keys handled elsewhere."""
    checker.unknown(section, table, [k.name for k in keys] + list(extra))
    return {k.name: checker.value(section, k, table) for k in keys}


__all__ = ["REQUIRED", "Boolean", "BranchPoints", "Subset", "Checker", "Choice", "ConfigError", "Interval", "Invalid",
           "Key", "Number", "Section", "Senses", "Table", "Text", "ValueType", "check_table",
           "reference_markdown", "sections", "setting_keys", "toml_repr"]
