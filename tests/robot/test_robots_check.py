"""``pickdemo robots check``: one broken spec or cell per check, each failing with its own line; the
toy arm and the shipped UR5 pass; bad input exits 2."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from pipeline.cli import main
from pipeline.commands.robots import check_spec
from pipeline.frames import make_T
from pipeline.perception.locate import R_WORLD_TCP_DOWN
from pipeline.robot.description import load_robot_description
from pipeline.robot.kinematics import Kinematics
from pipeline.settings import load_settings

from .toy_arm import urdf_text, write_arm

pytestmark = pytest.mark.slow


def _failed(findings) -> dict[str, str]:
    return {f.check: f.line() for f in findings if not f.ok}


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    return write_arm(tmp_path_factory.mktemp("toy"))


def test_the_toy_arm_passes_every_check(toy, capsys):
    assert main(["robots", "check", str(toy)]) == 0
    out = capsys.readouterr().out
    assert "FAIL" not in out and "robot toy_arm: all checks passed" in out
    for check in ("home: out of view", "reach: pre-grasp", "reach: lift", "calibrate: touch", "meshes"):
        assert f"PASS {check}:" in out


@pytest.mark.parametrize(
    "overrides, check, needle",
    [
        (["calibration.marker_fov_fraction=1.0"], "calibrate: markers", "calibration.marker_fov_fraction"),
        (["calibration.board_square_m=0.06"], "calibrate: board", "calibration.board_square"),
        (
            ["scene.camera.position_m=[0.6,0.0,0.84]", "calibration.touch_hover_m=0.45"],
            "calibrate: touch",
            "hover pose",
        ),
        (
            [
                "scene.camera.position_m=[0.95,0.0,0.84]",
                "objects.reach_max_m=1.3",
                "scene.table_size_m=[1.6,1.0,0.05]",
                "scene.table_center_xy_m=[0.6,0]",
            ],
            "reach: grasp",
            "scene.camera.position_m",
        ),
        (["robot.grasp_openings_m=[0.09]"], "gripper: opening", "robot.grasp_openings_m"),
        (["clear.bin_centre_xy_m=[0.5,0.0]"], "bin", "camera's view"),
    ],
)
def test_a_cell_that_does_not_fit_fails_its_check(toy, overrides, check, needle):
    failed = _failed(check_spec(toy, None, overrides))
    assert check in failed, failed
    assert needle in failed[check]


def _spec_with(tmp_path, toy, **arm):
    data = yaml.safe_load(toy.read_text())
    data["arm"].update({"urdf": str(toy.with_suffix(".urdf")), "package_dir": str(toy.parent), **arm})
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_home_in_the_view_is_named_with_its_link_and_numbers(tmp_path, toy):
    settings = load_settings()
    kin = Kinematics(load_robot_description(toy), settings.robot)
    q = kin.reach(make_T(R_WORLD_TCP_DOWN, [0.5, 0.0, 0.3]), kin.home, settings.robot)
    failed = _failed(check_spec(_spec_with(tmp_path, toy, home_deg=np.degrees(q).round(3).tolist()), None, []))
    line = failed["home: out of view"]
    assert "stands in the camera's view" in line and "% of the image" in line and "arm.home_deg" in line


def test_a_home_through_the_table_is_refused(tmp_path, toy):
    failed = _failed(check_spec(_spec_with(tmp_path, toy, home_deg=[0, 145, -110, 0, 145, 0]), None, []))
    assert "below the table top" in failed["home: clear"]


def test_a_missing_mesh_and_a_joint_without_a_motor(tmp_path, toy):
    urdf = urdf_text().replace('<box size="0.06 0.06 0.4"/>', '<mesh filename="package://toy/none.stl"/>')
    (tmp_path / "mesh.urdf").write_text(urdf)
    failed = _failed(check_spec(_spec_with(tmp_path, toy, urdf=str(tmp_path / "mesh.urdf")), None, []))
    assert "meshes" in failed and "none.stl" in failed["meshes"]
    weak = urdf_text().replace('effort="150"', 'effort="0"', 1)
    (tmp_path / "weak.urdf").write_text(weak)
    failed = _failed(check_spec(_spec_with(tmp_path, toy, urdf=str(tmp_path / "weak.urdf")), None, []))
    assert "no effort limit" in failed["joints: effort"]


def test_bad_input_exits_2(tmp_path, capsys):
    assert main(["robots", "check", str(tmp_path / "none.yaml")]) == 2
    (tmp_path / "bad.yaml").write_text("name: [")
    assert main(["robots", "check", str(tmp_path / "bad.yaml")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 2


def test_a_robot_urdf_that_would_crash_pybullet_is_one_line(tmp_path, toy, capsys):
    # Two root links segfault PyBullet: the robot's URDF is checked before any reader sees it.
    two_roots = urdf_text().replace("</robot>", '<link name="stray"/></robot>')
    (tmp_path / "two_roots.urdf").write_text(two_roots)
    spec = _spec_with(tmp_path, toy, urdf=str(tmp_path / "two_roots.urdf"))
    with pytest.raises(Exception, match="root links") as caught:
        load_robot_description(spec)
    assert type(caught.value).__name__ == "ConfigError"
    assert main(["run", "--robot", str(spec), "--out", str(tmp_path / "runs")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "root link" in err and len(err.strip().splitlines()) == 1
