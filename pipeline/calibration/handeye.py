"""Eye-to-hand calibration: the fixed camera in the robot's base, and the board on the flange.

Given N pairs ``(T_base_flange_i, T_cam_board_i)`` (the robot's forward kinematics at its joint
readings; the board's pose in each image), both unknowns are constant::

    T_cam_board_i = T_cam_base @ T_base_flange_i @ T_flange_board

**Solver: ``cv2.calibrateRobotWorldHandEye``** (Shah's closed form or Li's, ``calibration.handeye_method``).
OpenCV states it as ``cTw_i wTb = cTg gTb_i`` (the camera on the gripper looking at a fixed
pattern, "world"). Eye-to-hand is the same equation with the roles exchanged: inverting both
sides of the chain above gives ``T_board_cam_i T_cam_base = T_board_flange T_flange_base_i``, so
OpenCV's camera is our board, its world our camera, its gripper our flange:

- inputs: ``R/t_world2cam`` = ``T_board_cam_i`` (the inverted board poses), ``R/t_base2gripper`` =
  ``T_flange_base_i`` (the inverted flange poses);
- outputs: ``R/t_base2world`` = ``T_cam_base``, ``R/t_gripper2cam`` = ``T_board_flange``.

Why this one rather than ``cv2.calibrateHandEye`` (AX = XB) on inverted poses: eye-to-hand has two
unknowns, the camera in the base and the board on the flange, and the user needs both (the
first is the calibration, the second checks the mount and gives the per-pose residuals).
``calibrateHandEye`` solves for one, from the *relative* motions between pose pairs, and leaves the
other to be averaged out of the N chains afterwards; ``calibrateRobotWorldHandEye`` solves both at
once from the absolute poses, every pose weighing the same.

**Intrinsics** are refined from the same views first (``cv2.calibrateCamera`` on the ChArUco
corners, the factory intrinsics as the start; OpenCV 5 has no ``calibrateCameraCharuco``):
fx, fy, cx, cy free, distortion held at zero (the simulated camera is an ideal pinhole; a real
RealSense colour stream reports near-zero distortion too). The board poses are calibrateCamera's
own, consistent with the refined K.

Residuals per pose: the board pose predicted through the solved chain against the measured one
(mm, deg), and the board corners projected through the predicted pose against where they were
found (RMS px). Frames as :mod:`pipeline.frames`; metres, radians inside.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import InputError
from ..frames import invert_T, make_T, pose_error
from .charuco import BoardDetection

METHODS = {"shah": cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH, "li": cv2.CALIB_ROBOT_WORLD_HAND_EYE_LI}
"""``calibration.handeye_method`` -> OpenCV's flag."""

MIN_POSES = 3
"""Fewest poses the robot-world solvers accept (two independent rotation axes and one more)."""

INTRINSICS_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 200, 1e-12)
"""calibrateCamera's stop: converged to the last bit, as the calibration check's (accuracy.py)."""


@dataclass(frozen=True)
class PoseResidual:
    """One pose through the solved chain: translation (m) and rotation (rad) of the predicted board
    pose against the measured one, and the corners' reprojection RMS (px) through the prediction."""

    translation_m: float
    rotation_rad: float
    reprojection_rms_px: float

    def to_json(self) -> dict:
        return {
            "translation_mm": self.translation_m * 1000.0,
            "rotation_deg": math.degrees(self.rotation_rad),
            "reprojection_rms_px": self.reprojection_rms_px,
        }


@dataclass(frozen=True)
class HandEyeResult:
    """The eye-to-hand calibration.

    Attributes:
        T_base_cam: (4, 4) the camera (OpenCV frame) in the robot base, metres.
        T_flange_board: (4, 4) the board frame (:mod:`.charuco`) on the flange, metres.
        K: (3, 3) intrinsics, pixels (pixel-centre convention); dist: (5,) OpenCV distortion.
        width, height: image size, px.
        intrinsics_rms_px: calibrateCamera's RMS reprojection error (each view its own board pose).
        reprojection_rms_px: RMS of every corner reprojected through the hand-eye chain, px.
        residuals: one per pose used.
        method: the OpenCV method (``shah`` | ``li``).
    """

    T_base_cam: np.ndarray
    T_flange_board: np.ndarray
    K: np.ndarray
    dist: np.ndarray
    width: int
    height: int
    intrinsics_rms_px: float
    reprojection_rms_px: float
    residuals: tuple[PoseResidual, ...]
    method: str

    @property
    def n_poses(self) -> int:
        return len(self.residuals)


def solve_robot_world(
    T_base_flange: Sequence[np.ndarray], T_cam_board: Sequence[np.ndarray], method: str = "shah"
) -> tuple[np.ndarray, np.ndarray]:
    """(T_base_cam, T_flange_board), each (4, 4), from N >= 3 pose pairs (module notes).

    Raises:
        InputError: fewer than :data:`MIN_POSES` pairs, unequal counts, or OpenCV refuses them.
    """
    if len(T_base_flange) != len(T_cam_board):
        raise InputError(f"hand-eye: {len(T_base_flange)} flange poses but {len(T_cam_board)} board poses")
    if len(T_base_flange) < MIN_POSES:
        raise InputError(f"hand-eye: {len(T_base_flange)} poses, at least {MIN_POSES} needed")
    T_board_cam = [invert_T(np.asarray(T, dtype=float)) for T in T_cam_board]
    T_flange_base = [invert_T(np.asarray(T, dtype=float)) for T in T_base_flange]
    try:
        R_cam_base, t_cam_base, R_board_flange, t_board_flange = cv2.calibrateRobotWorldHandEye(
            [T[:3, :3] for T in T_board_cam],
            [T[:3, 3].reshape(3, 1) for T in T_board_cam],
            [T[:3, :3] for T in T_flange_base],
            [T[:3, 3].reshape(3, 1) for T in T_flange_base],
            method=METHODS[method],
        )
    except cv2.error as exc:
        raise InputError(f"hand-eye: OpenCV refused the poses: {str(exc).strip().splitlines()[-1]}") from None
    T_cam_base = make_T(R_cam_base, np.asarray(t_cam_base).reshape(3))
    T_board_flange = make_T(R_board_flange, np.asarray(t_board_flange).reshape(3))
    return invert_T(T_cam_base), invert_T(T_board_flange)


def refine_intrinsics(
    detections: Sequence[BoardDetection], size: tuple[int, int], K0: np.ndarray, refine: str
) -> tuple[np.ndarray, np.ndarray, float, list[np.ndarray]]:
    """(K (3, 3), dist (5,), RMS px, T_cam_board per view) by ``cv2.calibrateCamera`` from ``K0``.

    ``refine``: ``factory`` keeps ``K0`` and only solves the board poses; ``focal`` frees one focal
    length (fx = fy at K0's aspect, the principal point kept); ``full`` frees fx, fy, cx, cy.
    Distortion is held at zero always (module notes).
    """
    obj = [d.corners_board.astype(np.float32).reshape(-1, 1, 3) for d in detections]
    img = [d.corners_px.astype(np.float32).reshape(-1, 1, 2) for d in detections]
    flags = (
        cv2.CALIB_USE_INTRINSIC_GUESS
        | cv2.CALIB_ZERO_TANGENT_DIST
        | cv2.CALIB_FIX_K1
        | cv2.CALIB_FIX_K2
        | cv2.CALIB_FIX_K3
    )
    if refine == "factory":
        flags |= cv2.CALIB_FIX_FOCAL_LENGTH | cv2.CALIB_FIX_PRINCIPAL_POINT
    elif refine == "focal":
        flags |= cv2.CALIB_FIX_ASPECT_RATIO | cv2.CALIB_FIX_PRINCIPAL_POINT
    elif refine != "full":
        raise InputError(f"hand-eye: intrinsics {refine!r}: factory, focal or full")
    rms, K, dist, rvecs, tvecs = cv2.calibrateCamera(
        obj, img, size, np.asarray(K0, dtype=float).copy(), np.zeros(5), flags=flags, criteria=INTRINSICS_CRITERIA
    )
    poses = [make_T(cv2.Rodrigues(r)[0], np.asarray(t).reshape(3)) for r, t in zip(rvecs, tvecs, strict=True)]
    return np.asarray(K, dtype=float), np.asarray(dist, dtype=float).reshape(-1)[:5], float(rms), poses


def _reprojection(detection: BoardDetection, T_cam_board: np.ndarray, K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """(N,) pixel distances of the found corners from their projection through ``T_cam_board``."""
    rvec = cv2.Rodrigues(T_cam_board[:3, :3])[0]
    proj, _ = cv2.projectPoints(detection.corners_board, rvec, T_cam_board[:3, 3], K, dist)
    return np.linalg.norm(proj.reshape(-1, 2) - detection.corners_px, axis=1)


def calibrate_eye_to_hand(
    T_base_flange: Sequence[np.ndarray],
    detections: Sequence[BoardDetection],
    size: tuple[int, int],
    K0: np.ndarray,
    refine: str = "focal",
    method: str = "shah",
) -> HandEyeResult:
    """The whole calibration from N flange poses and the board found in each view (module notes).

    Args:
        T_base_flange: N (4, 4) flange poses in the base, from the joint readings.
        detections: the board's corners in the N images, same order.
        size: (width, height) of the images, px.
        K0: (3, 3) the factory intrinsics (the start of the refinement).
        refine: what to re-estimate of K, ``factory`` | ``focal`` | ``full`` (``calibration.handeye_intrinsics``).
        method: ``shah`` | ``li``.
    """
    if len(detections) != len(T_base_flange):
        raise InputError(f"hand-eye: {len(T_base_flange)} flange poses but {len(detections)} board views")
    if len(detections) < MIN_POSES:
        raise InputError(f"hand-eye: the board was found in {len(detections)} views, at least {MIN_POSES} needed")
    K, dist, intr_rms, T_cam_board = refine_intrinsics(detections, size, K0, refine)
    T_base_cam, T_flange_board = solve_robot_world(T_base_flange, T_cam_board, method)
    T_cam_base = invert_T(T_base_cam)
    residuals, distances = [], []
    for T_bf, T_cb, det in zip(T_base_flange, T_cam_board, detections, strict=True):
        predicted = T_cam_base @ np.asarray(T_bf, dtype=float) @ T_flange_board
        dt, dr = pose_error(predicted, T_cb)
        d = _reprojection(det, predicted, K, dist)
        distances.append(d)
        residuals.append(PoseResidual(dt, dr, float(np.sqrt(np.mean(d**2)))))
    all_d = np.concatenate(distances)
    return HandEyeResult(
        T_base_cam=T_base_cam,
        T_flange_board=T_flange_board,
        K=K,
        dist=dist,
        width=int(size[0]),
        height=int(size[1]),
        intrinsics_rms_px=intr_rms,
        reprojection_rms_px=float(np.sqrt(np.mean(all_d**2))),
        residuals=tuple(residuals),
        method=method,
    )


__all__ = [
    "METHODS",
    "HandEyeResult",
    "PoseResidual",
    "calibrate_eye_to_hand",
    "refine_intrinsics",
    "solve_robot_world",
]
