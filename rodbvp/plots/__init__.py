"""Figures (matplotlib): bifurcation diagrams, shapes of rods, the helix loads of the paper."""

from rodbvp import _lazy

#: Resolution (dots per inch) of every saved figure: 780 x 570 pixels for a bifurcation diagram.
FIGURE_DPI = 150

__getattr__, __dir__, __all__ = _lazy(__name__, {
    "bifurcation_diagram": "rodbvp.plots.diagrams",
    "centreline": "rodbvp.plots.shapes",
    "trivial_centreline": "rodbvp.plots.shapes",
    "shapes_figure": "rodbvp.plots.shapes",
    "run_shapes": "rodbvp.plots.shapes",
    "has_centreline": "rodbvp.bvp.shape",
    "helix_loads_figure": "rodbvp.plots.loads",
    "helices_figure": "rodbvp.plots.loads",
    "regenerate": "rodbvp.plots.paper",
})
