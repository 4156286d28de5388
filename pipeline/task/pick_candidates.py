"""The grasps a clearing pick may execute, from the paper's detector or a seam detector.

:func:`paper_candidates` takes the paper's grasp of every object (:mod:`pipeline.task.clutter`) in
``clear.pick_rule`` order; :func:`seam_candidates` a seam detector's grasps on the whole scene, best
score first (:mod:`pipeline.detector.seam`). Each is located (a world pose), checked for the hand's
clearance beside the jaws and tied to the mask region under it; :mod:`pipeline.task.clear` plans
them in that order.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..camera import RGBDFrame
from ..detector.overlay import draw_detection
from ..detector.seam import Detect
from ..detector.seam_overlay import draw_seam
from ..errors import InputError
from ..perception.locate import GraspPose, locate
from ..perception.segmentation import SceneMask
from ..robot.arm import Robot
from ..settings import Settings
from .clutter import ObjectGrasp, ObjectRegion, grasps_per_object, hand_clear
from .detection import chosen_box_xy
from .seam_pick import ALL_NEAR_FAILED, NONE_LOCATED, SeamDetection, located_grasps, seam_detect
from .seam_pick import NO_GRASP as SEAM_NO_GRASP
from .timing import timed

NO_GRASP = "no object has a grip zone"
"""A pick's reason when no object has a grasp: the clearing run ends."""


def pick_order(grasps: list[ObjectGrasp], rule: str) -> list[ObjectGrasp]:
    """The objects' grasps in the order ``rule`` would pick them: ``cheapest`` (the lowest cost of the
    cell's choice: short lever arm, long contact, clearance), ``highest`` (the tallest top first: a
    pile from the top) or ``largest`` (the most mask pixels first)."""
    if rule == "cheapest":
        return sorted(grasps, key=lambda g: g.cost)
    if rule == "highest":
        return sorted(grasps, key=lambda g: (-g.region.top_m, g.cost))
    if rule == "largest":
        return sorted(grasps, key=lambda g: (-g.region.area_px, g.cost))
    raise InputError(f"clear.pick_rule {rule!r}: not cheapest, highest or largest")


@dataclass(frozen=True)
class Candidate:
    """A grasp a pick may execute: its world pose, the mask region under it, whether the hand clears
    its neighbours, where it is (the place a failure keeps the next detections from), how to draw
    it; or, with ``error``, why it could not be located."""

    pose: GraspPose | None
    label: int
    clear: bool
    box_xy: np.ndarray | None
    draw: Callable[[tuple[str, ...]], np.ndarray]
    error: str | None = None


def paper_candidates(
    scene: SceneMask,
    labels: np.ndarray,
    regions: list[ObjectRegion],
    robot: Robot,
    frame: RGBDFrame,
    settings: Settings,
    avoid_xy: np.ndarray,
    t: dict[str, float],
) -> tuple[list[Candidate], str | None]:
    """The paper's grasp of every object, in ``clear.pick_rule`` order, located (or (``[]``, the
    reason the run ends) when no object has a grip zone)."""
    with timed(t, "detect"):
        grasps = grasps_per_object(scene.gray, labels, regions, robot.gripper, frame.camera, settings, avoid_xy)
    if not grasps:
        return [], NO_GRASP
    with timed(t, "locate"):
        return _located_paper(grasps, robot, frame, scene, settings), None


def _located_paper(
    grasps: list[ObjectGrasp], robot: Robot, frame: RGBDFrame, scene: SceneMask, settings: Settings
) -> list[Candidate]:
    """Each object's grasp located, in ``clear.pick_rule`` order (one that cannot be: its error)."""
    out = []
    for g in pick_order(grasps, settings.clear.pick_rule):
        box = chosen_box_xy(g.grasp, frame.camera, scene.table_z)
        draw = lambda lines, g=g: draw_detection(g.grasp, lines)  # noqa: E731 - one per grasp
        try:
            p = locate(
                g.grasp,
                frame,
                scene,
                gripper=robot.gripper,
                p=settings.locate,
                work_size=g.detector.work_size,
                opening_m=g.opening_m,
            )
        except InputError as exc:
            out.append(Candidate(None, g.region.label, False, box, draw, f"locate: {exc}"))
            continue
        clear = hand_clear(scene, frame.camera, p, robot.gripper, settings.clear.hand_clearance_m)
        out.append(Candidate(p, g.region.label, clear, box, draw))
    return out


def seam_candidates(
    seam: Detect,
    scene: SceneMask,
    labels: np.ndarray,
    robot: Robot,
    frame: RGBDFrame,
    settings: Settings,
    avoid_xy: np.ndarray,
    t: dict[str, float],
) -> tuple[list[Candidate], str | None]:
    """A seam detector's grasps on the whole scene, best score first, located from the camera
    image; those within ``task.retry_exclusion_m`` of a failed pick, or over no object, left out.
    The detector returned none: (``[]``, the reason the run ends); it failed: one candidate with
    the failure as its error (a failed pick)."""
    with timed(t, "detect"):
        detection = seam_detect(
            seam,
            settings.task.detector,
            frame,
            scene,
            robot.gripper,
            settings.task.detector_timeout_s,
            settings.task.detector_max_grasps,
        )
    px_per_m = 1.0 / frame.camera.metres_per_pixel(float(frame.camera.T_world_cam[2, 3]) - scene.table_z)

    def drawer(k: int | None) -> Callable[[tuple[str, ...]], np.ndarray]:
        return lambda lines: draw_seam(
            frame.rgb, detection.grasps, k, px_per_m, detection.pad_width_m, detection.pad_thickness_m, lines
        )

    if detection.failure == SEAM_NO_GRASP:
        return [], NO_GRASP
    if detection.failure is not None:
        return [Candidate(None, 0, False, None, drawer(None), f"detector: {detection.failure}")], None
    with timed(t, "locate"):
        out, near = _located_seam(detection, labels, robot, frame, scene, settings, avoid_xy, drawer)
    if not out:
        reason = f"detector: {ALL_NEAR_FAILED if near else NONE_LOCATED}"
        return [Candidate(None, 0, False, None, drawer(None), reason)], None
    return out, None


def _located_seam(
    detection: SeamDetection,
    labels: np.ndarray,
    robot: Robot,
    frame: RGBDFrame,
    scene: SceneMask,
    settings: Settings,
    avoid_xy: np.ndarray,
    drawer: Callable[[int | None], Callable[[tuple[str, ...]], np.ndarray]],
) -> tuple[list[Candidate], int]:
    """The seam detection's grasps located, over an object and off failed places; how many were
    left out for being near a failed place."""
    out = []
    poses, near = located_grasps(
        detection, frame, scene, robot.gripper, settings.locate, avoid_xy, settings.task.retry_exclusion_m
    )
    for k, p in poses:
        xy = p.surface_world[:2]
        foot = np.round(frame.camera.project(np.array([[xy[0], xy[1], scene.table_z]]))[0]).astype(int)
        h, w = labels.shape
        label = int(labels[foot[1], foot[0]]) if 0 <= foot[0] < w and 0 <= foot[1] < h else 0
        if label == 0:  # over no object: a pick of nothing
            continue
        clear = hand_clear(scene, frame.camera, p, robot.gripper, settings.clear.hand_clearance_m)
        out.append(Candidate(p, label, clear, xy.copy(), drawer(k)))
    return out, near


__all__ = ["NO_GRASP", "Candidate", "paper_candidates", "pick_order", "seam_candidates"]
