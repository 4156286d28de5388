"""The ChArUco board: its print, its detection in a rendered image, the pose from it."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from pipeline.calibration.charuco import (
    CharucoSpec,
    add_charuco_board,
    board_image,
    board_pose,
    detect_board,
    place_board,
)
from pipeline.errors import InputError
from pipeline.frames import make_T, pose_error, transform_points
from pipeline.settings import load_settings
from pipeline.sim.world import World

SPEC = CharucoSpec((6, 5), 0.024, 0.018, "DICT_5X5_100")


def test_the_board_frame_is_opencvs():
    corners = SPEC.corners_board()
    assert corners.shape == (SPEC.n_corners, 3)
    assert np.allclose(corners[0], [0.024, 0.024, 0.0])  # id 0: one square in from the top-left corner
    assert np.allclose(corners[1], [0.048, 0.024, 0.0])  # ids run along x (the columns) first
    assert np.allclose(SPEC.centre_board(), [0.072, 0.06, 0.0])


def test_the_printed_image_is_found_at_its_texels():
    img = board_image(SPEC, 40)
    assert img.shape == (7 * 40, 8 * 40)
    found = detect_board(img, SPEC, SPEC.n_corners)
    assert found is not None and len(found) == SPEC.n_corners
    # texel of a corner: one margin square plus the board coordinate, pixel centres at integers
    expected = 40 + found.corners_board[:, :2] / SPEC.square_m * 40 - 0.5
    assert np.abs(found.corners_px - expected).max() < 0.05


def test_an_image_without_the_board_gives_none():
    assert detect_board(np.full((200, 200), 0.8), SPEC, 6) is None


def test_a_board_the_dictionary_cannot_fill_is_refused():
    with pytest.raises(InputError, match="DICT_4X4_50"):
        CharucoSpec((30, 30), 0.01, 0.007, "DICT_4X4_50").cv_board()


@pytest.mark.parametrize("tilt_deg", [20.0, 35.0])
def test_a_rendered_board_is_detected_and_its_pose_recovered(tilt_deg, tmp_path):
    settings = load_settings(None, ["scene.camera.sensor=d435", "scene.camera.supersample=2"])
    with World(settings.scene, np.random.default_rng(26000)) as world:
        board = add_charuco_board(world, SPEC, 0.004, 96, tmp_path)
        cam = world.camera
        axis = np.array([1.0, 0.4, 0.0]) / math.hypot(1.0, 0.4)
        R = cv2.Rodrigues(axis * math.radians(tilt_deg))[0] @ cam.T_world_cam[:3, :3]
        T_world_board = make_T(R, np.array([0.52, 0.02, 0.35]) - R @ SPEC.centre_board())
        place_board(world, board, T_world_board)
        frame = world.capture()
    found = detect_board(frame.rgb, SPEC, SPEC.n_corners)
    assert found is not None and len(found) == SPEC.n_corners
    expected = cam.project(transform_points(T_world_board, found.corners_board))
    assert np.sqrt(np.mean(np.sum((found.corners_px - expected) ** 2, axis=1))) < 0.3  # px, under the D435's noise
    T_cam_board, rms = board_pose(found, cam.K)
    dt, dr = pose_error(T_cam_board, cam.T_cam_world @ T_world_board)
    assert rms < 0.3 and dt < 0.001 and math.degrees(dr) < 0.3
