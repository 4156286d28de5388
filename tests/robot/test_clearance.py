"""Continuous joints, the links' collision hulls, and IK kept off the table (toy arm: tests/robot/toy_arm.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.camera import rig_camera
from pipeline.frames import make_T
from pipeline.perception.locate import R_WORLD_TCP_DOWN
from pipeline.robot.clearance import Keepout, keepout, links_in_view
from pipeline.robot.description import load_robot_description
from pipeline.robot.kinematics import Kinematics
from pipeline.settings import load_settings

from .toy_arm import JOINTS, write_arm

ELBOW_DOWN_DEG = (0.0, 145.0, -110.0, 0.0, 145.0, 0.0)
"""A seed from which the damped IK lands elbow down: the upper arm under the table."""


@pytest.fixture(scope="module")
def settings():
    return load_settings()


def _kinematics(path, settings) -> Kinematics:
    kin = Kinematics(load_robot_description(path), settings.robot)
    kin.keep_clear(keepout(settings.scene, settings.robot))
    return kin


def test_continuous_joints_become_one_turn_revolute_joints(tmp_path, settings):
    continuous = ("pan", "wrist_roll", "flange_roll")
    spec = write_arm(tmp_path / "c", continuous=continuous)
    twin = write_arm(tmp_path / "r", limit_rad=math.pi)
    kin, ref = _kinematics(spec, settings), _kinematics(twin, settings)
    assert kin.n == ref.n == len(JOINTS)  # one coordinate each, not Pinocchio's (cos, sin)
    desc = load_robot_description(spec)
    for name in continuous:
        assert desc.joints[name].kind == "revolute"
        assert desc.joint_limits(name) == pytest.approx((-math.pi, math.pi))
        assert desc.joints[name].velocity == pytest.approx(3.2)  # the URDF's limits kept
    q = np.radians([30.0, -20.0, 100.0, 170.0, 50.0, -170.0])
    np.testing.assert_allclose(kin.fk(q), ref.fk(q), atol=1e-12)
    T = make_T(R_WORLD_TCP_DOWN, [0.5, 0.1, 0.05])
    q_ik = kin.reach(T, kin.home, settings.robot)
    assert q_ik is not None
    np.testing.assert_allclose(kin.fk(q_ik)[:3, 3], T[:3, 3], atol=1e-5)


def test_the_hulls_are_the_collision_boxes(tmp_path, settings):
    kin = _kinematics(write_arm(tmp_path), settings)
    pts = kin.clearance.world_points(np.zeros(kin.n))
    top = max(p[:, 2].max() for p in pts)
    # Upright: base 0.1 + turret 0.1 + 0.45 + 0.4 + 0.05 + 0.05 + 0.02, the gripper on top (80 mm body, 50 mm fingers).
    assert top == pytest.approx(1.17 + 0.08 + 0.05, abs=0.005)


def test_an_ik_branch_through_the_table_is_refused(tmp_path, settings):
    kin = _kinematics(write_arm(tmp_path), settings)
    T = make_T(R_WORLD_TCP_DOWN, [0.5, 0.0, 0.05])
    seed = np.radians(ELBOW_DOWN_DEG)
    r = settings.robot
    q_plain, dp, dr = kin.ik(T, seed, r.ik_tolerance_m, math.radians(r.ik_tolerance_deg), r.ik_max_iterations)
    assert dp < 1e-6
    why = kin.clearance.problem(q_plain)
    assert why is not None and "'upper_arm'" in why and "below the table top" in why
    q = kin.reach(T, seed, r)
    assert q is not None and kin.clearance.problem(q) is None
    assert q[2] > 0.0  # elbow up
    np.testing.assert_allclose(kin.fk(q)[:3, 3], T[:3, 3], atol=1e-5)


def test_a_clear_first_solution_is_returned_unchanged(tmp_path, settings):
    kin = _kinematics(write_arm(tmp_path), settings)
    free = Kinematics(load_robot_description(write_arm(tmp_path / "free")), settings.robot)
    T = make_T(R_WORLD_TCP_DOWN, [0.45, -0.1, 0.05])
    q, q_free = kin.reach(T, kin.home, settings.robot), free.reach(T, free.home, settings.robot)
    assert q is not None and q_free is not None
    assert np.array_equal(q, q_free)


def test_no_clear_solution_gives_none_and_the_reason(tmp_path, settings):
    kin = _kinematics(write_arm(tmp_path), settings)
    T = make_T(R_WORLD_TCP_DOWN, [0.5, 0.0, 0.05])
    assert kin.reach(T, kin.home, settings.robot) is not None
    # A table top 30 cm up: the turret (up to 0.2 m) and the arm always below it.
    kin.keep_clear(Keepout(0.3, None, 0.0, 0.0))
    assert kin.reach(T, kin.home, settings.robot) is None
    assert kin.refusal is not None and "below the table top" in kin.refusal


def test_a_joint_of_two_turns_moves_by_the_shorter_way(tmp_path, settings):
    kin = _kinematics(write_arm(tmp_path, limit_rad=2 * math.pi), settings)
    q = np.array([2 * math.pi - 0.1, 0.0, 0.0, -2 * math.pi + 0.2, 0.0, 0.0])
    np.testing.assert_allclose(kin.nearest_turn(q, np.zeros(6)), [-0.1, 0, 0, 0.2, 0, 0], atol=1e-12)


def test_links_in_view_by_their_hulls_and_above_the_camera(tmp_path, settings):
    kin = _kinematics(write_arm(tmp_path), settings)
    desc = load_robot_description(tmp_path / "toy_arm.yaml")
    camera = rig_camera(settings.scene.camera)
    assert links_in_view(kin.clearance.world_points(kin.home), desc.shapes.links, camera) == []
    # Upright, 1.3 m tall, the arm's top above the camera's 0.84 m: out of the view at x = 0.5 m ...
    upright = kin.clearance.world_points(np.zeros(6))
    assert links_in_view(upright, desc.shapes.links, camera) == []
    # ... and, the camera over the base, seen: the links through the camera's height cut at its plane.
    over = rig_camera(settings.scene.camera.model_copy(update={"position_m": (0.05, 0.0, 0.84)}))
    seen_upright = dict(links_in_view(upright, desc.shapes.links, over))
    assert {"upper_arm", "forearm"} <= set(seen_upright)
    assert all(0.0 < share <= 1.0 for share in seen_upright.values())
    # Reaching out over the view: the forearm and the hand are seen.
    T = make_T(R_WORLD_TCP_DOWN, [0.5, 0.0, 0.1])
    q = kin.reach(T, kin.home, settings.robot)
    seen = dict(links_in_view(kin.clearance.world_points(q), desc.shapes.links, camera))
    assert "pickdemo_gripper_base" in seen or "forearm" in seen
