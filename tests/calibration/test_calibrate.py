"""``pickdemo calibrate``: passes on the default config, fails (exit 1, readable) with a camera 1 cm off."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from pipeline.calibration.accuracy import intrinsics_rel_error, label_corners
from pipeline.calibration.markers import marker_depth_m
from pipeline.calibration.targets import Board
from pipeline.camera import rig_camera
from pipeline.cli import main
from pipeline.frames import make_T, pose_error, rot_z, transform_points
from pipeline.settings import load_settings

REQUIRED_KEYS = {
    "reprojection_rms_px",
    "intrinsics_max_rel_error",
    "extrinsic_translation_mm",
    "extrinsic_rotation_deg",
    "deprojection_mean_mm",
    "deprojection_max_mm",
    "deprojection_mean_px",
    "touch_mean_mm",
    "touch_max_mm",
    "passed",
}


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pipeline", "calibrate", *args], capture_output=True, text=True, timeout=600
    )


@pytest.mark.slow
@pytest.mark.parametrize("sensor", ["ideal", "d435"])
def test_calibration_passes_on_the_default_config(tmp_path, sensor):
    # Under the D435 the markers' depth is the median over their middle of the fused frames.
    proc = run_cli("--json", "--out", str(tmp_path), "--set", f"scene.camera.sensor={sensor}")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)  # exactly one JSON object on stdout
    assert REQUIRED_KEYS <= set(out)
    assert out["passed"] is True
    assert out["reprojection_rms_px"] <= 0.1
    assert out["intrinsics_max_rel_error"] <= 0.005
    assert out["extrinsic_translation_mm"] <= 2.0 and out["extrinsic_rotation_deg"] <= 0.2
    assert out["deprojection_mean_px"] <= 0.5 and out["touch_max_mm"] <= 2.0
    assert out["boards_found"] == out["boards"] and out["markers_found"] == out["markers"]
    stages = out["timings_s"]  # the one stage timer (pipeline.task.timing), as the cycle's
    assert list(stages) == ["setup", "board", "markers", "touch", "estimate"] and all(v >= 0 for v in stages.values())
    assert stages["board"] > 0 and stages["touch"] > 0
    assert (tmp_path / "calibration.png").is_file()
    assert json.loads((tmp_path / "report.json").read_text())["passed"] is True


@pytest.mark.slow
def test_calibration_fails_readably_when_the_configured_camera_is_1cm_off(tmp_path):
    rig = load_settings().scene.camera
    off = [rig.position_m[0] + 0.01, rig.position_m[1], rig.position_m[2]]
    proc = run_cli("--out", str(tmp_path), "--set", f"camera.position_m={off}")
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    table = proc.stdout
    assert "FAILED" in table and "extrinsic_translation_mm" in table
    assert "deprojection_mean_px" in table and "touch" in table
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["passed"] is False
    assert 8.0 < report["extrinsic_translation_mm"] < 12.0  # it sees the 10 mm
    assert report["truth_extrinsic_translation_mm"] < 2.0  # ... and the method itself is still right
    assert 8.0 < report["touch_mean_mm"] < 12.0


def test_bad_config_value_exits_2_with_one_line(capsys):
    assert main(["calibrate", "--set", "calibration.n_poses=1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "n_poses" in err[0]


def test_corner_labelling_undoes_any_flip_of_the_grid():
    cam = rig_camera(load_settings().scene.camera)
    board = Board(body=-1, squares=(9, 7), square_m=0.03, thickness_m=0.004)
    T = make_T(rot_z(0.3), [0.5, 0.02, 0.004])
    truth = cam.project(transform_points(T, board.corners_board()))
    cols, rows = board.inner_corners
    grid = truth.reshape(rows, cols, 2)
    for flipped in (grid[::-1], grid[:, ::-1], grid[::-1, ::-1]):
        assert np.array_equal(label_corners(flipped.reshape(-1, 2), board, T, cam), truth)


def test_error_measures():
    K = np.array([[1000.0, 0, 320], [0, 1000.0, 240], [0, 0, 1]])
    K2 = K.copy()
    K2[0, 2] = 323.2
    assert intrinsics_rel_error(K2, K) == pytest.approx(0.01)
    dt, dr = pose_error(make_T(rot_z(np.radians(0.5)), [0.01, 0, 0]), np.eye(4))
    assert dt == pytest.approx(0.01) and dr == pytest.approx(np.radians(0.5))


def test_a_markers_depth_is_the_median_of_its_valid_middle():
    rng = np.random.default_rng(0)
    depth = np.full((60, 60), 0.84) + rng.normal(0.0, 0.002, (60, 60))
    depth[28:32, 28:32] = np.nan  # holes are skipped
    depth[25, 25] = 0.5  # a flying pixel does not move it
    assert abs(marker_depth_m(depth, np.array([30.0, 30.0]), side_px=13.0) - 0.84) < 0.0006
    assert np.isnan(marker_depth_m(np.full((20, 20), np.nan), np.array([10.0, 10.0]), side_px=13.0))
    exact = np.full((20, 20), 0.8398)
    assert marker_depth_m(exact, np.array([10.2, 9.7]), side_px=13.0) == 0.8398
