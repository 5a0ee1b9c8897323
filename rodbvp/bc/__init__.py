"""End conditions: composable rows (``clamped("start") + sliding("end")``), compiled into one
table with its Jacobian per problem."""

from rodbvp import _lazy

__getattr__, __dir__, __all__ = _lazy(__name__, {
    "Condition": "rodbvp.bc.conditions",
    "Linear": "rodbvp.bc.conditions",
    "END_INDEX": "rodbvp.bc.conditions",
    "AXES": "rodbvp.bc.conditions",
    "IDENTITY": "rodbvp.bc.conditions",
    "scaled": "rodbvp.bc.conditions",
    "value": "rodbvp.bc.conditions",
    "difference": "rodbvp.bc.conditions",
    "hold_parameter": "rodbvp.bc.conditions",
    "axial_twist": "rodbvp.bc.conditions",
    "intrinsic_torque": "rodbvp.bc.conditions",
    "force_magnitude": "rodbvp.bc.conditions",
    "axial_torque": "rodbvp.bc.conditions",
    "radius": "rodbvp.bc.conditions",
    "radial_rate": "rodbvp.bc.conditions",
    "quaternion_norm": "rodbvp.bc.conditions",
    "orientation": "rodbvp.bc.conditions",
    "end_rotation": "rodbvp.bc.conditions",
    "rotation_about_axis": "rodbvp.bc.conditions",
    "position": "rodbvp.bc.conditions",
    "spatial_force": "rodbvp.bc.conditions",
    "spatial_torque": "rodbvp.bc.conditions",
    "planar_force": "rodbvp.bc.conditions",
    "compressive_load": "rodbvp.bc.conditions",
    "clamped": "rodbvp.bc.conditions",
    "sliding": "rodbvp.bc.conditions",
    "pinned": "rodbvp.bc.conditions",
    "free": "rodbvp.bc.conditions",
    "closed": "rodbvp.bc.conditions",
    "Kind": "rodbvp.bc.kernels",
})
