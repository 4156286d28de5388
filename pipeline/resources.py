"""Where the shipped data lives: the default config, the robot descriptions, the object specs and images.

The checkout's top-level ``configs/``, ``robots/`` and ``objects/`` are the one place this data is
edited. A wheel carries a copy as package data under ``pipeline/_data/`` (``setup.py`` copies it at
build time with :func:`copy_shipped`), found through :mod:`importlib.resources`; a checkout (an
editable install, the tests) reads the top-level folders. Code never builds these paths itself: it
asks :func:`data_path`.

Files a user brings (``--config``, ``--object PATH``, meshes, URDFs) are given by path and read from
there. Output goes to the current directory's ``logs/`` unless ``--out`` says otherwise
(:mod:`pipeline.runs.runlog`). Generated object files are a cache (:func:`cache_root`).

This module uses the standard library only: ``setup.py`` loads it by file path at build time.
"""

from __future__ import annotations

import functools
import importlib.metadata
import os
import re
import shutil
from importlib import resources
from pathlib import Path, PurePosixPath

PACKAGE = "pipeline"
DATA_SUBDIR = "_data"
"""Folder of the package data inside an installed ``pipeline`` package."""

SHIPPED: dict[str, tuple[str, ...]] = {
    "configs": ("*.yaml",),
    "robots": ("*.yaml",),
    "objects": ("README.md", "specs/*.yaml", "images/*.png", "examples/*.urdf"),
}
"""Top-level folder -> the glob patterns (relative to it) of the files that ship; nothing else does
(``objects/build/``, the cache of generated files, stays behind)."""

MARKER = ("configs", "default.yaml")
"""A file every data root holds."""

CACHE_ENV = "PICKDEMO_CACHE_DIR"
"""Environment variable naming the folder for generated files (overrides :func:`cache_root` and
:func:`robot_cache_root`)."""

_CHECKOUT = Path(__file__).resolve().parent.parent


class DataNotFound(RuntimeError):
    """Neither package data nor a checkout's data folders were found (a broken install)."""


def packaged_root() -> Path | None:
    """``pipeline/_data`` of the installed package when it holds the data (a wheel), else None."""
    root = resources.files(PACKAGE).joinpath(DATA_SUBDIR)
    if not isinstance(root, Path):  # a zipped install: PyBullet and OpenCV need real files
        return None
    return root if root.joinpath(*MARKER).is_file() else None


def in_checkout() -> bool:
    """True when the data is read from a source checkout rather than from package data."""
    return packaged_root() is None and _CHECKOUT.joinpath(*MARKER).is_file()


def data_root() -> Path:
    """The folder holding ``configs/``, ``robots/`` and ``objects/``: package data if the installed
    package carries it, else the checkout's top level.

    Raises:
        DataNotFound: neither holds ``configs/default.yaml``.
    """
    packaged = packaged_root()
    if packaged is not None:
        return packaged
    if _CHECKOUT.joinpath(*MARKER).is_file():
        return _CHECKOUT
    raise DataNotFound(
        f"pickdemo's data ({'/'.join(MARKER)}) is missing from {resources.files(PACKAGE)}: reinstall the package"
    )


def data_path(*parts: str) -> Path:
    """A shipped file or folder, e.g. ``data_path("configs", "default.yaml")`` (it may not exist:
    callers report a missing file in their own terms)."""
    return data_root().joinpath(*parts)


ROBOTS_DIR = "robots"
"""Folder of the shipped robot specs (``--robot NAME`` reads ``robots/NAME.yaml``)."""


def shipped_robots() -> list[str]:
    """Names of the shipped robot specs (``robots/*.yaml``), sorted."""
    return sorted(p.stem for p in data_path(ROBOTS_DIR).glob("*.yaml"))


def locate(path: str | Path) -> Path:
    """A path from a config value: absolute as given; relative, the shipped file of that name if
    there is one (``robots/panda.yaml``), else the file relative to the current directory (a user's)."""
    p = Path(path).expanduser()
    if p.is_absolute():
        return p
    shipped = data_path(*p.parts)
    return shipped if shipped.exists() else Path.cwd() / p


def user_or_shipped(path: str | Path) -> Path:
    """A file the user names (``--config``, ``--object``, an image): as given if it exists there;
    else, for a relative path, the shipped file of that name (``objects/images/pliers.png``,
    ``configs/default.yaml``) if there is one; else as given (its reader says it is missing)."""
    p = Path(path).expanduser()
    if p.exists() or p.is_absolute():
        return p
    shipped = data_path(*p.parts)
    return shipped if shipped.exists() else p


def cache_root() -> Path:
    """Folder for generated object files (meshes, URDFs), cached by content hash.

    ``$PICKDEMO_CACHE_DIR`` if set; in a checkout ``objects/build/`` (git-ignored, beside the specs);
    for an installed package the user cache (``$XDG_CACHE_HOME/pickdemo``, default
    ``~/.cache/pickdemo``), since site-packages is not the program's to write.
    """
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env).expanduser()
    if in_checkout():
        return _CHECKOUT / "objects" / "build"
    return _user_cache()


def robot_cache_root() -> Path:
    """Folder for measured robot descriptions (:mod:`pipeline.robot.description_cache`).

    ``$PICKDEMO_CACHE_DIR/robots`` if set; in a checkout ``robots/build/`` (git-ignored, beside the
    specs); for an installed package ``robots/`` in the user cache.
    """
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env).expanduser() / "robots"
    if in_checkout():
        return _CHECKOUT / "robots" / "build"
    return _user_cache() / "robots"


def _user_cache() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pickdemo"


# --- files inside installed distributions (robot descriptions and their meshes) -----------------------

PACKAGE_URI = "package://"
"""A ROS package URI, ``package://<package>/<path>``."""
_DIST_REF = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*[A-Za-z0-9]):(?!//)(.+)$")
"""``<distribution>:<path>``: a file inside an installed pip distribution (two characters at least
before the colon, so a Windows drive letter is no distribution)."""
SHARE_PREFIXES = (("cmeel.prefix", "share"), ("share",), ())
"""Where a distribution keeps a package's folder ``<name>/``, tried in turn: a cmeel prefix's
``share/`` (example-robot-data, Pinocchio), a data-files ``share/``, or its top level."""


def split_installed(ref: str) -> tuple[str, str] | None:
    """``package://<pkg>/<path>`` or ``<distribution>:<path>`` -> (name, path); None for a plain path."""
    if ref.startswith(PACKAGE_URI):
        name, _, rest = ref[len(PACKAGE_URI) :].partition("/")
        return (name, rest) if name and rest else None
    m = _DIST_REF.match(ref)
    return (m.group(1), m.group(2)) if m else None


def _inside(folder: Path, rest: str) -> Path | None:
    """``folder/rest`` if it exists and does not leave ``folder`` (no ``..`` or link out of it)."""
    if not rest or PurePosixPath(rest).is_absolute():
        return None
    target = folder / rest
    try:
        if not target.exists() or not target.resolve().is_relative_to(folder.resolve()):
            return None
    except (OSError, ValueError):
        return None
    return target


def package_folders(name: str) -> tuple[Path, ...]:
    """Folders of the installed distributions that a package ``name`` may map to, best first:

    1. the distribution ``name`` itself: its ``cmeel.prefix/share/<name>``, ``share/<name>``,
       ``<name>/`` (:data:`SHARE_PREFIXES`), or its importable package (``-`` read as ``_``);
    2. a folder ``<name>/`` inside any installed distribution, those under a ``share/`` first (a
       ROS package such as ``ur_description`` kept in another distribution's tree).

    Only the environment's own metadata is read (no network); empty when nothing matches."""
    own = _own_folders(name)
    return own + tuple(p for p in _scanned_folders(name) if p not in own)


@functools.lru_cache(maxsize=64)
def _own_folders(name: str) -> tuple[Path, ...]:
    found: list[Path] = []
    try:
        dist = importlib.metadata.distribution(name)
    except (importlib.metadata.PackageNotFoundError, ValueError):
        dist = None
    if dist is not None:
        found += [Path(str(dist.locate_file(PurePosixPath(*prefix, name)))) for prefix in SHARE_PREFIXES]
    module = name.replace("-", "_")
    if module.isidentifier():
        try:
            found.append(Path(str(resources.files(module))))
        except (ModuleNotFoundError, TypeError, ValueError):
            pass
    return tuple(dict.fromkeys(p for p in found if p.is_dir()))


@functools.lru_cache(maxsize=64)
def _scanned_folders(name: str) -> tuple[Path, ...]:
    shared: list[Path] = []
    other: list[Path] = []
    for dist in importlib.metadata.distributions():
        for f in dist.files or ():
            parts = PurePosixPath(str(f)).parts
            if name in parts[:-1]:
                k = parts.index(name)
                (shared if "share" in parts[:k] else other).append(
                    Path(str(dist.locate_file(PurePosixPath(*parts[: k + 1]))))
                )
    return tuple(p for p in dict.fromkeys(shared + other) if p.is_dir())


def installed_file(ref: str) -> Path | None:
    """The file a ``package://<pkg>/<path>`` or ``<distribution>:<path>`` reference names inside an
    installed distribution (:func:`package_folders`), absolute; None when none holds it (or for a
    plain path). A ``<distribution>:<path>`` is also tried from the distribution's install root."""
    split = split_installed(ref)
    if split is None:
        return None
    name, rest = split
    for folders in (_own_folders, _scanned_folders):  # the distribution's own first: no scan when it holds the file
        for folder in folders(name):
            hit = _inside(folder, rest)
            if hit is not None:
                return hit
    if not ref.startswith(PACKAGE_URI):
        try:
            root = Path(str(importlib.metadata.distribution(name).locate_file("")))
        except (importlib.metadata.PackageNotFoundError, ValueError):
            return None
        return _inside(root, rest)
    return None


def shipped_files(source_root: Path) -> list[Path]:
    """The data files under ``source_root`` that ship (relative paths, sorted)."""
    found: set[Path] = set()
    for folder, patterns in SHIPPED.items():
        for pattern in patterns:
            found.update(p.relative_to(source_root) for p in (source_root / folder).glob(pattern) if p.is_file())
    return sorted(found)


def copy_shipped(source_root: Path, dest: Path) -> list[Path]:
    """Copy the shipped data files of ``source_root`` (a checkout) into ``dest`` (which becomes a
    data root); returns the relative paths copied."""
    files = shipped_files(source_root)
    for rel in files:
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(source_root / rel, target)
    return files


def stage_package(dest: Path) -> Path:
    """A self-contained copy of the ``pipeline`` package (code plus ``_data``) at ``dest/pipeline``,
    as a wheel would install it; returns that folder. Used to ship the code to machines that only
    have the dependencies (a Ray cluster's runtime_env)."""
    package_dir = Path(str(resources.files(PACKAGE)))
    target = dest / PACKAGE
    shutil.copytree(package_dir, target, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", DATA_SUBDIR))
    copy_shipped(data_root(), target / DATA_SUBDIR)
    return target
