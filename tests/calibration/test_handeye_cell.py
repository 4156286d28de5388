"""The hand-eye calibration in the simulated cell, end to end (slow: the board is rendered per pose)."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from pipeline.calibration.calibration_file import read_calibration
from pipeline.calibration.charuco import CharucoSpec
from pipeline.calibration.handeye_cell import nominal_mount, plan_poses, run_handeye
from pipeline.commands import calibrate_handeye
from pipeline.errors import InputError
from pipeline.frames import invert_T, pose_error
from pipeline.settings import load_settings
from pipeline.task.cell import open_cell

FAST = ["calibration.handeye_poses=8"]


@pytest.mark.slow
def test_noise_free_rehearsal_finds_the_camera_and_the_mount():
    """No joint noise, no mount error, the ideal sensor: what is left is the renderer's corners."""
    settings = load_settings(
        None,
        [*FAST, "calibration.handeye_joint_noise_deg=0", "calibration.handeye_mount_error_mm=0"]
        + ["calibration.handeye_mount_error_deg=0"],
    )
    rep = run_handeye(settings, 26000)
    assert rep.views_found >= 6
    assert rep.figures["cam_translation_mm"] < 1.0 and rep.figures["cam_rotation_deg"] < 0.1
    assert rep.figures["mount_translation_mm"] < 1.0
    assert rep.passed
    assert np.allclose(rep.T_flange_board_true, rep.T_flange_board_nominal)


@pytest.mark.slow
def test_planned_poses_are_in_view_reached_and_tilted():
    settings = load_settings(None, FAST)
    c = settings.calibration
    rng = np.random.default_rng(26001)
    with open_cell(settings, rng) as cell:
        spec = CharucoSpec.from_settings(c)
        T_fb = nominal_mount(cell.robot, spec, c.handeye_mount_standoff_m)
        poses = plan_poses(settings, cell.robot, spec, T_fb, rng)
        cam = cell.world.camera
        for p in poses:
            tcp = cell.robot.kinematics.fk(p.q)
            from pipeline.calibration.handeye_cell import flange_pose

            T_world_board = flange_pose(cell.robot, p.q) @ T_fb
            dt, _ = pose_error(T_world_board, p.T_world_board_nominal)
            assert dt < 1e-5  # the IK reached the pose
            normal_cam = (invert_T(cam.T_world_cam) @ T_world_board)[:3, 2]
            tilt = np.degrees(np.arccos(np.clip(normal_cam[2], -1, 1)))
            assert c.handeye_tilt_deg[0] - 0.5 <= tilt <= c.handeye_tilt_deg[1] + 0.5
            assert tcp[2, 2] > 0.3  # the tool points up, at the camera
    assert len(poses) == c.handeye_poses


def _args(tmp_path, *extra: str) -> argparse.Namespace:
    p = argparse.ArgumentParser()
    calibrate_handeye.add_arguments(p)
    return p.parse_args(["--out", str(tmp_path), "--json", *[x for f in FAST for x in ("--set", f)], *extra])


@pytest.mark.slow
def test_the_command_writes_the_calibration_and_judges_it(tmp_path, capsys):
    code = calibrate_handeye.run(_args(tmp_path, "--robot", "ur5", "--seed", "26002", "--poses", "8"))
    out = json.loads(capsys.readouterr().out)
    assert code == (0 if out["passed"] else 1)
    assert out["robot"] == "ur5" and out["views"] == 8 and out["seed"] == 26002
    cal = read_calibration(tmp_path / "calibration.yaml")
    assert np.allclose(cal.T_base_cam_array, out["T_base_cam_estimated"])
    assert json.loads((tmp_path / "report.json").read_text())["figures"] == out["figures"]
    # a limit no calibration meets: the same run, exit 1, the files still written
    code = calibrate_handeye.run(
        _args(tmp_path / "strict", "--seed", "26002", "--set", "calibration.max_handeye_translation_mm=1e-6")
    )
    assert code == 1 and (tmp_path / "strict" / "calibration.yaml").is_file()


@pytest.mark.parametrize(
    "extra", [["--poses", "1"], ["--seed", "-1"], ["--set", "calibration.handeye_tilt_deg=[40,10]"]]
)
def test_bad_input_is_refused_before_any_work(tmp_path, extra):
    from pipeline.errors import ConfigError

    with pytest.raises((InputError, ConfigError)):
        calibrate_handeye.run(_args(tmp_path, *extra))
