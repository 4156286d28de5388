"""The captures folder: the cell writes it (--save-captures), the file path reads it back to the
same calibration; a poses CSV that must be refused in one line."""

from __future__ import annotations

import argparse
import csv
import json

import numpy as np
import pytest

from pipeline.calibration.captures import POSE_COLUMNS, read_poses
from pipeline.commands import calibrate_handeye
from pipeline.errors import InputError


def _run(*argv: str) -> int:
    p = argparse.ArgumentParser()
    calibrate_handeye.add_arguments(p)
    return calibrate_handeye.run(p.parse_args(list(argv)))


@pytest.mark.slow
def test_the_files_the_cell_writes_solve_to_the_cells_result(tmp_path, capsys):
    cap = tmp_path / "captures"
    common = ["--json", "--set", "calibration.handeye_poses=8"]
    _run("--robot", "ur5", "--seed", "26004", "--save-captures", str(cap), "--out", str(tmp_path / "cell"), *common)
    cell = json.loads(capsys.readouterr().out)
    images, poses = str(cap / "images"), str(cap / "poses.csv")
    assert _run("--images", images, "--poses", poses, "--out", str(tmp_path / "files"), *common) == 0
    files = json.loads(capsys.readouterr().out)
    for key in ("T_base_cam_estimated", "T_flange_board_estimated", "K_estimated"):
        assert np.abs(np.array(cell[key]) - np.array(files[key])).max() < 1e-6
    # joint readings only (the robot's forward kinematics): the same answer
    rows = list(csv.DictReader((cap / "poses.csv").open()))
    joints_only = tmp_path / "joints.csv"
    with joints_only.open("w", newline="") as f:
        keep = [k for k in rows[0] if k not in POSE_COLUMNS]
        w = csv.DictWriter(f, keep)
        w.writeheader()
        w.writerows({k: r[k] for k in keep} for r in rows)
    assert (
        _run("--robot", "ur5", "--images", images, "--poses", str(joints_only), "--out", str(tmp_path / "j"), *common)
        == 0
    )
    joints = json.loads(capsys.readouterr().out)
    assert np.abs(np.array(cell["T_base_cam_estimated"]) - np.array(joints["T_base_cam_estimated"])).max() < 1e-6
    with pytest.raises(InputError, match="or joints with --robot"):
        _run("--images", images, "--poses", str(joints_only), "--out", str(tmp_path / "x"))


@pytest.mark.parametrize(
    "text, needle",
    [
        ("", "empty"),
        ("x_m,y_m\n1,2\n", "no 'image' column"),
        ("image,x_m\na.png,1\n", "needs the columns"),
        ("image,x_m,y_m,z_m,qx,qy,qz,qw\na.png,1,2,3,0,0,0,2\n", "quaternion of norm 2"),
        ("image,x_m,y_m,z_m,qx,qy,qz,qw\na.png,1,2,nan,0,0,0,1\n", "not a finite number"),
        ("image,x_m,y_m,z_m,qx,qy,qz,qw\na.png,1,2,3,0,0,0\n", "7 cells, the header has 8"),
        ("image,x_m,y_m,z_m,qx,qy,qz,qw\na.png,1,2,three,0,0,0,1\n", "'three' is not a number"),
    ],
)
def test_a_bad_poses_file_is_one_line(tmp_path, text, needle):
    path = tmp_path / "poses.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=needle) as info:
        read_poses(path, None)
    assert "\n" not in str(info.value)


def test_an_image_outside_the_folder_is_refused(tmp_path):
    from pipeline.calibration.captures import read_image
    from pipeline.input_files import FolderFiles

    with pytest.raises(InputError, match="a file name inside"):
        read_image(FolderFiles(tmp_path), "../etc/passwd")
    with pytest.raises(InputError, match="not found"):
        read_image(FolderFiles(tmp_path), "missing.png")
