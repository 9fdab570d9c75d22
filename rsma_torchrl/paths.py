"""Path checks shared by the places that create directories from user input (the DP cache, a run directory)."""

from __future__ import annotations

from pathlib import Path


def blocking_file(directory: str | Path) -> Path | None:
    """The first of ``directory`` and its parents that exists but is not a directory (so no directory can be made
    there), None when there is none."""
    directory = Path(directory)
    return next((p for p in (directory, *directory.parents) if p.exists() and not p.is_dir()), None)
