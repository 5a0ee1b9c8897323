"""Observers of a continuation: what is told, as it happens, to whoever watches a branch.

An observer gets every accepted or located point with its table row, every special point
that has no solution (not located, not confirmed) with its row, every warning, and the end
of a branch (pacopy's ``callback``, PyElastica's ``make_callback``).  The branch tables on
disk (:class:`~rodbvp.continuation.branch.BranchWriter`) and a progress display are
observers; a user's own (a live plot, a logger) is a subclass of :class:`Observer`.
"""

from __future__ import annotations


class Observer:
    """Does nothing; override what you need."""

    def started(self, branch) -> None:
        """A branch starts (its first point follows)."""

    def point(self, branch, point, row: dict) -> None:
        """A point was accepted or located (``point.type`` says which kind, if special)."""

    def special(self, branch, special, row: dict) -> None:
        """A special point without a solution: detected but not located, or not confirmed."""

    def marked(self, branch, point, row: dict) -> None:
        """A stored point was labelled after the fact (the EP of a branch that ran out of steps)."""

    def warning(self, branch, message: str) -> None:
        """Something went wrong that did not stop the branch."""

    def finished(self, branch) -> None:
        """The branch ended (``branch.stop`` says why)."""


class ProgressBar(Observer):
    """A tqdm bar per branch: steps, the parameter, ds and the special points found so far;
    warnings are printed above it as they happen."""

    def __init__(self, total: int) -> None:
        self.total = total
        self._bar = None
        self._found: list[str] = []

    def started(self, branch) -> None:
        from tqdm.auto import tqdm

        self._found = []
        self._bar = tqdm(total=self.total, desc=f"branch {branch.id}", leave=True, dynamic_ncols=True)

    def point(self, branch, point, row: dict) -> None:
        if self._bar is None:
            return
        if point.type in ("LP", "BP", "UZ"):
            self._found.append(f"{point.type} {point.parameter:.8g}")
        else:
            self._bar.update(1)
        self._bar.set_postfix_str(f"{branch.parameter} = {point.parameter:.6g}, ds = {point.ds:.3g}"
                                  + (f"; {', '.join(self._found)}" if self._found else ""))

    def warning(self, branch, message: str) -> None:
        if self._bar is not None:
            self._bar.write(f"warning (branch {branch.id}): {message}")

    def finished(self, branch) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
