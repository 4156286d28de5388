"""One scene of the labelled grasp dataset: its capture and its candidate grasps, each executed.

:func:`label_scene` runs on a worker. It builds the scene of the bench trial ``(object, seed)``
(:func:`~pipeline.task.cycle.open_pick`), captures it, and proposes ``dataset.grasps_per_scene``
candidate grasps (:func:`candidates`): the paper's (the cell's own path), ``pca``'s, the best of
``antipodal``'s, and grasps drawn at random on the object (their centre on a mask pixel, any angle,
an opening up to the gripper's), so that failures are in the data too. Each candidate is then
executed from the same start state: the cell is built again from the same seed (the simulation is
deterministic, so the object rests where it rested), the candidate is located, planned, executed
and scored as a pick cycle. Its label: the object lifted and held (``grasp_success``), and placed
(``success``), with the failure reason.

The scene's files travel back in the report (:func:`encoded`): the colour image (PNG), the depth in
metres (32-bit float TIFF, NaN where invalid), the mask (PNG, 255 on the object) and the camera
model; :mod:`pipeline.dataset.writer` writes them.
"""

from __future__ import annotations

import base64
import io
import time
import traceback
from typing import Any

import cv2
import numpy as np

from ..detector import baselines
from ..detector.seam import Grasp, run_detector
from ..errors import InputError
from ..perception.locate import locate_uv
from ..runs.trial import Trial, with_overrides
from ..settings import Settings, validate_settings
from ..task.cycle import PickCell, execute_grasp, open_pick, perceive
from ..task.paper_pixel import paper_seam_grasp
from ..task.seam_pick import detector_view

ANTIPODAL_TAKEN = 3
"""Candidates taken from antipodal's ranking (its best few; the rest of the budget is random)."""
RANDOM_OPENING_MIN = 0.3
"""A random candidate's opening: at least this share of the gripper's widest, up to all of it."""
RANDOM_SEED_SALT = 0x5EED
"""Mixed into a scene's seed for its random candidates (not the scene's own draws)."""


def candidates(
    pick: PickCell, k: int, rng: np.random.Generator, timeout_s: float, max_grasps: int
) -> list[tuple[str, Grasp]]:
    """Up to ``k`` candidate grasps of ``pick``'s capture, each with its source (module notes)."""
    result = pick.result
    assert result.frame is not None and result.scene is not None
    out: list[tuple[str, Grasp]] = []
    paper = paper_seam_grasp(pick)
    if paper is not None:
        out.append(("paper", paper))
    view = detector_view(result.frame, result.scene, pick.robot.gripper)
    for name, fn, taken in (("pca", baselines.pca, 1), ("antipodal", baselines.antipodal, ANTIPODAL_TAKEN)):
        grasps, _ = run_detector(fn, view, timeout_s, max_grasps)
        out += [(name, g) for g in grasps[:taken]]
    out = out[:k]
    v, u = np.nonzero(view.mask)
    while len(out) < k and len(u):
        i = int(rng.integers(len(u)))
        opening = float(rng.uniform(RANDOM_OPENING_MIN, 1.0)) * view.max_opening_m
        out.append(("random", Grasp(float(u[i]), float(v[i]), float(rng.uniform(0.0, 180.0)), opening, 0.0)))
    return out


def _executed(settings: Settings, trial: Trial, g: Grasp, pick: PickCell | None) -> dict[str, Any]:
    """Execute ``g`` in ``pick`` (a fresh cell of the trial when None) and label it."""
    if pick is None:
        with open_pick(settings, trial.object_ref, trial.seed) as fresh:
            perceive(fresh, {})
            return _executed(settings, trial, g, fresh)
    result = pick.result
    assert result.frame is not None and result.scene is not None
    try:
        result.grasp = locate_uv(
            np.array([g.u, g.v]),
            g.angle_deg,
            result.frame,
            result.scene,
            pick.robot.gripper,
            settings.locate,
            g.opening_m,
            flattened=False,
        )
    except InputError as exc:
        return {"success": False, "grasp_success": False, "place_success": False, "failure_reason": f"locate: {exc}"}
    execute_grasp(pick, {})
    s = result.score
    return {
        "success": bool(s and s.success),
        "grasp_success": bool(s and s.grasp_success),
        "place_success": bool(s and s.place_success),
        "failure_reason": result.failure_reason,
        "opening_used_m": result.grasp.opening_m,
    }


def label_scene(data: dict, trial: Trial) -> dict[str, Any]:
    """The scene ``trial`` (its settings ``data``): its capture's files and its labelled candidates."""
    t0 = time.perf_counter()
    settings = validate_settings(with_overrides(data, trial))
    k = settings.dataset.grasps_per_scene
    rng = np.random.default_rng([trial.seed, RANDOM_SEED_SALT])
    with open_pick(settings, trial.object_ref, trial.seed) as pick:
        in_view = perceive(pick, {})
        result = pick.result
        assert result.frame is not None and result.scene is not None
        files = encoded(pick)
        task = settings.task
        found = candidates(pick, k, rng, task.detector_timeout_s, task.detector_max_grasps) if in_view else []
        labels = []
        fx = float(result.frame.camera.K[0, 0])
        for index, (source, g) in enumerate(found):
            px_per_m = fx / _depth_at(result.frame.depth_m, g, result.frame.camera)
            label = _executed(settings, trial, g, pick if index == 0 else None)
            labels.append(
                {
                    "index": index,
                    "source": source,
                    "u": g.u,
                    "v": g.v,
                    "angle_deg": g.angle_deg,
                    "opening_m": g.opening_m,
                    "opening_px": g.opening_m * px_per_m,
                    "jaw_px": pick.robot.gripper.finger_width_m * px_per_m,
                    "score": g.score,
                    **label,
                }
            )
    return {
        "key": trial.key,
        "object": result.object_name,
        "object_ref": trial.object_ref,
        "seed": trial.seed,
        "condition": trial.condition,
        "in_view": in_view,
        "grasps": labels,
        "files": files,
        "wall_s": time.perf_counter() - t0,
    }


def _depth_at(depth_m: np.ndarray, g: Grasp, camera: Any) -> float:
    """The depth under grasp ``g`` (the nearest valid within 2 px; the table's without one), m."""
    h, w = depth_m.shape
    u, v = int(round(g.u)), int(round(g.v))
    patch = depth_m[max(0, v - 2) : v + 3, max(0, u - 2) : u + 3]
    if np.isfinite(patch).any():
        return float(np.nanmin(patch))
    return float(camera.T_world_cam[2, 3])


def label_scene_safely(data: dict, trial: Trial) -> dict[str, Any]:
    """:func:`label_scene`, an exception turned into a scene without grasps and with its reason."""
    t0 = time.perf_counter()
    try:
        return label_scene(data, trial)
    except Exception as exc:
        return failed_scene(
            trial, f"error: {type(exc).__name__}: {' '.join(str(exc).split())}", t0, traceback.format_exc()
        )


def failed_scene(trial: Trial, reason: str, t0: float | None = None, trace: str | None = None) -> dict[str, Any]:
    """The report of a scene that could not be labelled (``reason``)."""
    return {
        "key": trial.key,
        "object": trial.object_ref,
        "object_ref": trial.object_ref,
        "seed": trial.seed,
        "condition": trial.condition,
        "in_view": False,
        "grasps": [],
        "error": reason,
        "traceback": trace,
        "wall_s": 0.0 if t0 is None else time.perf_counter() - t0,
    }


def encoded(pick: PickCell) -> dict[str, Any]:
    """The capture's files, base64: ``rgb`` PNG, ``depth`` float32 TIFF (metres, NaN invalid),
    ``mask`` PNG (255 object), and the ``camera`` model (plain JSON)."""
    import tifffile

    result = pick.result
    assert result.frame is not None and result.scene is not None
    frame, scene = result.frame, result.scene
    seen = scene.seen if scene.seen is not None else scene.mask > 0
    depth = io.BytesIO()
    tifffile.imwrite(depth, np.asarray(frame.depth_m, dtype=np.float32), compression="zlib")
    cam = frame.camera
    return {
        "rgb": _png(cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR)),
        "depth": base64.b64encode(depth.getvalue()).decode("ascii"),
        "mask": _png(np.where(seen, 255, 0).astype(np.uint8)),
        "camera": {
            "width": int(cam.width),
            "height": int(cam.height),
            "K": np.asarray(cam.K, dtype=float).tolist(),
            "T_world_cam": np.asarray(cam.T_world_cam, dtype=float).tolist(),
            "table_z_m": float(scene.table_z),
            "depth_unit": "m",
            "axes": "OpenCV: x right, y down, z forward; pixels u right, v down",
        },
    }


def _png(image: np.ndarray) -> str:
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise ValueError("PNG encoding failed")
    return base64.b64encode(buf.tobytes()).decode("ascii")


__all__ = ["candidates", "encoded", "failed_scene", "label_scene", "label_scene_safely"]
