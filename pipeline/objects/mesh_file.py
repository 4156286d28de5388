"""A user's mesh file (OBJ/STL) read only when it is safe to: its file, then its vertices.

Before trimesh reads it, the file must be a regular file of at most ``objects.max_mesh_mb`` (a 5 GB
sparse file, a FIFO or ``/dev/zero`` is refused unread). Before any geometry is computed from it
(hulls, volumes, inertia, shapely outlines), every vertex must be finite and, after the mesh's
scale, within ``objects.max_length_m`` of the origin: a NaN or a 1e308 vertex otherwise fails deep
inside trimesh, qhull or shapely. Vertices are in the file's units; scales are metres per unit.
"""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..input_files import read_bytes
from ..settings import ObjectsSettings

if TYPE_CHECKING:
    import trimesh

READABLE_SUFFIXES = (".obj", ".stl")
"""Mesh formats whose vertices are checked here (trimesh reads them without extra packages)."""


def check_vertices(vertices: np.ndarray, scale: float | np.ndarray, what: str, max_length_m: float) -> None:
    """Raise ``InputError`` unless every row of ``vertices`` (N, 3), in file units, is finite and
    within ``max_length_m`` metres per axis once multiplied by ``scale`` (a factor or (3,))."""
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"{what}: vertex {i} is ({', '.join(f'{c:g}' for c in v[i])}), not finite")
    limit = max_length_m / np.maximum(np.abs(np.broadcast_to(np.asarray(scale, dtype=float), (3,))), 1e-300)
    over = (np.abs(v) > limit).any(axis=1)  # compared before scaling: 1e308 x 1000 would overflow
    if over.any():
        i = int(np.argmax(over))
        raise InputError(
            f"{what}: vertex {i} at ({', '.join(f'{c:g}' for c in v[i])}) x scale lies beyond "
            f"{max_length_m:g} m (objects.max_length_m)"
        )


def read_mesh(
    path: Path, scale: float | np.ndarray, settings: ObjectsSettings, what: str = "mesh", data: bytes | None = None
) -> trimesh.Trimesh:
    """The mesh file at ``path`` scaled by ``scale``, after the checks of the module docstring, then
    processed as trimesh loads it by default (duplicate vertices merged). ``what`` starts each message;
    ``data``: the file's bytes when the caller has read them (:func:`pipeline.input_files.read_bytes`).

    Raises:
        InputError: not a regular file, too large, unreadable, no triangles, a bad vertex.
    """
    import trimesh

    if data is None:
        data = read_bytes(path, settings.max_mesh_mb, what)
    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=path.suffix.lower().lstrip("."), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise InputError(f"cannot read {what} {path}: {type(exc).__name__}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"{what} {path} has no triangles")
    check_vertices(mesh.vertices, scale, f"{what} {path}", settings.max_length_m)
    mesh.process()
    mesh.apply_scale(scale)
    return mesh


def solid(mesh: trimesh.Trimesh, what: str) -> trimesh.Trimesh:
    """The closed body a mesh stands for: itself when watertight, else its convex hull; refused
    (``InputError`` naming ``what``) when that has no volume (vertices on a line or a plane, which
    qhull cannot hull)."""
    from scipy.spatial import QhullError

    try:
        body = mesh if mesh.is_watertight else mesh.convex_hull
    except (QhullError, ValueError, IndexError):
        body = None
    if body is None or not np.isfinite(body.volume) or body.volume <= 0:
        raise InputError(f"{what} has no volume (its vertices lie on a plane or a line)")
    return body


def mesh_scale(element: ET.Element) -> np.ndarray:
    """(3,) the ``scale`` of a URDF ``<mesh>`` element (ones when absent; checked by
    :func:`pipeline.urdf_check.check_numbers`)."""
    values = [float(v) for v in (element.get("scale") or "1").split()]
    return np.broadcast_to(np.asarray(values, dtype=float), (3,)).copy()


def check_mesh_files(root: ET.Element, path: Path, settings: ObjectsSettings) -> None:
    """Read each local OBJ/STL mesh the URDF ``root`` (from ``path``) names, with its scale, through
    :func:`read_mesh`: a bad vertex is refused before PyBullet loads the file."""
    from .urdf import local_files

    seen: set[tuple[Path, tuple[float, ...]]] = set()
    for element, target in local_files(root, path):
        if element.tag != "mesh" or target.suffix.lower() not in READABLE_SUFFIXES:
            continue
        scale = mesh_scale(element)
        key = (target, tuple(scale))
        if key not in seen:
            seen.add(key)
            read_mesh(target, scale, settings, f"URDF {path}: mesh")
