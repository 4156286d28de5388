"""Measured robot descriptions, cached on disk (:func:`pipeline.resources.robot_cache_root`).

Composing a robot's URDF and measuring its gripper needs yourdfpy, and through it trimesh and
scipy: about 0.9 s of imports, more than a whole pick cycle. An entry keeps what
:func:`pipeline.robot.description.load_description` made of them (the composed URDF text, its
joints, the gripper's geometry) as JSON, under a key that covers everything the result depends
on:

- the spec's values and the folder ``package://`` resolves to;
- the arm's URDF file, byte for byte;
- the source of the modules that compose and measure (this package's), so that a change to the
  measuring code can never be served a stale entry.

An entry also records the size and modification time of every mesh file its URDF names; a mesh
that changed or went missing makes the entry stale. Entries are written atomically (safe with
parallel workers); an unreadable or unwritable cache is no error, only a slower start.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any

from ..resources import robot_cache_root

FORMAT = 1
"""Entry layout version, part of every key."""

SOURCES = (
    "description.py",
    "description_cache.py",
    "urdf_files.py",
    "gripper.py",
    "jaw_gripper.py",
    "link_shapes.py",
    "parallel_gripper.py",
    "spec.py",
    "urdf_elements.py",
    "../resources.py",
)
"""The modules (of this package) whose code shapes an entry."""

_MESH_FILE = re.compile(r'filename="([^"]+)"')


def key(spec_json: str, root: Path, urdf_path: Path) -> str:
    """The entry key (sha256 hex) of a spec (its JSON), its ``package://`` root and its URDF file."""
    h = hashlib.sha256(f"{FORMAT}\n{spec_json}\n{root}\n".encode())
    h.update(Path(urdf_path).read_bytes())
    here = Path(__file__).parent
    for name in SOURCES:
        h.update((here / name).read_bytes())
    return h.hexdigest()


def _path(k: str) -> Path:
    return robot_cache_root() / f"{k[:24]}.json"


def mesh_stats(urdf_xml: str) -> dict[str, list[int]]:
    """Size and modification time (ns) of every mesh file ``urdf_xml`` names (OSError if one is gone)."""
    out = {}
    for name in sorted(set(_MESH_FILE.findall(urdf_xml))):
        st = os.stat(name)
        out[name] = [st.st_size, st.st_mtime_ns]
    return out


def read(k: str) -> dict[str, Any] | None:
    """The entry stored under ``k``, or None (absent, unreadable, another key, or a mesh changed)."""
    try:
        with open(_path(k), encoding="utf-8") as f:
            stored = json.load(f)
        if stored.get("key") != k or mesh_stats(stored["entry"]["urdf_xml"]) != stored["meshes"]:
            return None
        entry: dict[str, Any] = stored["entry"]
        return entry
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None


def write(k: str, entry: dict[str, Any]) -> None:
    """Store ``entry`` under ``k``, atomically; a cache that cannot be written is skipped."""
    path = _path(k)
    with contextlib.suppress(OSError):
        path.parent.mkdir(parents=True, exist_ok=True)
        stored = {"key": k, "meshes": mesh_stats(entry["urdf_xml"]), "entry": entry}
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(stored, f)
            os.replace(tmp, path)
        finally:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)


__all__ = ["key", "mesh_stats", "read", "write"]
