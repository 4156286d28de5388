"""The cell's detection: the paper's detector on the cell's image, with the box made for each approach
opening in turn, finer strides when no grip zone is found, then the cell's choice among the candidates.

Takes the image the detector reads (the flattened depth mask's gray, or the camera's gray image), the
gripper's geometry and the camera; returns a :class:`~pipeline.detector.GraspPx`, the detector
settings that produced it and the approach opening.
"""

from __future__ import annotations

import numpy as np

from ..detector import GraspPx, detect
from ..robot.gripper import GripperGeometry
from ..settings import DetectorSettings, Settings
from .detector_box import detector_settings, grasp_openings_m, work_pixel_size_m
from .grasp_choice import choose


def detect_finer(gray: np.ndarray, p: DetectorSettings, retries: int) -> tuple[GraspPx, DetectorSettings]:
    """The paper's detector; when it finds no grip zone, again with half the stride, ``retries`` times.

    A coarse stride can step over the one narrow place a box fits; halving it costs a few ms.
    Returns the last result and the settings that produced it.
    """
    grasp = detect(gray, p)
    while not grasp.found and retries > 0 and p.stride > 1:
        p = p.model_copy(update={"stride": max(1, p.stride // 2)})
        grasp = detect(gray, p)
        retries -= 1
    return grasp, p


def detect_grasp(
    image: np.ndarray, gripper: GripperGeometry, camera, settings: Settings
) -> tuple[GraspPx, DetectorSettings, float]:
    """The cell's detection: the paper's steps on ``image`` (the mask, or the camera's gray image),
    with the box made for each approach opening of ``robot.grasp_openings_m`` in turn until a grip
    zone is found (each with the finer-stride retries), then the cell's choice among the candidates.

    Returns the grasp, the detector settings that found it (the last tried if none did) and the
    approach opening, metres.
    """
    robot_rule = settings.grasp_choice.rule != "paper"
    fallback: tuple[GraspPx, DetectorSettings, float] | None = None
    for opening in grasp_openings_m(gripper, settings):
        p = detector_settings(settings, gripper, camera, opening)
        grasp, p = detect_finer(image, p, settings.robot.finer_retries)
        if not grasp.found:
            continue
        if not robot_rule:
            return grasp, p, opening
        m_per_px = work_pixel_size_m(camera, p.work_size, settings.scene.table_height_m)
        chosen = choose(grasp, settings.grasp_choice, m_per_px)
        if chosen is not None:
            return chosen, p, opening
        if fallback is None:  # a grip zone without the wanted clearance: kept in case no wider opening has one
            relaxed = choose(grasp, settings.grasp_choice, m_per_px, need_clearance=False)
            assert relaxed is not None  # without the clearance test choose always returns a grasp
            fallback = (relaxed, p, opening)
    if fallback is not None:
        return fallback
    return grasp, p, opening


__all__ = ["detect_finer", "detect_grasp"]
