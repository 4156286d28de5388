"""``pickdemo grasp``: one grasp from a real RGB-D capture (colour, depth, intrinsics) and, with a
hand-eye calibration, its pose in the robot's base frame.

Inputs (each read within limits; any problem one line, exit 2):

- ``--rgb``: an 8-bit colour image (PNG, JPEG), (H, W, 3);
- ``--depth``: aligned to the colour image, (H, W): a 16-bit PNG in depth units (``--depth-scale``
  metres per unit; default the calibration's ``depth_scale``, else 0.001: RealSense millimetres)
  or a float32 TIFF in metres; 0, NaN and inf are "no depth";
- ``--intrinsics``: a JSON with the RealSense names (``width, height, fx, fy, ppx, ppy`` [, ``model,
  coeffs``]) or a ``calibration.yaml``; its size must be the image's;
- ``--calibration``: ``calibration.yaml`` of ``pickdemo calibrate handeye`` (``T_base_cam``).

The capture goes through the cell's perception (:func:`~pipeline.perception.segmentation.segment`)
with the table plane fitted from the capture's depth (``perception.table_plane: fit``). Without a
calibration the world frame is the fitted table's: z up out of the table, origin on the table
under the camera, x along the image's -v (only the pixels are reported then). With one, the world
is the robot base and the table's height is where the fitted plane meets the optical axis. The
detector is the cell's (``--detector``, default ``task.detector``), the gripper the robot's
(``--robot``). Prints one JSON object: found, the pixel grasp (u, v, angle_deg, opening_m, score)
and, with a calibration, ``base`` (position_m, yaw_deg, opening_m, score); writes the overlay
(``--overlay``, default ``grasp.png`` beside the colour image). Exit 0 with a grasp, 1 without.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import cv2
import numpy as np

from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from .common import add_config_arguments, add_detector_argument, add_robot_argument, info, print_json, settings_from

NAME = "grasp"

MAX_IMAGE_MB = 256.0
"""Largest colour or depth file read (a 4K float32 depth image is 32 MB: a cap, not a tuning)."""

DEFAULT_DEPTH_SCALE = 0.001
"""Metres per unit of a 16-bit depth PNG without a calibration: the RealSense default (1 mm)."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--rgb", required=True, metavar="PNG", help="colour image, 8-bit, aligned with the depth")
    p.add_argument("--depth", required=True, metavar="PNG|TIFF", help="16-bit PNG (depth units) or float32 TIFF (m)")
    p.add_argument("--intrinsics", required=True, metavar="FILE", help="RealSense-named JSON or calibration.yaml")
    # dest not "calibration": settings_from would make the file the *simulated* cell's trusted model
    p.add_argument(
        "--calibration",
        dest="calibration_file",
        metavar="FILE",
        help="calibration.yaml (T_base_cam): the grasp in the base frame",
    )
    p.add_argument("--depth-scale", type=float, metavar="M", help="metres per 16-bit depth unit (default 0.001)")
    p.add_argument("--overlay", metavar="PNG", help="where to write the overlay (default grasp.png beside --rgb)")
    add_config_arguments(p)
    add_robot_argument(p)
    add_detector_argument(p)


def _decode(path: Path, what: str, flags: int) -> np.ndarray:
    from ..input_files import read_bytes

    data = read_bytes(path, MAX_IMAGE_MB, what)
    try:
        img = cv2.imdecode(np.frombuffer(data, np.uint8), flags)
    except cv2.error:
        img = None
    if img is None or img.size == 0:
        raise InputError(f"{what} {path}: not an image OpenCV can read")
    return img


def read_rgb(path: Path) -> np.ndarray:
    """(H, W, 3) uint8 RGB."""
    img = _decode(path, "colour image", cv2.IMREAD_UNCHANGED)
    if img.dtype != np.uint8:
        raise InputError(f"colour image {path}: {img.dtype} pixels, 8-bit colour expected")
    if img.ndim == 2 or img.shape[2] not in (3, 4):
        raise InputError(f"colour image {path}: {1 if img.ndim == 2 else img.shape[2]} channels, 3 expected")
    return np.ascontiguousarray(cv2.cvtColor(img, cv2.COLOR_BGRA2RGB if img.shape[2] == 4 else cv2.COLOR_BGR2RGB))


def read_depth(path: Path, scale_m: float) -> np.ndarray:
    """(H, W) float depth in metres, NaN where there is none (module notes)."""
    img = _decode(path, "depth image", cv2.IMREAD_UNCHANGED)
    if img.ndim != 2:
        raise InputError(f"depth image {path}: {img.shape[2]} channels, one expected")
    if img.dtype == np.uint16:
        depth = img.astype(float) * scale_m
    elif img.dtype == np.float32:
        depth = img.astype(float)
    else:
        raise InputError(f"depth image {path}: {img.dtype} pixels; a 16-bit PNG or a float32 TIFF expected")
    depth[~np.isfinite(depth) | (depth <= 0.0)] = np.nan
    if not np.isfinite(depth).any():
        raise InputError(f"depth image {path}: no pixel has a depth (all zero or invalid)")
    return depth


def table_frame(K: np.ndarray, depth_m: np.ndarray, settings: Any) -> np.ndarray:
    """(4, 4) T_world_cam of the fitted table's frame (module notes).

    Raises:
        InputError: no table plane can be fitted to the depth.
    """
    from ..camera import PinholeCamera, RGBDFrame
    from ..perception.table_plane import camera_points, fit_plane

    h, w = depth_m.shape
    cam = PinholeCamera(w, h, K, np.eye(4), settings.scene.camera.near_m, settings.scene.camera.far_m)
    frame = RGBDFrame(rgb=np.zeros((h, w, 3), np.uint8), depth_m=depth_m, seg=np.full((h, w), -1), camera=cam)
    k = settings.perception.fit_stride_px
    plane = fit_plane(camera_points(frame)[::k, ::k].reshape(-1, 3), settings.perception)
    if plane is None or plane.d <= 0.0:
        raise InputError("depth image: no table plane found in it (the table must fill much of the view)")
    z_cam = -plane.n  # world z (up, towards the camera) in camera coordinates
    x_cam = np.array([0.0, -1.0, 0.0]) - z_cam * (-z_cam[1])  # image up, in the table's plane
    x_cam /= np.linalg.norm(x_cam)
    R_cam_world = np.column_stack([x_cam, np.cross(z_cam, x_cam), z_cam])
    T = np.eye(4)
    T[:3, :3] = R_cam_world.T
    T[:3, 3] = [0.0, 0.0, plane.d]
    return T


def _table_z(camera: Any, depth_m: np.ndarray, settings: Any) -> float:
    """World z of the fitted table where the optical axis meets it (the base frame of a calibration)."""
    T_table_cam = table_frame(camera.K, depth_m, settings)
    T_world_table = camera.T_world_cam @ np.linalg.inv(T_table_cam)
    return float(T_world_table[2, 3])


def _pixel_json(u: float, v: float, angle: float, opening: float | None, score: float | None) -> dict:
    return {"u": float(u), "v": float(v), "angle_deg": float(angle), "opening_m": opening, "score": score}


def run(args: argparse.Namespace) -> int:
    from .. import atomic
    from ..calibration.calibration_file import read_calibration, read_intrinsics
    from ..camera import PinholeCamera, RGBDFrame
    from ..perception.segmentation import segment
    from ..robot.description import load_robot_description

    if args.depth_scale is not None and not (math.isfinite(args.depth_scale) and 0.0 < args.depth_scale <= 1.0):
        raise InputError(f"--depth-scale {args.depth_scale}: metres per unit in (0, 1] expected")
    args.overrides = [*args.overrides, "perception.table_plane=fit"]
    settings = settings_from(args)
    rgb_path = Path(args.rgb)
    overlay = atomic.check_output_file(args.overlay or rgb_path.with_name("grasp.png"), "--overlay", (".png",))
    intr = read_intrinsics(Path(args.intrinsics))
    calibration = read_calibration(Path(args.calibration_file)) if args.calibration_file else None
    scale = args.depth_scale or (calibration.depth_scale if calibration else DEFAULT_DEPTH_SCALE)
    rgb = read_rgb(rgb_path)
    depth = read_depth(Path(args.depth), scale)
    h, w = rgb.shape[:2]
    if depth.shape != (h, w):
        raise InputError(
            f"depth image {args.depth}: {depth.shape[1]} x {depth.shape[0]}, the colour image is {w} x {h}"
        )
    if (intr.width, intr.height) != (w, h):
        raise InputError(f"intrinsics {args.intrinsics}: for {intr.width} x {intr.height}, the images are {w} x {h}")
    if calibration is not None and (calibration.camera.width, calibration.camera.height) != (w, h):
        raise InputError(
            f"calibration {args.calibration_file}: its camera is {calibration.camera.width} x "
            f"{calibration.camera.height}, the images are {w} x {h}"
        )
    near, far = settings.scene.camera.near_m, settings.scene.camera.far_m
    if calibration is None:
        camera = PinholeCamera(w, h, intr.K, table_frame(intr.K, depth, settings), near, far)
        table_z = 0.0
    else:
        camera = PinholeCamera(w, h, intr.K, calibration.T_base_cam_array, near, far)
        table_z = _table_z(camera, depth, settings)
    frame = RGBDFrame(rgb=rgb, depth_m=depth, seg=np.full((h, w), -1, np.int64), camera=camera)
    scene = segment(frame, table_z, settings.perception)
    gripper = load_robot_description(settings.robot.description).gripper
    settings = settings.model_copy(update={"scene": settings.scene.model_copy(update={"table_height_m": table_z})})
    out, image = _detect(frame, scene, gripper, settings)
    if calibration is None:
        out.pop("base", None)
    out |= {
        "calibration": args.calibration_file,
        "table_z_m": table_z if calibration else None,
        "overlay": str(overlay),
    }
    atomic.write_image(overlay, image)
    print_json(out)
    info(f"overlay written to {overlay}")
    return EXIT_OK if out["found"] else EXIT_TASK_FAILED


def _base_json(pose: Any, score: float | None) -> dict:
    return {
        "position_m": [float(x) for x in pose.position_m],
        "yaw_deg": math.degrees(pose.yaw_rad),
        "opening_m": float(pose.opening_m),
        "score": score,
        "T_base_tcp": pose.T_world_tcp,
    }


def _detect(frame: Any, scene: Any, gripper: Any, settings: Any) -> tuple[dict, np.ndarray]:
    """The cell's detector on the capture: (the JSON, the overlay BGR image)."""
    from ..detector.seam import load_detector

    fn = load_detector(settings.task.detector)
    if fn is None:
        return _paper(frame, scene, gripper, settings)
    from ..detector.seam_overlay import draw_seam
    from ..task.seam_pick import seam_detect, seam_pick

    t = settings.task
    detection = seam_detect(fn, t.detector, frame, scene, gripper, t.detector_timeout_s, t.detector_max_grasps)
    pick = seam_pick(detection, frame, scene, gripper, settings, settings.locate, np.zeros((0, 2)))
    g, pose = pick.detection.grasp, pick.grasp
    out: dict[str, Any] = {"found": pose is not None, "detector": t.detector, "reason": pick.detection.failure}
    if g is not None and pose is not None:
        out |= _pixel_json(g.u, g.v, g.angle_deg, g.opening_m, g.score) | {"base": _base_json(pose, g.score)}
    cam = frame.camera
    px_per_m = 1.0 / cam.metres_per_pixel(float(cam.T_world_cam[2, 3]) - scene.table_z)
    image = draw_seam(
        frame.rgb,
        pick.detection.grasps,
        pick.detection.chosen,
        px_per_m,
        gripper.finger_width_m,
        gripper.tip_thickness_m,
        (f"detector {t.detector}: " + ("found" if pose is not None else str(out["reason"])),),
    )
    return out, image


@dataclass(frozen=True)
class _Hand:
    """What the cell's grasp choice reads of the robot: its gripper (no simulator here)."""

    gripper: Any


def _paper(frame: Any, scene: Any, gripper: Any, settings: Any) -> tuple[dict, np.ndarray]:
    """The paper's detector as the cell runs it (:func:`~pipeline.task.paper_grasp.paper_grasp`:
    the cell's candidate choice, the next candidate when the hand would not clear the object)."""
    from ..detector.overlay import draw_detection
    from ..task.cycle_result import CycleResult
    from ..task.paper_grasp import paper_grasp

    result = CycleResult(object_name="capture", seed=0, settings=settings, frame=frame, scene=scene)
    hand = cast(Any, _Hand(gripper))
    paper_grasp(result, hand, settings, np.zeros((0, 2)), settings.locate, True, {})
    grasp_px, pose = result.grasp_px, result.grasp
    assert grasp_px is not None
    out: dict[str, Any] = {"found": pose is not None, "detector": "paper", "reason": result.failure_reason}
    lines: tuple[str, ...] = ()
    if pose is not None and grasp_px.angle_deg is not None:
        out |= {"criterion": grasp_px.criterion}
        out |= _pixel_json(pose.uv[0], pose.uv[1], grasp_px.angle_deg, pose.opening_m, None)
        out["base"] = _base_json(pose, None)
        x, y, z = pose.position_m
        lines = (f"x={x:.3f} y={y:.3f} z={z:.3f} m  yaw={math.degrees(pose.yaw_rad):.1f} deg",)
    return out, draw_detection(grasp_px, lines)
