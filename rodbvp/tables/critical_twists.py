"""The critical-twist table: per family, mode, root and tilt, the paper's prediction beside
the toolkit's linearised value and the value located by continuation.

One row per (model, family, mode, root, alpha) with the columns of :data:`COLUMNS`:

* ``s3_paper``: the paper's formula (``ckappa0`` with the family's wavenumber condition,
  :mod:`rodbvp.exact.predictions`), both roots;
* ``s3_linearized``: the package's linearised problem about the exact helix
  (:func:`rodbvp.bvp.critical.critical_points_along`);
* ``s3_continuation``: a branch point located by continuation along the helix branch;
* ``f0, j0, nu0, h0``: the zeroth-order loads at the critical twist;
* ``rel_linearized``, ``rel_continuation``: relative differences from the paper.

Neither computed column uses the paper's formula: each located point is identified by its own
wavenumber and null mode (:mod:`rodbvp.tables.families`).  Families I and III come from problem
(a), family II from problem (b); the ``clamped`` and ``pinned`` rows (the mechanical supports)
carry the critical twists nearest zero on each side, ``mode`` counting outward and ``root``
the sign of s3.  Located points that are no family's are rows of family ``other``, with what
they are.  The independent continuations run through a ``concurrent.futures`` executor (a
local process pool by default).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from concurrent.futures import Executor

import numpy as np
import pandas as pd

from rodbvp.exact.predictions import ROOTS, critical_twist, wavenumber, zeroth_order_loads
from rodbvp.problems.helix_problems import FRAME_MIN_COS_ALPHA
from rodbvp.tables.families import FAMILY_PROBLEM, SUPPORTS, Located, ProblemRun, critical_twists_of
from rodbvp.workers import process_pool

#: The paper's grid of tilts (Figs. 2 and 4-6).
PAPER_ALPHAS = (np.pi / 64, np.pi / 8, np.pi / 4, 3 * np.pi / 8, np.pi / 2)
COLUMNS = ("model", "family", "mode", "root", "alpha", "rho", "chi3", "s3_paper", "s3_linearized",
           "s3_continuation", "rel_linearized", "rel_continuation", "f0", "j0", "nu0", "h0", "note")
#: The continuations go past the highest requested mode's wavenumber by this much (in 1/rho0),
#: so that its critical twist lies inside their range.
WAVENUMBER_MARGIN = 0.1
#: Bound of |s3| rho0 of the continuations (the modes tabulated lie well inside).
S3_LIMIT = 6.0
#: Critical twists per side tabulated for the mechanical supports.
SUPPORT_COUNT = 2
#: A computed value is the same critical twist as a prediction within this relative distance
#: (used only to say which family a support's critical twist coincides with).
COINCIDENCE_RTOL = 1e-6


def _tasks(families: Sequence[str], supports: Sequence[str], alphas: Sequence[float]) -> list[tuple[str, float, float]]:
    problems = sorted({FAMILY_PROBLEM[f] for f in families})
    tasks = []
    for alpha in alphas:
        for name in problems:
            # the force-axis problems are undefined at tau0 = 0 of the circle only when s3 = 0,
            # and on the straight line; both sides are problems of their own
            tasks += [(name, alpha, side) for side in (1.0, -1.0)]
        for support in supports:
            if np.cos(alpha) < FRAME_MIN_COS_ALPHA:
                continue  # the frame helices are singular at every twist there (their rows say so)
            tasks += [(support, alpha, side) for side in (1.0, -1.0)]
    return tasks


def _run(task: tuple, radius: float, chi3: float, limit: float) -> ProblemRun:
    name, alpha, side = task
    return critical_twists_of(name, alpha, side, radius, chi3, wavenumber_limit=limit, s3_limit=S3_LIMIT / radius,
                              supports_count=SUPPORT_COUNT)


def critical_twist_runs(families: Sequence[str] = ("I", "II", "III"), modes: Iterable[int] = (1, 2, 3),
                        alphas: Iterable[float] = PAPER_ALPHAS, chi3: float = 2.0 / 3.0, radius: float = 1.0,
                        supports: Sequence[str] = (), executor: Executor | None = None) -> list[ProblemRun]:
    """The runs behind :func:`critical_twist_table` (every problem, tilt and side), through
    ``executor`` (default: a process pool on this machine's cores)."""
    modes = list(modes)
    length = 2 * np.pi * radius
    limit = max(wavenumber(f, max(modes), length) for f in families) + WAVENUMBER_MARGIN / radius if families else 0.0
    tasks = _tasks(families, supports, list(alphas))
    own = executor is None
    executor = process_pool() if own else executor
    try:
        futures = [executor.submit(_run, task, radius, chi3, limit) for task in tasks]
        return [future.result() for future in futures]
    finally:
        if own:
            executor.shutdown()


def _pick(located: list[Located], method: str, family: str, mode: int, root: str) -> Located | None:
    matches = [p for p in located if p.method == method and p.family == family and p.mode == mode and p.root == root]
    return matches[0] if matches else None


def _relative(value: float, reference: float) -> float:
    if not (np.isfinite(value) and np.isfinite(reference)) or reference == 0:
        return np.nan
    return (value - reference) / abs(reference)


def critical_twist_table(families: Sequence[str] = ("I", "II", "III"), modes: Iterable[int] = (1, 2, 3),
                         alphas: Iterable[float] = PAPER_ALPHAS, chi3: float = 2.0 / 3.0, radius: float = 1.0,
                         supports: Sequence[str] = (), executor: Executor | None = None,
                         runs: list[ProblemRun] | None = None) -> pd.DataFrame:
    """The critical-twist table (module docstring) as a DataFrame.

    Parameters
    ----------
    families : sequence of {'I', 'II', 'III'}
    modes : iterable of int
    alphas : iterable of float
        Tilts in (0, pi/2].
    chi3, radius : float
    supports : sequence of {'clamped', 'pinned'}
        Mechanical supports tabulated beside the families.
    executor : concurrent.futures.Executor, optional
        Where the independent continuations run (default: a local process pool).
    runs : list of ProblemRun, optional
        Runs already made (:func:`critical_twist_runs`), instead of computing them.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`COLUMNS`.
    """
    families = [f for f in families]
    unknown = set(families) - set(FAMILY_PROBLEM) | set(supports) - set(SUPPORTS)
    if unknown:
        raise ValueError(f"unknown families or supports {sorted(unknown)}: choose from "
                         f"{sorted(FAMILY_PROBLEM)} and {list(SUPPORTS)}")
    modes, alphas = list(modes), [float(a) for a in alphas]
    for alpha in alphas:
        if not 0.0 < alpha <= np.pi / 2:
            raise ValueError(f"alpha must lie in (0, pi/2] (alpha = 0 is the straight line, which carries no "
                             f"force and has no force axis), got {alpha}")
    if runs is None:
        runs = critical_twist_runs(families, modes, alphas, chi3, radius, supports, executor)
    rows = []
    length = 2 * np.pi * radius
    for alpha in alphas:
        located = [p for run in runs if run.alpha == alpha for p in run.located]
        used: set[int] = set()
        for family in families:
            for mode in modes:
                for root in ROOTS:
                    prediction = critical_twist(family, mode, root, alpha, radius, chi3, length)
                    row = _row("isotropic", family, mode, root, alpha, radius, chi3, prediction.s3, prediction.note)
                    notes = [prediction.note] if prediction.note else []
                    for method in ("linearized", "continuation"):
                        point = _pick(located, method, family, mode, root)
                        if point is not None:
                            used.add(id(point))
                            row[f"s3_{method}"] = point.s3
                            if point.note:
                                notes.append(f"{method}: {point.note}")
                        elif prediction.admissible and not prediction.force_free:
                            notes.append(f"no {method} critical point classified {family} n = {mode} ({root})")
                    _finish(row, notes, alpha, radius, chi3, length)
                    rows.append(row)
        for support in supports:
            for root, sign in (("+", 1.0), ("-", -1.0)):
                values = {m: sorted((p.s3 for p in located if p.method == m and p.problem == support
                                     and np.sign(p.s3) == sign), key=abs)
                          for m in ("linearized", "continuation")}
                for mode in range(1, SUPPORT_COUNT + 1):
                    row = _row("isotropic", support, mode, root, alpha, radius, chi3, np.nan, "")
                    for method, found in values.items():
                        if len(found) >= mode:
                            row[f"s3_{method}"] = found[mode - 1]
                    if np.cos(alpha) < FRAME_MIN_COS_ALPHA:
                        notes = ["not computed: at alpha = pi/2 the " + support + " helix is singular at every twist "
                                 "(" + ("the imposed rotation about the axis does not control the twist"
                                        if support == "pinned" else "its ends meet: a ring that can turn about the "
                                        "common end tangent; twisted_ring is Michell's problem") + ")"]
                    else:
                        notes = [_coincidence(row["s3_linearized"], families, modes, alpha, radius, chi3, length)]
                    _finish(row, [n for n in notes if n], alpha, radius, chi3, length)
                    rows.append(row)
        for point in located:
            if point.problem in SUPPORTS or id(point) in used or point.family:
                continue
            row = _row("isotropic", "other", 0, point.root, alpha, radius, chi3, np.nan, "")
            row[f"s3_{point.method}"] = point.s3
            _finish(row, [f"problem ({point.problem}), {point.method}: {point.note}"], alpha, radius, chi3, length)
            rows.append(row)
    return pd.DataFrame(rows, columns=list(COLUMNS))


def _row(model, family, mode, root, alpha, radius, chi3, s3_paper, note) -> dict:
    return {"model": model, "family": family, "mode": mode, "root": root, "alpha": alpha, "rho": radius,
            "chi3": chi3, "s3_paper": np.nan if s3_paper is None else s3_paper, "s3_linearized": np.nan,
            "s3_continuation": np.nan, "note": note}


def _finish(row: dict, notes: list[str], alpha: float, radius: float, chi3: float, length: float) -> None:
    row["rel_linearized"] = _relative(row["s3_linearized"], row["s3_paper"])
    row["rel_continuation"] = _relative(row["s3_continuation"], row["s3_paper"])
    s3 = next((row[c] for c in ("s3_paper", "s3_linearized", "s3_continuation") if np.isfinite(row[c])), np.nan)
    if np.isfinite(s3):
        loads = zeroth_order_loads(alpha, s3, radius, chi3, length)
        row.update({k: loads[k] for k in ("f0", "j0", "nu0", "h0")})
    else:
        row.update({k: np.nan for k in ("f0", "j0", "nu0", "h0")})
    row["note"] = "; ".join(dict.fromkeys(notes))


def _coincidence(value: float, families, modes, alpha, radius, chi3, length) -> str:
    """Which family's prediction a support's critical twist equals, if any."""
    if not np.isfinite(value):
        return "not found in range"
    for family in ("I", "II", "III"):
        for mode in modes:
            for root in ROOTS:
                s3 = critical_twist(family, mode, root, alpha, radius, chi3, length).s3
                if s3 is not None and abs(s3 - value) <= COINCIDENCE_RTOL * abs(value):
                    return f"equals family {family} n = {mode} ({root})"
    return ""


def to_markdown(table: pd.DataFrame, digits: int = 10) -> str:
    """A Markdown rendering of the table (alpha in units of pi, s3 to ``digits``)."""
    shown = table.copy()
    shown["alpha"] = [alpha_label(a) for a in shown["alpha"]]
    header = "| " + " | ".join(shown.columns) + " |"
    rule = "|" + "|".join("---" for _ in shown.columns) + "|"
    lines = [header, rule]
    for _, row in shown.iterrows():
        cells = []
        for column in shown.columns:
            value = row[column]
            if isinstance(value, float):
                cells.append("" if not np.isfinite(value) else
                             (f"{value:.1e}" if column.startswith("rel_") else f"{value:.{digits}g}"))
            else:
                cells.append(str(value))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def alpha_label(alpha: float, tex: bool = False) -> str:
    """A tilt as a fraction of pi when it is one with denominator <= 64 ("3pi/8", or
    the LaTeX "3\\pi/8" with ``tex``), else its value."""
    pi = r"\pi" if tex else "pi"
    for denominator in (1, 2, 4, 8, 16, 32, 64):
        numerator = alpha / np.pi * denominator
        if abs(numerator - round(numerator)) < 1e-12 and round(numerator) > 0:
            n = int(round(numerator))
            return f"{'' if n == 1 else n}{pi}/{denominator}" if denominator > 1 else f"{'' if n == 1 else n}{pi}"
    return f"{alpha:.6g}"
