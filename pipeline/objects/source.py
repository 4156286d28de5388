"""Turn what a user names with ``--object`` into an :class:`ObjectAsset`.

``--object`` accepts a registered name (``scissors_open``), a generated primitive
(``primitive_<N>``, see :mod:`.primitives`), a path to any URDF, or a path to an OBJ/STL mesh with
a scale (``objects.mesh_scale``, metres per mesh unit). A mesh becomes a uniform solid
(``objects.mesh_density_kg_m3``) with its frame moved to the centre of mass and, unless it is
already convex, a V-HACD convex decomposition for collision; the generated URDF is cached under
``objects/build/user/`` keyed by the mesh's bytes and the settings used.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import atomic
from ..errors import InputError
from ..input_files import read_bytes
from ..resources import user_or_shipped
from ..settings import ObjectsSettings
from . import catalog, primitives
from .asset import ObjectAsset
from .cache import COLLISION_FILE, HASH_CHARS, META_FILE, VISUAL_FILE, build, install_build
from .mesh import mass_properties, obj_text
from .mesh_file import check_mesh_files, read_mesh
from .mesh_file import solid as solid_of_mesh
from .plausibility import urdf_flags, with_mesh_inertia
from .spec import BUILDER_VERSION, DEFAULT_RESTITUTION, DEFAULT_ROLLING_FRICTION, DEFAULT_SPINNING_FRICTION, load_spec
from .urdf import Contact, shipped_limits, urdf_text, validate_urdf

if TYPE_CHECKING:
    import trimesh

URDF_SUFFIXES = (".urdf",)
MESH_SUFFIXES = (".obj", ".stl")
SPEC_SUFFIXES = (".yaml", ".yml")
USER_BUILD_DIR = "user"
INERTIA_BUILD_DIR = "inertia"
MESH_CHECKS_VERSION = 1
"""Part of a user mesh's cache key: bump when :mod:`.mesh_file` refuses more, so that no build made
before a check was there is reused."""


def resolve(
    ref: str, settings: ObjectsSettings, build_root: Path | None = None, specs: Path | None = None
) -> ObjectAsset:
    """The asset named by ``ref``: a registered name, ``primitive_<N>`` (the primitive of seed N,
    built on demand under ``<build_root>/primitives/``; ``build_root`` defaults to the object cache,
    :func:`pipeline.resources.cache_root`), a ``.urdf`` path, an ``.obj``/``.stl`` path,
    or the path of a spec file (``.yaml``, the format of ``objects/specs/``) not yet registered.

    Raises:
        InputError: unknown name, a ``primitive_`` name without a non-negative integer, missing
            file, unsupported suffix, broken URDF or mesh.
    """
    ref = str(ref).strip()
    build_root = build_root or catalog.build_dir()
    if not ref:
        raise InputError("empty object name")
    path = user_or_shipped(ref)  # a shipped spec (objects/specs/pliers.yaml) from anywhere
    suffix = path.suffix.lower()
    is_path = looks_like_path(ref)
    if not is_path and ref.startswith(primitives.NAME_PREFIX):
        seed = primitives.seed_of(ref)
        scale = primitives.fitted_scale(seed, settings.primitive_scale, settings.primitive_height_max_m)
        return primitives.get(seed, build_root / primitives.BUILD_SUBDIR, scale)
    if not is_path:
        return catalog.get(ref, specs, build_root)
    if not path.exists():
        raise InputError(f"object file not found: {path}")
    if suffix in URDF_SUFFIXES:
        return user_urdf(path, settings, build_root)
    if suffix in MESH_SUFFIXES:
        return user_mesh(path, settings, build_root)
    if suffix in SPEC_SUFFIXES:
        asset, _ = build(load_spec(path), build_root / USER_BUILD_DIR)
        return asset
    raise InputError(
        f"object {path}: unsupported file type {path.suffix or '(none)'!r} (use .urdf, .obj, .stl or .yaml)"
    )


def looks_like_path(ref: str) -> bool:
    """True when ``ref`` names a user's file (an object suffix, a ``/``, or an existing path) rather
    than a registered name or a primitive: what :func:`resolve` reads from disk."""
    ref = str(ref).strip()
    path = Path(ref).expanduser()
    return path.suffix.lower() in URDF_SUFFIXES + MESH_SUFFIXES + SPEC_SUFFIXES or "/" in ref or path.exists()


def user_urdf(path: Path, settings: ObjectsSettings | None = None, build_root: Path | None = None) -> ObjectAsset:
    """A user's URDF, checked (:func:`~.urdf.validate_urdf`: one tree, sane numbers, mesh files
    present, regular and within size; :func:`~.mesh_file.check_mesh_files`: their vertices) and judged for plausible
    physics (:mod:`.plausibility`; the flags are in :attr:`ObjectAsset.physics_flags`). With
    ``objects.inertia: from_mesh`` the asset loads a copy with its collision shape's inertia at the
    file's mass (under ``<build_root>/user/inertia/``); otherwise, and without ``settings``, the file
    as written.

    Its base link frame need not be at the centre of mass; PyBullet's base pose is the inertial
    frame, see :func:`pipeline.objects.spawn.centroid_pose`.
    """
    root = validate_urdf(path, settings)
    check_mesh_files(root, path, settings if settings is not None else shipped_limits())
    if settings is None:
        return ObjectAsset(name=path.stem, source="urdf", urdf_path=path.resolve())
    flags = tuple(f.line() for f in urdf_flags(path, settings))
    load = path.resolve()
    if settings.inertia == "from_mesh":
        load = with_mesh_inertia(
            path, (build_root or catalog.build_dir()) / USER_BUILD_DIR / INERTIA_BUILD_DIR, settings
        )
    return ObjectAsset(
        name=path.stem,
        source="urdf",
        urdf_path=load,
        physics_flags=flags,
        inertia="from_mesh" if load != path.resolve() else "as_given",
    )


def _load_mesh(path: Path, data: bytes, settings: ObjectsSettings) -> trimesh.Trimesh:
    """The user's mesh (``data``: its file's bytes), checked (:func:`~.mesh_file.read_mesh`) and
    scaled by ``objects.mesh_scale``."""
    mesh = read_mesh(path, settings.mesh_scale, settings, data=data)
    if mesh.extents.min() <= 0:
        raise InputError(f"mesh {path} is flat")
    return mesh


def user_mesh(path: Path, settings: ObjectsSettings, build_root: Path | None = None) -> ObjectAsset:
    """Build (or reuse) a URDF around a user OBJ/STL, scaled by ``settings.mesh_scale``, with the
    density, friction, colour and V-HACD limits of ``settings.mesh_*`` (all part of the cache key).

    A watertight mesh gets its true volume; an open one is given the volume of its convex hull.
    """
    import trimesh

    data = read_bytes(path, settings.max_mesh_mb, "mesh")
    params = {
        "builder": BUILDER_VERSION,
        "checks": MESH_CHECKS_VERSION,
        "scale": settings.mesh_scale,
        "density": settings.mesh_density_kg_m3,
        "friction": settings.mesh_lateral_friction,
        "rgba": list(settings.mesh_rgba),
        "vhacd_max_hulls": settings.mesh_vhacd_max_hulls,
        "vhacd_resolution": settings.mesh_vhacd_resolution,
    }
    key = hashlib.sha256(data + json.dumps(params, sort_keys=True).encode()).hexdigest()
    root = (build_root or catalog.build_dir()) / USER_BUILD_DIR
    target = root / f"{path.stem}-{key[:HASH_CHARS]}"
    if (target / META_FILE).is_file():
        try:
            return ObjectAsset.read_meta(target / META_FILE)
        except (OSError, ValueError, KeyError):
            pass
    mesh = _load_mesh(path, data, settings)
    props = mass_properties(solid_of_mesh(mesh, f"mesh {path}"), settings.mesh_density_kg_m3)
    mesh.apply_translation(-props.com_m)
    solid = solid_of_mesh(mesh, f"mesh {path}")
    pieces: tuple[trimesh.Trimesh, ...]
    if solid.is_convex:
        pieces = (solid,)
    else:
        parts = trimesh.decomposition.convex_decomposition(
            solid, maxConvexHulls=settings.mesh_vhacd_max_hulls, resolution=settings.mesh_vhacd_resolution
        )
        parts = parts if isinstance(parts, list) else [parts]
        pieces = tuple(trimesh.Trimesh(**p) if isinstance(p, dict) else p for p in parts)
    props = mass_properties(solid, settings.mesh_density_kg_m3)
    name = atomic.safe_name(path.stem, "mesh")
    asset = ObjectAsset(
        name=name,
        source="mesh",
        urdf_path=target / f"{name}.urdf",
        mass_kg=props.mass_kg,
        inertia_kg_m2=props.inertia_kg_m2,
        rest_height_m=float(-mesh.bounds[0, 2]),
        radius_m=float(np.hypot(mesh.vertices[:, 0], mesh.vertices[:, 1]).max()),
        n_collision_pieces=len(pieces),
        content_hash=key,
    )
    contact = Contact(
        settings.mesh_lateral_friction, DEFAULT_ROLLING_FRICTION, DEFAULT_SPINNING_FRICTION, DEFAULT_RESTITUTION
    )
    install_build(
        asset,
        target,
        {
            VISUAL_FILE: obj_text((mesh,), (name,)),
            COLLISION_FILE: obj_text(pieces),
            asset.urdf_path.name: urdf_text(
                name, VISUAL_FILE, COLLISION_FILE, props.mass_kg, props.inertia_kg_m2, settings.mesh_rgba, contact
            ),
        },
    )
    return asset
