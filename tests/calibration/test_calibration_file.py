"""calibration.yaml: the round trip, the RealSense names, and files that must be refused in one line."""

from __future__ import annotations

import json
import math
import os

import cv2
import numpy as np
import pytest

from pipeline.calibration.calibration_file import (
    FORMAT,
    build,
    max_abs_difference,
    read_calibration,
    read_intrinsics,
    write_calibration,
)
from pipeline.calibration.charuco import CharucoSpec
from pipeline.calibration.handeye import HandEyeResult, PoseResidual
from pipeline.errors import InputError
from pipeline.frames import make_T

SPEC = CharucoSpec((6, 5), 0.024, 0.018, "DICT_5X5_100")


def _result() -> HandEyeResult:
    R = cv2.Rodrigues(np.array([math.pi, 0.01, -0.02]))[0]
    return HandEyeResult(
        T_base_cam=make_T(R, [0.5001234567890123, -0.0002, 0.8399]),
        T_flange_board=make_T(cv2.Rodrigues(np.array([0.01, 3.1, 0.0]))[0], [-0.072, 0.06, 0.125]),
        K=np.array([[931.25, 0.0, 249.1], [0.0, 931.2, 248.9], [0.0, 0.0, 1.0]]),
        dist=np.array([0.01, -0.002, 0.0, 0.0, 0.0]),
        width=499,
        height=499,
        intrinsics_rms_px=0.1,
        reprojection_rms_px=0.3,
        residuals=(PoseResidual(0.0003, 0.001, 0.25), PoseResidual(0.0002, 0.002, 0.3)),
        method="shah",
    )


def test_the_file_reads_back_to_the_bit(tmp_path):
    written = build(_result(), "panda", 0.001, SPEC)
    path = write_calibration(tmp_path / "calibration.yaml", written)
    back = read_calibration(path)
    assert back == written
    assert max_abs_difference(back, written) == 0.0
    assert np.array_equal(back.T_base_cam_array, _result().T_base_cam)
    text = path.read_text()
    assert text.splitlines()[1] == f"format: {FORMAT}"
    for key in ("width:", "height:", "fx:", "fy:", "ppx:", "ppy:", "model: brown_conrady", "coeffs:", "depth_scale:"):
        assert key in text
    assert back.tool.startswith("pickdemo ") and back.date.endswith("Z")
    assert np.allclose(back.camera.K, _result().K)
    assert read_intrinsics(path) == back.camera  # the calibration file also serves as intrinsics


def test_realsense_intrinsics_json_is_read(tmp_path):
    path = tmp_path / "intrinsics.json"
    rs = {"width": 640, "height": 480, "ppx": 321.5, "ppy": 239.2, "fx": 615.1, "fy": 615.3}
    path.write_text(json.dumps(rs | {"model": "distortion.inverse_brown_conrady", "coeffs": [0, 0, 0, 0, 0]}))
    intr = read_intrinsics(path)
    assert intr.model == "inverse_brown_conrady" and intr.K[0, 2] == 321.5
    path.write_text(json.dumps({"intrinsics": rs}))
    assert read_intrinsics(path).fx == 615.1


def _good(tmp_path):
    path = write_calibration(tmp_path / "calibration.yaml", build(_result(), "panda", 0.001, SPEC))
    return path, path.read_text()


@pytest.mark.parametrize(
    "edit, needle",
    [
        (lambda t: t.replace("fx: 931.25", "fx: -931.25"), "camera.fx"),
        (lambda t: t.replace("ppx: 249.1", "ppx: 900.0"), "principal point"),
        (lambda t: t.replace("format: pickdemo-calibration/1", "format: other/2"), "format"),
        (lambda t: t.replace("depth_scale: 0.001", "depth_scale: .nan"), "depth_scale"),
        (lambda t: t.replace("depth_scale: 0.001", "depth_scale: 0.001\nextra: 1"), "extra"),
        (lambda t: t.replace("- [0.0, 0.0, 0.0, 1.0]", "- [0.0, 0.0, 0.0, 2.0]", 1), "last row"),
        (lambda t: t.replace("dictionary: DICT_5X5_100", "dictionary: DICT_9X9_1"), "dictionary"),
        (lambda t: "[1, 2, 3]\n", "not a mapping"),
        (lambda t: "a: [\n", "not valid YAML"),
        (lambda t: "", "not a mapping"),
    ],
)
def test_a_bad_file_is_one_line(tmp_path, edit, needle):
    path, text = _good(tmp_path)
    path.write_text(edit(text))
    with pytest.raises(InputError, match=needle) as info:
        read_calibration(path)
    assert "\n" not in str(info.value) and str(path) in str(info.value)


def test_a_rotation_that_is_not_rigid_is_refused(tmp_path):
    path, text = _good(tmp_path)
    data = read_calibration(path).model_dump(mode="json")
    data["T_base_cam"][0][0] *= 1.01
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match="T_base_cam: .*not a rigid transform"):
        read_calibration(path)


def test_hostile_files_are_refused_before_they_are_read(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_calibration(tmp_path / "missing.yaml")
    with pytest.raises(InputError, match="a folder"):
        read_calibration(tmp_path)
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="a FIFO"):
        read_calibration(fifo)
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (2 * 1024 * 1024))
    with pytest.raises(InputError, match="larger than"):
        read_calibration(big)
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InputError, match="UTF-8"):
        read_intrinsics(binary)
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(
        "a: &a [x, x, x, x, x, x, x, x, x]\n"
        + "".join(
            f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
            for p, c in zip("abcdefgh", "bcdefghi", strict=True)
        )
    )
    with pytest.raises(InputError, match="refused"):
        read_calibration(bomb)
