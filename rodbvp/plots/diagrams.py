"""Bifurcation diagrams from branch tables.

Axes in physical names and units (:mod:`rodbvp.runs.columns`), one line per branch (a switched
branch starts at its BP, so the lines join there), the special points marked, and a legend of
only what is drawn.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from matplotlib.figure import Figure
import pandas as pd

from rodbvp.plots import FIGURE_DPI

#: Marker, colour and legend text per special-point type (EPs are drawn small and unlabelled
#: in the legend only where a branch ends on one).
MARKERS = {
    "BP": ("o", "tab:red", "branch point (BP)"),
    "LP": ("s", "tab:green", "fold (LP)"),
    "UZ": ("^", "tab:purple", "user event (UZ)"),
    "EP": ("x", "0.3", "end point (EP)"),
}
#: Line colours of the branches, in order.
BRANCH_COLOURS = ("black", "tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink",
                  "tab:olive", "tab:cyan")
#: Figure size (inches) of a single diagram: readable at a journal's column width.
DIAGRAM_SIZE = (5.2, 3.8)


def bifurcation_diagram(points: pd.DataFrame, x: str = "value", y: str = "amplitude",
                        special: pd.DataFrame | None = None, origins: Mapping[int, tuple[int, int]] | None = None,
                        parameter: str | None = None, title: str | None = None, ax=None,
                        path: Path | str | None = None, xlabel: str | None = None, ylabel: str | None = None):
    """Draw the branches of a run table (``points.csv``) in the plane (x, y).

    Parameters
    ----------
    points : DataFrame
        Rows of points.csv (every branch), or of ``Branch.frame``.
    x, y : str
        Columns for the axes (``value`` is the continuation parameter).
    special : DataFrame, optional
        Rows of special_points.csv: their located points are marked (default: the typed rows
        of ``points``).
    origins : mapping, optional
        branch -> (parent branch, BP label), for the legend.
    parameter : str, optional
        The continuation parameter (default: the ``parameter`` column).
    title : str, optional
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).
    path : path, optional
        Save there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from rodbvp.runs.columns import axis_label

    if parameter is None and "parameter" in points and len(points):
        parameter = str(points["parameter"].iloc[0])
    figure = None
    if ax is None:
        figure = Figure(figsize=DIAGRAM_SIZE, layout="constrained")
        ax = figure.subplots()
    else:
        figure = ax.figure
    origins = dict(origins or {})
    for i, (branch, rows) in enumerate(points.groupby("branch", sort=True)):
        rows = rows.sort_values("point")
        label = f"branch {branch}"
        if branch in origins:
            # a switched branch's first point is its BP
            label += f" (from the BP at {float(rows[x].iloc[0]):.5g})" if x == "value" else \
                f" (from BP label {origins[branch][1]})"
        ax.plot(rows[x], rows[y], "-", lw=1.4, color=BRANCH_COLOURS[i % len(BRANCH_COLOURS)], label=label, zorder=2)
    marks = special if special is not None else points[points["type"] != ""]
    if marks is not None and len(marks):
        marks = marks[marks["point"].astype(str) != ""]
        if "status" in marks:
            marks = marks[marks["status"].isin(["located", ""])]
    drawn = set()
    for kind, (marker, colour, text) in MARKERS.items():
        rows = marks[marks["type"] == kind] if marks is not None and len(marks) else marks
        if rows is None or not len(rows):
            continue
        rows = rows[pd.to_numeric(rows[x], errors="coerce").notna() & pd.to_numeric(rows[y], errors="coerce").notna()]
        if not len(rows):
            continue
        size = 5 if kind == "EP" else 7
        ax.plot(pd.to_numeric(rows[x]), pd.to_numeric(rows[y]), marker, color=colour, ms=size,
                mfc="none" if kind != "EP" else colour, mew=1.4, ls="none", label=text, zorder=3)
        drawn.add(kind)
    ax.set_xlabel(xlabel or axis_label(x, parameter))
    ax.set_ylabel(ylabel or axis_label(y, parameter))
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", frameon=False)
    if path is not None:
        figure.savefig(path, dpi=FIGURE_DPI)
    return figure


__all__ = ["BRANCH_COLOURS", "MARKERS", "bifurcation_diagram"]
