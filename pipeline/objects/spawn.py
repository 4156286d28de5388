"""Put an object into a :class:`~pipeline.sim.world.World`, lying on the table, and read its pose back.

Usage::

    asset = resolve("scissors_open", settings.objects)            # or a .urdf / .obj / .stl path
    obj = spawn(world, asset, settings.objects)                   # random pose from world.rng
    T_world_obj = centroid_pose(world, obj.body_id)               # true centroid pose, any time

The object frame ``obj`` has its origin at the centre of mass and the axes of the URDF's base link.
For objects built here the link frame *is* that frame (z up through the plate). Bodies are loaded
with the file's inertia (``World.load_urdf(..., inertia_from_file=True)``; otherwise PyBullet
replaces it by a box estimate); PyBullet then reports the principal inertial frame as the base
pose, which :func:`centroid_pose` converts back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon, box

from ..frames import invert_T, make_T
from ..settings import ObjectsSettings
from ..sim.world import World
from .asset import ObjectAsset
from .placement import Placer, TablePose
from .urdf import one_link, rolls_freely

#: Height above the table where an object of unknown size is parked to be measured, metres.
PARK_HEIGHT_M = 1.0
#: Grid spacing of the vertical rays that find a body's footprint (:func:`footprint_centroid_xy`), m.
FOOTPRINT_RAY_SPACING_M = 0.001
#: Rays cast per batch (PyBullet's batch limit is 16384) ...
RAY_BATCH = 8192
#: ... and at most this many over a body (a larger one gets a coarser grid).
FOOTPRINT_RAYS_MAX = 40000
#: The footprint of a user's object measured again at scoring: a quarter of the rays, its centroid within 0.1 mm.
RESCORE_RAY_SPACING_M = 0.002


@dataclass(frozen=True)
class SpawnedObject:
    """An object lying in a world.

    Attributes:
        body_id: PyBullet body id in its world.
        asset: what was loaded.
        pose: where it was put (centroid x, y and yaw, world frame).
        rest_height_m: height of the centroid above the table top when resting, metres.
        height_m: the object's extent along world z, metres.
        footprint: its outline seen from above, object frame, metres (of a file without a
            profile: its padded box, conservative).
        footprint_centroid_m: the centroid of its true footprint, object frame, metres (the
            profile's, else measured by vertical rays: :func:`footprint_centroid_xy`).
    """

    body_id: int
    asset: ObjectAsset
    pose: TablePose
    rest_height_m: float
    height_m: float
    footprint: Polygon
    footprint_centroid_m: tuple[float, float]


def centroid_pose(world: World, body_id: int) -> np.ndarray:
    """(4, 4) ``T_world_obj``: the centre of mass, with the axes of the body's base link frame.

    PyBullet's base pose is the (principal) inertial frame; its translation is the centre of mass,
    its rotation is undone here so that the axes are those of the URDF link (for objects built here:
    the profile's x-y plane, z up through the plate). With ``inertia_from_file`` PyBullet
    diagonalises the file's inertia tensor, so the inertial frame
    (:attr:`DynamicsInfo.T_link_inertial <pipeline.sim.world.DynamicsInfo>`) is rotated to the
    principal axes whenever the tensor has products of inertia.
    """
    T_world_inertial = world.body_pose(body_id)
    T_world_link = T_world_inertial @ invert_T(world.dynamics_info(body_id).T_link_inertial)
    return make_T(T_world_link[:3, :3], T_world_inertial[:3, 3])


def footprint_centroid_xy(world: World, body_id: int, spacing_m: float = FOOTPRINT_RAY_SPACING_M) -> np.ndarray:
    """(2,) world x, y of the centroid of a body's footprint as it lies now: vertical rays on a
    ``spacing_m`` grid over its box (coarser past :data:`FOOTPRINT_RAYS_MAX` rays), the centroid of those that hit it first (any shape, whatever
    its file says; the box centre if no ray hits). Collision shapes are padded by their margin, so
    for an object with a profile the profile's centroid is the truer one."""
    lo, hi = world.aabb(body_id)
    spacing_m = max(spacing_m, float(np.sqrt((hi[0] - lo[0]) * (hi[1] - lo[1]) / FOOTPRINT_RAYS_MAX)))
    xs = np.arange(lo[0] + spacing_m / 2, hi[0], spacing_m)
    ys = np.arange(lo[1] + spacing_m / 2, hi[1], spacing_m)
    gx, gy = (a.ravel() for a in np.meshgrid(xs, ys))
    if len(gx) == 0:
        return (lo[:2] + hi[:2]) / 2.0
    top, bottom = np.full(len(gx), hi[2] + spacing_m), np.full(len(gx), lo[2] - spacing_m)
    starts, ends = np.column_stack([gx, gy, top]), np.column_stack([gx, gy, bottom])
    hit = np.concatenate(
        [
            np.asarray(world.ray_hits(starts[k : k + RAY_BATCH], ends[k : k + RAY_BATCH])) == body_id
            for k in range(0, len(gx), RAY_BATCH)
        ]
    )
    if not hit.any():
        return (lo[:2] + hi[:2]) / 2.0
    return np.array([gx[hit].mean(), gy[hit].mean()])


def footprint_centroid_world(world: World, obj: SpawnedObject) -> np.ndarray:
    """(2,) world x, y of ``obj``'s footprint centroid where it lies now (simulator truth, for scoring).

    An object built here lies on its profile: its centroid, carried with the pose, is exact. Any
    other is measured again by rays as it lies now: a user's object may rest on another face than
    the one it was spawned on (a blob topples off its file's pose), and a point carried from the
    spawn would then be off the footprint by up to its height."""
    if obj.asset.profile is None:
        return footprint_centroid_xy(world, obj.body_id, RESCORE_RAY_SPACING_M)
    cx, cy = obj.footprint_centroid_m
    return (centroid_pose(world, obj.body_id) @ np.array([cx, cy, 0.0, 1.0]))[:2]


def set_centroid_pose(world: World, body_id: int, T_world_obj: np.ndarray) -> None:
    """Teleport a body so that :func:`centroid_pose` becomes ``T_world_obj`` (velocities zeroed)."""
    R_link_inertial = world.dynamics_info(body_id).T_link_inertial[:3, :3]
    world.set_body_pose(body_id, make_T(T_world_obj[:3, :3] @ R_link_inertial, T_world_obj[:3, 3]))


def _measure(world: World, body_id: int, asset: ObjectAsset) -> tuple[Polygon, float, float, tuple[float, float]]:
    """Footprint (object frame), resting centroid height, vertical extent and footprint centroid
    (object frame, m) of a loaded body, parked level at yaw 0 (object axes = world axes)."""
    if asset.profile is not None and asset.thickness_m is not None:
        c = asset.profile.centroid
        rest = asset.rest_height_m if asset.rest_height_m is not None else asset.thickness_m / 2.0
        return asset.profile, rest, asset.thickness_m, (float(c.x), float(c.y))
    # The AABB is padded (collision margin and more): good for a conservative footprint only.
    lo, hi = world.aabb(body_id)
    centre = centroid_pose(world, body_id)[:3, 3]
    footprint = box(lo[0] - centre[0], lo[1] - centre[1], hi[0] - centre[0], hi[1] - centre[1])
    # The resting height is exact: the gap PyBullet's collision detection sees down to the table.
    gaps = world.closest_distances(body_id, world.table_id, 2 * PARK_HEIGHT_M)
    if gaps.size:
        rest = float(centre[2] - world.table_top_z - gaps.min())
    else:
        rest = float(centre[2] - lo[2])
    cx, cy = footprint_centroid_xy(world, body_id) - centre[:2]
    return footprint, rest, float(hi[2] - lo[2]), (float(cx), float(cy))


def load_parked(
    world: World, asset: ObjectAsset, settings: ObjectsSettings
) -> tuple[int, Polygon, float, float, tuple[float, float]]:
    """Load ``asset`` parked ``PARK_HEIGHT_M`` above the table centre and measure it: (body id,
    footprint in the object frame, resting centroid height above the table, vertical extent,
    footprint centroid in the object frame).

    A user's URDF with joints is loaded in PyBullet's reduced coordinates whatever
    ``scene.object_maximal_coordinates`` says (:func:`~.urdf.one_link`). A user's URDF that would roll for ever in Bullet (:func:`~.urdf.rolls_freely`) rolls and spins
    against ``objects.round_rolling_friction`` / ``round_spinning_friction`` (the file is left as
    it is). The body hangs in the air: place it (:func:`lay_on_table`) before the world is stepped.
    """
    cx, cy = world.scene.table_center_xy_m
    park = TablePose(cx, cy, 0.0).T_world_obj(world.table_top_z + PARK_HEIGHT_M)
    # Maximal coordinates for one-link bodies only: PyBullet's maximal-coordinate multibodies with
    # joints corrupt its memory (a user's two-link URDF, loaded and removed, crashed the disconnect).
    maximal = world.scene.object_maximal_coordinates and (asset.source != "urdf" or one_link(asset.urdf_path))
    body = world.load_urdf(asset.urdf_path, park, inertia_from_file=True, maximal=maximal)
    set_centroid_pose(world, body, park)
    if asset.source == "urdf" and rolls_freely(asset.urdf_path):
        world.set_rolling_resistance(body, settings.round_rolling_friction, settings.round_spinning_friction)
    footprint, rest_h, height, centroid = _measure(world, body, asset)
    return body, footprint, rest_h, height, centroid


def lay_on_table(world: World, body_id: int, pose: TablePose, rest_height_m: float, settings: ObjectsSettings) -> None:
    """Put a loaded body flat at ``pose``, ``objects.spawn_gap_m`` above its resting height (velocities zeroed)."""
    set_centroid_pose(world, body_id, pose.T_world_obj(world.table_top_z + rest_height_m + settings.spawn_gap_m))


def spawn(world: World, asset: ObjectAsset, settings: ObjectsSettings, pose: TablePose | None = None) -> SpawnedObject:
    """Load ``asset`` and lay it on the table at ``pose``, else at ``objects.pose``, else at a random
    pose drawn from ``world.rng`` inside the camera's view and the robot's reach.

    The object is left ``objects.spawn_gap_m`` above the table with zero velocity; step the world to
    let it settle. Raises ``InputError`` if PyBullet cannot load the file or no pose fits.
    """
    body, footprint, rest_h, height, centroid = load_parked(world, asset, settings)
    if pose is None:
        placer = Placer(footprint, world.table_top_z + height, world.camera, world.scene, settings)
        try:
            pose = placer.choose(world.rng)
        except Exception:
            world.remove_body(body)
            raise
    lay_on_table(world, body, pose, rest_h, settings)
    return SpawnedObject(
        body_id=body,
        asset=asset,
        pose=pose,
        rest_height_m=rest_h,
        height_m=height,
        footprint=footprint,
        footprint_centroid_m=centroid,
    )
