"""Energy models, lowered to one polynomial representation with compiled torques and their
derivatives."""

from rodbvp import _lazy

__getattr__, __dir__, __all__ = _lazy(__name__, {
    "EnergyModel": "rodbvp.energy.models",
    "EnergyModelError": "rodbvp.energy.models",
    "MODELS": "rodbvp.energy.models",
    "isotropic_kirchhoff": "rodbvp.energy.models",
    "anisotropic_kirchhoff": "rodbvp.energy.models",
    "bend_twist_coupling": "rodbvp.energy.models",
    "isotropic_cubic": "rodbvp.energy.models",
    "isotropic_quartic": "rodbvp.energy.models",
    "anisotropic_cubic": "rodbvp.energy.models",
    "anisotropic_quartic": "rodbvp.energy.models",
    "model_from_config": "rodbvp.energy.models",
})
