"""The Panda: description from the installed package, gripper geometry, detector box, grip force, IK
(Pinocchio, checked here against PyBullet's own forward kinematics)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from pipeline.camera import model_camera, work_pixel_size_m
from pipeline.errors import ConfigError
from pipeline.frames import make_T, pose_error, rot_z
from pipeline.perception.locate import R_WORLD_TCP_DOWN
from pipeline.resources import data_root
from pipeline.robot.description import load_robot_description, load_spec, resolve_package_uri
from pipeline.settings import load_settings
from pipeline.task.detector_box import derive_box_px, detector_settings


def test_description_resolves_from_the_installed_package_not_the_working_directory(settings, tmp_path):
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        desc = load_robot_description(settings.robot.description)
    finally:
        os.chdir(cwd)
    assert "package://" not in desc.urdf_xml
    assert "site-packages" in str(desc.root) and desc.root.is_dir()
    assert not list(data_root().glob("robots/**/*.stl")) and not list(data_root().glob("robots/**/*.dae"))
    assert resolve_package_uri("package://example-robot-data/a/b.stl", Path("/x")) == "/x/a/b.stl"


def test_a_wrong_name_in_the_spec_is_a_config_error(settings, tmp_path):
    spec = load_spec(settings.robot.description)
    bad = tmp_path / "bad.yaml"
    bad.write_text((data_root() / settings.robot.description).read_text().replace(spec.tcp_link, "no_such_link"))
    with pytest.raises(ConfigError, match="no_such_link"):
        load_robot_description(bad)


def test_gripper_geometry_comes_from_the_urdf(cell):
    _, robot = cell
    g = robot.gripper
    assert g.max_opening_m == pytest.approx(0.08, abs=1e-4)  # 2 x 0.04 travel, pads flush at zero
    assert g.finger_width_m == pytest.approx(0.0175)
    assert g.tip_thickness_m == pytest.approx(0.0152)
    assert g.pad_below_tcp_m == pytest.approx(0.0095, abs=1e-4)  # the pads end ~9.5 mm below the TCP
    assert robot.opening_m() == pytest.approx(g.max_opening_m)


def test_detector_box_is_derived_or_taken_from_config(settings, robot_description):
    from pipeline.robot.gripper import gripper_geometry

    g = gripper_geometry(robot_description)
    cam = model_camera(settings)
    m = work_pixel_size_m(cam, settings.detector.work_size, settings.scene.table_height_m)
    assert m == pytest.approx(0.45 / 220, rel=2e-3)  # 0.45 m of table over 220 work pixels
    A, B = derive_box_px(g, cam, settings.detector.work_size, settings.scene.table_height_m)
    assert A == round((g.max_opening_m + 2 * g.tip_thickness_m) / m)
    assert B == round(g.finger_width_m / m)
    derived = detector_settings(settings, g, cam)
    # The approach opening may be configured below the maximum; the box never exceeds the gripper.
    assert derived.B == B and round(2 * g.tip_thickness_m / m) < derived.A <= A
    explicit = load_settings(overrides=["robot.detector_box=config", "detector.A=44", "detector.B=20"])
    kept = detector_settings(explicit, g, cam)
    assert (kept.A, kept.B) == (44, 20)


def test_home_pose_and_links_found_by_name(cell):
    _, robot = cell
    assert np.allclose(robot.q(), robot.spec.home_rad)
    assert robot.index.links[robot.spec.tcp_link] == robot.tcp_link
    dp, dr = pose_error(robot.kinematics.fk(robot.q()), robot.tcp_pose())  # Pinocchio vs PyBullet
    assert dp < 1e-6 and dr < 1e-5  # PyBullet agrees to ~1e-7 m, ~1e-6 rad


def test_finger_contact_settings_are_applied(cell):
    world, robot = cell
    for j in robot.fingers:
        info = world.bullet.getDynamicsInfo(robot.body, j)
        assert info[1] == pytest.approx(robot.spec.finger_lateral_friction)
        assert info[6] == pytest.approx(robot.spec.finger_rolling_friction)
        assert info[7] == pytest.approx(robot.spec.finger_spinning_friction)


def test_grip_reaches_the_commanded_force_on_both_fingers(cell):
    world, robot = cell
    T = robot.tcp_pose()
    world.add_box([0.01, 0.015, 0.01], make_T(R=T[:3, :3], t=T[:3, 3]), rgba=(1, 0, 0, 1), mass=0.0)
    robot.grip()
    world.step(world.steps_for(1.0))
    forces = robot.finger_forces_n()
    assert np.allclose(forces, robot.spec.grip_force_n, rtol=0.01), forces
    assert robot.opening_m() == pytest.approx(0.03, abs=1e-3)  # stopped by the 3 cm box, both fingers moved
    q = robot.finger_q()
    assert abs(q[0] - q[1]) < 1e-3


def test_ik_lands_within_a_millimetre_over_the_workspace(cell):
    world, robot = cell
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(25):
        p = [rng.uniform(0.3, 0.7), rng.uniform(-0.22, 0.22), rng.uniform(0.01, 0.3)]
        T = make_T(rot_z(rng.uniform(-math.pi / 2, math.pi / 2)) @ R_WORLD_TCP_DOWN, p)
        q = robot.kinematics.reach(T, robot.spec.home_rad, robot.settings)
        assert q is not None, p
        assert np.allclose(robot.q(), robot.spec.home_rad)  # solving does not move the robot
        robot.reset(q)
        dp, dr = pose_error(robot.tcp_pose(), T)  # checked with PyBullet's own forward kinematics
        worst = max(worst, dp)
        assert dr < math.radians(0.1)
        robot.reset(robot.spec.home_rad)
    assert worst < 1e-3


def test_position_controlled_move_arrives(cell):
    world, robot = cell
    T = make_T(R_WORLD_TCP_DOWN, [0.5, 0.1, 0.1])
    q = robot.kinematics.reach(T, robot.q(), robot.settings)
    steps = robot.move_to(q)
    assert steps < robot.settings.settle_steps
    assert pose_error(robot.tcp_pose(), T)[0] < 1e-3


def test_grip_force_saturates_above_what_the_closing_speed_allows(cell):
    """Velocity control caps the force near speed x effective mass / dt (~54 N at 0.1 m/s, 240 Hz):
    the configured grip force must stay below that cap, and asking for more is not silently met."""
    world, robot = cell
    T = robot.tcp_pose()
    world.add_box([0.01, 0.015, 0.01], make_T(R=T[:3, :3], t=T[:3, 3]), rgba=(1, 0, 0, 1), mass=0.0)
    robot.grip(100.0)
    world.step(world.steps_for(1.0))
    cap = robot.finger_forces_n()
    assert np.all(cap < 100.0)
    assert np.all(cap > robot.spec.grip_force_n)  # the default force is below the cap, hence reached


def test_joint_and_finger_states_and_contacts_are_small_records(cell):
    world, robot = cell
    T = robot.tcp_pose()
    box = world.add_box([0.01, 0.015, 0.01], make_T(R=T[:3, :3], t=T[:3, 3]), rgba=(1, 0, 0, 1), mass=0.0)
    robot.grip()
    world.step(world.steps_for(0.5))
    arm, fingers = robot.joint_states(), robot.finger_states()
    assert len(arm.q) == len(arm.qd) == len(arm.effort) == robot.n_arm and len(fingers.q) == 2
    assert np.array_equal(robot.q(), arm.q) and np.allclose(robot.spec.home_rad, arm.q, atol=1e-3)
    assert np.array_equal(robot.finger_forces_n(), -np.array(fingers.effort))
    with pytest.raises(AttributeError):
        arm.q = ()  # frozen
    touching = {(c.link, c.other_body) for c in robot.contacts()}
    assert {(robot.fingers[0], box), (robot.fingers[1], box)} <= touching
