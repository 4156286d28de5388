"""The cell's detection: the paper's detector on the cell's image, with the box made for each approach
opening in turn, finer strides when no grip zone is found, then the cell's choice among the candidates.

Takes the image the detector reads (the flattened depth mask's gray, or the camera's gray image), the
gripper's geometry and the camera; returns a :class:`~pipeline.detector.GraspPx`, the detector
settings that produced it and the approach opening.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..camera import work_pixel_size_m
from ..detector import GraspPx, detect
from ..robot.gripper import GripperGeometry
from ..settings import DetectorSettings, Settings
from .detector_box import detector_settings, grasp_openings_m
from .grasp_choice import choose

EVERY_ZONE_TRIED = "every grip zone lies near a failed grasp"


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


def _boxes_xy(grasp: GraspPx, camera, table_z: float, uv_work: np.ndarray) -> np.ndarray:
    assert grasp.binarized is not None
    uv = grasp.binarized.frame.to_input(np.atleast_2d(np.asarray(uv_work, dtype=float)))
    return camera.pixel_to_plane(np.atleast_2d(uv), table_z)[:, :2]


def chosen_box_xy(grasp: GraspPx, camera, table_z: float) -> np.ndarray:
    """(2,) world x, y of the chosen candidate's box centre on the table plane: the place a retry
    stays away from (box centres are what :func:`candidates_near` compares)."""
    if grasp.winner is None or grasp.binarized is None:
        raise ValueError("the grasp has no chosen candidate")
    return _boxes_xy(grasp, camera, table_z, grasp.candidates.uv_work[grasp.winner])[0]


def candidates_near(grasp: GraspPx, camera, table_z: float, avoid_xy: np.ndarray, radius_m: float) -> np.ndarray:
    """(n,) bool: which of ``grasp``'s candidates have their box centre, taken to the table plane,
    within ``radius_m`` of any of the (k, 2) world points ``avoid_xy``."""
    c = grasp.candidates
    if len(c) == 0 or len(avoid_xy) == 0 or grasp.binarized is None:
        return np.zeros(len(c), dtype=bool)
    xy = _boxes_xy(grasp, camera, table_z, c.uv_work)
    d = np.linalg.norm(xy[:, None, :] - np.asarray(avoid_xy, dtype=float)[None, :, :], axis=2)
    return (d < radius_m).any(axis=1)


def detect_grasp(
    image: np.ndarray,
    gripper: GripperGeometry,
    camera,
    settings: Settings,
    avoid_xy: np.ndarray | None = None,
    avoid_radius_m: float | None = None,
) -> tuple[GraspPx, DetectorSettings, float]:
    """The cell's detection: the paper's steps on ``image`` (the mask, or the camera's gray image),
    with the box made for each approach opening of ``robot.grasp_openings_m`` in turn until a grip
    zone is found (each with the finer-stride retries), then the cell's choice among the candidates.

    ``avoid_xy`` (k, 2), world metres: places of failed grasps (a retry; :func:`chosen_box_xy`).
    Candidates whose box centre lies within ``avoid_radius_m`` (default
    ``task.retry_exclusion_m``) of one are left out, and the choice is the cell's even under the
    paper's rule (the paper's steps 15-17 would pick the failed grasp again). When every candidate
    is left out the result is "no grip zone" (reason: every grip zone was tried).

    Returns the grasp, the detector settings that found it (the last tried if none did) and the
    approach opening, metres.
    """
    retry = avoid_xy is not None and len(avoid_xy) > 0
    robot_rule = settings.grasp_choice.rule != "paper" or retry
    table_z = settings.scene.table_height_m
    fallback: tuple[GraspPx, DetectorSettings, float] | None = None
    for opening in grasp_openings_m(gripper, settings):
        p = detector_settings(settings, gripper, camera, opening)
        grasp, p = detect_finer(image, p, settings.robot.finer_retries)
        if not grasp.found:
            continue
        if not robot_rule:
            return grasp, p, opening
        m_per_px = work_pixel_size_m(camera, p.work_size, table_z)
        excluded = (
            candidates_near(
                grasp,
                camera,
                table_z,
                np.asarray(avoid_xy),
                settings.task.retry_exclusion_m if avoid_radius_m is None else avoid_radius_m,
            )
            if retry
            else None
        )
        chosen = choose(grasp, settings.grasp_choice, m_per_px, excluded=excluded)
        if chosen is not None:
            return chosen, p, opening
        if fallback is None:  # a grip zone without the wanted clearance: kept in case no wider opening has one
            relaxed = choose(grasp, settings.grasp_choice, m_per_px, need_clearance=False, excluded=excluded)
            if relaxed is not None:
                fallback = (relaxed, p, opening)
    if fallback is not None:
        return fallback
    if grasp.found:  # candidates, but every one near a failed grasp
        grasp = dataclasses.replace(grasp, found=False, reason=EVERY_ZONE_TRIED, winner=None)
    return grasp, p, opening


__all__ = ["EVERY_ZONE_TRIED", "candidates_near", "chosen_box_xy", "detect_finer", "detect_grasp"]
