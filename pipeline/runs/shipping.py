"""The user's object and detector files, staged to travel with a bench to machines that do not have them (a Ray
cluster's nodes, :mod:`pipeline.runs.ray_backend`).

A trial's object reference that names a file (``--objects part.stl``, ``my_tool.urdf``, a spec
``.yaml``; see :func:`pipeline.objects.source.looks_like_path`) is copied with the files it needs
into a Python package folder, :data:`PACKAGE` (shipped as the Ray job's ``working_dir``): a mesh or a
spec alone; an OBJ with its ``mtllib`` files and their texture maps; a URDF with the local meshes
and textures it names (and theirs). Each reference gets its own folder ``f<k>/``, in which its
files keep their layout relative to their common folder, so a URDF's relative mesh names still
hold; a URDF that names a mesh by absolute path is rewritten to name the copy. File names are
kept, so the object's name (the file's stem) and its trial key are the same on every machine.

A detector given as ``path/to/file.py:callable`` (``task.detector``) travels the same way, its one
file under ``d<k>/``. On the worker, :func:`shipped_path` gives where a reference's copy arrived and
:func:`shipped_detector` the detector spec to load there.
"""

from __future__ import annotations

import os
import shutil
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..objects.source import URDF_SUFFIXES, looks_like_path
from ..objects.urdf import local_files

PACKAGE = "pickdemo_user_files"
"""Name of the staged package that carries the user's object files."""

_MTL_MAPS = ("map_", "bump", "disp", "decal", "norm", "refl")
"""MTL statements whose last word is an image file."""


def file_refs(refs: Iterable[str]) -> list[str]:
    """The object references among ``refs`` (pick trials') that name a user's file (each once, in order)."""
    return [r for r in dict.fromkeys(refs) if looks_like_path(r)]


def stage_user_files(refs: Iterable[str], dest: Path) -> tuple[Path, dict[str, str]]:
    """Copy the files of every file reference in ``refs`` into ``dest/<PACKAGE>``.

    Returns the package folder and, for each file reference, the path of its main file inside it
    (POSIX, relative: ``f0/part.stl``). No file reference: an empty mapping (the folder holds only
    its ``__init__.py``).

    Raises:
        InputError: a file to ship cannot be read.
    """
    package = dest / PACKAGE
    package.mkdir(parents=True)
    (package / "__init__.py").write_text('"""Object files shipped with a pickdemo bench."""\n', encoding="utf-8")
    shipped: dict[str, str] = {}
    for k, ref in enumerate(file_refs(refs)):
        main = Path(ref).expanduser().resolve()
        files = needed_files(main)
        base = Path(os.path.commonpath([f.parent for f in files]))
        folder = package / f"f{k}"
        try:
            for f in files:
                target = folder / f.relative_to(base)
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(f, target)
        except OSError as exc:
            raise InputError(f"cannot ship object file {ref}: {exc.strerror or exc}") from None
        if main.suffix.lower() in URDF_SUFFIXES:
            _point_absolute_names_at_copies(folder / main.relative_to(base), main, base, folder)
        shipped[ref] = (folder / main.relative_to(base)).relative_to(package).as_posix()
    return package, shipped


def needed_files(main: Path) -> list[Path]:
    """``main`` (absolute) and the local files it needs that exist (absolute, each once)."""
    found: dict[Path, None] = {main: None}
    suffix = main.suffix.lower()
    if suffix in URDF_SUFFIXES:
        try:
            root = ET.parse(main).getroot()
        except (ET.ParseError, OSError):
            root = None
        for _, target in local_files(root, main) if root is not None else []:
            found[target.resolve()] = None
    for f in list(found):
        if f.suffix.lower() == ".obj":
            found.update(dict.fromkeys(_obj_extras(f)))
    return [main] + [f for f in found if f != main and f.is_file()]


def _obj_extras(obj: Path) -> list[Path]:
    """The material libraries an OBJ names and the images they name (absolute)."""
    out = []
    for lib in _statements(obj, ("mtllib",)):
        mtl = (obj.parent / lib).resolve()
        out.append(mtl)
        out.extend((mtl.parent / name).resolve() for name in _statements(mtl, _MTL_MAPS))
    return out


def _statements(path: Path, keywords: tuple[str, ...]) -> list[str]:
    """The last word of each line of ``path`` that starts with one of ``keywords`` (none if unreadable)."""
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return []
    return [words[-1] for line in lines if (words := line.split()) and words[0].startswith(keywords) and len(words) > 1]


def _point_absolute_names_at_copies(copy: Path, original: Path, base: Path, folder: Path) -> None:
    """Rewrite the copied URDF ``copy`` so that files it names by absolute path name their copies."""
    try:
        tree = ET.parse(copy)
    except ET.ParseError:
        return
    changed = False
    for element, target in local_files(tree.getroot(), original):
        name = element.get("filename") or ""
        if Path(name.removeprefix("file://")).is_absolute() and target.resolve().is_file():
            element.set("filename", os.path.relpath(folder / target.resolve().relative_to(base), copy.parent))
            changed = True
    if changed:
        tree.write(copy, encoding="utf-8", xml_declaration=True)


DETECTOR_KEY = "task.detector"
"""The setting that names a detector (``--detector``, ``--grid task.detector=...``)."""
DETECTOR_MARK = "detector:"
"""Prefix of a detector spec's entry in the shipped mapping (object references have none)."""


def detector_specs(data: dict, overrides: Iterable[tuple[tuple[str, Any], ...]]) -> list[str]:
    """The detector specs a bench uses: its settings' (``data``, the settings as a mapping) and its
    trials' overrides' (each once, in order)."""
    specs = [str(data.get("task", {}).get("detector", ""))]
    specs += [str(value) for pairs in overrides for key, value in pairs if key == DETECTOR_KEY]
    return list(dict.fromkeys(s for s in specs if s))


def stage_detector_files(specs: Iterable[str], package: Path) -> dict[str, str]:
    """Copy the file of each ``path/to/file.py:callable`` spec into ``package/d<k>/`` (a detector is
    one file: what it imports must be installed on the workers); returns ``DETECTOR_MARK + spec`` ->
    the shipped spec, its path relative to the package (:func:`shipped_detector` resolves it).

    Raises:
        InputError: a detector file cannot be read.
    """
    from ..detector.seam import detector_file

    out: dict[str, str] = {}
    for k, spec in enumerate(specs):
        path = detector_file(spec)
        if path is None:
            continue
        folder = package / f"d{k}"
        try:
            folder.mkdir(parents=True)
            shutil.copy2(path.resolve(), folder / path.name)
        except OSError as exc:
            raise InputError(f"cannot ship detector file {path}: {exc.strerror or exc}") from None
        out[DETECTOR_MARK + spec] = f"d{k}/{path.name}:{spec.rpartition(':')[2]}"
    return out


def shipped_detector(spec: str, shipped: dict[str, str]) -> str:
    """The spec to load on this machine for the driver's detector ``spec``: its shipped copy's, if
    it was shipped, else ``spec`` itself."""
    relative = shipped.get(DETECTOR_MARK + spec)
    if relative is None:
        return spec
    path, _, attr = relative.rpartition(":")
    return f"{shipped_path(path)}:{attr}"


def shipped_path(relative: str) -> Path:
    """Where the file staged as ``relative`` (a value of :func:`stage_user_files`'s mapping) is on
    this machine: inside the :data:`PACKAGE` that arrived with the task."""
    import importlib

    package = importlib.import_module(PACKAGE)
    return Path(str(package.__file__)).parent / relative


__all__ = [
    "PACKAGE",
    "detector_specs",
    "file_refs",
    "needed_files",
    "shipped_detector",
    "shipped_path",
    "stage_detector_files",
    "stage_user_files",
]
