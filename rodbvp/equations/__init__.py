"""The material-frame equilibrium equations: layouts of the states, the compiled system, rotations."""

from rodbvp import _lazy

__getattr__, __dir__, __all__ = _lazy(__name__, {
    "StateLayout": "rodbvp.equations.layout",
    "LayoutError": "rodbvp.equations.layout",
    "CORE_NAMES": "rodbvp.equations.layout",
    "PARAMETER_NAMES": "rodbvp.equations.layout",
    "RodEquations": "rodbvp.equations.system",
    "KernelArgs": "rodbvp.equations.system",
    "quaternion_product": "rodbvp.equations.rotations",
    "quaternion_about_z": "rodbvp.equations.rotations",
    "quaternion_from_matrix": "rodbvp.equations.rotations",
    "matrix_from_quaternion": "rodbvp.equations.rotations",
})
