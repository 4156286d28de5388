"""Put an object into a :class:`~pipeline.world.World`, lying on the table, and read its pose back.

Usage::

    asset = resolve("scissors_open", settings.objects)            # or a .urdf / .obj / .stl path
    obj = spawn(world, asset, settings.objects)                   # random pose from world.rng
    T_world_obj = centroid_pose(world, obj.body_id)               # true centroid pose, any time

The object frame ``obj`` is the body's centre-of-mass frame. For objects built here it is also the
URDF link frame (z up through the plate); for a user URDF it is the inertial frame PyBullet
reports as the base pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon, box

from ..settings import ObjectsSettings
from ..world import World
from .asset import ObjectAsset
from .placement import Placer, TablePose

#: Gap left under an object when it is put on the table, metres (it then drops onto it).
SPAWN_GAP_M = 0.0005
#: Height above the table where an object of unknown size is parked to be measured, metres.
PARK_HEIGHT_M = 1.0


@dataclass(frozen=True)
class SpawnedObject:
    """An object lying in a world.

    Attributes:
        body_id: PyBullet body id in ``world.bullet``.
        asset: what was loaded.
        pose: where it was put (centroid x, y and yaw, world frame).
        rest_height_m: height of the centroid above the table top when resting, metres.
        height_m: the object's extent along world z, metres.
        footprint: its outline seen from above, object frame, metres.
    """

    body_id: int
    asset: ObjectAsset
    pose: TablePose
    rest_height_m: float
    height_m: float
    footprint: Polygon

    def T_world_obj_rest(self, table_top_z: float) -> np.ndarray:
        """(4, 4) the pose it was put at, resting exactly on a table top at ``table_top_z`` m."""
        return self.pose.T_world_obj(table_top_z + self.rest_height_m)


def centroid_pose(world: World, body_id: int) -> np.ndarray:
    """(4, 4) ``T_world_obj``: the body's centre-of-mass frame in the world (PyBullet's base pose)."""
    return world.body_pose(body_id)


def _measure(world: World, body_id: int, asset: ObjectAsset) -> tuple[Polygon, float, float]:
    """Footprint (object frame), resting centroid height and vertical extent of a loaded body."""
    if asset.profile is not None and asset.thickness_m is not None:
        return asset.profile, asset.thickness_m / 2.0, asset.thickness_m
    # The AABB is padded (collision margin and more): good for a conservative footprint only.
    lo, hi = (np.asarray(c, dtype=float) for c in world.bullet.getAABB(body_id))
    centre = world.body_pose(body_id)[:3, 3]
    footprint = box(lo[0] - centre[0], lo[1] - centre[1], hi[0] - centre[0], hi[1] - centre[1])
    # The resting height is exact: the gap PyBullet's collision detection sees down to the table.
    gaps = world.bullet.getClosestPoints(body_id, world.table_id, 2 * PARK_HEIGHT_M)
    if gaps:
        rest = float(centre[2] - world.table_top_z - min(g[8] for g in gaps))
    else:
        rest = float(centre[2] - lo[2])
    return footprint, rest, float(hi[2] - lo[2])


def spawn(world: World, asset: ObjectAsset, settings: ObjectsSettings, pose: TablePose | None = None) -> SpawnedObject:
    """Load ``asset`` and lay it on the table at ``pose``, else at ``objects.pose``, else at a random
    pose drawn from ``world.rng`` inside the camera's view and the robot's reach.

    The object is left :data:`SPAWN_GAP_M` above the table with zero velocity; step the world to
    let it settle. Raises ``InputError`` if PyBullet cannot load the file or no pose fits.
    """
    table_z = world.table_top_z
    cx, cy = world.scene.table_center_xy_m
    park = TablePose(cx, cy, 0.0).T_world_obj(table_z + PARK_HEIGHT_M)
    body = world.load_urdf(asset.urdf_path, park)
    world.set_body_pose(body, park)
    footprint, rest_h, height = _measure(world, body, asset)
    if pose is None:
        placer = Placer(footprint, table_z + height, world.camera, world.scene, settings)
        try:
            pose = placer.choose(world.rng)
        except Exception:
            world.remove_body(body)
            raise
    world.set_body_pose(body, pose.T_world_obj(table_z + rest_h + SPAWN_GAP_M))
    return SpawnedObject(body_id=body, asset=asset, pose=pose, rest_height_m=rest_h, height_m=height, footprint=footprint)
