"""Shapes of rods: the centreline of a solution in space, drawn beside the undeformed (trivial)
solution, dashed, with the axis as an arrow -- as the paper's Figs. 4-6 and 8-10 draw deformed
helices.

:func:`centreline` works for every layout: frame layouts carry the position (helical layouts
turned back into space), planar ones (x, z), cylindrical ones (phi, z) with the radius from the
first integrals (``eq:rhocyl``).  :func:`shapes_figure` takes solutions (e.g. from
:meth:`rodbvp.runs.runner.RunFolder.solution`), so the same function draws a buckled Greenhill
rod, a buckled ring or a deformed helix.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rodbvp.plots import FIGURE_DPI

#: Points along the rod at which shapes are drawn.
SHAPE_POINTS = 301
#: A reference curve is straight (its axis is its direction) when its second principal extent
#: is below this fraction of its first, and planar (its axis is the plane's normal) when its
#: third is below this fraction of its second.
FLATNESS = 0.05
#: Panel size (inches) of one 3D shape.
PANEL = 2.7
#: The view of 3D shapes (degrees): the axis upright, seen from slightly above.
VIEW_ELEVATION, VIEW_AZIMUTH = 18.0, -60.0


def centreline(solution, points: int = SHAPE_POINTS) -> np.ndarray:
    """The centreline (3, points) of a :class:`~rodbvp.bvp.solve.Solution`."""
    from rodbvp.bvp.shape import centreline as solution_centreline

    return solution_centreline(solution, np.linspace(-0.5, 0.5, points))


def trivial_centreline(solution, points: int = SHAPE_POINTS) -> np.ndarray | None:
    """The centreline of the problem's trivial solution at the solution's parameters (None when
    the problem knows none)."""
    from rodbvp.bvp.shape import positions

    problem = solution.problem
    if problem.trivial is None:
        return None
    t = np.linspace(-0.5, 0.5, points)
    trivial = problem.trivial(solution.parameters)
    nu = trivial.unknowns.get("nu", solution.nu)
    return positions(problem, trivial.states(t), solution.length * t, nu)


def auto_axis(curve: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centre, unit direction) of the axis of a straight curve (its direction), of a planar
    one (its normal) or otherwise z."""
    centre = curve.mean(axis=1)
    _, sigma, vt = np.linalg.svd((curve - centre[:, None]).T, full_matrices=False)
    if sigma[1] < FLATNESS * sigma[0]:
        direction = vt[0]
    elif sigma[2] < FLATNESS * sigma[1]:
        direction = vt[2]
    else:
        direction = np.array([0.0, 0.0, 1.0])
    if direction[np.argmax(np.abs(direction))] < 0:
        direction = -direction
    return centre, direction


def _upright(direction: np.ndarray) -> np.ndarray:
    """The rotation that turns the unit vector ``direction`` into z (Rodrigues)."""
    z = np.array([0.0, 0.0, 1.0])
    v, c = np.cross(direction, z), float(direction @ z)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + k + k @ k / (1.0 + c)


def _equal_3d(ax, curves: Sequence[np.ndarray]) -> None:
    data = np.hstack(curves)
    low, high = data.min(axis=1), data.max(axis=1)
    centre, half = (low + high) / 2, max((high - low).max() / 2, 1e-9)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))


def shapes_figure(solutions: Sequence, references: Sequence | None = None, labels: Sequence[str] | None = None,
                  axis: str | tuple | None = "auto", exaggerate: float = 1.0, title: str | None = None,
                  path: Path | str | None = None, planar: bool | None = None, columns: int | None = None):
    """The rods of ``solutions``, one panel each, beside the undeformed rod (dashed).

    Parameters
    ----------
    solutions : sequence of Solution or of arrays (3, m)
        Solutions with a centreline (:func:`~rodbvp.bvp.shape.has_centreline`), or centrelines already computed
        (a first-order shape, say; give their ``references`` then).
    references : sequence, optional
        One undeformed centreline (3, m) per solution, or None each; default: the problem's
        trivial solution at the same parameters (:func:`trivial_centreline`).
    labels : sequence of str, optional
        Panel titles.
    axis : "auto", (centre, direction) or None
        The arrow of the axis: "auto" from the reference (:func:`auto_axis`).
    exaggerate : float
        Draw reference + exaggerate * (shape - reference), as the paper does near a branch point.
    title : str, optional
    path : path, optional
        Save there.
    planar : bool, optional
        Draw in the (x, z) plane (default: for planar layouts).
    columns : int, optional
        Panels per row (default: all in one row, at most 4).

    Returns
    -------
    matplotlib.figure.Figure
    """
    return draw_shapes(shape_panels(solutions, references, labels, exaggerate, title, planar), axis, path, columns)


@dataclass
class ShapePanels:
    """What a shapes figure draws, computed: the centrelines (3, m) of its panels, the undeformed
    ones (or None), the panels' labels, whether it is drawn in the (x, z) plane, and its title.
    Drawing needs nothing else (:func:`draw_shapes`): not the solutions, nor their problem's
    compiled kernels, so that another process can draw it (:mod:`rodbvp.runs.figures`)."""

    curves: list[np.ndarray]
    references: list[np.ndarray | None]
    labels: list[str] | None
    planar: bool
    title: str | None = None


def shape_panels(solutions: Sequence, references: Sequence | None = None, labels: Sequence[str] | None = None,
                 exaggerate: float = 1.0, title: str | None = None, planar: bool | None = None) -> ShapePanels:
    """The :class:`ShapePanels` of :func:`shapes_figure` (its parameters)."""
    if len(solutions) == 0:
        raise ValueError("shapes_figure needs at least one solution")
    given = [isinstance(s, np.ndarray) for s in solutions]
    if planar is None:
        planar = not any(given) and all(s.problem.equations.layout.planar for s in solutions)
    curves = [np.asarray(s, dtype=float) if g else centreline(s) for s, g in zip(solutions, given)]
    if references is None:
        references = [None if g else trivial_centreline(s) for s, g in zip(solutions, given)]
    references = [None if r is None else np.asarray(r, dtype=float) for r in references]
    if exaggerate != 1.0:
        curves = [r + exaggerate * (c - r) if r is not None and r.shape == c.shape else c
                  for c, r in zip(curves, references)]
    return ShapePanels(curves, references, None if labels is None else list(labels), bool(planar), title)


def draw_shapes(panels: ShapePanels, axis: str | tuple | None = "auto", path: Path | str | None = None,
                columns: int | None = None):
    """Draw :class:`ShapePanels` (``axis``, ``path`` and ``columns`` as for :func:`shapes_figure`);
    returns the matplotlib Figure."""
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    curves, references, labels, title = panels.curves, panels.references, panels.labels, panels.title
    count = len(curves)
    if panels.planar:
        figure = Figure(figsize=(5.2, 4.0), layout="constrained")
        ax = figure.subplots()
        colours = colormaps["viridis"](np.linspace(0.0, 0.85, count))
        for i, (curve, colour) in enumerate(zip(curves, colours)):
            ax.plot(curve[0], curve[2], "-", color=colour, lw=1.8, label=labels[i] if labels else None)
        drawn = [r for r in references if r is not None]
        if drawn:
            ax.plot(drawn[0][0], drawn[0][2], "--", color="0.4", lw=1.2, label="undeformed")
        ax.set_aspect("equal")
        ax.set_xlabel("$x$ [length]")
        ax.set_ylabel("$z$ [length]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small", frameon=False, loc="upper left", bbox_to_anchor=(1.02, 1.0))
        if title:
            ax.set_title(title)
    else:
        columns = columns or min(count, 4)
        rows = int(np.ceil(count / columns))
        figure = Figure(figsize=(PANEL * columns, PANEL * rows + (0.4 if title else 0.0)), layout="constrained")
        for i, (curve, reference) in enumerate(zip(curves, references)):
            ax = figure.add_subplot(rows, columns, i + 1, projection="3d")
            centre, direction = None, None
            if axis is not None:
                centre, direction = auto_axis(reference if reference is not None else curve) if axis == "auto" \
                    else (np.asarray(axis[0], dtype=float), np.asarray(axis[1], dtype=float))
                # drawn upright: the axis vertical, through the origin
                turn = _upright(direction / np.linalg.norm(direction))
                curve = turn @ (curve - centre[:, None])
                reference = None if reference is None else turn @ (reference - centre[:, None])
            ax.plot(*curve, "-", color="black", lw=1.8)
            shown = [curve]
            if reference is not None:
                ax.plot(*reference, "--", color="0.35", lw=1.3)
                shown.append(reference)
            if direction is not None:
                extent = np.ptp(np.hstack(shown), axis=1).max()
                low = min(c[2].min() for c in shown) - 0.15 * extent
                high = max(c[2].max() for c in shown) + 0.15 * extent
                # beside the rod where the undeformed rod is the axis itself (a straight rod)
                on_axis = reference is not None and np.hypot(reference[0], reference[1]).max() < 0.01 * extent
                side = -0.3 * extent if on_axis else 0.0
                ax.quiver(side, 0.0, low, 0.0, 0.0, high - low, color="tab:red", lw=1.0, alpha=0.8,
                          arrow_length_ratio=0.06)
                shown.append(np.array([[side, side], [0.0, 0.0], [low, high]]))
            _equal_3d(ax, shown)
            ax.view_init(elev=VIEW_ELEVATION, azim=VIEW_AZIMUTH)
            ax.set_axis_off()
            if labels:
                ax.set_title(labels[i], fontsize="medium")
        if title:
            figure.suptitle(title)
    if path is not None:
        figure.savefig(path, dpi=FIGURE_DPI)
    return figure


def run_shapes(folder: Path | str, branch: int | None = None, count: int = 3, path: Path | str | None = None,
               exaggerate: float = 1.0):
    """The shapes at ``count`` points spread along a branch of a run folder (default: its last
    branch), labelled with the continuation parameter (:func:`run_shape_panels`)."""
    return draw_shapes(run_shape_panels(folder, branch, count, exaggerate), path=path)


def run_shape_panels(folder: Path | str, branch: int | None = None, count: int = 3,
                     exaggerate: float = 1.0) -> ShapePanels:
    """The :class:`ShapePanels` of :func:`run_shapes`."""
    from rodbvp.runs.columns import column
    from rodbvp.runs.runner import RunFolder

    run = RunFolder(folder)
    points = run.points
    branch = int(points["branch"].max()) if branch is None else branch
    rows = points[points["branch"] == branch].sort_values("point")
    fractions = np.arange(1, count + 1) / count
    picks = np.unique(np.clip((fractions * (len(rows) - 1)).round().astype(int), 0, len(rows) - 1))
    chosen = rows.iloc[picks]
    solutions = [run.solution(branch, int(p)) for p in chosen["point"]]
    symbol = column(run.parameter).symbol or run.parameter
    labels = [f"${symbol}$ = {v:.4g}" for v in chosen["value"]]
    return shape_panels(solutions, labels=labels, exaggerate=exaggerate,
                        title=f"{run.prepared.problem.name}: branch {branch}")


__all__ = ["ShapePanels", "auto_axis", "centreline", "draw_shapes", "run_shape_panels", "run_shapes",
           "shape_panels", "shapes_figure", "trivial_centreline"]
