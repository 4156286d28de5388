"""The workspace checks a robot must pass before a cycle (pipeline.task.workspace): one line each."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from pipeline.errors import ConfigError
from pipeline.resources import data_path
from pipeline.settings import load_settings
from pipeline.task.cell import open_cell
from pipeline.task.workspace import reset_checks


def _open(*overrides: str) -> None:
    reset_checks()
    with open_cell(load_settings(overrides=list(overrides)), np.random.default_rng(0)):
        pass


@pytest.mark.parametrize("name", ["panda", "ur5", "xarm7"])
def test_the_shipped_robots_fit_the_cell(name: str) -> None:
    _open(f"robot.description=robots/{name}.yaml")


def test_a_home_pose_in_the_cameras_view_is_refused(tmp_path: Path) -> None:
    data = yaml.safe_load(data_path("robots", "ur5.yaml").read_text())
    data["arm"]["home_deg"] = [0.0, -90.0, 90.0, -90.0, -90.0, 0.0]  # the hand right under the camera
    path = tmp_path / "ur5_home_in_view.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="at home .* stands in the camera's view") as err:
        _open(f"robot.description={path}")
    assert "\n" not in str(err.value)


def test_a_view_out_of_reach_is_refused() -> None:
    # The xArm7 reaches about 0.7 m: a camera over x = 0.9 m puts the view's far corners past it.
    with pytest.raises(ConfigError, match="cannot reach the camera's view top-down"):
        _open("robot.description=robots/xarm7.yaml", "scene.camera.position_m=[0.9,0.0,0.84]")


def test_a_place_spot_out_of_reach_is_refused() -> None:
    with pytest.raises(ConfigError, match="cannot reach the place spot"):
        _open("task.place_pose.x_m=0.45", "task.place_pose.y_m=-0.95")


def test_a_gripper_that_cannot_open_or_a_tcp_off_the_fingers_is_refused(tmp_path: Path) -> None:
    from pipeline.robot.description import load_robot_description
    from pipeline.robot.gripper import gripper_geometry

    data = yaml.safe_load(data_path("robots", "panda.yaml").read_text())
    data["gripper"]["tcp_link"] = "panda_link8"  # the flange: 10 cm behind the pads
    path = tmp_path / "panda_tcp_off.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="TCP .* off the fingers"):
        gripper_geometry(load_robot_description(path))


def test_a_gripper_that_cannot_open_is_refused(tmp_path: Path) -> None:
    from pipeline.robot.description import load_robot_description
    from pipeline.robot.gripper import gripper_geometry

    desc = load_robot_description("robots/panda.yaml")
    urdf = tmp_path / "urdf" / "panda_shut.urdf"
    urdf.parent.mkdir()
    urdf.write_text(desc.urdf_xml.replace('upper="0.04"', 'upper="0.0"'))
    data = yaml.safe_load(data_path("robots", "panda.yaml").read_text())
    for key in ("distribution", "share_dir", "srdf"):
        data["arm"].pop(key)
    data["arm"]["urdf"] = str(urdf)
    path = tmp_path / "panda_shut.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="the gripper cannot open"):
        gripper_geometry(load_robot_description(path))


def test_a_pass_is_kept_on_disk_for_the_same_robot_cell_and_code_and_a_failure_is_not(tmp_path, monkeypatch) -> None:
    from pipeline.resources import CACHE_ENV
    from pipeline.robot.kinematics import Kinematics
    from pipeline.task import workspace

    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(workspace, "_disk_reads", True)
    monkeypatch.setattr(workspace, "_passed", set())
    settings = load_settings()
    with open_cell(settings, np.random.default_rng(0)):
        pass
    records = list((tmp_path / "robots" / "workspace").glob("*.ok"))
    assert len(records) == 1
    # A new process (nothing passed in memory) with the same robot and cell reads the pass: the
    # checks do not run, even with an IK that would fail them all.
    workspace._passed.clear()
    monkeypatch.setattr(Kinematics, "reach", lambda *a, **k: None)
    with open_cell(settings, np.random.default_rng(0)):
        pass
    # Another cell (the place spot moved) is another key: the checks run, fail, and keep nothing.
    workspace._passed.clear()
    with pytest.raises(ConfigError, match="cannot reach the camera's view"):
        open_cell(load_settings(overrides=["task.place_pose.x_m=0.46"]), np.random.default_rng(0))
    assert list((tmp_path / "robots" / "workspace").glob("*.ok")) == records
