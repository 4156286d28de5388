"""pickdemo grasp on capture files: a synthetic top-down capture of a box (exact depth, known pose),
the depth PNG's scale and invalid pixels, and each bad-file case."""

from __future__ import annotations

import argparse
import json

import cv2
import numpy as np
import pytest

from pipeline.calibration.calibration_file import stating, write_calibration
from pipeline.camera import rig_camera
from pipeline.commands import grasp
from pipeline.errors import InputError
from pipeline.frames import invert_T, transform_points
from pipeline.settings import load_settings

BOX_CENTRE = np.array([0.52, 0.03])  # world x, y of the box, metres
BOX_HALF = np.array([0.03, 0.015])  # half sides along world x, y
BOX_HEIGHT = 0.04


def _capture(size: tuple[int, int] = (480, 480)):
    """(rgb, depth_m, camera): the ideal cell camera (``size`` px) over a white table (z = 0) with a grey box."""
    w, h = size
    cam = rig_camera(load_settings(None, [f"scene.camera.width={w}", f"scene.camera.height={h}"]).scene.camera)
    h, w = cam.height, cam.width
    u, v = np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float))
    uv = np.stack([u.ravel(), v.ravel()], axis=1)
    on_table = cam.pixel_to_plane(uv, 0.0)
    on_top = cam.pixel_to_plane(uv, BOX_HEIGHT)
    inside = np.all(np.abs(on_top[:, :2] - BOX_CENTRE) <= BOX_HALF, axis=1)
    points = np.where(inside[:, None], on_top, on_table)
    depth = transform_points(invert_T(cam.T_world_cam), points)[:, 2].reshape(h, w)
    rgb = np.full((h, w, 3), 245, np.uint8)
    rgb[inside.reshape(h, w)] = (90, 90, 100)
    return rgb, depth, cam


def _files(tmp_path, depth_png: bool = True, size: tuple[int, int] = (480, 480)):
    rgb, depth, cam = _capture(size)
    cv2.imwrite(str(tmp_path / "color.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if depth_png:
        cv2.imwrite(str(tmp_path / "depth.png"), np.round(depth * 1000).astype(np.uint16))
    else:
        cv2.imwrite(str(tmp_path / "depth.tiff"), depth.astype(np.float32))
    K = cam.K
    intr = {"width": cam.width, "height": cam.height, "fx": K[0, 0], "fy": K[1, 1], "ppx": K[0, 2], "ppy": K[1, 2]}
    (tmp_path / "intrinsics.json").write_text(json.dumps(intr))
    calibration = stating(cam, "panda", "pickdemo test")
    write_calibration(tmp_path / "calibration.yaml", calibration)
    return tmp_path


def _args(tmp_path, *extra: str) -> argparse.Namespace:
    p = argparse.ArgumentParser()
    grasp.add_arguments(p)
    base = ["--rgb", str(tmp_path / "color.png"), "--intrinsics", str(tmp_path / "intrinsics.json")]
    if "--depth" not in extra:
        base += ["--depth", str(tmp_path / "depth.png")]
    return p.parse_args([*base, *extra])


@pytest.mark.parametrize("depth_png", [True, False])
def test_the_box_is_grasped_in_the_base_frame(tmp_path, capsys, depth_png):
    folder = _files(tmp_path, depth_png)
    depth = ["--depth", str(folder / ("depth.png" if depth_png else "depth.tiff"))]
    code = grasp.run(_args(folder, *depth, "--calibration", str(folder / "calibration.yaml")))
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["found"]
    x, y, z = out["base"]["position_m"]
    assert np.hypot(x - BOX_CENTRE[0], y - BOX_CENTRE[1]) < 0.006  # the jaws close across the box's middle
    assert abs(out["table_z_m"]) < 0.002  # the fitted table is the base frame's z = 0
    assert 0.0 < out["base"]["opening_m"] <= 0.08
    assert (folder / "grasp.png").is_file()


def test_a_real_cameras_size_is_not_the_simulated_cells(tmp_path, capsys):
    """A 640 x 480 capture and calibration: nothing of the simulated camera's 480 x 480 is asked for."""
    folder = _files(tmp_path, size=(640, 480))
    assert grasp.run(_args(folder, "--calibration", str(folder / "calibration.yaml"))) == 0
    out = json.loads(capsys.readouterr().out)
    x, y, _ = out["base"]["position_m"]
    assert np.hypot(x - BOX_CENTRE[0], y - BOX_CENTRE[1]) < 0.006


def test_without_a_calibration_only_pixels(tmp_path, capsys):
    folder = _files(tmp_path)
    assert grasp.run(_args(folder)) == 0
    out = json.loads(capsys.readouterr().out)
    assert "base" not in out and out["found"]
    _, _, cam = _capture()
    uv_box = cam.project(np.array([*BOX_CENTRE, BOX_HEIGHT]))
    assert np.hypot(out["u"] - uv_box[0], out["v"] - uv_box[1]) < 12


def test_depth_png_scale_and_invalid_pixels(tmp_path):
    img = np.array([[0, 1000], [65535, 250]], np.uint16)
    cv2.imwrite(str(tmp_path / "d.png"), img)
    depth = grasp.read_depth(tmp_path / "d.png", 0.001)
    assert np.isnan(depth[0, 0]) and depth[0, 1] == 1.0 and depth[1, 0] == pytest.approx(65.535)
    assert grasp.read_depth(tmp_path / "d.png", 0.0001)[1, 1] == pytest.approx(0.025)
    cv2.imwrite(str(tmp_path / "f.tiff"), np.array([[np.nan, -1.0], [0.5, np.inf]], np.float32))
    depth = grasp.read_depth(tmp_path / "f.tiff", 0.001)
    assert np.isnan(depth[0, 0]) and np.isnan(depth[0, 1]) and depth[1, 0] == 0.5 and np.isnan(depth[1, 1])


@pytest.mark.parametrize(
    "case, needle",
    [
        ("zero_depth", "no pixel has a depth"),
        ("small_depth", "the colour image is 480 x 480"),
        ("rgb_depth", "channels, one expected"),
        ("gray_rgb", "channels, 3 expected"),
        ("8bit_depth", "uint8 pixels"),
        ("intrinsics_size", "for 640 x 480, the images are 480 x 480"),
        ("not_image", "not an image"),
        ("missing", "not found"),
        ("bad_json", "not valid YAML"),
        ("scale", "--depth-scale"),
    ],
)
def test_bad_files_are_one_line(tmp_path, case, needle):
    folder = _files(tmp_path)
    extra: list[str] = []
    d = folder / "depth.png"
    if case == "zero_depth":
        cv2.imwrite(str(d), np.zeros((480, 480), np.uint16))
    elif case == "small_depth":
        cv2.imwrite(str(d), np.full((240, 240), 800, np.uint16))
    elif case == "rgb_depth":
        cv2.imwrite(str(d), np.full((480, 480, 3), 80, np.uint8))
    elif case == "gray_rgb":
        cv2.imwrite(str(folder / "color.png"), np.full((480, 480), 200, np.uint8))
    elif case == "8bit_depth":
        cv2.imwrite(str(d), np.full((480, 480), 80, np.uint8))
    elif case == "intrinsics_size":
        intr = json.loads((folder / "intrinsics.json").read_text()) | {"width": 640, "ppx": 320.0}
        (folder / "intrinsics.json").write_text(json.dumps(intr))
    elif case == "not_image":
        (folder / "color.png").write_bytes(b"not a png at all")
    elif case == "missing":
        (folder / "color.png").unlink()
    elif case == "bad_json":
        (folder / "intrinsics.json").write_text("{width: [")
    elif case == "scale":
        extra = ["--depth-scale", "-1"]
    with pytest.raises(InputError, match=needle) as info:
        grasp.run(_args(folder, *extra))
    assert "\n" not in str(info.value)
