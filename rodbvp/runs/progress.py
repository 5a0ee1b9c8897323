"""What a run shows while it works: per branch its steps, the parameter, ds and the special
points found so far; warnings as they happen; how each branch ended.

On a terminal a tqdm bar per branch (stderr) carries the steps, the parameter and ds, with the
special points, warnings and branch ends written above it; elsewhere (a log, CI, a pipe) the
same events are plain lines, without the per-step noise.  ``rodbvp run --quiet`` uses none.
"""

from __future__ import annotations

import sys

from rodbvp.continuation.observers import Observer

#: Special-point types worth a line of their own (the EP of every branch start is not).
REPORTED = ("LP", "BP", "UZ")


class RunProgress(Observer):
    """Progress of the branches of a run (:mod:`this module's <rodbvp.runs.progress>` docstring)."""

    def __init__(self, stream=None, bar: bool | None = None) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.bar = bool(getattr(self.stream, "isatty", lambda: False)()) if bar is None else bar
        self._expected: dict[int, tuple[int, int, str]] = {}
        self._tqdm = None
        self._found: list[str] = []

    def expect(self, branch: int, total: int, done: int = 0, what: str = "") -> None:
        """The next start of ``branch``: ``total`` steps at most, ``done`` of them already done."""
        self._expected[branch] = (total, done, what)

    def _write(self, text: str) -> None:
        if self._tqdm is not None:
            self._tqdm.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def started(self, branch) -> None:
        total, done, what = self._expected.get(branch.id, (None, 0, ""))
        self._found = []
        origin = f" from BP label {branch.origin[1]} of branch {branch.origin[0]}" if branch.origin else ""
        resumed = f", resumed after step {done}" if done else ""
        if self.bar:
            from tqdm.auto import tqdm

            self._tqdm = tqdm(total=total, initial=done, desc=f"branch {branch.id}", file=self.stream,
                              leave=True, dynamic_ncols=True, unit="step")
        self._write(f"branch {branch.id}{origin}{what}: continuing in {branch.parameter}{resumed}")

    def point(self, branch, point, row: dict) -> None:
        if point.type in REPORTED:
            kernel = f" (kernel dimension {point.kernel_dimension})" if point.type == "BP" else ""
            self._found.append(f"{point.type} {point.parameter:.8g}")
            self._write(f"  branch {branch.id}: {point.type} at {branch.parameter} = {point.parameter:.10g}{kernel}")
        elif self._tqdm is not None and not point.type:
            self._tqdm.update(1)
        if self._tqdm is not None:
            found = f"; {', '.join(self._found[-4:])}" if self._found else ""
            self._tqdm.set_postfix_str(f"{branch.parameter} = {point.parameter:.6g}, ds = {point.ds:.3g}{found}",
                                       refresh=False)

    def special(self, branch, special, row: dict) -> None:
        self._found.append(f"{special.kind}? {special.value:.6g}")

    def warning(self, branch, message: str) -> None:
        self._write(f"  warning (branch {branch.id}): {message}")

    def finished(self, branch) -> None:
        if self._tqdm is not None:
            self._tqdm.close()
            self._tqdm = None
        points = branch.offset + len(branch.points)
        total = self._expected.get(branch.id, (None,))[0]
        self._write(f"branch {branch.id}: {points} points; {stop_reason(branch, total) or 'stopped'}")


def stop_reason(branch, max_steps: int | None = None) -> str:
    """The branch's stop as a sentence, with the branch's own ``max_steps`` (a resumed branch
    is continued with the steps it has left, and its engine only knows those)."""
    from rodbvp.continuation.points import Stop

    if branch.stop is Stop.MAX_STEPS and max_steps is not None and branch.points:
        return f"{Stop.MAX_STEPS.value}: max_steps = {max_steps} at {branch.parameter} = " \
               f"{branch.points[-1].parameter:.10g}"
    return branch.stop_reason


__all__ = ["RunProgress", "stop_reason"]
