"""The eye-to-hand solver on synthetic poses with a known answer (no simulator)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from pipeline.calibration.charuco import BoardDetection, CharucoSpec
from pipeline.calibration.handeye import calibrate_eye_to_hand, solve_robot_world
from pipeline.errors import InputError
from pipeline.frames import invert_T, make_T, pose_error


def _random_T(rng: np.random.Generator, t_scale: float) -> np.ndarray:
    R = cv2.Rodrigues(rng.normal(size=3))[0]
    return make_T(R, rng.uniform(-t_scale, t_scale, 3))


def _truth(rng: np.random.Generator):
    T_base_cam = make_T(cv2.Rodrigues(np.array([math.pi, 0.0, 0.0]) + rng.normal(0, 0.1, 3))[0], [0.5, 0.0, 0.84])
    T_flange_board = make_T(cv2.Rodrigues(rng.normal(0, 0.2, 3))[0], [-0.07, -0.06, 0.14])
    return T_base_cam, T_flange_board


@pytest.mark.parametrize("method", ["shah", "li"])
def test_noise_free_poses_give_the_answer(method):
    rng = np.random.default_rng(26000)
    T_base_cam, T_flange_board = _truth(rng)
    T_base_flange = [_random_T(rng, 0.5) for _ in range(15)]
    T_cam_board = [invert_T(T_base_cam) @ T @ T_flange_board for T in T_base_flange]
    est_cam, est_board = solve_robot_world(T_base_flange, T_cam_board, method)
    dt, dr = pose_error(est_cam, T_base_cam)
    assert dt < 1e-6 and dr < 1e-6
    dt, dr = pose_error(est_board, T_flange_board)
    assert dt < 1e-6 and dr < 1e-6


def test_too_few_or_unequal_poses_are_refused():
    T = [np.eye(4)] * 2
    with pytest.raises(InputError, match="at least 3"):
        solve_robot_world(T, T)
    with pytest.raises(InputError, match="2 flange poses but 3"):
        solve_robot_world(T, [np.eye(4)] * 3)


def test_the_whole_calibration_on_projected_corners():
    """Exact corner pixels from a known camera: K, T_base_cam and the mount come back, residuals ~0."""
    rng = np.random.default_rng(26001)
    spec = CharucoSpec((6, 5), 0.024, 0.018, "DICT_5X5_100")
    K = np.array([[931.2, 0.0, 249.0], [0.0, 931.2, 249.0], [0.0, 0.0, 1.0]])
    T_base_cam, T_flange_board = _truth(rng)
    corners = spec.corners_board()
    flanges, detections = [], []
    while len(flanges) < 12:
        # board 0.4-0.6 m in front of the camera, tilted 15-35 deg
        tilt = rng.uniform(math.radians(15), math.radians(35)) * _unit(rng)
        R_cam_board = cv2.Rodrigues(tilt)[0]
        t = np.array([*rng.uniform(-0.04, 0.04, 2), rng.uniform(0.4, 0.6)]) - R_cam_board @ spec.centre_board()
        T_cam_board = make_T(R_cam_board, t)
        flanges.append(T_base_cam @ T_cam_board @ invert_T(T_flange_board))
        p = (corners @ R_cam_board.T + t) @ K.T
        detections.append(BoardDetection(np.arange(len(corners)), p[:, :2] / p[:, 2:], corners))
    K0 = K.copy()
    K0[0, 0] *= 1.01
    K0[1, 1] *= 0.99
    result = calibrate_eye_to_hand(flanges, detections, (499, 499), K0, refine="full")
    assert np.allclose(result.K, K, atol=1e-5)
    dt, dr = pose_error(result.T_base_cam, T_base_cam)
    assert dt < 1e-6 and dr < 1e-6
    dt, dr = pose_error(result.T_flange_board, T_flange_board)
    assert dt < 1e-6 and dr < 1e-6
    assert result.reprojection_rms_px < 1e-4
    assert len(result.residuals) == 12
    assert max(r.translation_m for r in result.residuals) < 1e-6


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = np.array([*rng.normal(size=2), 0.0])
    return v / np.linalg.norm(v)
