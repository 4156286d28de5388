"""``pickdemo objects``: exit codes, one-line errors, the JSON contract, the contact sheet."""

from __future__ import annotations

import json
import subprocess
import sys

import cv2
import pytest

from pipeline.cli import main
from pipeline.objects import catalog

BAD_SPECS = {
    "self_intersecting": """
name: self_intersecting
thickness_m: 0.004
density_kg_m3: 1000
parts:
  - {kind: polygon, points_m: [[0, 0], [0.05, 0.05], [0.05, 0], [0, 0.05]]}
""",
    "zero_thickness": """
name: zero_thickness
thickness_m: 0
density_kg_m3: 1000
parts:
  - {kind: disc, center_m: [0, 0], radius_m: 0.02}
""",
    "wrong_name": """
name: another
thickness_m: 0.004
density_kg_m3: 1000
parts:
  - {kind: disc, center_m: [0, 0], radius_m: 0.02}
""",
}


def _run(capsys, *argv):
    code = main(["objects", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_error(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith("pickdemo objects: error:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("stem", sorted(BAD_SPECS))
def test_bad_spec_exits_2_with_one_line(tmp_path, capsys, stem):
    path = tmp_path / f"{stem}.yaml"
    path.write_text(BAD_SPECS[stem])
    code, out, err = _run(capsys, "build", "--object", str(path))
    assert code == 2 and out == ""
    line = _one_line_error(err)
    assert {
        "self_intersecting": "self-intersection",
        "zero_thickness": "thickness_m = 0",
        "wrong_name": "differs from the file name",
    }[stem] in line


def test_unknown_name_exits_2(capsys):
    code, _, err = _run(capsys, "check", "hammer")
    assert code == 2
    assert "unknown object 'hammer'" in _one_line_error(err)


@pytest.mark.parametrize("content", [None, "<robot><link", "<robot name='r'/>"])
def test_missing_or_broken_urdf_exits_2(tmp_path, capsys, content):
    path = tmp_path / "thing.urdf"
    if content is not None:
        path.write_text(content)
    code, _, err = _run(capsys, "check", "--object", str(path))
    assert code == 2
    _one_line_error(err)


def test_bad_scale_exits_2(capsys):
    code, _, err = _run(capsys, "check", "--object", "part.stl", "--scale", "-1")
    assert code == 2 and "--scale" in _one_line_error(err)


def test_list_json_names_every_registered_object(capsys):
    code, out, _ = _run(capsys, "list", "--json")
    data = json.loads(out)
    assert code == 0 and data["count"] == len(catalog.names())
    assert [r["name"] for r in data["objects"]] == list(catalog.names())
    assert sum(r["paper"] for r in data["objects"]) == 5


def test_build_json_reports_every_object(capsys):
    code, out, _ = _run(capsys, "build", "--json")
    data = json.loads(out)
    assert code == 0 and {o["name"] for o in data["objects"]} == set(catalog.names())
    assert all(o["urdf"].endswith(".urdf") for o in data["objects"])


def test_check_json_is_one_object_on_stdout_in_a_real_process():
    # A subprocess, so that anything PyBullet's C code prints on stdout would break the parse.
    proc = subprocess.run(
        [sys.executable, "-m", "pipeline", "objects", "check", "scissors_open", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["passed"] is True and data["objects"][0]["name"] == "scissors_open"
    checks = {c["name"]: c for c in data["objects"][0]["checks"]}
    assert checks["finger_holes"]["value"] == 2 and checks["mask_iou"]["value"] >= 0.95


def test_sheet_draws_a_tile_per_object(tmp_path, capsys):
    out_png = tmp_path / "sheet.png"
    code, out, _ = _run(capsys, "sheet", "scissors_open", "wrench", "--out", str(out_png), "--json")
    data = json.loads(out)
    assert code == 0 and [o["name"] for o in data["objects"]] == ["scissors_open", "wrench"]
    img = cv2.imread(str(out_png))
    assert img is not None and 2 * 300 < img.shape[1] < 3 * 300  # one row of just the two tiles
    # The binarized object is drawn: the tile holds black pixels.
    assert (img[:, :330] < 30).all(axis=2).sum() > 100
