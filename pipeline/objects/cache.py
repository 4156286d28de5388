"""Generated files of an object, cached by content hash in the object cache (:func:`pipeline.resources.cache_root`: ``objects/build/`` in a checkout).

A spec builds into ``<build_root>/<name>-<hash12>/`` (``visual.obj``, ``collision.obj``,
``<name>.urdf``, ``meta.json``), where the hash covers the spec and the builder version. A folder
that exists with a matching ``meta.json`` is reused; otherwise the object is built in a temporary
folder and renamed into place (atomic, safe with parallel workers), and older builds of the same
name are removed.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..errors import InputError
from .asset import ObjectAsset
from .mesh import extrude, mass_properties, obj_text
from .profiles import build_profile
from .spec import ObjectSpec
from .urdf import Contact, urdf_text

HASH_CHARS = 12
"""Hex characters of the content hash in a build folder's name (48 bits: no collision in practice)."""
VISUAL_FILE = "visual.obj"
COLLISION_FILE = "collision.obj"
META_FILE = "meta.json"


def build_dir(spec: ObjectSpec, build_root: Path) -> Path:
    """The cache folder of ``spec``: ``<build_root>/<name>-<hash12>``."""
    return build_root / f"{spec.name}-{spec.content_hash()[:HASH_CHARS]}"


def cached(spec: ObjectSpec, build_root: Path) -> ObjectAsset | None:
    """The cached asset of ``spec`` if its files are present and current, else None."""
    return read_cached(build_dir(spec, build_root), spec.content_hash())


def read_cached(folder: Path, content_hash: str) -> ObjectAsset | None:
    """The asset recorded in ``folder/meta.json`` if it has ``content_hash`` and its URDF exists, else None."""
    meta = folder / META_FILE
    if not meta.is_file():
        return None
    try:
        asset = ObjectAsset.read_meta(meta)
    except (OSError, ValueError, KeyError):
        return None
    if asset.content_hash != content_hash or not asset.urdf_path.is_file():
        return None
    return asset


def build(spec: ObjectSpec, build_root: Path, force: bool = False) -> tuple[ObjectAsset, bool]:
    """Build (or reuse) the files of ``spec``.

    Returns:
        (asset, built): ``built`` is False when the cache was current.

    Raises:
        InputError: the spec's profile is invalid (see :func:`~.profiles.build_profile`) or the
            build folder cannot be written.
    """
    if not force:
        hit = cached(spec, build_root)
        if hit is not None:
            return hit, False
    profile = build_profile(spec)
    try:
        meshes = extrude(profile, spec.thickness_m)
    except ValueError as exc:
        raise InputError(f"object {spec.name}: {exc}") from None
    props = mass_properties(meshes.visual, spec.density_kg_m3)
    target = build_dir(spec, build_root)
    asset = ObjectAsset(
        name=spec.name,
        source="catalog",
        urdf_path=target / f"{spec.name}.urdf",
        mass_kg=props.mass_kg,
        inertia_kg_m2=props.inertia_kg_m2,
        rest_height_m=spec.thickness_m / 2,
        radius_m=float(np.hypot(*np.asarray(profile.polygon.exterior.coords).T).max()),
        thickness_m=spec.thickness_m,
        profile=profile.polygon,
        hole_points_m=profile.hole_points(),
        hole_clearance_m=profile.hole_clearance_m(),
        n_collision_pieces=len(meshes.pieces),
        content_hash=spec.content_hash(),
    )
    contact = Contact(spec.lateral_friction, spec.rolling_friction, spec.spinning_friction, spec.restitution)
    install_build(
        asset,
        target,
        {
            VISUAL_FILE: obj_text((meshes.visual,), (spec.name,)),
            COLLISION_FILE: obj_text(meshes.pieces),
            asset.urdf_path.name: urdf_text(
                spec.name, VISUAL_FILE, COLLISION_FILE, props.mass_kg, props.inertia_kg_m2, spec.color_rgba, contact
            ),
        },
        replace=force,
    )
    prune_builds(spec.name, build_root, keep=target)
    return asset, True


def install_build(asset: ObjectAsset, target: Path, files: dict[str, str], replace: bool = False) -> None:
    """Write ``files`` (file name -> text) and ``asset``'s meta into a fresh temporary folder next to
    ``target``, then move it into place (:func:`install_folder`); the temporary folder never stays.

    Raises:
        InputError: the build folder cannot be written.
    """
    root = target.parent
    try:
        root.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{asset.name}-", dir=root))
    except OSError as exc:
        raise InputError(f"cannot write object build folder {root}: {exc.strerror}") from None
    try:
        for name, text in files.items():
            (tmp / name).write_text(text)
        asset.write_meta(tmp / META_FILE)
        install_folder(tmp, target, replace=replace)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def install_folder(tmp: Path, target: Path, replace: bool = False) -> None:
    """Move the finished folder into place. A complete folder already there (another process built
    the same content) is kept unless ``replace``; an incomplete one is replaced."""
    if target.exists() and (replace or not (target / META_FILE).is_file()):
        shutil.rmtree(target, ignore_errors=True)
    try:
        os.rename(tmp, target)
    except OSError:
        if not (target / META_FILE).is_file():
            raise


def prune_builds(name: str, build_root: Path, keep: Path) -> None:
    """Remove the other ``<name>-<hash12>`` folders under ``build_root`` (stale builds of ``name``)."""
    for old in build_root.glob(f"{name}-*"):
        stem_hash = old.name[len(name) + 1 :]
        if (
            old != keep
            and old.is_dir()
            and len(stem_hash) == HASH_CHARS
            and all(c in "0123456789abcdef" for c in stem_hash)
        ):
            shutil.rmtree(old, ignore_errors=True)
