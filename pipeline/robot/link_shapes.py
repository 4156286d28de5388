"""The links' collision shapes as point sets, for checks that need more than a bounding box.

Every link's collision geometry (boxes, cylinders, spheres, meshes) is reduced to the vertices of
its convex hull (a mesh's hull vertices, a box's corners, a cylinder's two rings, a sphere's
octahedron and cube corners scaled to its radius), all that a convex test needs: whether a link dips
below the table top, comes near the camera, or stands in the camera's view
(:mod:`pipeline.robot.clearance`).

The points are kept in the frame of the link's *carrier*: the nearest link above it that an arm
joint moves (an arm joint's child), or the URDF root for the links fixed to the base. A check at
arm joints ``q`` then places one point set per carrier with Pinocchio's forward kinematics. The
gripper's own joints (fingers, a jaw) are not arm joints: their links are swept over their travel
(the points at the joints' lower limit, zero and upper limit, together), so a check holds whatever
the gripper's opening.

Frames: each carrier's points are in that carrier link's URDF frame, metres.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError
from ..frames import transform_points

if TYPE_CHECKING:
    import yourdfpy

    from .spec import RobotSpec

MAX_POINTS_PER_SHAPE = 256
"""Hull vertices kept of one mesh (evenly strided beyond this: the hull shrinks by little)."""
CYLINDER_SIDES = 16
"""Points on each of a cylinder's two rings."""
ROOT = ""
"""Carrier name of the links fixed to the base (the URDF root's frame = the world)."""


@dataclass(frozen=True)
class LinkShapes:
    """Collision hull points of every link, grouped by carrier (module notes).

    Attributes:
        carriers: carrier link names; :data:`ROOT` for the links fixed to the base.
        points: per carrier, (n, 3) points in the carrier's frame, m.
        links: per carrier, (n,) the name of the link each point belongs to.
        gripper: per carrier, (n,) True for the points of the gripper (its hand link and below).
    """

    carriers: tuple[str, ...]
    points: tuple[np.ndarray, ...]
    links: tuple[tuple[str, ...], ...]
    gripper: tuple[np.ndarray, ...]

    def to_json(self) -> dict[str, Any]:
        return {
            "carriers": list(self.carriers),
            "points": [np.round(p, 6).tolist() for p in self.points],
            "links": [list(names) for names in self.links],
            "gripper": [g.astype(int).tolist() for g in self.gripper],
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> LinkShapes:
        return cls(
            carriers=tuple(str(c) for c in d["carriers"]),
            points=tuple(np.asarray(p, dtype=float).reshape(-1, 3) for p in d["points"]),
            links=tuple(tuple(str(n) for n in names) for names in d["links"]),
            gripper=tuple(np.asarray(g, dtype=bool).reshape(-1) for g in d["gripper"]),
        )


def _box_corners(size: np.ndarray) -> np.ndarray:
    return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size / 2.0


def _cylinder(radius: float, length: float) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, CYLINDER_SIDES, endpoint=False)
    # The ring's circumscribed polygon (radius / cos(pi / n)): the hull holds the whole cylinder.
    r = radius / np.cos(np.pi / CYLINDER_SIDES)
    ring = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    return np.vstack([np.column_stack([ring, np.full(len(a), z)]) for z in (-length / 2.0, length / 2.0)])


def _sphere(radius: float) -> np.ndarray:
    axes = np.vstack([np.eye(3), -np.eye(3)])
    return np.vstack([axes, _box_corners(np.full(3, 2.0 / np.sqrt(3.0)))]) * radius


def _mesh_hull(filename: str, scale: Any) -> np.ndarray:
    import trimesh

    try:
        mesh: Any = trimesh.load(filename, force="mesh")
        pts = np.asarray(mesh.convex_hull.vertices if len(mesh.vertices) > 3 else mesh.vertices, dtype=float)
    except Exception as exc:  # trimesh and qhull raise many kinds on a bad file
        raise ConfigError(f"cannot read the collision mesh {filename}: {type(exc).__name__}") from None
    if not np.isfinite(pts).all():
        raise ConfigError(f"collision mesh {filename}: vertices that are not finite numbers")
    if len(pts) > MAX_POINTS_PER_SHAPE:
        pts = pts[:: int(np.ceil(len(pts) / MAX_POINTS_PER_SHAPE))]
    factor = np.ones(3) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), (3,))
    return np.asarray(pts * factor)


def _geometry_points(geometry: Any) -> np.ndarray | None:
    if geometry is None:
        return None
    if geometry.box is not None:
        return _box_corners(np.asarray(geometry.box.size, dtype=float))
    if geometry.cylinder is not None:
        return _cylinder(float(geometry.cylinder.radius), float(geometry.cylinder.length))
    if geometry.sphere is not None:
        return _sphere(float(geometry.sphere.radius))
    if geometry.mesh is not None:
        return _mesh_hull(geometry.mesh.filename, geometry.mesh.scale)
    return None


def link_points(urdf: yourdfpy.URDF, link: str) -> np.ndarray:
    """(n, 3) hull points of one link's collision geometry, in the link's frame, m (n = 0: none)."""
    out = []
    for c in urdf.link_map[link].collisions:
        pts = _geometry_points(c.geometry)
        if pts is not None:
            out.append(transform_points(np.eye(4) if c.origin is None else np.asarray(c.origin), pts))
    return np.vstack(out) if out else np.zeros((0, 3))


def measure_shapes(spec: RobotSpec, urdf: yourdfpy.URDF, gripper_links: set[str]) -> LinkShapes:
    """The collision hull points of every link of ``urdf`` by carrier (module notes).

    Args:
        spec: the robot spec (its arm joints make the carriers).
        urdf: the composed URDF, its mesh paths absolute.
        gripper_links: the links that belong to the gripper (flagged in :attr:`LinkShapes.gripper`).
    """
    arm = set(spec.arm_joints)
    parent_joint = {j.child: j for j in urdf.robot.joints}
    carrier_of: dict[str, str] = {}

    def carrier(link: str) -> str:
        if link not in carrier_of:
            joint = parent_joint.get(link)
            if joint is None:
                carrier_of[link] = ROOT
            elif joint.name in arm:
                carrier_of[link] = link
            else:
                carrier_of[link] = carrier(joint.parent)
        return carrier_of[link]

    # The gripper's joints at their lower limit, zero and upper limit: its links swept over the travel.
    actuated = [
        j for j in urdf.robot.joints if j.type in ("prismatic", "revolute") and j.name not in arm and not j.mimic
    ]
    settings = []
    for pick in (0, 1, 2):
        cfg = {}
        for j in actuated:
            lo = float(j.limit.lower) if j.limit is not None and j.limit.lower is not None else 0.0
            hi = float(j.limit.upper) if j.limit is not None and j.limit.upper is not None else 0.0
            cfg[j.name] = (lo, 0.0, hi)[pick]
        settings.append(cfg)
    groups: dict[str, list[tuple[np.ndarray, str, bool]]] = {}
    base_cfg = {name: 0.0 for name in urdf.actuated_joint_names}
    for link in urdf.link_map:
        pts = link_points(urdf, link)
        if len(pts) == 0:
            continue
        c = carrier(link)
        frame_from = c if c != ROOT else urdf.base_link
        placed = []
        for cfg in settings if actuated else [{}]:
            urdf.update_cfg({**base_cfg, **cfg})
            placed.append(transform_points(np.asarray(urdf.get_transform(link, frame_from)), pts))
        groups.setdefault(c, []).append((np.unique(np.vstack(placed).round(9), axis=0), link, link in gripper_links))
    urdf.update_cfg(base_cfg)
    carriers = tuple(groups)
    return LinkShapes(
        carriers=carriers,
        points=tuple(np.vstack([p for p, _, _ in groups[c]]) for c in carriers),
        links=tuple(tuple(name for p, name, _ in groups[c] for _ in range(len(p))) for c in carriers),
        gripper=tuple(np.concatenate([np.full(len(p), g) for p, _, g in groups[c]]) for c in carriers),
    )


__all__ = ["LinkShapes", "ROOT", "link_points", "measure_shapes"]
