"""The simulator half of ``objects check``, run through a :class:`~pipeline.sim.world.World`.

* ``settle``: dropped flat from ``objects.check_drop_m`` above its resting height, the object comes
  to rest within ``check_settle_s``, without rising more than ``check_bounce_max_m`` above the
  lowest point it had reached (a bounce), drifting more than ``check_drift_max_m`` sideways, or
  tilting more than ``check_max_tilt_deg``.
* ``hole_rays``: a vertical ray through the deepest point of each hole misses the object and hits
  the table (the collision compound keeps holes open).
* ``finger_holes``: wherever a finger pad's cross-section fits inside a hole in 2-D, a pad-sized box
  placed there does not touch the object in PyBullet (a finger passes through a scissors ring).
* ``mask_iou``: the object's segmentation mask, rendered top-down, against its profile's exact
  silhouette projected with the same camera model (union of the convex prisms' hulls).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import MultiPoint, Polygon, box

from ...camera import PinholeCamera
from ...frames import make_T, rot_z, transform_points
from ...settings import ObjectsSettings
from ...sim.world import World
from ..asset import ObjectAsset
from ..decompose import convex_pieces
from ..placement import TablePose
from ..spawn import SpawnedObject, centroid_pose, set_centroid_pose, spawn
from .geometry import CheckItem

#: Relative agreement of PyBullet's loaded mass and inertia with ours (it stores them as floats).
LOADED_REL_TOL = 1e-5


def settle(world: World, obj: SpawnedObject, settings: ObjectsSettings) -> list[CheckItem]:
    """Drop the object, step ``check_settle_s``, and judge how it came to rest (settle, bounce, drift)."""
    n = world.steps_for(settings.check_settle_s)
    T0 = centroid_pose(world, obj.body_id)
    T0[2, 3] += settings.check_drop_m
    set_centroid_pose(world, obj.body_id, T0)
    radius = obj.asset.radius_m or 0.0
    lowest = T0[2, 3]
    rise = drift = 0.0
    last_moving = 0
    for k in range(1, n + 1):
        world.step()
        T = centroid_pose(world, obj.body_id)
        lowest = min(lowest, T[2, 3])
        rise = max(rise, T[2, 3] - lowest)
        drift = max(drift, float(np.hypot(*(T[:2, 3] - T0[:2, 3]))))
        v, w = world.base_velocity(obj.body_id)
        if np.linalg.norm(v) + np.linalg.norm(w) * radius > settings.check_rest_speed_max_m_s:
            last_moving = k
    tilt_deg = math.degrees(math.acos(float(np.clip(T[2, 2], -1.0, 1.0))))
    settle_s = last_moving * world.time_step_s
    return [
        CheckItem(
            "settle",
            last_moving < n and tilt_deg <= settings.check_max_tilt_deg,
            settle_s,
            f"at rest after {settle_s:.3f} s (max {settings.check_settle_s:g}), lying flat (tilt {tilt_deg:.2f} deg)",
        ),
        CheckItem(
            "bounce",
            rise <= settings.check_bounce_max_m,
            rise,
            f"rose {rise * 1000:.3f} mm after touching down (max {settings.check_bounce_max_m * 1000:g})",
        ),
        CheckItem(
            "drift",
            drift <= settings.check_drift_max_m,
            drift,
            f"slid {drift * 1000:.3f} mm while settling (max {settings.check_drift_max_m * 1000:g})",
        ),
    ]


def hole_rays(world: World, obj: SpawnedObject, settings: ObjectsSettings) -> CheckItem | None:
    """Cast a vertical ray through each hole (from ``check_ray_clearance_m`` above the object to as far
    below the table top); it must reach the table."""
    asset = obj.asset
    if asset.n_holes == 0:
        return None
    T = centroid_pose(world, obj.body_id)
    pts = np.column_stack([asset.hole_points_m, np.zeros(asset.n_holes)])
    p_world = transform_points(T, pts)
    top = world.table_top_z + obj.height_m + settings.check_ray_clearance_m
    bottom = world.table_top_z - settings.check_ray_clearance_m
    starts = [[x, y, top] for x, y, _ in p_world]
    ends = [[x, y, bottom] for x, y, _ in p_world]
    hits = world.ray_hits(np.asarray(starts), np.asarray(ends))
    blocked = [k for k, h in enumerate(hits) if h != world.table_id]
    return CheckItem(
        "hole_rays",
        not blocked,
        float(asset.n_holes - len(blocked)),
        f"{asset.n_holes - len(blocked)}/{asset.n_holes} rays through holes reach the table"
        + (f" (blocked: {blocked})" if blocked else ""),
    )


def _finger_slot(hole: Polygon, center: np.ndarray, pad_xy_m: tuple[float, float]) -> float | None:
    """Yaw (object frame, rad) at which a pad cross-section centred at ``center`` fits in ``hole``."""
    rect = np.asarray(hole.minimum_rotated_rectangle.exterior.coords)[:3]
    edges = np.diff(rect, axis=0)
    long_edge = edges[np.argmax(np.hypot(*edges.T))]
    base = math.atan2(long_edge[1], long_edge[0])
    w, d = pad_xy_m
    for yaw in (base, base + math.pi / 2):
        pad = affinity.rotate(box(-w / 2, -d / 2, w / 2, d / 2), yaw, origin=(0, 0), use_radians=True)
        if hole.contains(affinity.translate(pad, *center)):
            return yaw
    return None


def finger_holes(
    world: World, obj: SpawnedObject, pad_xy_m: tuple[float, float], settings: ObjectsSettings
) -> CheckItem | None:
    """Put a finger-pad box (``check_finger_box_height_m`` high) through every hole it fits in (2-D);
    PyBullet must see no contact."""
    asset = obj.asset
    if asset.profile is None or asset.n_holes == 0:
        return None
    T = centroid_pose(world, obj.body_id)
    holes = [Polygon(r.coords) for r in asset.profile.interiors]
    tested = touching = 0
    for hole, c in zip(holes, asset.hole_points_m, strict=False):
        yaw = _finger_slot(hole, c, pad_xy_m)
        if yaw is None:
            continue
        tested += 1
        T_obj_box = make_T(rot_z(yaw), np.array([c[0], c[1], 0.0]))
        half = (pad_xy_m[0] / 2, pad_xy_m[1] / 2, settings.check_finger_box_height_m / 2)
        finger = world.add_box(half, T @ T_obj_box, rgba=(0, 0, 1, 1), mass=0.0)
        if world.closest_distances(obj.body_id, finger, 0.0).size:
            touching += 1
        world.remove_body(finger)
    if tested == 0:
        return CheckItem(
            "finger_holes",
            True,
            0.0,
            f"no hole is large enough for a {pad_xy_m[0] * 1000:.1f} x {pad_xy_m[1] * 1000:.1f} mm finger pad",
        )
    return CheckItem(
        "finger_holes",
        touching == 0,
        float(tested - touching),
        f"a {pad_xy_m[0] * 1000:.1f} x {pad_xy_m[1] * 1000:.1f} mm finger passes through "
        f"{tested - touching}/{tested} finger-sized holes",
    )


def silhouette_mask(camera: PinholeCamera, profile: Polygon, thickness_m: float, T_world_obj: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixels whose *centre* sees the extruded profile.

    Exact for a pinhole camera: the plate is the union of convex prisms (one per convex piece of
    the profile), and each prism's image is the convex hull of its eight-or-more projected corners.
    """
    hulls = []
    for piece in convex_pieces(profile):
        xy = np.asarray(piece.exterior.coords)[:-1]
        corners = np.vstack([np.column_stack([xy, np.full(len(xy), z)]) for z in (-thickness_m / 2, thickness_m / 2)])
        hulls.append(MultiPoint(camera.project(transform_points(T_world_obj, corners))).convex_hull)
    image = shapely.union_all(hulls)
    mask = np.zeros((camera.height, camera.width), dtype=bool)
    u0, v0, u1, v1 = image.bounds
    us = np.arange(max(0, math.floor(u0)), min(camera.width, math.ceil(u1) + 1))
    vs = np.arange(max(0, math.floor(v0)), min(camera.height, math.ceil(v1) + 1))
    if len(us) and len(vs):
        uu, vv = np.meshgrid(us, vs)
        mask[vs[0] : vs[-1] + 1, us[0] : us[-1] + 1] = shapely.contains_xy(image, uu, vv)
    return mask


def overhead_camera(world: World, center_xy: np.ndarray, radius_m: float, top_z: float, fill: float) -> PinholeCamera:
    """The mounted camera's intrinsics and orientation, moved over ``center_xy`` so that an object
    of ``radius_m`` fills the share ``fill`` of the half image."""
    cam = world.camera
    half_px = min(cam.width, cam.height) / 2
    height = top_z + radius_m * float(cam.K[0, 0]) / (fill * half_px)
    T = cam.T_world_cam.copy()
    T[:3, 3] = [center_xy[0], center_xy[1], height]
    return cam.with_pose(T)


def mask_iou(world: World, obj: SpawnedObject, settings: ObjectsSettings) -> CheckItem | None:
    """Rendered segmentation of the object vs its profile's silhouette, intersection over union."""
    asset = obj.asset
    if asset.profile is None or asset.thickness_m is None or asset.radius_m is None:
        return None
    T = centroid_pose(world, obj.body_id)
    cam = overhead_camera(
        world, T[:2, 3], asset.radius_m, world.table_top_z + obj.height_m, settings.check_mask_view_fill
    )
    _, _, seg = world.render(cam)
    rendered = seg == obj.body_id
    expected = silhouette_mask(cam, asset.profile, asset.thickness_m, T)
    union = np.logical_or(rendered, expected).sum()
    iou = float(np.logical_and(rendered, expected).sum() / union) if union else 0.0
    return CheckItem(
        "mask_iou",
        iou >= settings.check_iou_min,
        iou,
        f"rendered mask vs profile IoU {iou:.4f} (min {settings.check_iou_min:g}, {int(expected.sum())} px)",
    )


def loaded_mass(world: World, obj: SpawnedObject, settings: ObjectsSettings) -> CheckItem:
    """The mass and principal inertia PyBullet loaded are sane and, for our meshes, the computed ones."""
    info = world.dynamics_info(obj.body_id)
    mass, inertia = info.mass_kg, np.sort(info.inertia_diagonal_kg_m2)
    lo, hi = settings.check_mass_range_kg
    ok = lo <= mass <= hi and inertia[0] > 0 and inertia[0] + inertia[1] >= inertia[2] * (1 - LOADED_REL_TOL)
    a = obj.asset
    if a.mass_kg is not None and a.inertia_kg_m2 is not None:
        ok = (
            ok
            and math.isclose(mass, a.mass_kg, rel_tol=LOADED_REL_TOL)
            and np.allclose(inertia, np.linalg.eigvalsh(a.inertia_kg_m2), rtol=LOADED_REL_TOL, atol=0.0)
        )
    return CheckItem(
        "loaded_inertia",
        bool(ok),
        mass,
        f"PyBullet body: {mass * 1000:.1f} g, principal inertia {', '.join(f'{i:.3e}' for i in inertia)} kg m^2",
    )


def physics_checks(
    world: World, asset: ObjectAsset, settings: ObjectsSettings, pad_xy_m: tuple[float, float]
) -> list[CheckItem]:
    """Lay ``asset`` under the camera, let it settle, then cast rays, push fingers and render."""
    cam_xy = world.camera.position_m[:2]
    obj = spawn(world, asset, settings, TablePose(float(cam_xy[0]), float(cam_xy[1]), 0.0))
    try:
        items = [
            loaded_mass(world, obj, settings),
            *settle(world, obj, settings),
            hole_rays(world, obj, settings),
            finger_holes(world, obj, pad_xy_m, settings),
            mask_iou(world, obj, settings),
        ]
    finally:
        world.remove_body(obj.body_id)
    return [i for i in items if i is not None]
