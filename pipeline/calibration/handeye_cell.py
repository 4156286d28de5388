"""Eye-to-hand calibration rehearsed in the simulated cell, against the simulator's truth.

The arm carries a ChArUco board (:mod:`.charuco`) on its flange: the board's printed face looks out
along the flange's z axis (the tool axis), ``calibration.handeye_mount_standoff_m`` beyond the TCP,
centred on the axis. To show it to the fixed top-down camera the arm turns the tool up.

1. **Poses.** Each of ``calibration.handeye_poses`` board poses is drawn from the seeded generator:
   the board centre ``handeye_height_m`` above the table, at most ``handeye_max_offset_m`` off the
   camera's axis, tilted from facing the camera by ``handeye_tilt_deg`` about a horizontal axis of
   random heading and turned about its normal by up to ``handeye_max_roll_deg``; kept when the
   whole print lies ``handeye_view_margin_px`` inside the image (the trusted camera model) and the
   cell's IK (:meth:`~pipeline.robot.kinematics.Kinematics.reach`, from home, clear of the table and
   the camera) reaches the flange pose the *nominal* mount asks for, with joints the arm's motors
   hold (:func:`holds`) and no part of the arm between the camera and the board (:func:`in_sight`).
2. **Capture.** The arm is put at the solution and held there by its motors (physics steps until
   it settles: a static pose, no motion blur); the board is put where the *true* mount puts it on
   the flange at the arm's actual joints; the camera renders through its sensor model
   (``scene.camera.sensor``: a D435's colour noise), each pixel the mean of
   ``handeye_supersample`` squared samples. The arm is rendered too (its collision shapes): a pose
   where it hides part of the board gives fewer corners, or none (the view is then dropped).
3. **Noise where a real cell has it.** The true mount is the nominal one moved by
   ``handeye_mount_error_mm`` in a random direction and turned ``handeye_mount_error_deg`` about a
   random axis; the joint readings the solver gets are the actual joints plus Gaussian encoder
   noise of ``handeye_joint_noise_deg``; the image noise is the sensor's, plus Gaussian noise of
   ``handeye_image_noise_sigma`` gray levels on each image when that is above 0 (drawn after the
   joint readings of the view, so the poses and readings do not depend on it).
4. **Solve** (:func:`~pipeline.calibration.handeye.calibrate_eye_to_hand`) from the flange poses at
   the readings (Pinocchio forward kinematics of the flange link) and the boards found, starting
   from the trusted camera model's K.
5. **Judge** against the truth: T_base_cam (mm, deg), the board's mount T_flange_board (mm, deg),
   fx, fy, cx, cy, and the reprojection RMS; limits ``calibration.max_handeye_*``.

World frame = robot base (:mod:`pipeline.frames`); metres and radians inside, mm and deg in figures.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import pinocchio as pin

from .. import atomic
from ..camera import PinholeCamera, model_camera
from ..errors import ConfigError, InputError
from ..frames import invert_T, make_T, pose_error, rot_z, transform_points
from ..robot.arm import Robot
from ..robot.kinematics import Kinematics
from ..settings import Settings
from ..task.cell import open_cell
from ..task.timing import Timings, timed
from .accuracy import intrinsics_rel_error
from .charuco import BoardDetection, CharucoSpec, add_charuco_board, detect_board, place_board
from .handeye import HandEyeResult, calibrate_eye_to_hand

SIGHT_SHORT_M = 0.002
"""A sight ray stops this short of the board point it looks at (the board's own mount is not in the
way; a geometric margin, not a tuning)."""


def flange_link(robot: Robot) -> str:
    """The link the board is mounted on: the arm's flange (``arm.flange_link``), else the TCP link."""
    return robot.spec.arm.flange_link or robot.spec.tcp_link


def link_pose(kin: Kinematics, link: str, q: np.ndarray) -> np.ndarray:
    """(4, 4) ``T_base_link`` at arm joints ``q`` (rad): Pinocchio forward kinematics."""
    if not kin.model.existFrame(link, pin.BODY):
        raise ConfigError(f"link {link!r} not in the kinematic model")
    pin.framesForwardKinematics(kin.model, kin.data, np.asarray(q, dtype=float))
    return kin.data.oMf[kin.model.getFrameId(link, pin.BODY)].homogeneous.copy()


def flange_pose(robot: Robot, q: np.ndarray) -> np.ndarray:
    """(4, 4) ``T_base_flange`` at arm joints ``q`` (rad): FK of the URDF PyBullet loaded."""
    return link_pose(robot.kinematics, flange_link(robot), q)


def nominal_mount(robot: Robot, spec: CharucoSpec, standoff_m: float) -> np.ndarray:
    """(4, 4) ``T_flange_board`` as designed (module notes): face out along flange z, centred."""
    T_flange_tcp = invert_T(flange_pose(robot, robot.spec.home_rad)) @ robot.kinematics.fk(robot.spec.home_rad)
    R = np.diag([1.0, -1.0, -1.0])  # board z (into the board) = -flange z: the print faces out
    centre = np.array([0.0, 0.0, float(T_flange_tcp[2, 3]) + standoff_m])
    return make_T(R, centre - R @ spec.centre_board())


def _random_axis(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def perturbed(T: np.ndarray, mm: float, deg: float, rng: np.random.Generator) -> np.ndarray:
    """``T`` moved ``mm`` in a random direction and turned ``deg`` about a random axis (its own frame)."""
    dT = make_T(cv2.Rodrigues(_random_axis(rng) * math.radians(deg))[0], _random_axis(rng) * mm / 1000.0)
    return T @ dT


def _in_view(cam: PinholeCamera, p_world: np.ndarray, margin_px: float) -> bool:
    p_cam = transform_points(cam.T_cam_world, p_world)
    if np.any(p_cam[:, 2] <= cam.near_m):
        return False
    uv = cam.project_cam(p_cam)
    return bool(np.all(uv >= margin_px) and np.all(uv <= [cam.width - 1 - margin_px, cam.height - 1 - margin_px]))


def holds(robot: Robot, q: np.ndarray) -> bool:
    """Put the arm at ``q`` (rad) and let its motors hold it (:meth:`Robot.move_to`): whether it
    settles there. Some IK branches the arm cannot hold (the UR5 with its wrist over, reaching up:
    it sagged 0.05-0.5 rad and swung the board out of view)."""
    robot.reset(q)
    return robot.move_to(q) < robot.settings.settle_steps


def in_sight(robot: Robot, cam: PinholeCamera, T_world_board: np.ndarray, spec: CharucoSpec) -> bool:
    """Whether the camera sees every board corner and the print's outline past the arm as it stands:
    a ray from the optical centre to each (stopping :data:`SIGHT_SHORT_M` short) hits no part of
    the robot (the Panda's elbow rose between the camera and the board in some poses)."""
    points = transform_points(T_world_board, np.vstack([spec.corners_board(), spec.outline_board()]))
    origin = cam.position_m
    direction = points - origin
    ends = points - SIGHT_SHORT_M * direction / np.linalg.norm(direction, axis=1, keepdims=True)
    return robot.body not in robot.world.ray_hits(np.repeat(origin[None], len(points), axis=0), ends)


@dataclass(frozen=True)
class PlannedPose:
    """One board pose: the arm joints (rad) and the board where the nominal mount puts it (world)."""

    q: np.ndarray
    T_world_board_nominal: np.ndarray


def plan_poses(
    settings: Settings, robot: Robot, spec: CharucoSpec, T_flange_board: np.ndarray, rng: np.random.Generator
) -> list[PlannedPose]:
    """``handeye_poses`` reachable board poses in view (module notes, step 1).

    Raises:
        ConfigError: a pose could not be found in ``handeye_pose_attempts`` draws.
    """
    c = settings.calibration
    cam = model_camera(settings)
    table_z = settings.scene.table_height_m
    kin = robot.kinematics
    T_flange_tcp = invert_T(flange_pose(robot, robot.spec.home_rad)) @ kin.fk(robot.spec.home_rad)
    outline, centre_b = spec.outline_board(), spec.centre_board()
    axis_xy = cam.position_m[:2]
    R_facing = cam.T_world_cam[:3, :3]  # board axes along the camera's: upright in the image, z away
    poses: list[PlannedPose] = []
    for k in range(c.handeye_poses):
        for _ in range(c.handeye_pose_attempts):
            heading = rng.uniform(-math.pi, math.pi)
            tilt = math.radians(rng.uniform(*c.handeye_tilt_deg))
            roll = math.radians(rng.uniform(-c.handeye_max_roll_deg, c.handeye_max_roll_deg))
            axis = np.array([math.cos(heading), math.sin(heading), 0.0])
            R = cv2.Rodrigues(axis * tilt)[0] @ R_facing @ rot_z(roll)
            offset = rng.uniform(-1.0, 1.0, 2) * c.handeye_max_offset_m
            centre = np.array([*(axis_xy + offset), table_z + rng.uniform(*c.handeye_height_m)])
            T_world_board = make_T(R, centre - R @ centre_b)
            if not _in_view(cam, transform_points(T_world_board, outline), c.handeye_view_margin_px):
                continue
            T_world_tcp = T_world_board @ invert_T(T_flange_board) @ T_flange_tcp
            q = kin.reach(T_world_tcp, robot.spec.home_rad, robot.settings)
            if q is not None and holds(robot, q) and in_sight(robot, cam, T_world_board, spec):
                poses.append(PlannedPose(q=q, T_world_board_nominal=T_world_board))
                break
        else:
            raise ConfigError(
                f"hand-eye: no reachable board pose in view after {c.handeye_pose_attempts} draws (pose {k + 1}); "
                "try calibration.handeye_height_m, handeye_tilt_deg or handeye_max_offset_m"
            )
    return poses


@dataclass(frozen=True)
class HandEyeCellReport:
    """The in-cell calibration and its errors against the truth.

    Attributes:
        result: the solved calibration.
        T_base_cam_true, T_flange_board_true, K_true: the simulator's truth.
        T_flange_board_nominal: the mount as designed.
        figures: the judged figures (``*_mm``, ``*_deg``, ``*_px``, relative intrinsics error).
        limits, failures: the ``calibration.max_handeye_*`` limits and the figures over them.
        views, views_found: poses captured, and those whose board was found.
        seed: the generator's seed.
    """

    result: HandEyeResult
    T_base_cam_true: np.ndarray
    T_flange_board_true: np.ndarray
    T_flange_board_nominal: np.ndarray
    K_true: np.ndarray
    figures: dict[str, float]
    limits: dict[str, float]
    failures: list[str]
    views: int
    views_found: int
    seed: int
    images: list[np.ndarray] = field(repr=False, default_factory=list)
    """(H, W, 3) BGR of every view, in order (with ``keep_images``)."""
    q_readings: list[np.ndarray] = field(repr=False, default_factory=list)
    """(n,) the joint readings (noisy, rad) of every view, in order."""
    T_base_flange_readings: list[np.ndarray] = field(repr=False, default_factory=list)
    """(4, 4) the flange pose at each reading, every view, in order."""
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return not self.failures

    def to_json(self, calibration_path: Path, out_dir: Path, robot: str, sensor: str) -> dict:
        """The report as ``report.json`` holds it (``pickdemo calibrate handeye``, a calibrated bench)."""
        r = self.result
        return {
            "passed": self.passed,
            "failures": self.failures,
            "figures": self.figures,
            "limits": self.limits,
            "robot": robot,
            "sensor": sensor,
            "seed": self.seed,
            "method": r.method,
            "views": self.views,
            "views_found": self.views_found,
            "T_base_cam_estimated": r.T_base_cam,
            "T_base_cam_true": self.T_base_cam_true,
            "T_flange_board_estimated": r.T_flange_board,
            "T_flange_board_true": self.T_flange_board_true,
            "T_flange_board_nominal": self.T_flange_board_nominal,
            "K_estimated": r.K,
            "K_true": self.K_true,
            "residuals": [x.to_json() for x in r.residuals],
            "timings_s": self.timings_s,
            "calibration": str(calibration_path),
            "log_dir": str(out_dir),
        }

    def write(self, folder: Path, settings: Settings) -> dict:
        """Write ``calibration.yaml`` (:mod:`.calibration_file`) and ``report.json`` (:meth:`to_json`)
        into ``folder`` (created); the report as written, in JSON types. ``settings``: the run's
        (the robot's name, the sensor, the board, the depth scale)."""
        from .calibration_file import build, write_calibration

        c = settings.calibration
        robot = Path(settings.robot.description).stem
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot create folder {folder}: {exc.strerror}") from None
        calibration = build(self.result, robot, c.handeye_depth_scale, CharucoSpec.from_settings(c))
        path = write_calibration(folder / "calibration.yaml", calibration)
        report = self.to_json(path, folder, robot, settings.scene.camera.sensor)
        report = json.loads(json.dumps(report, default=atomic.json_default))
        atomic.write_json(folder / "report.json", report)
        return report


def run_handeye(settings: Settings, seed: int, keep_images: bool = False) -> HandEyeCellReport:
    """The whole rehearsal (module notes) in a fresh cell; every draw from ``default_rng(seed)``."""
    c = settings.calibration
    rng = np.random.default_rng(seed)
    spec = CharucoSpec.from_settings(c)
    spec.cv_board()  # a board the dictionary cannot fill: InputError before the cell is built
    scene = settings.scene.model_copy(
        update={"camera": settings.scene.camera.model_copy(update={"supersample": c.handeye_supersample})}
    )
    t: Timings = {}
    with contextlib.ExitStack() as stack:
        with timed(t, "setup"):
            cell = stack.enter_context(open_cell(settings, rng, scene=scene))
            tmp = stack.enter_context(tempfile.TemporaryDirectory(prefix="pickdemo_handeye_"))
            world, robot = cell.world, cell.robot
            board = add_charuco_board(
                world, spec, c.handeye_board_thickness_m, c.handeye_texture_px_per_square, Path(tmp)
            )
            T_fb_nominal = nominal_mount(robot, spec, c.handeye_mount_standoff_m)
            T_fb_true = perturbed(T_fb_nominal, c.handeye_mount_error_mm, c.handeye_mount_error_deg, rng)
        with timed(t, "plan"):
            poses = plan_poses(settings, robot, spec, T_fb_nominal, rng)
        flanges: list[np.ndarray] = []
        detections: list[BoardDetection] = []
        images: list[np.ndarray] = []
        readings: list[np.ndarray] = []
        read_flanges: list[np.ndarray] = []
        sigma = math.radians(c.handeye_joint_noise_deg)
        for pose in poses:
            with timed(t, "move"):
                holds(robot, pose.q)
                q_true = robot.q()
                place_board(world, board, flange_pose(robot, q_true) @ T_fb_true)
            with timed(t, "capture"):
                frame = world.capture(model_camera(settings))
            q_read = q_true + rng.normal(0.0, sigma, q_true.shape)
            readings.append(q_read)
            read_flanges.append(flange_pose(robot, q_read))
            if c.handeye_image_noise_sigma > 0.0:
                noisy = frame.rgb + rng.normal(0.0, c.handeye_image_noise_sigma, frame.rgb.shape)
                frame = dataclasses.replace(frame, rgb=np.clip(np.rint(noisy), 0, 255).astype(np.uint8))
            with timed(t, "detect"):
                found = detect_board(frame.rgb, spec, c.handeye_min_corners)
            if keep_images:
                images.append(frame.bgr)
            if found is not None:
                flanges.append(read_flanges[-1])
                detections.append(found)
        truth = world.camera
        model = model_camera(settings)
        with timed(t, "solve"):
            result = calibrate_eye_to_hand(
                flanges,
                detections,
                (model.width, model.height),
                model.K,
                refine=c.handeye_intrinsics,
                method=c.handeye_method,
            )
    figures, limits = _figures(settings, result, truth.T_world_cam, T_fb_true, truth.K)
    failures = [k for k, lim in limits.items() if not figures[k] <= lim]
    return HandEyeCellReport(
        result=result,
        T_base_cam_true=truth.T_world_cam,
        T_flange_board_true=T_fb_true,
        T_flange_board_nominal=T_fb_nominal,
        K_true=truth.K,
        figures=figures,
        limits=limits,
        failures=failures,
        views=len(poses),
        views_found=len(detections),
        seed=seed,
        images=images,
        q_readings=readings,
        T_base_flange_readings=read_flanges,
        timings_s=t,
    )


def _figures(
    settings: Settings, result: HandEyeResult, T_base_cam_true: np.ndarray, T_fb_true: np.ndarray, K_true: np.ndarray
) -> tuple[dict[str, float], dict[str, float]]:
    c = settings.calibration
    cam_t, cam_r = pose_error(result.T_base_cam, T_base_cam_true)
    mount_t, mount_r = pose_error(result.T_flange_board, T_fb_true)
    figures = {
        "cam_translation_mm": cam_t * 1000.0,
        "cam_rotation_deg": math.degrees(cam_r),
        "mount_translation_mm": mount_t * 1000.0,
        "mount_rotation_deg": math.degrees(mount_r),
        "reprojection_rms_px": result.reprojection_rms_px,
        "intrinsics_rms_px": result.intrinsics_rms_px,
        "intrinsics_max_rel_error": intrinsics_rel_error(result.K, K_true),
        "residual_max_mm": max(r.translation_m for r in result.residuals) * 1000.0,
        "residual_max_deg": math.degrees(max(r.rotation_rad for r in result.residuals)),
    }
    limits = {
        "cam_translation_mm": c.max_handeye_translation_mm,
        "cam_rotation_deg": c.max_handeye_rotation_deg,
        "mount_translation_mm": c.max_handeye_mount_mm,
        "reprojection_rms_px": c.max_handeye_reprojection_px,
    }
    return figures, limits


__all__ = [
    "HandEyeCellReport",
    "flange_pose",
    "holds",
    "in_sight",
    "link_pose",
    "nominal_mount",
    "plan_poses",
    "run_handeye",
]
