"""The touch test's hover poses: on the IK branch nearest home (a generated UR10 spec)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.cli import main
from pipeline.frames import make_T
from pipeline.perception.locate import R_WORLD_TCP_DOWN
from pipeline.robot.description import load_robot_description
from pipeline.robot.kinematics import Kinematics
from pipeline.settings import load_settings

pytestmark = pytest.mark.slow


def test_far_hover_poses_keep_the_wrist_on_the_branch_of_home(tmp_path):
    # The UR10 from its URDF alone: the first IK branch for its far calibration markers (0.59-0.68 m
    # out, 6 cm up) turns wrist joints 2 and 3 half round from home, and the straight move there
    # folded the wrist into the forearm (touch errors of 430-450 mm). reach_nearest keeps them on
    # home's side.
    spec = tmp_path / "ur10.yaml"
    assert main(["robots", "init", "package://ur_description/urdf/ur10_robot.urdf", "--out", str(spec)]) == 0
    robot = load_settings(overrides=[f"robot.description={spec}"]).robot
    desc = load_robot_description(str(spec))
    kin = Kinematics(desc, robot)
    home = desc.spec.home_rad
    first_turns, near_turns = [], []
    for x in (0.59, 0.68):
        for y in (-0.18, 0.0, 0.18):
            T = make_T(R_WORLD_TCP_DOWN, [x, y, 0.15])  # the TCP over a marker at hover height
            first, near = kin.reach(T, home, robot), kin.reach_nearest(T, home, robot)
            assert first is not None and near is not None
            first_turns.append(np.abs(kin.nearest_turn(first, home) - home)[3:5].max())
            near_turns.append(np.abs(near - home)[3:5].max())
    assert max(near_turns) < math.pi / 2
    assert max(first_turns) > math.pi / 2  # what the test guards against is still there to be chosen
