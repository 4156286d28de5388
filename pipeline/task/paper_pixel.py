"""The paper's grasp, as the cell's own path finds it, given the way a seam detector gives one.

The cell runs the paper's detector on the flattened depth mask (:mod:`pipeline.task.detection`);
a seam detector, the gymnasium environment's action and the dataset give grasps in the camera
image's pixels (:mod:`pipeline.detector.seam`). :func:`paper_seam_grasp` turns the first into the
second: the camera pixel whose deprojection (with the depth ``locate`` reads under it) lands on the
paper's grasp point, its angle and the approach opening the cell chose.
"""

from __future__ import annotations

import copy

import numpy as np

from ..detector.seam import Grasp
from ..errors import InputError
from ..frames import WorkFrame
from ..perception.locate import surface_depth_m
from .cycle import PickCell
from .paper_grasp import paper_grasp

FIT_ITERATIONS = 3
"""Steps that move the pixel until it deprojects onto the paper's grasp point (2 suffice: the
depth under it stops changing)."""


def pixel_seeing(pick: PickCell, xy: np.ndarray, z: float, window_px: int) -> np.ndarray:
    """(2,) the camera pixel whose deprojection, with the nearest depth within ``window_px`` of it,
    lands on world ``xy``: projected at height ``z``, then again at the height the depth gives."""
    frame = pick.result.frame
    assert frame is not None
    cam = frame.camera
    uv = cam.project(np.array([[xy[0], xy[1], z]]))[0]
    for _ in range(FIT_ITERATIONS):
        try:
            depth = surface_depth_m(frame.depth_m, uv, window_px)
        except InputError:
            return uv
        seen = cam.deproject(uv, depth)
        uv = cam.project(np.array([[xy[0], xy[1], seen[2]]]))[0]
    return uv


def paper_seam_grasp(pick: PickCell) -> Grasp | None:
    """The cell's paper grasp of ``pick``'s capture (its detection, choice of candidate and the
    hand's clearance check, as ``bench`` runs them) in camera pixels; None without one."""
    result = pick.result
    settings = result.settings
    if result.scene is None or result.frame is None or not result.scene.mask.any():
        return None
    flattened = settings.perception.source == "depth"
    probe = copy.copy(result)  # the probe's detection leaves the pick's own result as it was
    opening = paper_grasp(probe, pick.robot, settings, np.zeros((0, 2)), settings.locate, flattened, {})
    g = probe.grasp_px
    if opening is None or g is None or probe.detector is None or g.angle_deg is None:
        return None
    assert g.u_work is not None and g.v_work is not None
    cam = result.frame.camera
    work = WorkFrame(cam.width, cam.height, probe.detector.work_size)
    point = (g.u_section_work, g.v_section_work) if g.u_section_work is not None else (g.u_work, g.v_work)
    uv_flat = work.to_input(np.array(point, dtype=float))
    target = cam.pixel_to_plane(uv_flat, result.scene.table_z)
    top = float(result.scene.height_at(uv_flat[None, :])[0]) + result.scene.table_z
    uv = pixel_seeing(pick, target[:2], top, settings.locate.depth_window_px)
    return Grasp(float(uv[0]), float(uv[1]), float(g.angle_deg), float(opening), 1.0)


__all__ = ["paper_seam_grasp", "pixel_seeing"]
