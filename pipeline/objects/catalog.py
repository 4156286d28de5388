"""The registered objects: one YAML spec per object in the shipped ``objects/specs/``, built on demand.

Adding an object means adding ``objects/specs/<name>.yaml`` (see :mod:`.spec` for the format); the
registry is the folder's content, sorted by name. ``PAPER_OBJECTS`` are the five tools the paper
tests (its Figs. 12-22).
"""

from __future__ import annotations

from pathlib import Path

from .. import resources
from ..errors import InputError
from .asset import ObjectAsset
from .cache import build
from .spec import ObjectSpec, load_spec

SPEC_SUFFIX = ".yaml"

PAPER_OBJECTS = ("scissors_open", "scissors_closed", "scissors_curved", "pliers", "scalpel")


def specs_dir() -> Path:
    """The shipped ``objects/specs/`` (:mod:`pipeline.resources`)."""
    return resources.data_path("objects", "specs")


def build_dir() -> Path:
    """Where generated object files are cached (:func:`pipeline.resources.cache_root`)."""
    return resources.cache_root()


def names(specs: Path | None = None) -> tuple[str, ...]:
    """Registered object names (the specs in ``specs``, default :func:`specs_dir`), sorted."""
    return tuple(sorted(p.stem for p in (specs or specs_dir()).glob(f"*{SPEC_SUFFIX}")))


def spec(name: str, specs: Path | None = None) -> ObjectSpec:
    """The validated spec of a registered object (``InputError`` if unknown or invalid)."""
    specs = specs or specs_dir()
    path = specs / f"{name}{SPEC_SUFFIX}"
    if not path.is_file():
        known = ", ".join(names(specs)) or "none"
        raise InputError(f"unknown object {name!r} (registered: {known})")
    return load_spec(path)


def get(name: str, specs: Path | None = None, build_root: Path | None = None) -> ObjectAsset:
    """The built asset of a registered object, building it if its cache is missing or stale."""
    asset, _ = build(spec(name, specs), build_root or build_dir())
    return asset
