"""The branch tables an output folder holds -- a run's, or a sweep's merged ones -- read on
demand (pandas DataFrames, :func:`rodbvp.continuation.branch.read_points`)."""

from __future__ import annotations

from pathlib import Path


class FolderTables:
    """``points`` and ``special`` of the tables in ``self.folder``."""

    folder: Path

    @property
    def points(self):
        from rodbvp.continuation.branch import read_points

        return read_points(self.folder)

    @property
    def special(self):
        from rodbvp.continuation.branch import read_special_points

        return read_special_points(self.folder)
