"""The jaw gripper (gripper: kind: jaw): the angle <-> gap table, the composed URDF, the geometry the
cell reads, the robot driving one jaw, and a grasp turned half a turn. On the SO-101's spec."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.perception.locate import GraspPose, flipped
from pipeline.robot.arm import Robot
from pipeline.robot.description import load_robot_description, urdf_model
from pipeline.robot.gripper import gripper_geometry
from pipeline.robot.jaw_gripper import MAX_PAD_TILT_RAD, PAD_NAME, jaw_model
from pipeline.settings import load_settings
from pipeline.sim.world import World

SO101 = "robots/so101.yaml"


@pytest.fixture(scope="module")
def so101():
    desc = load_robot_description(SO101)
    joint = urdf_model(desc).joint_map["gripper"]
    model = jaw_model(
        desc.spec.gripper, np.asarray(joint.origin), np.asarray(joint.axis), joint.limit.lower, joint.limit.upper
    )
    return desc, model


def test_the_gap_grows_with_the_jaw_angle_and_the_pads_are_parallel_where_measured(so101):
    _, model = so101
    angles, gaps = model.table()
    assert np.all(np.diff(gaps) > 0) and np.all(np.diff(angles) > 0)  # this jaw opens with its angle
    assert model.tilt_rad(0.0) < 1e-3  # the ridges were measured parallel at jaw angle 0
    assert model.tilt_rad(angles[-1]) <= MAX_PAD_TILT_RAD + 1e-9
    assert model.gap_m(0.0) == pytest.approx(0.0158, abs=0.0005)  # the ridges' faces, -18 mm and -2.2 mm
    assert gaps[0] == pytest.approx(0.0017, abs=0.0005)  # shut at the joint's lower limit
    assert 0.05 < model.lever_m() < 0.075  # the pad's middle about 63 mm from the pivot


def test_the_composed_urdf_has_boxes_for_the_jaws_and_a_tcp_between_them(so101):
    desc, model = so101
    urdf = urdf_model(desc)
    hand, jaw = urdf.link_map["gripper_link"], urdf.link_map["moving_jaw_so101_v1_link"]
    for link in (hand, jaw):
        assert all(c.geometry.box is not None for c in link.collisions)  # the meshes' hulls are gone
    assert [c.name for c in jaw.collisions] == [PAD_NAME]
    assert sum(c.name == PAD_NAME for c in hand.collisions) == 1
    assert "gripper_tcp" in urdf.link_map
    T = urdf.get_transform("gripper_tcp", "gripper_link")
    np.testing.assert_allclose(T, model.T_hand_tcp(desc.spec.gripper.approach_opening_m), atol=1e-7)


def test_the_geometry_maps_openings_to_the_one_jaw_joint(so101):
    desc, model = so101
    g = gripper_geometry(desc)
    assert g.is_jaw and g.n_joints == 1
    for opening in (0.01, 0.02, 0.035):
        (angle,) = g.finger_positions(opening)
        assert model.gap_m(angle) == pytest.approx(opening, abs=2e-4)
        assert float(g.opening_from(np.array([angle]))) == pytest.approx(opening, abs=2e-4)
    # The fixed pad stays put: the middle of a narrower gap lies nearer it (TCP -y).
    assert g.gap_centre_offset_m(0.02) == pytest.approx((0.02 - g.tcp_opening_m) / 2)
    assert g.gap_centre_offset_m(g.tcp_opening_m) == 0.0
    # The 40 mm pads, the TCP at their middle, and the moving pad's arc: its lowest point over the range.
    centre = np.array([0.0, 0.0, 0.0, 1.0])  # the moving pad's centre, each angle of the range
    lowest = max(
        float((np.linalg.inv(model.T_hand_tcp(g.tcp_opening_m)) @ model.T_hand_moving(a) @ centre)[2])
        for a in g.jaw_table[0]
    )
    assert g.pad_below_tcp_m >= 0.02 and g.pad_below_tcp_m >= lowest
    assert g.pad_below_tcp_m == pytest.approx(0.02, abs=0.002)
    assert g.effort_per_n == pytest.approx(model.lever_m())


def test_a_jaw_descending_nearly_shut_reaches_deeper(so101):
    """The moving pad's tip rises as the jaw closes, so the pads' depth depends on the opening the
    jaws descend with: the fixed pad's end when nearly shut, the whole range's lowest point wide open."""
    desc, model = so101
    g = gripper_geometry(desc)
    depths = [g.pad_below_at(o) for o in np.linspace(0.0, g.max_opening_m, 30)]
    assert np.all(np.diff(depths) >= -1e-12)  # deeper for a wider opening: the arc it closes through
    assert depths[-1] == pytest.approx(g.pad_below_tcp_m)
    assert g.pad_below_at(0.005) == pytest.approx(0.02, abs=1e-6)  # the fixed pad's end, 20 mm past the TCP
    assert g.pad_below_at(0.02) > g.pad_below_at(0.01) + 0.001  # the moving tip 1 mm lower 10 mm further open
    # Two fingers move alike: one depth at any opening.
    panda = gripper_geometry(load_robot_description("robots/panda.yaml"))
    assert panda.pad_below_at(0.01) == panda.pad_below_at(0.08) == panda.pad_below_tcp_m


def test_the_robot_drives_the_jaw_to_a_gap_and_closes_it():
    settings = load_settings(overrides=[f"robot.description={SO101}"])
    with World(settings.scene, np.random.default_rng(0)) as world:
        robot = Robot(world, load_robot_description(SO101), settings.robot)
        assert len(robot.fingers) == 1 and len(robot.pad_links) == 2
        assert robot.opening_m() == pytest.approx(robot.gripper.max_opening_m, abs=1e-6)
        robot.set_opening(0.02)
        for _ in range(240):
            world.step()
        assert robot.opening_m() == pytest.approx(0.02, abs=3e-4)
        robot.grip()
        for _ in range(240):
            world.step()
        assert robot.opening_m() == pytest.approx(robot.gripper.jaw_table[1][0], abs=3e-4)  # shut: nothing held
        arm_q, finger_q, effort = robot.step_states()
        assert len(arm_q) == 5 and len(finger_q) == 1 and len(effort) == 1


@pytest.mark.parametrize("offset_m", [0.0, -0.01])
def test_a_grasp_turned_half_a_turn_keeps_the_middle_of_the_gap(offset_m):
    class Jaw:
        def gap_centre_offset_m(self, opening_m: float) -> float:
            return offset_m

    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [0.2, 0.05, 0.02]
    grasp = GraspPose(T_world_tcp=T, opening_m=0.02, yaw_rad=0.3, surface_world=np.zeros(3), uv=np.zeros(2))
    turned = flipped(grasp, Jaw())
    middle = T[:3, 3] + offset_m * T[:3, 1]
    np.testing.assert_allclose(turned.T_world_tcp[:3, 3] + offset_m * turned.T_world_tcp[:3, 1], middle, atol=1e-12)
    np.testing.assert_allclose(turned.T_world_tcp[:3, 1], -T[:3, 1], atol=1e-12)  # the jaws swapped sides
    np.testing.assert_allclose(turned.T_world_tcp[:3, 2], T[:3, 2], atol=1e-12)  # still top-down
    assert turned.yaw_rad == pytest.approx(0.3 + np.pi)


def test_the_so101_fits_its_own_cell():
    from pipeline.task.cell import open_cell
    from pipeline.task.workspace import reset_checks

    reset_checks()
    settings = load_settings(overrides=[f"robot.description={SO101}"])
    assert settings.scene.camera.position_m[2] == pytest.approx(0.5)  # its cell, from the spec
    with open_cell(settings, np.random.default_rng(0)):
        pass
