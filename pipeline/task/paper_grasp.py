"""The paper's detector in the cycle: its grasp detected and located into the cycle's result, and,
when the hand would come down on the object beside the jaws, the cell's next choice whose hand clears.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..perception.locate import locate
from ..robot.arm import Robot
from ..settings import LocateSettings, Settings
from .clutter import hand_clear
from .cycle_result import CycleResult
from .detection import chosen_box_xy, detect_grasp
from .timing import timed

HAND_CHECK_GRASPS = 3
"""A grasp whose hand would come down on the object itself beside the jaws (a lying bottle held at
its neck, the hand on its body) gives way to the cell's next choice, up to this many of them."""


def _a_grasp_the_hand_clears(
    result: CycleResult, robot: Robot, settings: Settings, avoid_xy: np.ndarray, p: LocateSettings, flattened: bool
) -> float | None:
    """Replace ``result``'s grasp by the cell's next choice whose hand passes
    ``clear.hand_clearance_m`` above everything beside the jaws (:func:`~pipeline.task.clutter.hand_clear`),
    leaving out every candidate within the hand's half length (along the section) of a rejected one,
    where the hand would come down on the same thing; keep the first if none does. Returns the
    approach opening of the replacement (None: the first kept)."""
    assert result.scene is not None and result.frame is not None and result.grasp_px is not None
    cam, table_z = result.frame.camera, settings.scene.table_height_m
    radius = max(robot.gripper.hand_half_size_m[0], settings.task.retry_exclusion_m)
    avoid = np.asarray(avoid_xy, dtype=float).reshape(-1, 2)  # earlier failures: kept out at this radius too
    image = result.scene.gray if flattened else result.frame.gray
    tried = result.grasp_px
    for _ in range(HAND_CHECK_GRASPS - 1):
        avoid = np.vstack([avoid, chosen_box_xy(tried, cam, table_z)])
        grasp_px, detector, opening = detect_grasp(image, robot.gripper, cam, settings, avoid, radius)
        tried = grasp_px
        if not grasp_px.found:
            return None
        try:
            pose = locate(
                grasp_px,
                result.frame,
                result.scene,
                gripper=robot.gripper,
                p=p,
                work_size=detector.work_size,
                opening_m=opening,
                flattened=flattened,
            )
        except InputError:
            return None
        if hand_clear(result.scene, cam, pose, robot.gripper, settings.clear.hand_clearance_m):
            result.grasp_px, result.detector, result.grasp = grasp_px, detector, pose
            return opening
    return None


def paper_grasp(
    result: CycleResult,
    robot: Robot,
    settings: Settings,
    avoid_xy: np.ndarray,
    locate_settings: LocateSettings,
    flattened: bool,
    t: dict[str, float],
) -> float | None:
    """The paper's detector and locate into ``result`` (its grasp, or its failure reason); the
    approach opening of the grasp found and located (None: none was)."""
    assert result.scene is not None and result.frame is not None
    with timed(t, "detect"):
        image = result.scene.gray if flattened else result.frame.gray
        result.grasp_px, result.detector, opening = detect_grasp(
            image, robot.gripper, result.frame.camera, settings, avoid_xy
        )
    if not result.grasp_px.found:
        result.failure_reason = f"detector: {result.grasp_px.reason}"
        return None
    with timed(t, "locate"):
        try:
            result.grasp = locate(
                result.grasp_px,
                result.frame,
                result.scene,
                gripper=robot.gripper,
                p=locate_settings,
                work_size=result.detector.work_size,
                opening_m=opening,
                flattened=flattened,
            )
        except InputError as exc:  # the image led there: a failed task, not the user's input
            result.failure_reason = f"locate: {exc}"
            return None
    if not hand_clear(result.scene, result.frame.camera, result.grasp, robot.gripper, settings.clear.hand_clearance_m):
        with timed(t, "detect"):
            other = _a_grasp_the_hand_clears(result, robot, settings, avoid_xy, locate_settings, flattened)
        opening = opening if other is None else other
    return opening
