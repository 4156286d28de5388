"""``pickdemo robots init``: the chain, flange, limits and mount read from a URDF; an existing --out
and a URDF with two roots refused with one line. (The whole search takes minutes: tools/arms.py.)"""

from __future__ import annotations

import math

import pytest

from pipeline.cli import main
from pipeline.errors import InputError
from pipeline.robot.description import load_robot_description, urdf_model
from pipeline.robot.link_shapes import link_points
from pipeline.robot.spec_init import find_arm, limits_of, mount_of

from .toy_arm import JOINTS, urdf_text, write_arm

UR5 = "example-robot-data:robots/ur_description/urdf/ur5_robot.urdf"


def test_the_chain_flange_and_limits_of_a_urdf(tmp_path):
    (tmp_path / "arm.urdf").write_text(urdf_text(continuous=("pan",)))
    arm = find_arm(str(tmp_path / "arm.urdf"), tmp_path / "arm.yaml", "parallel")
    assert arm.joints == list(JOINTS) and arm.flange == "tool0" and arm.base_link == "base_link"
    assert arm.urdf_ref == "arm.urdf"  # relative to the spec's folder
    assert arm.lower[0] == -math.pi and arm.upper[0] == math.pi  # the continuous pan
    assert all(v == pytest.approx(3.14) for v in arm.velocity)  # the URDF's 3.2 capped at 180 deg/s
    assert limits_of(6) == ([8.0, 8.0, 10.0, 15.0, 15.0, 15.0], [4000.0, 4000.0, 5000.0, 7500.0, 7500.0, 7500.0])


def test_an_installed_arm_is_named_by_its_distribution_and_its_own_fingers_left_out(tmp_path):
    arm = find_arm(UR5, tmp_path / "ur5.yaml", "parallel")
    assert arm.urdf_ref == UR5 and arm.flange == "tool0" and len(arm.joints) == 6
    z1 = find_arm("example-robot-data:robots/z1_description/urdf/z1.urdf", tmp_path / "z1.yaml", "parallel")
    assert "jointGripper" not in z1.joints and z1.own_fingers == ["jointGripper"] and len(z1.joints) == 6


def test_the_mount_points_the_gripper_along_the_wrist_beyond_the_flange(tmp_path):
    spec = write_arm(tmp_path)
    desc = load_robot_description(spec)
    urdf = urdf_model(desc)
    arm = find_arm(str(tmp_path / "toy_arm.urdf"), spec, "parallel")
    xyz, rpy, why = mount_of(urdf, {link: link_points(urdf, link) for link in urdf.link_map}, arm)
    assert rpy == [0.0, 0.0, 0.0] and "+z" in why  # tool0's z continues the forearm
    # Past the flange box's far face (tool0 sits on it) by the 2 mm gap: nothing of the arm beyond.
    assert xyz == [0.0, 0.0, 0.002]  # tool0 on the flange box's far face: only the 2 mm gap (no gripper counted)


def test_two_roots_and_a_short_chain_are_one_line(tmp_path):
    two = urdf_text().replace("</robot>", '<link name="stray"/></robot>')
    (tmp_path / "two.urdf").write_text(two)
    with pytest.raises(InputError, match="2 root links"):
        find_arm(str(tmp_path / "two.urdf"), tmp_path / "x.yaml", "parallel")
    (tmp_path / "short.urdf").write_text('<robot name="r"><link name="a"/></robot>')
    with pytest.raises(InputError, match="needs 5 or more"):
        find_arm(str(tmp_path / "short.urdf"), tmp_path / "x.yaml", "parallel")


def test_an_existing_out_is_never_overwritten(tmp_path, capsys):
    out = tmp_path / "mine.yaml"
    out.write_text("keep: me\n")
    assert main(["robots", "init", UR5, "--out", str(out)]) == 2
    assert out.read_text() == "keep: me\n"
    err = capsys.readouterr().err
    assert "never overwritten" in err and "Traceback" not in err
    assert main(["robots", "init", "no-such-dist-xyz:a.urdf", "--out", str(tmp_path / "n.yaml")]) == 2


PANDA = "package://panda_description/urdf/panda.urdf"


def test_the_srdf_a_description_package_ships_is_found_and_named_like_the_urdf(tmp_path):
    # Without the Panda's SRDF its own fingers collide with its hand: 20 of 50 paper picks, 50 with it.
    panda = find_arm(PANDA, tmp_path / "panda.yaml", "parallel")
    assert panda.srdf_ref == "package://panda_description/srdf/panda.srdf" and panda.srdf_path.is_file()
    ur5 = find_arm(UR5, tmp_path / "ur5.yaml", "parallel")  # ur5_robot.urdf: ur5.srdf, by the stem's first word
    assert ur5.srdf_ref == "example-robot-data:robots/ur_description/srdf/ur5.srdf"
    (tmp_path / "arm.urdf").write_text(urdf_text())
    assert find_arm(str(tmp_path / "arm.urdf"), tmp_path / "arm.yaml", "parallel").srdf_ref is None
    (tmp_path / "arm.srdf").write_text("<robot name='toy_arm'/>")
    assert find_arm(str(tmp_path / "arm.urdf"), tmp_path / "out" / "arm.yaml", "parallel").srdf_ref == "../arm.srdf"


def test_own_gripper_finds_the_hand_its_two_fingers_and_its_tcp(tmp_path):
    panda = find_arm(PANDA, tmp_path / "panda.yaml", "own")
    assert panda.own_gripper == {
        "kind": "urdf",
        "hand_link": "panda_hand",
        "tcp_link": "panda_hand_tcp",
        "finger_joints": ["panda_finger_joint1", "panda_finger_joint2"],
    }
    assert find_arm(PANDA, tmp_path / "panda.yaml", "parallel").own_gripper is None
    with pytest.raises(InputError, match="no joint of its own gripper"):
        (tmp_path / "arm.urdf").write_text(urdf_text())
        find_arm(str(tmp_path / "arm.urdf"), tmp_path / "arm.yaml", "own")
    with pytest.raises(InputError, match="not two parallel fingers"):  # the Z1's one revolute jaw
        find_arm("example-robot-data:robots/z1_description/urdf/z1.urdf", tmp_path / "z1.yaml", "own")


@pytest.mark.parametrize(
    ("ref", "rpy", "why"),
    [
        # The xArm7's flange sits on its last joint and its link7 mesh reaches back into the wrist:
        # the tool goes on away from joint 6 (+z; "towards the longer side" pointed it back, -z).
        ("package://xarm_description/urdf/xarm7.urdf", [0.0, 0.0, 0.0], "away from the joint before it"),
        # The Panda's last two joints are side by side: the longer side decides (+z).
        ("package://panda_description/urdf/panda.urdf", [0.0, 0.0, 0.0], "towards its longer side"),
    ],
)
def test_a_flange_on_its_last_joint_points_the_tool_away_from_the_joint_before(tmp_path, ref, rpy, why):
    import math as _math

    from pipeline.commands.robots_init import Probe

    arm = find_arm(ref, tmp_path / "arm.yaml", "parallel")
    home = [_math.degrees(min(max(0.0, lo + 0.05), hi - 0.05)) for lo, hi in zip(arm.lower, arm.upper, strict=True)]
    probe = Probe(arm, "arm", tmp_path, None, [])
    desc, _, _ = probe.load(home, ([0.0] * 3, [0.0] * 3), {"kind": "parallel"}, {})
    urdf = urdf_model(desc)
    _, got_rpy, got_why = mount_of(urdf, {link: link_points(urdf, link) for link in urdf.link_map}, arm)
    assert got_rpy == rpy and why in got_why
