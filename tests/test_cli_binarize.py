"""``detect`` and ``sweep`` with ``--binarize fixed|otsu|border`` (= ``--set detector.binarization=...``)."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from pipeline.cli import main
from pipeline.detector import detect
from pipeline.detector import synthetic as syn
from pipeline.detector.overlay import draw_detection
from pipeline.settings import load_settings


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def grey_png(tmp_path_factory):
    """The synthetic scissors (gray 77) on a light-grey background (204 = 0.8): fixed sees no background."""
    img = np.where(syn.scissors() == syn.BLACK, 77, 204).astype(np.uint8)
    path = tmp_path_factory.mktemp("binarize") / "grey.png"
    cv2.imwrite(str(path), img)
    return str(path)


def detect_json(capsys, *argv):
    code, out, _ = run_cli(capsys, "detect", *argv, "--json")
    return code, json.loads(out)


def test_default_is_fixed_and_fails_on_grey(capsys, grey_png):
    code, data = detect_json(capsys, grey_png)
    assert code == 1 and not data["found"] and data["reason"].startswith("no background")
    assert data["params"]["binarization"] == "fixed" and data["binarization"] == {"mode": "fixed", "level": 0.9}


@pytest.mark.parametrize("mode", ["otsu", "border"])
def test_binarize_flag_equals_set_override(capsys, grey_png, mode):
    code, flag = detect_json(capsys, grey_png, "--binarize", mode)
    _, setting = detect_json(capsys, grey_png, "--set", f"detector.binarization={mode}")
    assert code == 0 and flag["found"]
    assert flag["params"]["binarization"] == mode and flag["binarization"]["mode"] == mode
    for data in (flag, setting):
        data.pop("time_s")
    assert flag == setting


def test_binarize_flag_wins_over_set(capsys, grey_png):
    _, data = detect_json(capsys, grey_png, "--set", "detector.binarization=otsu", "--binarize", "border")
    assert data["params"]["binarization"] == "border"


def test_bad_binarize_choice_exits_2(capsys, grey_png):
    code, out, err = run_cli(capsys, "detect", grey_png, "--binarize", "median")
    assert code == 2 and "invalid choice" in err and out == ""


def test_sweep_takes_binarize(capsys, grey_png, tmp_path):
    plot = tmp_path / "fig21.png"
    code, out, _ = run_cli(
        capsys,
        "sweep",
        grey_png,
        "--grades",
        "5,10",
        "--repeat",
        "1",
        "--binarize",
        "border",
        "--json",
        "--plot",
        str(plot),
    )
    data = json.loads(out)
    assert code == 0 and data["params"]["binarization"] == "border"
    assert all(r["found"] for r in data["rows"]) and plot.stat().st_size > 10_000


def test_overlay_caption_names_the_rule(capsys, grey_png, tmp_path):
    p = load_settings().detector
    image = syn.scissors()
    fixed = detect(image, p)
    border = detect(image, p.model_copy(update={"binarization": "border"}))
    assert fixed.binarized.rule.describe() == "binarize=fixed (0.9)"
    assert border.binarized.rule.describe() == "binarize=border (1.000 +- 0.100)"
    a, b = draw_detection(fixed), draw_detection(border)
    n = 220 * 3
    assert np.array_equal(a[:n], b[:n]) and not np.array_equal(a[n:], b[n:])  # same drawing, other caption
    out = tmp_path / "overlay.png"
    code, _, _ = run_cli(capsys, "detect", grey_png, "--binarize", "otsu", "--overlay", str(out))
    assert code == 0 and cv2.imread(str(out)) is not None
