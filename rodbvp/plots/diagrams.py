"""Bifurcation diagrams from branch tables."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

#: Marker per special-point type.
MARKERS = {"BP": ("o", "tab:red"), "LP": ("s", "tab:green"), "UZ": ("^", "tab:purple"), "EP": ("x", "k")}


def bifurcation_diagram(points: pd.DataFrame, x: str = "value", y: str = "amplitude",
                        xlabel: str | None = None, path: Path | str | None = None):
    """One line per branch, special points marked; saved to ``path`` when given."""
    figure, axes = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for branch, rows in points.groupby("branch"):
        rows = rows.sort_values("point")
        axes.plot(rows[x], rows[y], "-", lw=1.2, label=f"branch {branch}")
        for kind, (marker, colour) in MARKERS.items():
            marked = rows[rows["type"] == kind]
            if len(marked):
                axes.plot(marked[x], marked[y], marker, color=colour, ms=6, mfc="none")
    for kind, (marker, colour) in MARKERS.items():
        axes.plot([], [], marker, color=colour, mfc="none", label=kind)
    axes.set_xlabel(xlabel or x)
    axes.set_ylabel(y)
    axes.legend(fontsize="small")
    axes.grid(alpha=0.3)
    if path is not None:
        figure.savefig(path, dpi=120)
        plt.close(figure)
    return figure
