"""Provenance of figures and reports: the jumpbot version and the git commit of its source."""

from __future__ import annotations

from functools import cache

__all__ = ["provenance", "stamp_figure"]


@cache
def provenance() -> str:
    """'jumpbot 0.1.0, commit 1a2b3c4d5e6f' (the commit only in a git checkout)."""
    from .. import __version__
    from ..outputs import git_commit

    commit = git_commit()
    return f"jumpbot {__version__}" + (f", commit {commit[:12]}" if commit else "")


def stamp_figure(fig, extra: str = "") -> None:
    """Write the provenance (and ``extra``, e.g. the robot) small in the figure's corner.

    A figure with constrained layout keeps a strip at the bottom for it; with
    ``tight_layout`` call ``fig.tight_layout(rect=(0, 0.03, 1, 1))``.
    """
    text = provenance() + (f"; {extra}" if extra else "")
    engine = fig.get_layout_engine()
    if engine is not None and type(engine).__name__ == "ConstrainedLayoutEngine":
        engine.set(rect=(0, 0.03, 1, 0.97))  # keep a strip at the bottom for the stamp
    fig.text(0.995, 0.004, text, ha="right", va="bottom", fontsize=6.5, color="0.4")
