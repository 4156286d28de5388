"""A bench that trusts its own hand-eye calibration (``bench --calibrate handeye``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pipeline.calibration.calibration_file import read_calibration
from pipeline.errors import InputError
from pipeline.runs import calibrated
from pipeline.runs.calibrated import calibrate_conditions, format_calibrations, read_index
from pipeline.runs.conditions import Condition, parse_grid
from pipeline.runs.pages.calibration_axis import calibration_section
from pipeline.settings import load_settings

FAST = ["calibration.handeye_poses=5"]


@pytest.fixture(scope="module")
def grid_bench(tmp_path_factory):
    """Two conditions of joint noise, each calibrated once into a bench folder."""
    settings = load_settings(None, FAST)
    conditions = parse_grid("calibration.handeye_joint_noise_deg=0,0.5", settings)
    out = tmp_path_factory.mktemp("bench")
    return settings, conditions, out, calibrate_conditions(settings, conditions, out, 26000, resume=False)


@pytest.mark.slow
def test_each_condition_trusts_its_own_calibration(grid_bench):
    settings, conditions, out, done = grid_bench
    index = read_index(out)
    assert index is not None and [r["condition"] for r in index] == [c.name for c in conditions]
    for before, after, row in zip(conditions, done, index, strict=True):
        assert after.name == before.name
        assert after.overrides[: len(before.overrides)] == before.overrides
        extra = dict(after.overrides[len(before.overrides) :])
        cal = read_calibration(out / row["file"])
        assert np.allclose(extra["camera.T_base_cam"], cal.T_base_cam)
        assert extra["camera.intrinsics"]["fx"] == cal.camera.fx
        report = json.loads((out / row["file"]).with_name("report.json").read_text())
        assert report["seed"] == 26000
        assert row["cam_translation_mm"] == pytest.approx(report["figures"]["cam_translation_mm"])
    # More joint noise, a worse calibration: the axis the bench measures along.
    assert index[1]["cam_translation_mm"] > index[0]["cam_translation_mm"]


@pytest.mark.slow
def test_a_resume_reads_the_calibrations_and_never_solves_again(grid_bench, monkeypatch):
    settings, conditions, out, done = grid_bench

    def no_solving(*args, **kwargs):
        raise AssertionError("calibrated again")

    monkeypatch.setattr(calibrated, "_calibrate", no_solving)
    again = calibrate_conditions(settings, conditions, out, 26000, resume=True)
    assert again == done
    with pytest.raises(InputError, match="already holds a calibration"):
        calibrate_conditions(settings, conditions, out, 26000, resume=False)
    with pytest.raises(InputError, match="seed 26000"):
        calibrate_conditions(settings, conditions, out, 26001, resume=True)


def test_a_folder_with_results_or_a_condition_setting_the_camera_is_refused(tmp_path):
    settings = load_settings(None, FAST)
    (tmp_path / "trials").mkdir()
    (tmp_path / "trials" / "x_1.json").write_text("{}")
    with pytest.raises(InputError, match="already holds bench results"):
        calibrate_conditions(settings, [], tmp_path, 1, resume=False)
    own = Condition("mine", (("camera.T_base_cam", np.eye(4).tolist()),))
    with pytest.raises(InputError, match="sets the camera model itself"):
        calibrate_conditions(settings, [own], tmp_path / "new", 1, resume=False)


def test_an_index_that_is_not_the_tools_is_ignored(tmp_path):
    assert read_index(tmp_path) is None
    (tmp_path / calibrated.INDEX_NAME).write_text("[1, 2]")
    assert read_index(tmp_path) is None
    (tmp_path / calibrated.INDEX_NAME).write_text('{"calibrations": [3]}')
    assert read_index(tmp_path) is None


def _row(name: str, mm: float) -> dict:
    return {
        "condition": name,
        "file": f"calibrations/{name}/calibration.yaml",
        "passed": mm < 2,
        "cam_translation_mm": mm,
        "cam_rotation_deg": mm / 10,
        "mount_translation_mm": mm,
        "reprojection_rms_px": 0.3,
        "views": 15,
        "views_found": 14,
    }


def _trial(condition: str, success: bool, place_mm: float) -> tuple[str, dict]:
    report = {"kind": "pick", "condition": condition, "success": success, "score": {"place_error_mm": place_mm}}
    return f"{condition}__o_1", report


def test_the_section_puts_each_calibration_beside_its_success_and_place_error():
    rows = [_row("a", 0.4), _row("b", 12.0)]
    items = [_trial("a", True, 1.5), _trial("a", True, 2.5), _trial("b", False, 30.0), _trial("b", True, 6.0)]
    page = calibration_section(items, rows)  # type: ignore[arg-type]
    assert "data:image/svg" in page and "0.40" in page and "12.00" in page
    assert "2.00" in page  # a's median place error; b's failure does not count
    assert "6.00" in page and "30.00" not in page
    assert calibration_section(items, []) == ""  # type: ignore[arg-type]
    text = format_calibrations(rows, {"a": {"success_rate": 1.0, "median_place_error_mm": 2.0}})
    assert "100 %" in text and "12.00" in text and text.splitlines()[-1].rstrip().endswith("-")
