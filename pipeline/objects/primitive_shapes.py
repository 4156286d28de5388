"""Geometry of the generated primitives (:mod:`.primitives`): visual mesh, collision, footprint.

Object frame ``obj``, metres: origin at the centre of mass, z up as the object rests, x along its
long axis (a lying cylinder's or capsule's axis). Every shape is symmetric about z = 0.

Collision. A box is PyBullet's exact URDF ``<box>``. A URDF ``<cylinder>`` would become a convex
hull padded by PyBullet's 1 mm mesh margin (it would rest 1 mm high) and the exact ``<capsule>``
keeps rolling, rolling friction being 0. So cylinders and capsules are convex hulls of regular
polygons of :data:`COLLISION_SEGMENTS` sides, shrunk by the margin, a flat side down when lying.
Few, wide sides, because Bullet lets a body resting on a long narrow strip tip about the strip's
diagonal and roll away. A capsule's caps are separate pieces :data:`CAP_CLEARANCE_M` smaller that
hang clear of the table, because one hull with its caps can still roll away. L/T plates are
extruded by :func:`~.mesh.extrude` like the catalogue's plates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import LineString, Point, Polygon, box

from .mesh import BULLET_MESH_MARGIN_M, extrude
from .profiles import QUAD_SEGS, Profile
from .urdf import Geometry, box_geometry

if TYPE_CHECKING:
    import trimesh

    from .primitives import PrimitiveSpec

#: Sides of the visual meshes of cylinders and capsules, and of their collision hulls (multiples of
#: 4: a flat side faces down and one faces each side, where the jaws close).
VISUAL_SEGMENTS = 64
COLLISION_SEGMENTS = 12
#: A capsule's collision caps are this much smaller than its cylinder, metres.
CAP_CLEARANCE_M = 0.0001
#: Rotation taking an axis along z to one along x (a lying cylinder or capsule), roll-pitch-yaw, rad.
LYING_RPY_RAD = (0.0, math.pi / 2, 0.0)


@dataclass(frozen=True)
class Shape:
    """What a primitive is built from, object frame, metres.

    Attributes:
        visual: watertight visual mesh (also gives the inertia).
        collision: a URDF primitive, or convex pieces whose margin-padded union is the shape.
        profile: footprint seen from above, centred on the COM.
        rest_height_m: the COM's height above the table as it rests (None: half its height, the
            shapes symmetric about their mid-height plane).
    """

    visual: trimesh.Trimesh
    collision: Geometry | tuple[trimesh.Trimesh, ...]
    profile: Polygon
    rest_height_m: float | None = None


def ring_hull(radius_m: float, z_m: np.ndarray, scale: np.ndarray, sides: int) -> trimesh.Trimesh:
    """Convex hull of rings about z of ``sides`` vertices each, a flat side facing +x: ring k at
    height ``z_m[k]`` with vertex radius ``radius_m * scale[k]`` (metres)."""
    import trimesh

    a = (2 * np.arange(sides) + 1) * math.pi / sides
    ring = np.column_stack([np.cos(a), np.sin(a)]) * radius_m
    points = [np.column_stack([ring * k, np.full(sides, z)]) for z, k in zip(z_m, scale, strict=False)]
    return trimesh.convex.convex_hull(np.vstack(points))


def _cap(radius_m: float, centre_z_m: float, sides: int) -> tuple[np.ndarray, np.ndarray]:
    """Heights (m) and radius scales of a hemisphere's rings, ``sides // 4`` steps of latitude,
    about its centre at ``centre_z_m`` on z, bulging away from the origin."""
    lat = np.linspace(0.0, math.pi / 2, sides // 4 + 1)
    return centre_z_m + math.copysign(radius_m, centre_z_m) * np.sin(lat), np.cos(lat)


def round_meshes(radius_m: float, length_m: float, capped: bool) -> tuple[trimesh.Trimesh, tuple[trimesh.Trimesh, ...]]:
    """Visual mesh and convex collision pieces of a cylinder (``capped``: a capsule) along z of
    ``radius_m`` and overall ``length_m``, centred on the origin.

    The collision cylinder circumscribes radius - margin and is shorter by the margin at each end
    (a capsule's cylinder: not at all), so that PyBullet's padding gives the shape back.
    """
    m, n = BULLET_MESH_MARGIN_M, COLLISION_SEGMENTS
    grow = 1 / math.cos(math.pi / n)
    half = length_m / 2 - (radius_m if capped else 0.0)
    inset = 0.0 if capped else m
    straight = ring_hull((radius_m - m) * grow, np.array([inset - half, half - inset]), np.ones(2), n)
    if not capped:
        return ring_hull(radius_m, np.array([-half, half]), np.ones(2), VISUAL_SEGMENTS), (straight,)
    rings = [_cap(radius_m, z, VISUAL_SEGMENTS) for z in (-half, half)]
    visual = ring_hull(
        radius_m, np.concatenate([z for z, _ in rings]), np.concatenate([k for _, k in rings]), VISUAL_SEGMENTS
    )
    cap_r = radius_m - m - CAP_CLEARANCE_M
    caps = tuple(ring_hull(cap_r * grow, *_cap(cap_r, z, n), n) for z in (-half, half))
    return visual, (straight, *caps)


def _lying(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """``mesh`` (axis along z) turned by :data:`LYING_RPY_RAD`: axis along x, its +x side down."""
    import trimesh

    mesh.apply_transform(trimesh.transformations.euler_matrix(*LYING_RPY_RAD, axes="sxyz"))
    return mesh


def _box(spec: PrimitiveSpec) -> Shape:
    import trimesh

    size = (spec.dim("size_x_m"), spec.dim("size_y_m"), spec.dim("size_z_m"))
    footprint = box(-size[0] / 2, -size[1] / 2, size[0] / 2, size[1] / 2)
    return Shape(trimesh.creation.box(extents=size), box_geometry(size), footprint)


def _round(spec: PrimitiveSpec) -> Shape:
    """A cylinder (lying or standing) or a lying capsule."""
    r, length = spec.dim("diameter_m") / 2, spec.dim("length_m")
    visual, pieces = round_meshes(r, length, spec.kind == "capsule")
    if spec.pose == "standing":
        return Shape(visual, pieces, Point(0.0, 0.0).buffer(r, quad_segs=QUAD_SEGS))
    if spec.kind == "capsule":
        top = LineString([(r - length / 2, 0.0), (length / 2 - r, 0.0)]).buffer(r, quad_segs=QUAD_SEGS)
    else:
        top = box(-length / 2, -r, length / 2, r)
    return Shape(_lying(visual), tuple(_lying(p) for p in pieces), top)


def plate_polygon(spec: PrimitiveSpec) -> Polygon:
    """The L or T outline centred on its area centroid: arm 1 along x, arm 2 along y (metres)."""
    w1, a1, w2, a2 = (spec.dim(k) for k in ("arm1_width_m", "arm1_length_m", "arm2_width_m", "arm2_length_m"))
    x0 = 0.0 if spec.kind == "l_plate" else (a1 - w2) / 2
    outline = shapely.simplify(box(0.0, 0.0, a1, w1).union(box(x0, w1 - a2, x0 + w2, w1)), 0.0)
    c = outline.centroid
    return affinity.translate(outline, -c.x, -c.y)


def _plate(spec: PrimitiveSpec) -> Shape:
    polygon = plate_polygon(spec)
    meshes = extrude(Profile(polygon=polygon, offset_m=(0.0, 0.0)), spec.dim("thickness_m"))
    return Shape(meshes.visual, meshes.pieces, polygon)


def _revolved(spec: PrimitiveSpec) -> Shape:
    """A bottle or tub (:mod:`.household`): its centre of mass is not at mid-height."""
    from .household import revolved_shape

    geo = revolved_shape(spec.kind, dict(spec.dimensions_m), spec.pose == "lying")
    return Shape(geo.visual, geo.pieces, geo.profile, geo.rest_height_m)


def shape(spec: PrimitiveSpec) -> Shape:
    """The visual mesh, collision and footprint of ``spec`` (object frame, metres)."""
    builders = {"box": _box, "carton": _box, "cylinder": _round, "can": _round, "capsule": _round}
    builders |= {"bottle": _revolved, "tub": _revolved}
    return builders.get(spec.kind, _plate)(spec)
