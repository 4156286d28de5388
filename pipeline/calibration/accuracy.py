"""The pixel-to-world calibration check, against the simulator's ground truth.

Three measurements, each compared with the camera model the pipeline trusts (``camera`` section,
:func:`pipeline.camera.model_camera`) and, to check the method itself, with the mounted camera
(``scene.camera``, ground truth):

1. **Camera calibration.** A checkerboard on a thin textured box is rendered in several poses
   (one flat on the table, the others tilted); OpenCV finds its corners (``findChessboardCorners``,
   ``cornerSubPix``), estimates ``K`` (``calibrateCamera``, no distortion: the simulated camera is an
   ideal pinhole) and, from the known board poses, ``T_world_cam`` (``solvePnP`` per pose, averaged).
2. **Deprojection.** Flat markers at known world points across the view are found in the image
   (dark blobs, centroids), deprojected with the model camera and metric depth, and compared with
   where they are.
3. **Touch test.** The TCP is driven (IK, position control, physics steps) to the pixel-derived
   marker points, pads a small clearance above them, and where it arrives is compared with where
   the markers are.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..camera import PinholeCamera, model_camera, work_pixel_size_m
from ..errors import ConfigError
from ..frames import invert_T, make_T, pose_error, rot_z, transform_points
from ..perception.fusion import fuse
from ..settings import CalibrationSettings, Settings
from ..task.cell import open_cell
from ..task.sensing import capture_frames
from ..task.timing import Timings, timed
from .markers import find_markers, marker_depth_m, marker_points
from .targets import Board, add_board, add_marker, place_board
from .touch import touch


@dataclass(frozen=True)
class BoardView:
    """One rendered board pose. ``corners_px`` (N, 2) camera px or None when not found."""

    T_world_board: np.ndarray
    corners_px: np.ndarray | None
    gray: np.ndarray


@dataclass(frozen=True)
class MarkerResult:
    """One marker: true top centre, found pixel, deprojected point, touch arrival (world, metres)."""

    true_world: np.ndarray
    uv: np.ndarray | None
    deprojected_world: np.ndarray | None
    touched_world: np.ndarray | None

    @property
    def deprojection_error_m(self) -> float | None:
        return (
            None if self.deprojected_world is None else float(np.linalg.norm(self.deprojected_world - self.true_world))
        )

    @property
    def touch_error_m(self) -> float | None:
        return None if self.touched_world is None else float(np.linalg.norm(self.touched_world - self.true_world))


@dataclass(frozen=True)
class CalibrationReport:
    """Figures of the check (the ``--json`` keys) plus what is needed to draw them."""

    figures: dict[str, float]
    limits: dict[str, float]
    failures: list[str]
    K_est: np.ndarray
    T_world_cam_est: np.ndarray
    model: PinholeCamera
    truth: PinholeCamera
    board: Board
    views: list[BoardView] = field(repr=False)
    markers: list[MarkerResult] = field(repr=False)
    marker_gray: np.ndarray | None = field(repr=False, default=None)
    timings_s: dict[str, float] = field(default_factory=dict)
    """Wall time per stage, s: setup, board (renders, corners), markers (capture, blobs, depth),
    touch, estimate (OpenCV's calibration)."""

    @property
    def passed(self) -> bool:
        return not self.failures

    def to_json(self) -> dict:
        out: dict[str, Any] = dict(self.figures)
        out.update(
            passed=self.passed,
            failures=self.failures,
            limits=self.limits,
            K_estimated=self.K_est,
            K_model=self.model.K,
            K_true=self.truth.K,
            T_world_cam_estimated=self.T_world_cam_est,
            T_world_cam_model=self.model.T_world_cam,
            T_world_cam_true=self.truth.T_world_cam,
            boards_found=sum(v.corners_px is not None for v in self.views),
            boards=len(self.views),
            markers_found=sum(m.uv is not None for m in self.markers),
            markers=len(self.markers),
            timings_s=self.timings_s,
        )
        return out


# --- poses -------------------------------------------------------------------------------------------


def _in_view(cam: PinholeCamera, p_world: np.ndarray, margin_px: float) -> bool:
    p_cam = transform_points(cam.T_cam_world, p_world)
    if np.any(p_cam[:, 2] <= cam.near_m):
        return False
    uv = cam.project_cam(p_cam)
    return bool(
        np.all(uv >= margin_px)
        and np.all(uv[:, 0] <= cam.width - 1 - margin_px)
        and np.all(uv[:, 1] <= cam.height - 1 - margin_px)
    )


def board_poses(
    c: CalibrationSettings, board: Board, cam: PinholeCamera, table_z: float, rng: np.random.Generator
) -> list[np.ndarray]:
    """``n_poses`` board poses, all fully in view of ``cam``.

    Pose 0 lies flat on the table under the view centre (the reference a user would measure). The
    others are tilted by ``min_tilt_fraction`` to 1 of ``max_tilt_deg`` about axes spread evenly
    around the vertical (each shifted by up to ``heading_jitter`` of the spacing, so the principal
    point is seen from all sides), turned at random, shifted by up to ``max_offset_m``, and lifted so
    no edge dips below ``lift_m`` above the table. A pose that leaves the view is drawn again with
    tilt and offset scaled by ``pose_retry_shrink``, at most ``pose_attempts`` times.

    Raises:
        ConfigError: no pose fits the view (board too large for the camera).
    """
    centre = cam.pixel_to_plane(np.array([(cam.width - 1) / 2, (cam.height - 1) / 2]), table_z)
    poses = [make_T(t=[centre[0], centre[1], table_z + board.thickness_m])]
    margin = 2.0 * (c.corner_window_px + 1)
    if not _in_view(cam, transform_points(poses[0], board.outline_board()), margin):
        size = 2.0 * board.half_extents_m[:2]
        w, h = cam.width, cam.height
        view = cam.pixel_to_plane(np.array([[-0.5, -0.5], [w - 0.5, h - 0.5]]), table_z)
        vx, vy = np.abs(view[1, :2] - view[0, :2])
        raise ConfigError(
            f"calibration board ({size[0]:.3f} x {size[1]:.3f} m) does not fit the camera's view "
            f"({vx:.3f} x {vy:.3f} m of table, {margin:g} px margins); use fewer or smaller squares "
            f"(calibration.board_squares, calibration.board_square_m)"
        )
    radius = float(np.linalg.norm(board.half_extents_m[:2]))
    n_tilted = c.n_poses - 1
    for k in range(n_tilted):
        shrink = 1.0
        for _ in range(c.pose_attempts):
            heading = 2 * math.pi * (k + rng.uniform(-c.heading_jitter, c.heading_jitter)) / n_tilted
            tilt = math.radians(shrink * rng.uniform(c.min_tilt_fraction, 1.0) * c.max_tilt_deg)
            axis = np.array([math.cos(heading), math.sin(heading), 0.0])
            R = cv2.Rodrigues(axis * tilt)[0] @ rot_z(rng.uniform(-math.pi, math.pi))
            lift = c.lift_m + radius * math.sin(tilt)
            t = centre + np.array([*(shrink * rng.uniform(-c.max_offset_m, c.max_offset_m, 2)), lift])
            T = make_T(R, t)
            if _in_view(cam, transform_points(T, board.outline_board()), margin):
                poses.append(T)
                break
            shrink *= c.pose_retry_shrink
        else:
            raise ConfigError(f"calibration: no tilted board pose fits the view after {c.pose_attempts} draws")
    return poses


# --- 1. camera calibration ---------------------------------------------------------------------------


def find_corners(gray: np.ndarray, board: Board, window_px: int) -> np.ndarray | None:
    """(N, 2) sub-pixel inner corners of a (H, W) gray image in [0, 1], OpenCV's order, or None.

    ``findChessboardCorners`` needs 8 bits; ``cornerSubPix`` refines on the float image so the
    anti-aliased edge levels are not rounded.
    """
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    ok, corners = cv2.findChessboardCorners(np.round(gray * 255).astype(np.uint8), board.inner_corners, flags=flags)
    if not ok:
        return None
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-4)
    corners = cv2.cornerSubPix(gray.astype(np.float32), corners, (window_px, window_px), (-1, -1), crit)
    return corners.reshape(-1, 2).astype(float)


def label_corners(found_px: np.ndarray, board: Board, T_world_board: np.ndarray, cam: PinholeCamera) -> np.ndarray:
    """Reorder found corners to :meth:`Board.corners_board` order.

    OpenCV lists the grid row by row but may start from any of its four corners; the corner
    positions are symmetric under either flip, so the flip is chosen by projecting the known board
    corners with ``cam``. Only the labelling, not the measurement, depends on it.
    """
    expected = cam.project(transform_points(T_world_board, board.corners_board()))
    cols, rows = board.inner_corners
    grid = found_px.reshape(rows, cols, 2)
    options = [grid, grid[::-1], grid[:, ::-1], grid[::-1, ::-1]]
    errors = [np.linalg.norm(o.reshape(-1, 2) - expected, axis=1).mean() for o in options]
    return options[int(np.argmin(errors))].reshape(-1, 2).copy()


def _mean_pose(Ts: list[np.ndarray]) -> np.ndarray:
    t = np.mean([T[:3, 3] for T in Ts], axis=0)
    U, _, Vt = np.linalg.svd(np.sum([T[:3, :3] for T in Ts], axis=0))
    R = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
    return make_T(R, t)


def estimate_camera(
    views: list[BoardView], board: Board, size: tuple[int, int]
) -> tuple[float, np.ndarray, np.ndarray]:
    """(reprojection RMS px, K (3, 3), T_world_cam (4, 4)) from the views whose corners were found."""
    used = [(v, v.corners_px) for v in views if v.corners_px is not None]
    obj = [board.corners_board().astype(np.float32) for _ in used]
    img = [corners.astype(np.float32).reshape(-1, 1, 2) for _, corners in used]
    flags = cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K1 | cv2.CALIB_FIX_K2 | cv2.CALIB_FIX_K3
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 200, 1e-12)
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img, size, None, None, flags=flags, criteria=crit)
    Ts = []
    for v, corners in used:
        ok, rvec, tvec = cv2.solvePnP(board.corners_board(), corners, K, dist, flags=cv2.SOLVEPNP_ITERATIVE)
        T_cam_board = make_T(cv2.Rodrigues(rvec)[0], tvec.reshape(3))
        Ts.append(v.T_world_board @ invert_T(T_cam_board))
    return float(rms), K, _mean_pose(Ts)


def intrinsics_rel_error(K_est: np.ndarray, K_ref: np.ndarray) -> float:
    """Largest relative error of fx, fy, cx, cy."""
    idx = [(0, 0), (1, 1), (0, 2), (1, 2)]
    return max(abs(K_est[i] - K_ref[i]) / abs(K_ref[i]) for i in idx)


# --- the whole check ---------------------------------------------------------------------------------


def run_check(settings: Settings, gui: bool = False) -> CalibrationReport:
    """Run the three measurements in a fresh world (seeded by ``calibration.seed``) and judge them."""
    c = settings.calibration
    model = model_camera(settings)
    table_z = settings.scene.table_height_m
    # The check renders each pixel as the mean of supersample x supersample samples, as a sensor
    # integrates light over its area: sub-pixel corners need it (the pick cycle does not).
    scene = settings.scene.model_copy(
        update={"camera": settings.scene.camera.model_copy(update={"supersample": c.supersample})}
    )
    t: Timings = {}
    with contextlib.ExitStack() as stack:
        with timed(t, "setup"):
            cell = stack.enter_context(
                open_cell(settings, np.random.default_rng(c.seed), gui=gui, visuals=True, scene=scene)
            )
            tmp = stack.enter_context(tempfile.TemporaryDirectory(prefix="pickdemo_calibrate_"))
            world, robot = cell.world, cell.robot
            truth = world.camera
            board = add_board(
                world, c.board_squares, c.board_square_m, c.board_thickness_m, c.board_texture_px_per_square, Path(tmp)
            )
        views = []
        with timed(t, "board"):
            for T in board_poses(c, board, model, table_z, world.rng):
                place_board(world, board, T)
                gray = world.capture(model).gray
                found = find_corners(gray, board, c.corner_window_px)
                if found is not None:
                    found = label_corners(found, board, T, model)
                views.append(BoardView(T_world_board=T, corners_px=found, gray=gray))
            world.remove_body(board.body)
        with timed(t, "markers"):
            markers_true = marker_points(c, truth, table_z)
            for p in markers_true:
                add_marker(world, p, c.marker_size_m, c.marker_height_m)
            frames = capture_frames(world, model, settings)  # a noisy sensor: the cell's fused frames
            frame = fuse(frames).frame if len(frames) > 1 else frames[0]
            side_px = c.marker_size_m / model.metres_per_pixel(float(model.position_m[2] - table_z))
            area = c.min_marker_area_fraction * side_px**2
            found_uv = find_markers(
                frame.gray, model.project(markers_true), area, c.marker_gray_max, c.marker_blob_pad_px
            )
        markers = []
        for p_true, uv in zip(markers_true, found_uv, strict=False):
            if uv is None:
                markers.append(MarkerResult(p_true, None, None, None))
                continue
            with timed(t, "markers"):
                p_dep = model.deproject(uv, marker_depth_m(frame.depth_m, uv, side_px))
            with timed(t, "touch"):
                arrived = touch(robot, p_dep, c.touch_clearance_m, c.touch_hover_m)
            markers.append(MarkerResult(p_true, uv, p_dep, arrived))
        with timed(t, "estimate"):
            usable = [v for v in views if v.corners_px is not None]
            if len(usable) >= 3:
                rms, K_est, T_est = estimate_camera(views, board, (model.width, model.height))
            else:
                rms, K_est, T_est = math.inf, np.full((3, 3), np.nan), np.full((4, 4), np.nan)
        m_per_work_px = work_pixel_size_m(model, settings.detector.work_size, table_z)
        report = _judge(c, rms, K_est, T_est, model, truth, board, views, markers, m_per_work_px, frame.gray)
        if report.failures:  # say why, where the set-up explains it (pipeline/calibration/fit.py)
            from .fit import calibration_findings

            findings = calibration_findings(settings, robot.kinematics, truth, robot.gripper.pad_below_tcp_m)
            report = dataclasses.replace(report, failures=report.failures + [f.line() for f in findings if not f.ok])
    return dataclasses.replace(report, timings_s=t)


def _stats(values: list[float | None]) -> tuple[float, float]:
    vals = [v for v in values if v is not None]
    if len(vals) < len(values) or not vals:
        return math.inf, math.inf
    return float(np.mean(vals)), float(np.max(vals))


def _judge(
    c: CalibrationSettings,
    rms: float,
    K_est: np.ndarray,
    T_est: np.ndarray,
    model: PinholeCamera,
    truth: PinholeCamera,
    board: Board,
    views: list[BoardView],
    markers: list[MarkerResult],
    m_per_work_px: float,
    marker_gray: np.ndarray,
) -> CalibrationReport:
    ext_t, ext_r = pose_error(T_est, model.T_world_cam)
    true_t, true_r = pose_error(T_est, truth.T_world_cam)
    dep_mean, dep_max = _stats([m.deprojection_error_m for m in markers])
    touch_mean, touch_max = _stats([m.touch_error_m for m in markers])
    figures = {
        "reprojection_rms_px": rms,
        "intrinsics_max_rel_error": intrinsics_rel_error(K_est, model.K),
        "extrinsic_translation_mm": ext_t * 1000.0,
        "extrinsic_rotation_deg": math.degrees(ext_r),
        "deprojection_mean_mm": dep_mean * 1000.0,
        "deprojection_max_mm": dep_max * 1000.0,
        "deprojection_mean_px": dep_mean / m_per_work_px,
        "touch_mean_mm": touch_mean * 1000.0,
        "touch_max_mm": touch_max * 1000.0,
        "truth_intrinsics_max_rel_error": intrinsics_rel_error(K_est, truth.K),
        "truth_extrinsic_translation_mm": true_t * 1000.0,
        "truth_extrinsic_rotation_deg": math.degrees(true_r),
    }
    limits = {
        "reprojection_rms_px": c.max_reprojection_rms_px,
        "intrinsics_max_rel_error": c.max_intrinsics_rel_error,
        "extrinsic_translation_mm": c.max_extrinsic_translation_mm,
        "extrinsic_rotation_deg": c.max_extrinsic_rotation_deg,
        "deprojection_mean_px": c.max_deprojection_mean_px,
        "touch_mean_mm": c.max_touch_mm,
        "touch_max_mm": c.max_touch_mm,
        "truth_intrinsics_max_rel_error": c.max_intrinsics_rel_error,
        "truth_extrinsic_translation_mm": c.max_extrinsic_translation_mm,
        "truth_extrinsic_rotation_deg": c.max_extrinsic_rotation_deg,
    }
    failures = [k for k, lim in limits.items() if not figures[k] <= lim]
    return CalibrationReport(
        figures=figures,
        limits=limits,
        failures=failures,
        K_est=K_est,
        T_world_cam_est=T_est,
        model=model,
        truth=truth,
        board=board,
        views=views,
        markers=markers,
        marker_gray=marker_gray,
    )


__all__ = ["CalibrationReport", "run_check", "estimate_camera", "find_corners", "marker_points"]
