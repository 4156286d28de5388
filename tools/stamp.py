"""The stamp a measurement tool puts on its figures: the commit (``+changes`` when the code it
measures differs from it), the date, the machine's cores and the command that made them."""

from __future__ import annotations

import datetime
import os
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MEASURED = ("pipeline", "configs", "robots")
"""The folders whose code and settings decide a figure: uncommitted changes there mark the stamp."""


def stamp(tool: str, argv: list[str]) -> dict:
    """``{"commit", "date", "cores", "command"}`` for ``python -m tools.<tool> <argv>``."""
    git = ["git", "-C", str(REPO)]
    commit = subprocess.run([*git, "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=False)
    dirty = subprocess.run([*git, "status", "--porcelain", *MEASURED], capture_output=True, text=True, check=False)
    return {
        "commit": commit.stdout.strip() + ("+changes" if dirty.stdout.strip() else ""),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "cores": os.cpu_count(),
        "command": " ".join([f"python -m tools.{tool}", *argv]),
    }
