"""``--calibration FILE``: a calibration file as the camera model the pipeline trusts (the simulator
keeps its true camera, so a calibration's error shows as it would on a real cell)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pipeline.calibration.calibration_file import stating, write_calibration
from pipeline.camera import PinholeCamera, model_camera, rig_camera
from pipeline.cli import main
from pipeline.commands.common import calibration_overrides
from pipeline.errors import ConfigError
from pipeline.frames import make_T
from pipeline.settings import load_settings


def calibration_yaml(path, K, T_base_cam, width, height) -> str:
    camera = PinholeCamera(width, height, np.asarray(K, dtype=float), np.asarray(T_base_cam, dtype=float), 0.01, 10.0)
    write_calibration(path, stating(camera, "panda", "pickdemo test"))
    return str(path)


def test_a_perfect_calibration_gives_the_mounted_model_and_a_shifted_one_moves_it(tmp_path):
    settings = load_settings()
    truth = rig_camera(settings.scene.camera)
    perfect = calibration_yaml(tmp_path / "c.yaml", truth.K, truth.T_world_cam, truth.width, truth.height)
    trusted = model_camera(load_settings(overrides=calibration_overrides(perfect)))
    assert np.allclose(trusted.K, truth.K) and np.allclose(trusted.T_world_cam, truth.T_world_cam, atol=1e-12)
    shifted = truth.T_world_cam @ make_T(t=[0.005, 0.0, 0.0])
    off = calibration_yaml(tmp_path / "off.yaml", truth.K, shifted, truth.width, truth.height)
    moved = model_camera(load_settings(overrides=calibration_overrides(off)))
    assert np.linalg.norm(moved.position_m - truth.position_m) == pytest.approx(0.005, abs=1e-9)


def test_a_calibration_for_another_image_size_or_not_rigid_is_refused(tmp_path):
    truth = rig_camera(load_settings().scene.camera)
    small = calibration_yaml(tmp_path / "s.yaml", truth.K, truth.T_world_cam, 320, 240)
    with pytest.raises(ConfigError, match=r"intrinsics are for a 320 x 240 image"):
        load_settings(overrides=calibration_overrides(small))
    with pytest.raises(ConfigError, match="not both"):
        load_settings(overrides=[*calibration_overrides(small), "camera.fov_deg=40"])
    sheared = np.array(truth.T_world_cam)
    sheared[0, 1] += 0.01
    with pytest.raises(ConfigError, match="orthonormal"):
        load_settings(overrides=[f"camera.T_base_cam={json.dumps(sheared.tolist())}"])


@pytest.mark.slow
def test_run_trusts_the_calibration_and_its_error_shows_in_the_place(tmp_path, capsys):
    settings = load_settings()
    truth = rig_camera(settings.scene.camera)
    perfect = calibration_yaml(tmp_path / "c.yaml", truth.K, truth.T_world_cam, truth.width, truth.height)
    off = calibration_yaml(
        tmp_path / "off.yaml", truth.K, truth.T_world_cam @ make_T(t=[0.012, 0.0, 0.0]), truth.width, truth.height
    )
    reports = []
    for cal, out in ((perfect, "a"), (off, "b")):
        code = main(["run", "--seed", "26000", "--calibration", cal, "--json", "--out", str(tmp_path / out)])
        reports.append((code, json.loads(capsys.readouterr().out)))
    (ok_code, ok), (_, shifted) = reports
    assert ok_code == 0 and ok["success"]
    # The pipeline locates the grasp through the model it trusts: 12 mm of camera error, 12 mm off.
    where = [np.array([r["grasp"]["world"]["x_m"], r["grasp"]["world"]["y_m"]]) for r in (ok, shifted)]
    assert np.linalg.norm(where[1] - where[0]) == pytest.approx(0.012, abs=0.003)
    assert main(["run", "--calibration", str(tmp_path / "missing.yaml")]) == 2
