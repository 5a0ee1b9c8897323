"""Tables of critical twists per family, mode, root and tilt (``rodbvp table``)."""

from rodbvp.tables.critical_twists import PAPER_ALPHAS, critical_twist_runs, critical_twist_table, to_markdown

__all__ = ["PAPER_ALPHAS", "critical_twist_runs", "critical_twist_table", "to_markdown"]
