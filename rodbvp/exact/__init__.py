"""Exact solutions (the twisted helix) and the paper's linearised predictions."""

from rodbvp import _lazy

__getattr__, __dir__, __all__ = _lazy(__name__, {
    "Helix": "rodbvp.exact.helix",
    "HelixGeometryError": "rodbvp.exact.helix",
}, optional={
    "FAMILIES": "rodbvp.exact.predictions",
    "ROOTS": "rodbvp.exact.predictions",
    "CriticalTwist": "rodbvp.exact.predictions",
    "AnisotropicCriticalTwist": "rodbvp.exact.predictions",
    "tan_roots": "rodbvp.exact.predictions",
    "wavenumber": "rodbvp.exact.predictions",
    "critical_twist": "rodbvp.exact.predictions",
    "critical_twists": "rodbvp.exact.predictions",
    "zeroth_order_loads": "rodbvp.exact.predictions",
    "anisotropic_critical_twist": "rodbvp.exact.predictions",
    "anisotropic_resonances": "rodbvp.exact.predictions",
})
