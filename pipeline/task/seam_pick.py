"""A seam detector's grasp in the cell: its view of the capture, its grasps to a world pose.

:func:`detector_view` builds the :class:`~pipeline.detector.seam.DetectorView` of a capture: the
colour and depth the sensor gave, the camera pixels perception called object, the camera model
the pipeline trusts and the gripper's size. :func:`seam_pick` runs the detector (with the deadline
``task.detector_timeout_s``) and takes its grasps best score first: each is located from the camera
image (its pixel deprojected with the depth under it, :func:`~pipeline.perception.locate.locate_uv`),
and the first whose hand clears what stands beside the jaws (as for the paper's grasps) and that is
not within ``task.retry_exclusion_m`` of a failed grasp is the pick. The detector's list is its own
ranking; the cell does not re-rank it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..camera import RGBDFrame
from ..detector.seam import Detect, DetectorFailure, DetectorView, Grasp, run_detector
from ..errors import InputError
from ..perception.locate import GraspPose, locate_uv
from ..perception.segmentation import SceneMask
from ..robot.gripper import GripperGeometry
from ..settings import LocateSettings, Settings
from .clutter import hand_clear

NO_GRASP = "no grasp"
"""Failure reason (after ``detector: ``) when the detector returned an empty list."""
NONE_LOCATED = "none of its grasps could be located"
"""... when no grasp it returned could be located (no valid depth under its pixel)."""
ALL_NEAR_FAILED = "every grasp lies near a failed grasp"
"""... when each grasp it returned is within the retry exclusion of a failed one."""


@dataclass(frozen=True)
class SeamDetection:
    """What a seam detector returned for one capture and what the cell took.

    Attributes:
        name: the detector's spec (``task.detector``).
        grasps: its grasps, best score first (:class:`~pipeline.detector.seam.Grasp`, camera pixels).
        chosen: index into ``grasps`` of the one executed (None: none was).
        time_s: its wall time, seconds.
        failure: why nothing was taken (None when one was): the trial's reason after ``detector: ``.
        pad_width_m, pad_thickness_m: the gripper's pads (for drawing the grasps), metres.
    """

    name: str
    grasps: tuple[Grasp, ...] = ()
    chosen: int | None = None
    time_s: float = 0.0
    failure: str | None = None
    pad_width_m: float = 0.0
    pad_thickness_m: float = 0.0

    @property
    def grasp(self) -> Grasp | None:
        return None if self.chosen is None else self.grasps[self.chosen]

    def to_json(self) -> dict:
        """The report's ``grasp.pixel`` block of a seam detection."""
        g = self.grasp
        return {
            "detector": self.name,
            "found": g is not None,
            "reason": self.failure,
            "u": None if g is None else g.u,
            "v": None if g is None else g.v,
            "angle_deg": None if g is None else g.angle_deg,
            "opening_m": None if g is None else g.opening_m,
            "score": None if g is None else g.score,
            "chosen": self.chosen,
            "n_candidates": len(self.grasps),
            "time_s": self.time_s,
        }


@dataclass
class SeamPick:
    """The outcome of :func:`seam_pick`: the detection and the world grasp (None on a failure)."""

    detection: SeamDetection
    grasp: GraspPose | None = None
    tried: list[GraspPose] = field(default_factory=list)


def detector_view(frame: RGBDFrame, scene: SceneMask, gripper: GripperGeometry) -> DetectorView:
    """A capture as a seam detector sees it (module notes)."""
    cam = frame.camera
    seen = scene.seen if scene.seen is not None else scene.mask > 0
    return DetectorView(
        rgb=frame.rgb,
        depth_m=np.asarray(frame.depth_m, dtype=np.float32),
        mask=np.asarray(seen, dtype=bool),
        K=np.asarray(cam.K, dtype=float),
        T_world_cam=np.asarray(cam.T_world_cam, dtype=float),
        table_z=float(scene.table_z),
        max_opening_m=float(gripper.max_opening_m),
        finger_width_m=float(gripper.finger_width_m),
        finger_thickness_m=float(gripper.tip_thickness_m),
    )


def seam_detect(
    fn: Detect,
    name: str,
    frame: RGBDFrame,
    scene: SceneMask,
    gripper: GripperGeometry,
    timeout_s: float,
    max_grasps: int,
) -> SeamDetection:
    """Run the seam detector ``fn`` (spec ``name``) on a capture: its grasps best first (at most
    ``max_grasps``, ``task.detector_max_grasps``), or why it gave none (its ``failure``)."""
    view = detector_view(frame, scene, gripper)
    pads: dict[str, Any] = {"pad_width_m": view.finger_width_m, "pad_thickness_m": view.finger_thickness_m}
    try:
        grasps, elapsed = run_detector(fn, view, timeout_s, max_grasps)
    except DetectorFailure as exc:
        return SeamDetection(name, failure=str(exc), **pads)
    return SeamDetection(name, tuple(grasps), None, elapsed, None if grasps else NO_GRASP, **pads)


def located_grasps(
    detection: SeamDetection,
    frame: RGBDFrame,
    scene: SceneMask,
    gripper: GripperGeometry,
    p: LocateSettings,
    avoid_xy: np.ndarray,
    radius_m: float,
) -> tuple[list[tuple[int, GraspPose]], int]:
    """``detection``'s grasps located from the camera image, best first, as (index, pose), leaving
    out those that cannot be located and those within ``radius_m`` of a point of ``avoid_xy``
    (k, 2), world metres; and how many were left out for being near one."""
    avoid = np.asarray(avoid_xy, dtype=float).reshape(-1, 2)
    out: list[tuple[int, GraspPose]] = []
    near = 0
    for k, g in enumerate(detection.grasps):
        try:
            pose = locate_uv(np.array([g.u, g.v]), g.angle_deg, frame, scene, gripper, p, g.opening_m, flattened=False)
        except InputError:
            continue
        if len(avoid) and np.min(np.linalg.norm(avoid - pose.surface_world[:2], axis=1)) < radius_m:
            near += 1
            continue
        out.append((k, pose))
    return out, near


def seam_pick(
    detection: SeamDetection,
    frame: RGBDFrame,
    scene: SceneMask,
    gripper: GripperGeometry,
    settings: Settings,
    locate_settings: LocateSettings,
    avoid_xy: np.ndarray,
) -> SeamPick:
    """The grasp to execute among ``detection``'s (module notes); ``avoid_xy`` (k, 2), world
    metres: where earlier attempts failed. No grasp taken: the pick's ``grasp`` is None and its
    detection's ``failure`` says why."""
    if not detection.grasps:
        return SeamPick(detection)
    clearance = settings.clear.hand_clearance_m
    located: list[tuple[int, GraspPose]] = []
    poses, near_failed = located_grasps(
        detection, frame, scene, gripper, locate_settings, avoid_xy, settings.task.retry_exclusion_m
    )
    for k, pose in poses:
        located.append((k, pose))
        if hand_clear(scene, frame.camera, pose, gripper, clearance):
            return SeamPick(replace(detection, chosen=k), pose, [p for _, p in located])
    if located:  # none clears the hand: the detector's best that located
        k, pose = located[0]
        return SeamPick(replace(detection, chosen=k), pose, [p for _, p in located])
    return SeamPick(replace(detection, failure=ALL_NEAR_FAILED if near_failed else NONE_LOCATED))


__all__ = [
    "ALL_NEAR_FAILED",
    "NONE_LOCATED",
    "NO_GRASP",
    "SeamDetection",
    "SeamPick",
    "detector_view",
    "seam_detect",
    "seam_pick",
]
