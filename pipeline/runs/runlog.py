"""Run folders and what goes in them: ``logs/<UTC time>_<object>_<seed>/``.

Everything is written atomically (:mod:`pipeline.atomic`): ``report.json`` last, so a folder with a
report is a complete run.
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import os
import platform
import re
from pathlib import Path
from typing import Any

from .. import atomic

LOGS_SUBDIR = "logs"
DISTRIBUTION = "pickdemo"


def utc_stamp(now: _dt.datetime | None = None) -> str:
    """``20261212T210455Z``: sortable, filesystem-safe UTC time."""
    now = now or _dt.datetime.now(_dt.timezone.utc)
    return now.strftime("%Y%m%dT%H%M%SZ")


def logs_dir() -> Path:
    """``logs/`` of the current directory: where runs go unless ``--out`` says otherwise."""
    return Path.cwd() / LOGS_SUBDIR


def run_dir(object_name: str, seed: int, root: Path | None = None) -> Path:
    """A new, unique run folder ``<root>/<UTC time>_<object>_<seed>`` (created)."""
    base = (root or logs_dir()) / f"{utc_stamp()}_{atomic.safe_name(object_name, 'object')}_{seed}"
    os.makedirs(base.parent, exist_ok=True)
    path, k = base, 1
    while True:  # mkdir itself decides: two runs starting in the same second get different folders
        try:
            path.mkdir()
            return path
        except FileExistsError:
            k += 1
            path = base.with_name(f"{base.name}-{k}")


def package_versions() -> dict[str, str]:
    """Installed versions of this package and of what it requires (from its own metadata), and Python's."""
    out = {"python": platform.python_version()}
    try:
        requires = importlib.metadata.requires(DISTRIBUTION) or []
    except importlib.metadata.PackageNotFoundError:
        requires = []
    names = [re.split(r"[\s<>=!~;\[]", r, maxsplit=1)[0] for r in requires if "extra ==" not in r]
    for name in [DISTRIBUTION, *names]:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            pass
    return out


def write_report(folder: Path, report: dict[str, Any]) -> Path:
    """Atomically write ``report.json`` into ``folder``."""
    return atomic.write_json(Path(folder) / "report.json", report)
