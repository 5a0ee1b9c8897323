"""The classical problems and the paper's: builders returning (problem, guess)."""

from rodbvp import _lazy

__getattr__, __dir__, __all__ = _lazy(__name__, {
    "greenhill": "rodbvp.problems.straight_rod",
    "elastica_pinned": "rodbvp.problems.straight_rod",
    "clamped_strip": "rodbvp.problems.straight_rod",
    "elastica_load": "rodbvp.problems.straight_rod",
    "elastica_end_rotation": "rodbvp.problems.straight_rod",
    "straight_twisted_state": "rodbvp.problems.straight_rod",
    "force_axis_problem": "rodbvp.problems.helix_problems",
    "clamped_helix": "rodbvp.problems.helix_problems",
    "pinned_helix": "rodbvp.problems.helix_problems",
    "twisted_ring": "rodbvp.problems.helix_problems",
    "FORCE_AXIS_KINDS": "rodbvp.problems.helix_problems",
})
