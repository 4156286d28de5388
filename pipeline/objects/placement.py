"""Where an object lies: a pose from config, or a random one inside the camera's view and the reach.

A :class:`TablePose` is the object's centroid x, y in the world and its yaw about world z. A random
pose is drawn from the run's seeded ``numpy.random.Generator`` by rejection sampling: x, y uniform
over the table area the camera sees, yaw uniform in [0, 2 pi), kept when

* the whole footprint, grown by ``objects.view_margin_m``, projects inside the image (tested at
  the object's top face, the height where the view is narrowest),
* the footprint lies on the table, and
* the centroid's horizontal distance from the robot base (the world origin) is within
  [``objects.reach_min_m``, ``objects.reach_max_m``].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely import affinity
from shapely.geometry import Polygon, box

from ..camera import PinholeCamera
from ..errors import InputError
from ..frames import make_T, rot_z
from ..settings import ObjectsSettings, SceneSettings


@dataclass(frozen=True)
class TablePose:
    """An object's resting pose on the table.

    Attributes:
        x_m, y_m: centroid in the world frame, metres.
        yaw_rad: rotation of the object frame about world z, radians.
    """

    x_m: float
    y_m: float
    yaw_rad: float

    def T_world_obj(self, z_m: float) -> np.ndarray:
        """(4, 4) object pose with the centroid at height ``z_m`` (metres), object lying flat."""
        return make_T(rot_z(self.yaw_rad), np.array([self.x_m, self.y_m, z_m]))

    def to_json(self) -> dict:
        return {"x_m": self.x_m, "y_m": self.y_m, "yaw_deg": math.degrees(self.yaw_rad)}


def footprint_world(footprint: Polygon, pose: TablePose) -> Polygon:
    """The object-frame footprint (metres) placed at ``pose`` on the table, world x-y."""
    placed = affinity.rotate(footprint, pose.yaw_rad, origin=(0.0, 0.0), use_radians=True)
    return affinity.translate(placed, pose.x_m, pose.y_m)


def view_polygon(camera: PinholeCamera, z_m: float) -> Polygon:
    """The part of the plane ``z = z_m`` (world) the image covers, out to the outer pixel edges."""
    w, h = camera.width, camera.height
    corners = np.array([[-0.5, -0.5], [w - 0.5, -0.5], [w - 0.5, h - 0.5], [-0.5, h - 0.5]])
    return Polygon(camera.pixel_to_plane(corners, z_m)[:, :2])


def table_polygon(scene: SceneSettings) -> Polygon:
    """The table top's rectangle, world x-y, metres."""
    cx, cy = scene.table_center_xy_m
    hx, hy = scene.table_size_m[0] / 2, scene.table_size_m[1] / 2
    return box(cx - hx, cy - hy, cx + hx, cy + hy)


def _short_side_m(poly: Polygon) -> float:
    """The shorter side of the smallest rotated rectangle around ``poly``: no turn makes it narrower."""
    rect = np.asarray(poly.minimum_rotated_rectangle.exterior.coords)
    sides = np.linalg.norm(np.diff(rect[:3], axis=0), axis=1)
    return float(sides.min())


def _span_m(poly: Polygon) -> float:
    x0, y0, x1, y1 = poly.bounds
    return max(x1 - x0, y1 - y0)


class Placer:
    """Tests and draws poses for one object footprint in one cell.

    Args:
        footprint: the object's outline seen from above, object frame, metres.
        top_z_m: world height of the object's top face when it rests on the table, metres.
        camera: the mounted camera.
        scene, objects: the cell's and the objects' settings.
    """

    def __init__(
        self, footprint: Polygon, top_z_m: float, camera: PinholeCamera, scene: SceneSettings, objects: ObjectsSettings
    ):
        self.footprint = footprint.buffer(objects.view_margin_m)
        camera_z = float(camera.T_world_cam[2, 3])
        try:
            self.view = view_polygon(camera, top_z_m)
        except ValueError:  # the object's top at or above the camera: the plane is behind it
            raise InputError(
                f"object too large for the scene: its top ({top_z_m:.3f} m) reaches the camera ({camera_z:.3f} m)"
            ) from None
        self.table = table_polygon(scene)
        self.objects = objects
        for name, region in (("camera's view", self.view), ("table", self.table)):
            if self.footprint.area > region.area or _short_side_m(self.footprint) > _span_m(region):
                raise InputError(
                    f"object too large for the scene: {_span_m(self.footprint):.3f} m across (with the "
                    f"{objects.view_margin_m:g} m margin), the {name} {_span_m(region):.3f} m"
                )

    def why_not(self, pose: TablePose) -> str | None:
        """None if ``pose`` is acceptable, else a short reason."""
        r = math.hypot(pose.x_m, pose.y_m)
        if not self.objects.reach_min_m <= r <= self.objects.reach_max_m:
            return (
                f"centroid {r:.3f} m from the robot base, outside the reach "
                f"[{self.objects.reach_min_m:g}, {self.objects.reach_max_m:g}] m"
            )
        placed = footprint_world(self.footprint, pose)
        if not self.view.contains(placed):
            return "object not entirely inside the camera's view"
        if not self.table.contains(placed):
            return "object not entirely on the table"
        return None

    def draw(self, rng: np.random.Generator) -> TablePose:
        """One candidate pose, not yet tested: x, y uniform over the view's bounding box, yaw in [0, 2 pi)."""
        x0, y0, x1, y1 = self.view.bounds
        return TablePose(float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)), float(rng.uniform(0.0, 2 * math.pi)))

    def sample(self, rng: np.random.Generator) -> TablePose:
        """A random acceptable pose (``InputError`` if none is found in ``placement_tries``)."""
        for _ in range(self.objects.placement_tries):
            pose = self.draw(rng)
            if self.why_not(pose) is None:
                return pose
        raise InputError(
            f"no pose found in {self.objects.placement_tries} tries that keeps the object inside the camera's "
            f"view, on the table and within reach (object {_span_m(self.footprint):.3f} m across)"
        )

    def configured(self) -> TablePose | None:
        """The pose from ``objects.pose`` (``InputError`` if it is not acceptable), or None."""
        p = self.objects.pose
        if p is None:
            return None
        pose = TablePose(p.x_m, p.y_m, math.radians(p.yaw_deg))
        reason = self.why_not(pose)
        if reason is not None:
            raise InputError(f"objects.pose ({p.x_m:g}, {p.y_m:g}, {p.yaw_deg:g} deg): {reason}")
        return pose

    def choose(self, rng: np.random.Generator) -> TablePose:
        """The configured pose if there is one, else a random one."""
        configured = self.configured()
        return configured if configured is not None else self.sample(rng)
