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

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..camera import PinholeCamera, model_camera
from ..errors import ConfigError
from ..frames import invert_T, make_T, pose_error, rot_z, transform_points
from ..perception.fusion import fuse
from ..perception.locate import R_WORLD_TCP_DOWN
from ..robot.arm import Robot
from ..settings import CalibrationSettings, Settings
from ..task.cell import open_cell
from ..task.detector_box import work_pixel_size_m
from ..task.sensing import capture_frames
from .targets import Board, add_board, add_marker, place_board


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
        raise ConfigError("calibration board does not fit the camera's view; use fewer or smaller squares")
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


# --- 2. markers --------------------------------------------------------------------------------------


def marker_points(c: CalibrationSettings, cam: PinholeCamera, table_z: float) -> np.ndarray:
    """(M, 3) marker top centres on a grid spanning ``marker_fov_fraction`` of the view, metres."""
    nu, nv = c.markers_grid
    f = c.marker_fov_fraction
    us = (cam.width - 1) / 2 + np.linspace(-0.5, 0.5, nu) * f * (cam.width - 1)
    vs = (cam.height - 1) / 2 + np.linspace(-0.5, 0.5, nv) * f * (cam.height - 1)
    uv = np.array([[u, v] for v in vs for u in us])
    return cam.pixel_to_plane(uv, table_z + c.marker_height_m)


def find_markers(
    gray: np.ndarray, expected_uv: np.ndarray, min_area_px: float, gray_max: float, pad_px: int
) -> list[np.ndarray | None]:
    """Centre (2,) of the dark blob nearest each expected pixel (within half the grid spacing), or None.

    Blobs are the pixels darker than ``gray_max`` (``calibration.marker_gray_max``) with at least
    ``min_area_px`` pixels; each centre is the darkness-weighted (``1 - gray``) centroid over the
    blob's bounding box grown by ``pad_px`` (``calibration.marker_blob_pad_px``), which uses the
    anti-aliased edge pixels and is sub-pixel accurate.
    """
    mask = (gray < gray_max).astype(np.uint8)
    n, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    h, w = gray.shape
    blobs = []
    for i in range(1, n):
        if stats[i, cv2.CC_STAT_AREA] < min_area_px:
            continue
        x0, y0 = stats[i, cv2.CC_STAT_LEFT] - pad_px, stats[i, cv2.CC_STAT_TOP] - pad_px
        x1 = stats[i, cv2.CC_STAT_LEFT] + stats[i, cv2.CC_STAT_WIDTH] + pad_px
        y1 = stats[i, cv2.CC_STAT_TOP] + stats[i, cv2.CC_STAT_HEIGHT] + pad_px
        x0, y0, x1, y1 = max(0, x0), max(0, y0), min(w, x1), min(h, y1)
        weight = 1.0 - gray[y0:y1, x0:x1]
        vs, us = np.mgrid[y0:y1, x0:x1]
        blobs.append(np.array([(weight * us).sum(), (weight * vs).sum()]) / weight.sum())
    spacing = (
        np.min([np.linalg.norm(a - b) for i, a in enumerate(expected_uv) for b in expected_uv[i + 1 :]])
        if len(expected_uv) > 1
        else np.inf
    )
    out: list[np.ndarray | None] = []
    for e in expected_uv:
        d = [np.linalg.norm(b - e) for b in blobs]
        out.append(blobs[int(np.argmin(d))] if d and min(d) < spacing / 2 else None)
    return out


# --- 3. touch test -----------------------------------------------------------------------------------


TOUCH_MAX_JOINT_TURN_RAD = 1.0
"""Largest turn of any joint a touch makes straight from the last marker's hover pose (more: by home)."""


TOUCH_WAYPOINT_RAD = 0.05
"""Largest joint turn between the waypoints of a touch move (each settled in turn)."""


def _move(robot: Robot, q: np.ndarray) -> None:
    """Settle at ``q`` through waypoints on the straight joint-space line, at most
    :data:`TOUCH_WAYPOINT_RAD` apart: one settle across a large turn overshoots on a lighter arm
    (the xArm7's wrist swung 30-90 deg off and its fingers into the table)."""
    q0 = robot.q()
    n = max(1, math.ceil(float(np.abs(q - q0).max()) / TOUCH_WAYPOINT_RAD))
    for k in range(1, n + 1):
        robot.move_to(q0 + (q - q0) * (k / n))


def touch(robot: Robot, target_world: np.ndarray, clearance_m: float, hover_m: float) -> np.ndarray | None:
    """Drive the pads to ``clearance_m`` above ``target_world`` via a hover pose ``hover_m`` higher;
    where they arrive, or None."""
    offset = np.array([0.0, 0.0, robot.gripper.pad_below_tcp_m + clearance_m])
    T_touch = make_T(R_WORLD_TCP_DOWN, np.asarray(target_world) + offset)
    T_hover = make_T(R_WORLD_TCP_DOWN, np.asarray(target_world) + offset + [0.0, 0.0, hover_m])
    kin, s = robot.kinematics, robot.settings
    # Every hover pose is solved from home: neighbouring markers then get neighbouring joint
    # positions (solved from the last one, a redundant arm drifts along its null space, and the
    # settle between two far-apart solutions swept a hand through the table).
    hover = kin.reach(T_hover, robot.spec.home_rad, s)
    if hover is None:
        return None
    if np.abs(hover - robot.q()).max() > TOUCH_MAX_JOINT_TURN_RAD:
        _move(robot, robot.spec.home_rad)  # another branch: by home, above the table
    _move(robot, hover)
    down = kin.reach(T_touch, hover, s)
    if down is None:
        return None
    _move(robot, down)
    arrived = robot.tcp_pose()[:3, 3] - offset
    _move(robot, hover)
    return arrived


# --- the whole check ---------------------------------------------------------------------------------


MARKER_DEPTH_WINDOW = 0.5
"""Share of a marker's side, centred on its found pixel, whose valid depths' median is its depth."""


def marker_depth_m(depth_m: np.ndarray, uv: np.ndarray, side_px: float) -> float:
    """Depth of a marker found at pixel ``uv``: the median of the valid depths (metres, (H, W), NaN
    invalid) over the central :data:`MARKER_DEPTH_WINDOW` of its ``side_px`` square (a flat print:
    one value when the depth is exact; a stereo camera's noise averaged over its pixels); NaN when
    none is valid."""
    h, w = depth_m.shape
    u, v = (int(round(float(c))) for c in uv)
    r = max(0, int(MARKER_DEPTH_WINDOW * side_px / 2.0))
    patch = depth_m[max(0, v - r) : min(h, v + r + 1), max(0, u - r) : min(w, u + r + 1)]
    valid = patch[np.isfinite(patch)]
    return float(np.median(valid)) if valid.size else math.nan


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
    with (
        open_cell(settings, np.random.default_rng(c.seed), gui=gui, visuals=True, scene=scene) as cell,
        tempfile.TemporaryDirectory(prefix="pickdemo_calibrate_") as tmp,
    ):
        world, robot = cell.world, cell.robot
        truth = world.camera
        board = add_board(
            world, c.board_squares, c.board_square_m, c.board_thickness_m, c.board_texture_px_per_square, Path(tmp)
        )
        views = []
        for T in board_poses(c, board, model, table_z, world.rng):
            place_board(world, board, T)
            gray = world.capture(model).gray
            found = find_corners(gray, board, c.corner_window_px)
            if found is not None:
                found = label_corners(found, board, T, model)
            views.append(BoardView(T_world_board=T, corners_px=found, gray=gray))
        world.remove_body(board.body)
        markers_true = marker_points(c, truth, table_z)
        for p in markers_true:
            add_marker(world, p, c.marker_size_m, c.marker_height_m)
        frames = capture_frames(world, model, settings)  # a noisy sensor: the cell's fused frames
        frame = fuse(frames).frame if len(frames) > 1 else frames[0]
        side_px = c.marker_size_m / model.metres_per_pixel(float(model.position_m[2] - table_z))
        area = c.min_marker_area_fraction * side_px**2
        found_uv = find_markers(frame.gray, model.project(markers_true), area, c.marker_gray_max, c.marker_blob_pad_px)
        markers = []
        for p_true, uv in zip(markers_true, found_uv, strict=False):
            if uv is None:
                markers.append(MarkerResult(p_true, None, None, None))
                continue
            depth = marker_depth_m(frame.depth_m, uv, side_px)
            p_dep = model.deproject(uv, depth)
            markers.append(MarkerResult(p_true, uv, p_dep, touch(robot, p_dep, c.touch_clearance_m, c.touch_hover_m)))
        usable = [v for v in views if v.corners_px is not None]
        if len(usable) >= 3:
            rms, K_est, T_est = estimate_camera(views, board, (model.width, model.height))
        else:
            rms, K_est, T_est = math.inf, np.full((3, 3), np.nan), np.full((4, 4), np.nan)
        m_per_work_px = work_pixel_size_m(model, settings.detector.work_size, table_z)
        return _judge(c, rms, K_est, T_est, model, truth, board, views, markers, m_per_work_px, frame.gray)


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
