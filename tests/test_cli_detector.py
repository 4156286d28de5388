"""The ``detect`` and ``sweep`` commands: JSON contract, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import cv2
import numpy as np
import pytest

from pipeline.cli import main
from pipeline.detector import synthetic as syn
from pipeline.resources import data_path

EXAMPLE = str(data_path("objects", "images", "scissors.png"))
DETECT_KEYS = {
    "found",
    "u",
    "v",
    "u_work",
    "v_work",
    "angle_deg",
    "criterion",
    "n_candidates",
    "centroid_uv",
    "distance_px",
    "A",
    "B",
    "grade",
    "time_s",
    "impl",
    "params",
}


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_detect_json_has_the_contract_keys(capsys):
    code, out, err = run_cli(capsys, "detect", EXAMPLE, "--json", "--repeat", "3")
    assert code == 0
    data = json.loads(out)  # exactly one JSON object on stdout
    assert DETECT_KEYS <= set(data)
    assert data["found"] and data["criterion"] in ("largest_area", "best_fit")
    assert 0 <= data["angle_deg"] < 180
    # Input-image pixels are twice the work-frame pixels for this 440 x 440 example.
    assert data["u"] == pytest.approx((data["u_work"] + 0.5) * 2 - 0.5)
    assert data["repeat"] == 3 and data["params"]["grade_deg"] == 5


def test_detect_impls_agree_and_set_overrides(capsys):
    _, out_f, _ = run_cli(capsys, "detect", EXAMPLE, "--json", "--set", "detector.grade=10")
    _, out_r, _ = run_cli(capsys, "detect", EXAMPLE, "--json", "--set", "detector.grade=10", "--impl", "reference")
    f, r = json.loads(out_f), json.loads(out_r)
    assert f["grade"] == 10 and f["impl"] == "fast" and r["impl"] == "reference"
    for key in ("u", "v", "angle_deg", "criterion", "n_candidates", "distance_px"):
        assert f[key] == r[key]


def test_detect_overlay_is_written(capsys, tmp_path):
    out = tmp_path / "sub" / "overlay.png"
    code, _, _ = run_cli(capsys, "detect", EXAMPLE, "--overlay", str(out))
    assert code == 0
    img = cv2.imread(str(out))
    assert img is not None and img.shape[0] > 660 and img.shape[1] == 660
    assert (img[:, :, 2] > 150).sum() > 100  # the red winning box is drawn


def test_all_white_exits_1_with_report(capsys, tmp_path):
    p = tmp_path / "white.png"
    cv2.imwrite(str(p), syn.blank(64))
    code, out, _ = run_cli(capsys, "detect", str(p), "--json")
    assert code == 1
    data = json.loads(out)
    assert data["found"] is False and data["reason"] == "no grip zone" and data["n_candidates"] == 0


def test_all_black_exits_1(capsys, tmp_path):
    p = tmp_path / "black.png"
    cv2.imwrite(str(p), np.zeros((64, 64), np.uint8))
    code, out, _ = run_cli(capsys, "detect", str(p), "--json")
    assert code == 1 and json.loads(out)["reason"].startswith("no background")


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["detect", "missing.png"], "image not found"),
        (["detect", EXAMPLE, "--set", "detector.pmin=95"], "pmin_pct"),
        (["detect", EXAMPLE, "--set", "detector.bogus=1"], "unknown key"),
        (["detect", EXAMPLE, "--repeat", "0"], "--repeat"),
        (["detect", EXAMPLE, "--impl", "slow"], "invalid choice"),
        (["detect", EXAMPLE, "--config", "nope.yaml"], "config file not found"),
        (["sweep", EXAMPLE, "--grades", "1,x"], "--grades"),
        (["sweep", EXAMPLE, "--grades", "0,5"], "[0.1, 180)"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, needle):
    code, out, err = run_cli(capsys, *argv)
    assert code == 2
    assert needle in err and err.count("\n") == 1 and out == ""


def test_not_an_image_via_subprocess_has_no_traceback(tmp_path):
    p = tmp_path / "notes.png"
    p.write_text("not a png")
    res = subprocess.run([sys.executable, "-m", "pipeline", "detect", str(p)], capture_output=True, text=True)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr and "not a readable image" in res.stderr
    assert res.stderr.count("\n") == 1


def test_sweep_json_and_plot(capsys, tmp_path):
    plot = tmp_path / "fig21.png"
    code, out, _ = run_cli(
        capsys, "sweep", EXAMPLE, "--grades", "1,5,10", "--json", "--plot", str(plot), "--repeat", "1"
    )
    assert code == 0
    data = json.loads(out)
    rows = data["rows"]
    assert [r["grade_deg"] for r in rows] == [1, 5, 10]
    assert rows[0]["relative_error_pct"] == 0 and rows[0]["n"] >= rows[1]["n"] >= rows[2]["n"]
    assert plot.stat().st_size > 10_000
