"""The registered objects: one YAML spec per object in ``objects/specs/``, built on demand.

Adding an object means adding ``objects/specs/<name>.yaml`` (see :mod:`.spec` for the format); the
registry is the folder's content, sorted by name. ``PAPER_OBJECTS`` are the five tools the paper
tests (its Figs. 12-22).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..settings import REPO_ROOT
from .asset import ObjectAsset
from .cache import build
from .spec import ObjectSpec, load_spec

OBJECTS_DIR = REPO_ROOT / "objects"
SPECS_DIR = OBJECTS_DIR / "specs"
BUILD_DIR = OBJECTS_DIR / "build"
SPEC_SUFFIX = ".yaml"

PAPER_OBJECTS = ("scissors_open", "scissors_closed", "scissors_curved", "pliers", "scalpel")


def names(specs_dir: Path = SPECS_DIR) -> tuple[str, ...]:
    """Registered object names, sorted."""
    return tuple(sorted(p.stem for p in specs_dir.glob(f"*{SPEC_SUFFIX}")))


def spec(name: str, specs_dir: Path = SPECS_DIR) -> ObjectSpec:
    """The validated spec of a registered object (``InputError`` if unknown or invalid)."""
    path = specs_dir / f"{name}{SPEC_SUFFIX}"
    if not path.is_file():
        known = ", ".join(names(specs_dir)) or "none"
        raise InputError(f"unknown object {name!r} (registered: {known})")
    return load_spec(path)


def get(name: str, specs_dir: Path = SPECS_DIR, build_root: Path = BUILD_DIR) -> ObjectAsset:
    """The built asset of a registered object, building it if its cache is missing or stale."""
    asset, _ = build(spec(name, specs_dir), build_root)
    return asset
