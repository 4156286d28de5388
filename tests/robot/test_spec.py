"""Robot specs as data: the shipped arms load, a bad spec exits 2 with one line naming the problem,
the generated gripper's geometry and the detector box it gives, and --robot / --grid robot=."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from pipeline.camera import model_camera, work_pixel_size_m
from pipeline.errors import ConfigError
from pipeline.resources import data_path
from pipeline.robot import parallel_gripper
from pipeline.robot.description import load_robot_description
from pipeline.robot.gripper import gripper_geometry
from pipeline.robot.spec import load_spec, robot_path, shipped_robots
from pipeline.settings import load_settings
from pipeline.task.detector_box import derive_box_px

ARMS = ("panda", "ur5", "xarm7")  # two-finger grippers
SHIPPED = (*ARMS, "so101")  # and the SO-101's jaw


def _spec_data(name: str) -> dict:
    return yaml.safe_load(data_path("robots", f"{name}.yaml").read_text())


def _write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_the_shipped_robots_are_the_four_arms_and_names_resolve() -> None:
    assert set(SHIPPED) <= set(shipped_robots())
    assert robot_path("ur5") == "robots/ur5.yaml"
    assert robot_path("my/arm.yaml") == "my/arm.yaml"
    with pytest.raises(ConfigError, match="unknown robot 'ur9'"):
        robot_path("ur9")


@pytest.mark.parametrize("name", ARMS)
def test_each_shipped_robot_loads_with_its_gripper_between_the_pads(name: str) -> None:
    desc = load_robot_description(f"robots/{name}.yaml")
    g = gripper_geometry(desc)
    assert 0.07 < g.max_opening_m < 0.09
    assert 0.0 < g.pad_below_tcp_m < g.pad_length_m  # the TCP lies along the pads
    assert g.finger_reach_m > g.pad_length_m / 2


def test_the_generated_gripper_measures_as_its_numbers() -> None:
    spec = load_spec("robots/ur5.yaml")
    g = gripper_geometry(load_robot_description("robots/ur5.yaml"))
    numbers = spec.gripper
    assert numbers.kind == "parallel"
    assert g.max_opening_m == pytest.approx(numbers.stroke_m)
    assert g.finger_width_m == pytest.approx(numbers.finger_width_m)
    assert g.tip_thickness_m == pytest.approx(numbers.finger_thickness_m)
    assert g.pad_length_m == pytest.approx(numbers.pad_length_m)
    assert g.pad_below_tcp_m == pytest.approx(numbers.pad_length_m / 2)
    assert g.finger_reach_m == pytest.approx(numbers.finger_length_m)
    assert g.hand_half_size_m == pytest.approx((numbers.body_size_m[0] / 2, numbers.body_size_m[1] / 2))
    assert g.finger_travel_m == pytest.approx((numbers.stroke_m / 2, numbers.stroke_m / 2))
    assert g.finger_positions(0.05) == pytest.approx((0.025, 0.025))


@pytest.mark.parametrize("name", SHIPPED)
def test_the_detector_box_follows_each_gripper(name: str) -> None:
    settings = load_settings(overrides=[f"robot.description=robots/{name}.yaml"])
    g = gripper_geometry(load_robot_description(settings.robot.description))
    camera = model_camera(settings)
    m = work_pixel_size_m(camera, settings.detector.work_size, settings.scene.table_height_m)
    A, B = derive_box_px(g, camera, settings.detector.work_size, settings.scene.table_height_m)
    assert A == round((g.max_opening_m + 2 * g.tip_thickness_m) / m)
    assert B == round(g.finger_width_m / m)
    if name == "panda":
        assert (A, B) == (54, 9)  # 80 mm + 2 x 15.2 mm over 2.05 mm work pixels; 17.5 mm fingers
    elif name == "so101":
        assert (A, B) == (44, 8)  # its cell's 1.22 mm work pixels: a 37.3 mm jaw + 2 x 8 mm pads; 10 mm pads
    else:
        assert (A, B) == (49, 11)  # 85 mm + 2 x 8 mm; 22 mm fingers


def test_a_wider_stroke_gives_a_wider_box(tmp_path: Path) -> None:
    data = _spec_data("ur5")
    data["gripper"].update(stroke_m=0.11, body_size_m=[0.06, 0.15, 0.08])
    g = gripper_geometry(load_robot_description(_write(tmp_path, data)))
    settings = load_settings()
    A, _ = derive_box_px(g, model_camera(settings), settings.detector.work_size, 0.0)
    assert A == round((0.11 + 0.016) / work_pixel_size_m(model_camera(settings), settings.detector.work_size, 0.0))


BAD_SPECS = [
    # (change to the UR5's spec, what the one-line message names)
    ({"gripper": {"kind": "suction"}}, "gripper"),
    ({"gripper": {"kind": "parallel", "pad_length_m": 0.08}}, "longer than the finger"),
    ({"gripper": {"kind": "parallel", "stroke_m": 0.2}}, "cannot hold the fingers open"),
    ({"gripper": {"kind": "parallel", "stroke_m": -0.01}}, "gripper.stroke_m"),
    ({"arm": {"home_deg": [0.0, 0.0]}}, "home_deg: needs 6 values"),
    ({"arm": {"flange_link": "no_such_flange"}}, "no_such_flange"),
    ({"arm": {"flange_link": None}}, "flange_link"),
    ({"arm": {"joints": ["shoulder_pan_joint", "nope", "a", "b", "c", "d"]}}, "'nope' not in the URDF"),
    ({"arm": {"urdf": "robots/none.urdf"}}, "URDF not found"),
    ({"arm": {"distribution": "not-installed-dist"}}, "not installed"),
    ({"arm": {"max_velocity_rad_s": [9.0] * 6}}, "exceeds the URDF"),
    ({"arm": {"home_deg": [0.0, 0.0, 400.0, 0.0, 0.0, 0.0]}}, "home of elbow_joint outside"),
    ({"arm": {"max_jerk_rad_s3": [0.0] * 6}}, "must be positive"),
    ({"colour": "red"}, "colour"),
]


@pytest.mark.parametrize(("change", "message"), BAD_SPECS)
def test_a_bad_spec_is_one_config_error_naming_it(tmp_path: Path, change: dict, message: str) -> None:
    data = _spec_data("ur5")
    for section, value in change.items():
        if isinstance(value, dict) and isinstance(data.get(section), dict):
            data[section].update(value)
        else:
            data[section] = value
    with pytest.raises(ConfigError, match=message) as err:
        load_robot_description(_write(tmp_path, data))
    assert "\n" not in str(err.value)


def test_the_old_flat_format_is_refused_with_a_pointer(tmp_path: Path) -> None:
    path = tmp_path / "old.yaml"
    path.write_text("name: x\narm_joints: [a]\nbase_link: b\n")
    with pytest.raises(ConfigError, match="arm/gripper/mount"):
        load_spec(path)


def test_a_file_urdf_resolves_beside_its_spec(tmp_path: Path) -> None:
    desc = load_robot_description("robots/ur5.yaml")
    (tmp_path / "arm").mkdir()
    (tmp_path / "arm" / "my_arm.urdf").write_text(desc.urdf_xml)  # absolute mesh paths inside
    data = _spec_data("ur5")
    for key in ("distribution", "share_dir"):
        data["arm"].pop(key)
    data["arm"]["urdf"] = "arm/my_arm.urdf"
    data["arm"]["flange_link"] = "wrist_3_link"  # (the file already holds a gripper on tool0)
    data["mount"] = {"xyz_m": [0.0, 0.1, 0.0]}
    # Its own gripper names clash with the one the file already has.
    with pytest.raises(ConfigError, match="already has a link 'gripper_base'"):
        load_robot_description(_write(tmp_path, data))
    data["gripper"] = {
        "kind": "urdf",
        "hand_link": parallel_gripper.BASE_LINK,
        "tcp_link": parallel_gripper.TCP_LINK,
        "finger_joints": list(parallel_gripper.FINGER_JOINTS),
    }
    mine = load_robot_description(_write(tmp_path, data))
    assert mine.root == tmp_path  # package:// would map to the URDF folder's parent
    assert gripper_geometry(mine).max_opening_m == pytest.approx(0.085)


def test_robot_cell_overrides_sit_under_the_users_settings(tmp_path: Path) -> None:
    data = _spec_data("ur5")
    data["cell"] = {"scene.camera.position_m": [0.4, 0.0, 0.7], "task.place_pose.x_m": 0.3}
    path = _write(tmp_path, data)
    s = load_settings(overrides=[f"robot.description={path}"])
    assert s.scene.camera.position_m == (0.4, 0.0, 0.7) or list(s.scene.camera.position_m) == [0.4, 0.0, 0.7]
    assert s.task.place_pose.x_m == 0.3
    user = load_settings(overrides=[f"robot.description={path}", "task.place_pose.x_m=0.35"])
    assert user.task.place_pose.x_m == 0.35  # the user's --set wins
    assert np.allclose(load_settings().scene.camera.position_m, (0.5, 0.0, 0.84))  # the Panda's cell as before
