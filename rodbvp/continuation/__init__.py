"""Pseudo-arclength continuation: settings, the step loop, special points, switching and
branch tables."""

from rodbvp.continuation.branch import (
    BASE_COLUMNS,
    BranchWriter,
    load_solution,
    read_points,
    read_special_points,
)
from rodbvp.continuation.engine import Continuation, ContinuationError
from rodbvp.continuation.events import CONFIRM_RATIO, BranchPoint, DoubleKernel, Fold, UserEvent
from rodbvp.continuation.points import Branch, BranchScales, Point, SpecialPoint, Stop
from rodbvp.continuation.settings import ContinuationSettings, SettingsError

__all__ = ["BASE_COLUMNS", "CONFIRM_RATIO", "Branch", "BranchPoint", "BranchScales", "BranchWriter",
           "Continuation", "ContinuationError", "ContinuationSettings", "DoubleKernel", "Fold", "Point",
           "SettingsError", "SpecialPoint", "Stop", "UserEvent", "load_solution", "read_points",
           "read_special_points"]
