"""Several objects in one view: the whole-scene mask split into objects, and a grasp per object.

The detector runs once per approach opening on the *whole-scene* mask, so its step 8 (the tips must
land on free space) and step 11 see every object, not only the one being grasped: a box whose tip
would come down on a neighbour is rejected by the paper's own test. Each candidate is then given
to the object its section belongs to: the mask pixels along the candidate's closing axis between
the tips (the section the jaws would squeeze) must all belong to one connected region of the mask
(:func:`split_objects`); a candidate whose section spans two regions would squeeze two objects and
belongs to none. Each object then gets the cell's choice among its own candidates
(:func:`~pipeline.task.grasp_choice.choose`), its lever arms measured from its own centroid.

Packed objects that touch form one region; they are grasped as one object would be (the detector's
section then decides where), which is what a single top-down camera can tell.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..camera import work_pixel_size_m
from ..detector import GraspPx
from ..perception.locate import GraspPose
from ..perception.segmentation import SceneMask
from ..perception.touching import split_touching
from ..robot.gripper import GripperGeometry
from ..settings import DetectorSettings, Settings
from .detection import candidates_near, detect_finer
from .detector_box import detector_settings, grasp_openings_m
from .grasp_choice import candidate_costs, choose

SECTION_SAMPLES = 15
"""Points sampled along each candidate's closing axis between the tips to find its object."""


@dataclass(frozen=True)
class ObjectRegion:
    """One connected region of the flattened mask (camera pixels).

    Attributes:
        label: its label in :attr:`ClutterView.labels` (1, 2, ...).
        area_px: pixels. centroid_uv: (2,) mean pixel. top_m: highest point above the table, m.
    """

    label: int
    area_px: int
    centroid_uv: np.ndarray
    top_m: float


@dataclass(frozen=True)
class ObjectGrasp:
    """An object's best grasp: the region, the detection (its winner chosen for this object), the
    detector settings and approach opening that found it, and the winner's cost (work px)."""

    region: ObjectRegion
    grasp: GraspPx
    detector: DetectorSettings
    opening_m: float
    cost: float


def split_objects(
    scene: SceneMask, min_px: int, touching: tuple[float, float] | None = None
) -> tuple[np.ndarray, list[ObjectRegion]]:
    """(H, W) int32 labels (0: free) and the regions of at least ``min_px`` pixels, largest first:
    the mask's connected regions, or, with ``touching`` = (min radius px, neck ratio), its objects
    with touching ones told apart (:func:`~pipeline.perception.touching.split_touching`)."""
    if touching is None:
        _, labels = cv2.connectedComponents(scene.mask, connectivity=8)
    else:
        labels = split_touching(scene.mask, *touching)
    n = int(labels.max()) + 1
    v, u = np.nonzero(labels)
    k = labels[v, u].astype(np.intp)
    area = np.bincount(k, minlength=n)
    centroid = np.stack([np.bincount(k, u, n), np.bincount(k, v, n)], axis=1) / np.maximum(area, 1)[:, None]
    top = np.zeros(n)
    np.maximum.at(top, k, scene.height_m[v, u])
    regions = []
    for label in range(1, n):
        if area[label] < min_px:
            labels[labels == label] = 0
            continue
        regions.append(ObjectRegion(label, int(area[label]), centroid[label], float(top[label])))
    regions.sort(key=lambda r: -r.area_px)
    return labels.astype(np.int32), regions


def touching_split(settings: Settings, camera) -> tuple[float, float]:
    """``clear.split_min_radius_m`` in camera pixels at the table and ``clear.split_neck_ratio``:
    the ``touching`` argument of :func:`split_objects`."""
    c = settings.clear
    m_per_px = camera.metres_per_pixel(float(camera.T_world_cam[2, 3] - settings.scene.table_height_m))
    return c.split_min_radius_m / m_per_px, c.split_neck_ratio


def object_footprint(scene: SceneMask, min_px: int) -> np.ndarray:
    """(H, W) bool: the footprint of the one object in view: every mask region of at least
    ``min_px`` pixels (a step in an object's height can split its mask; specks are left out), else
    the whole mask."""
    labels, regions = split_objects(scene, min_px)
    return labels > 0 if regions else scene.mask > 0


def hand_clear(scene: SceneMask, camera, pose: GraspPose, gripper: GripperGeometry, clearance_m: float) -> bool:
    """Whether the hand, at the grasp ``pose``, stays ``clearance_m`` clear of everything in view:
    over the hand's footprint (its half sizes along TCP x and y, grown by the clearance), outside
    the jaws' own footprint (the opening x the finger width, whose top :func:`~pipeline.perception.locate.locate`
    already kept below the hand), no mask pixel rises to within ``clearance_m`` of the hand's bottom
    (the pad ends plus the finger reach). Touching objects form one mask region, so this looks at
    heights, not at which object a pixel belongs to: a neighbour beside the jaws taller than the
    hand's bottom, or a taller part of the object itself, would push the hand off its grasp."""
    hx, hy = (h + clearance_m for h in gripper.hand_half_size_m)
    step = max(camera.metres_per_pixel(float(camera.T_world_cam[2, 3] - scene.table_z)), 1e-4)
    a, b = (g.ravel() for g in np.meshgrid(np.arange(-hx, hx + 1e-12, step), np.arange(-hy, hy + 1e-12, step)))
    jaws = (np.abs(a) <= gripper.finger_width_m / 2.0) & (np.abs(b) <= pose.opening_m / 2.0)
    a, b = a[~jaws], b[~jaws]
    yaw = pose.yaw_rad
    section, closing = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    xy = pose.T_world_tcp[:2, 3] + a[:, None] * section + b[:, None] * closing
    uv = np.rint(camera.project(np.column_stack([xy, np.full(len(xy), scene.table_z)]))).astype(np.intp)
    h, w = scene.mask.shape
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    heights = scene.height_m[uv[inside, 1], uv[inside, 0]]
    hand_bottom = pose.pad_end_height_m + gripper.finger_reach_m
    return not bool((heights > hand_bottom - clearance_m).any())


def candidate_labels(grasp: GraspPx, labels: np.ndarray) -> np.ndarray:
    """(n,) the region label each candidate's section lies on (0: none, more than one, or a
    section that reaches the image's outermost pixels)."""
    c, params, b = grasp.candidates, grasp.params, grasp.binarized
    if len(c) == 0 or params is None or b is None:
        return np.zeros(len(c), dtype=np.int64)
    rad = np.radians(c.angle_deg)
    closing = np.stack([np.sin(rad), np.cos(rad)], axis=1)  # image direction of the closing axis
    half = (params.A - 1) / 2.0
    t = np.linspace(-half, half, SECTION_SAMPLES)
    pts_work = c.uv_work[:, None, :] + t[None, :, None] * closing[:, None, :]  # (n, S, 2)
    uv = np.rint(b.frame.to_input(pts_work)).astype(np.intp)
    h, w = labels.shape
    inside = (uv[..., 0] >= 0) & (uv[..., 0] < w) & (uv[..., 1] >= 0) & (uv[..., 1] < h)
    hit = np.zeros(uv.shape[:2], dtype=np.int64)
    hit[inside] = labels[uv[..., 1][inside], uv[..., 0][inside]]
    top = hit.max(axis=1)
    low = np.where(hit > 0, hit, np.iinfo(np.int64).max).min(axis=1)
    # A section that runs to the image's edge is not seen whole: the object may go on beyond it.
    seen = ((uv >= 1) & (uv < np.array([w - 1, h - 1]))).all(axis=(1, 2))
    return np.where((top > 0) & (low == top) & seen, top, 0)


def _for_region(grasp: GraspPx, region: ObjectRegion) -> GraspPx:
    """``grasp`` with the centroid replaced by the region's (the lever arms of the choice)."""
    assert grasp.binarized is not None
    work = grasp.binarized.frame.to_work(region.centroid_uv)
    return dataclasses.replace(
        grasp,
        centroid_uv=(float(region.centroid_uv[0]), float(region.centroid_uv[1])),
        centroid_uv_work=(float(work[0]), float(work[1])),
    )


def grasps_per_object(
    image: np.ndarray,
    labels: np.ndarray,
    regions: list[ObjectRegion],
    gripper: GripperGeometry,
    camera,
    settings: Settings,
    avoid_xy: np.ndarray,
) -> list[ObjectGrasp]:
    """The best grasp of every region that has one (module notes), for each approach opening in
    turn (a region takes the first opening that gives it a grasp with the wanted clearance, else a
    relaxed one), leaving out candidates within ``task.retry_exclusion_m`` of ``avoid_xy`` (k, 2)."""
    table_z = settings.scene.table_height_m
    found: dict[int, ObjectGrasp] = {}
    relaxed: dict[int, ObjectGrasp] = {}
    for opening in grasp_openings_m(gripper, settings):
        if len(found) == len(regions):
            break
        p = detector_settings(settings, gripper, camera, opening)
        grasp, p = detect_finer(image, p, settings.robot.finer_retries)
        if not grasp.found or len(grasp.candidates) == 0:
            continue
        m_per_px = work_pixel_size_m(camera, p.work_size, table_z)
        owner = candidate_labels(grasp, labels)
        near = candidates_near(grasp, camera, table_z, avoid_xy, settings.task.retry_exclusion_m)
        for region in regions:
            if region.label in found:
                continue
            mine = _for_region(grasp, region)
            excluded = (owner != region.label) | near
            for need, store in ((True, found), (False, relaxed)):
                if need is False and region.label in relaxed:
                    continue
                chosen = choose(mine, settings.grasp_choice, m_per_px, need_clearance=need, excluded=excluded)
                if chosen is not None and chosen.winner is not None:
                    cost = float(candidate_costs(chosen, settings.grasp_choice, m_per_px)[chosen.winner])
                    store[region.label] = ObjectGrasp(region, chosen, p, opening, cost)
                    break
    out = [found.get(r.label) or relaxed.get(r.label) for r in regions]
    return [g for g in out if g is not None]


__all__ = [
    "ObjectGrasp",
    "ObjectRegion",
    "candidate_labels",
    "grasps_per_object",
    "hand_clear",
    "object_footprint",
    "split_objects",
    "touching_split",
]
