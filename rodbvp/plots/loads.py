"""The zeroth-order loads of the deformed helices against the tilt, as in the paper's Figs. 7
(isotropic rods) and 11 (slightly anisotropic rods), and the helices of Fig. 2.

For each family and mode the critical twist s3(alpha) (:mod:`rodbvp.exact.predictions`, the
'+' root as the paper draws it, or '-') fixes the helix, whose loads are closed forms
(:class:`~rodbvp.exact.helix.Helix`): the scaled force rho0^2 f0, torque rho0 j0, intrinsic
tension rho0^2 nu0 and energy rho0 h0 / pi (the paper's scaling: its line and circle values
(rho0 Q)^2/chi3 and 1 - 1/chi3 + (rho0 Q)^2/chi3).  Pure bending (s3 = 0) is dashed.  Branch
points located by continuation are drawn over the curves (their loads at the located twist).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from matplotlib.figure import Figure
import numpy as np

from rodbvp.plots import FIGURE_DPI

#: The families and modes of Figs. 7 and 11.
PAPER_MODES: dict[str, tuple[int, ...]] = {"I": (1, 2), "II": (1, 3), "III": (1, 2)}
#: Colour per family (the paper's black, gray, light gray, made distinguishable in colour).
FAMILY_COLOURS = {"I": "black", "II": "tab:blue", "III": "tab:orange"}
#: Line style of the lower and the upper mode of a family.
MODE_STYLES = ("-", "-.")
#: The four panels: key, axis label.
PANELS = (
    ("f0", r"scaled force $\rho_0^2 f_0$"),
    ("j0", r"scaled torque $\rho_0 j_0$"),
    ("nu0", r"scaled intrinsic tension $\rho_0^2 \nu_0$"),
    ("h0", r"scaled energy $\rho_0 h_0 / \pi$"),
)
#: Samples of alpha in [0, pi/2].
ALPHA_SAMPLES = 361


def scaled_loads(alpha: float, s3: float, radius: float = 1.0, chi3: float = 2.0 / 3.0) -> dict[str, float]:
    """rho0^2 f0, rho0 j0, rho0^2 nu0 and rho0 h0 / pi of the helix (L = 2 pi rho0)."""
    from rodbvp.exact.helix import Helix

    helix = Helix(alpha=float(alpha), radius=radius, chi3=chi3, s3=float(s3))
    return {"f0": radius ** 2 * helix.force, "j0": radius * helix.axial_torque, "nu0": radius ** 2 * helix.tension,
            "h0": radius * helix.energy() / np.pi}


def family_curve(family: str, mode: int, alphas: np.ndarray, root: str = "+", radius: float = 1.0,
                 chi3: float = 2.0 / 3.0, anisotropic: bool = False) -> dict[str, np.ndarray]:
    """s3 and the scaled loads along alpha for one family and mode (NaN where no root)."""
    from rodbvp.exact.predictions import anisotropic_critical_twist, critical_twist

    out = {key: np.full(alphas.size, np.nan) for key in ("s3", *dict(PANELS))}
    for i, alpha in enumerate(alphas):
        twist = (anisotropic_critical_twist(family, mode, root, alpha, radius, chi3) if anisotropic
                 else critical_twist(family, mode, root, alpha, radius, chi3))
        if twist.s3 is None:
            continue
        out["s3"][i] = twist.s3
        for key, value in scaled_loads(alpha, twist.s3, radius, chi3).items():
            out[key][i] = value
    return out


def helix_loads_figure(modes: Mapping[str, Sequence[int]] = PAPER_MODES, root: str = "+",
                       chi3: float = 2.0 / 3.0, radius: float = 1.0, anisotropic: bool = False,
                       located=None, alphas: np.ndarray | None = None, title: str | None = None,
                       path: Path | str | None = None):
    """Figs. 7 / 11: the four scaled loads against alpha per family and mode.

    Parameters
    ----------
    modes : mapping
        family -> modes to draw.
    root : {'+', '-'}
        The root of ``ckappa0`` (the sign of q for ``anisotropic``).
    chi3, radius : float
    anisotropic : bool
        The slightly anisotropic rod's twists (Fig. 11) instead of the isotropic ones (Fig. 7).
    located : DataFrame, optional
        Branch points found by continuation: columns ``alpha``, ``s3``, ``family`` (and ``mode``);
        drawn as markers at their loads.
    alphas : array, optional
        Tilts to draw the curves at (default 0 .. pi/2).
    title : str, optional
    path : path, optional
        Save there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    alphas = np.linspace(0.0, np.pi / 2, ALPHA_SAMPLES) if alphas is None else np.asarray(alphas, dtype=float)
    figure = Figure(figsize=(8.6, 6.6), layout="constrained")
    axes = figure.subplots(2, 2, sharex=True)
    bending = {key: np.array([scaled_loads(a, 0.0, radius, chi3)[key] for a in alphas]) for key, _ in PANELS}
    for ax, (key, label) in zip(axes.flat, PANELS):
        ax.plot(alphas, bending[key], "--", color="0.45", lw=1.2, label="pure bending ($s_3 = 0$)")
        for family, family_modes in modes.items():
            for m, mode in enumerate(family_modes):
                curve = family_curve(family, mode, alphas, root, radius, chi3, anisotropic)
                ax.plot(alphas, curve[key], MODE_STYLES[m % len(MODE_STYLES)], color=FAMILY_COLOURS[family], lw=1.5,
                        label=f"family {family}, n = {mode}")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.set_xticks(np.pi * np.array([0, 1, 2, 3, 4]) / 8)
        ax.set_xticklabels(["0", r"$\pi/8$", r"$\pi/4$", r"$3\pi/8$", r"$\pi/2$"])
    if located is not None and len(located):
        for family, rows in located.groupby("family"):
            values = [scaled_loads(a, s, radius, chi3) for a, s in zip(rows["alpha"], rows["s3"])]
            for ax, (key, _) in zip(axes.flat, PANELS):
                ax.plot(rows["alpha"], [v[key] for v in values], "o", color=FAMILY_COLOURS.get(family, "tab:red"),
                        mfc="none", ms=6, mew=1.3, label=f"located by continuation ({family})")
    for ax in axes[1]:
        ax.set_xlabel(r"tilt $\alpha$")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    figure.legend(unique.values(), unique.keys(), loc="outside lower center", ncol=3, fontsize="small", frameon=False)
    rod = "a slightly anisotropic rod" if anisotropic else "an isotropic rod"
    which = f"q {'>' if root == '+' else '<'} 0" if anisotropic else f"root {root}"
    figure.suptitle(title or f"Deformed helices of {rod}: zeroth-order loads "
                             f"($L = 2\\pi\\rho_0$, $\\chi_3 = {chi3:.3g}$, {which})")
    if path is not None:
        figure.savefig(path, dpi=FIGURE_DPI)
    return figure


def critical_twist_figure(modes: Mapping[str, Sequence[int]] = PAPER_MODES, chi3: float = 2.0 / 3.0,
                          radius: float = 1.0, located=None, path: Path | str | None = None):
    """rho0 s3 at the critical twists against alpha, both roots, with the located BPs."""
    alphas = np.linspace(0.0, np.pi / 2, ALPHA_SAMPLES)
    figure = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = figure.subplots()
    tau0 = np.sin(2 * alphas) / 2
    ax.plot(alphas, tau0 * radius, ":", color="0.4", lw=1.2, label=r"$s_3 = \tau_0$ (no force)")
    for family, family_modes in modes.items():
        for m, mode in enumerate(family_modes):
            for root, width in (("+", 1.6), ("-", 0.9)):
                curve = family_curve(family, mode, alphas, root, radius, chi3)
                ax.plot(alphas, radius * curve["s3"], MODE_STYLES[m % len(MODE_STYLES)], color=FAMILY_COLOURS[family],
                        lw=width, label=f"family {family}, n = {mode}" if root == "+" else None)
    if located is not None and len(located):
        for family, rows in located.groupby("family"):
            ax.plot(rows["alpha"], radius * rows["s3"], "o", color=FAMILY_COLOURS.get(family, "tab:red"), mfc="none",
                    ms=6, mew=1.3, label=f"located by continuation ({family})")
    ax.set_xticks(np.pi * np.array([0, 1, 2, 3, 4]) / 8)
    ax.set_xticklabels(["0", r"$\pi/8$", r"$\pi/4$", r"$3\pi/8$", r"$\pi/2$"])
    ax.set_xlabel(r"tilt $\alpha$")
    ax.set_ylabel(r"critical twist $\rho_0 s_3$ (thick: + root, thin: − root)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="x-small", frameon=False, ncol=2)
    ax.set_title(f"Critical twists of the three families ($\\chi_3 = {chi3:.3g}$, $L = 2\\pi\\rho_0$)")
    if path is not None:
        figure.savefig(path, dpi=FIGURE_DPI)
    return figure


def helices_figure(alphas: Sequence[float] = tuple(np.pi * np.arange(5) / 8), radius: float = 1.0,
                   path: Path | str | None = None):
    """Helices of length 2 pi rho0 at several tilts with their axis (the paper's Fig. 2)."""
    from rodbvp.exact.helix import Helix
    from rodbvp.plots.shapes import _equal_3d

    figure = Figure(figsize=(2.3 * len(alphas), 2.8), layout="constrained")
    names = {0: "0", 1: r"\pi/8", 2: r"\pi/4", 3: r"3\pi/8", 4: r"\pi/2"}
    for i, alpha in enumerate(alphas):
        ax = figure.add_subplot(1, len(alphas), i + 1, projection="3d")
        helix = Helix(alpha=float(alpha), radius=radius)
        s = np.linspace(-np.pi * radius, np.pi * radius, 400)
        curve = helix.position(s) if alpha > 0 else np.vstack([np.zeros(s.size), np.zeros(s.size), s])
        ax.plot(*curve, color="black", lw=1.8)
        half = max(np.ptp(curve[2]) / 2, radius) * 1.25
        ax.quiver(0, 0, -half, 0, 0, 2 * half, color="tab:red", lw=1.2, arrow_length_ratio=0.08)
        _equal_3d(ax, [curve, np.array([[0, 0], [0, 0], [-half, half]])])
        ax.set_axis_off()
        k = round(float(alpha) / (np.pi / 8))
        label = names.get(k, f"{alpha:.3g}") if abs(k * np.pi / 8 - alpha) < 1e-12 else f"{alpha:.3g}"
        ax.set_title(rf"$\alpha = {label}$")
    figure.suptitle(r"Helices of length $L = 2\pi\rho_0$; the arrow is the helical axis")
    if path is not None:
        figure.savefig(path, dpi=FIGURE_DPI)
    return figure


__all__ = ["FAMILY_COLOURS", "PAPER_MODES", "critical_twist_figure", "family_curve", "helices_figure",
           "helix_loads_figure", "scaled_loads"]
