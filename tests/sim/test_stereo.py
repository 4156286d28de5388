"""The stereo depth camera model: noise against distance, quantisation, range, occlusion, fusion of its
frames (:mod:`pipeline.perception.fusion`), presets, and the settings that choose it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pipeline.devices import COLOUR_STREAMS
from pipeline.perception.fusion import fuse, fused_depth
from pipeline.settings import load_settings
from pipeline.sim.stereo import (
    OCCLUSION_TOLERANCE_PX,
    PRESETS,
    StereoModel,
    sensor_model,
    stereo_frame,
)

H, W = 120, 160
FX = 150.0
K = np.array([[FX, 0.0, 80.0], [0.0, FX, 60.0], [0.0, 0.0, 1.0]])
TABLE_Z = 0.84
BOX_Z = 0.74
BOX_ROWS = slice(40, 80)
BOX_U0, BOX_U1 = 60, 100
"""The box covers columns BOX_U0 .. BOX_U1 - 1."""

TINY_STEP = 1e-6
"""A disparity step small enough to take quantisation out of a noise measurement."""


def gray(level: int = 128) -> np.ndarray:
    return np.full((H, W, 3), level, dtype=np.uint8)


def plane(z: float) -> np.ndarray:
    return np.full((H, W), z)


def box_scene() -> np.ndarray:
    depth = plane(TABLE_Z)
    depth[BOX_ROWS, BOX_U0:BOX_U1] = BOX_Z
    return depth


def d435(**changes) -> StereoModel:
    """The D435 preset; the disparity model alone unless ``depth_unit_m`` is given (the whole-unit
    rounding of its z16 stream is tested on its own below)."""
    return dataclasses.replace(PRESETS["d435"], **{"depth_unit_m": 0.0, **changes})


def test_a_d400_reports_depth_in_whole_millimetres_as_its_z16_stream_does() -> None:
    model = PRESETS["d435"]
    assert model.depth_unit_m == 0.001 and PRESETS["d415"].depth_unit_m == 0.001
    depth = np.tile(np.linspace(0.4, 2.0, W), (H, 1))
    result = stereo_frame(gray(), depth, K, model, np.random.default_rng(6))
    mm = result.depth_m[~result.invalid] * 1000.0
    assert mm.size > 0 and np.allclose(mm, np.round(mm), atol=1e-9)
    # A 16-bit PNG in millimetres holds the frame exactly.
    png = np.where(result.invalid, 0, np.round(result.depth_m * 1000.0)).astype(np.uint16)
    assert np.array_equal(np.where(png > 0, png * 0.001, np.nan), result.depth_m, equal_nan=True)


def exact(**changes) -> StereoModel:
    """A noiseless model with a wide range and a long baseline (occlusion bands several pixels wide)."""
    fields = dict(
        baseline_m=0.3,
        focal_px=FX,
        subpixel_sigma_px=0.0,
        subpixel_step_px=0.0,
        min_range_m=0.1,
        max_range_m=5.0,
        rgb_noise_sigma=0.0,
        occlusion=True,
    )
    fields.update(changes)
    return StereoModel(**fields)


@pytest.mark.parametrize("z", [0.5, 0.84, 1.5])
def test_depth_noise_follows_stereo_geometry(z: float) -> None:
    model = d435(subpixel_step_px=TINY_STEP, occlusion=False)
    result = stereo_frame(gray(), plane(z), K, model, np.random.default_rng(1))
    values = result.depth_m[~result.invalid]
    assert values.size > 0.99 * H * W
    expected = z * z * model.subpixel_sigma_px / (model.focal_px * model.baseline_m)
    assert float(model.sigma_z_m(z)) == pytest.approx(expected)
    assert values.std() == pytest.approx(expected, rel=0.10)
    assert values.mean() == pytest.approx(z, abs=3 * expected / math.sqrt(values.size) + 1e-6)


def test_depth_noise_grows_with_the_square_of_distance() -> None:
    model = d435(subpixel_step_px=TINY_STEP, occlusion=False)
    near = stereo_frame(gray(), plane(0.5), K, model, np.random.default_rng(2))
    far = stereo_frame(gray(), plane(1.5), K, model, np.random.default_rng(3))
    ratio = np.nanstd(far.depth_m) / np.nanstd(near.depth_m)
    assert ratio == pytest.approx(9.0, rel=0.10)
    assert np.allclose(model.sigma_z_m(np.array([0.5, 1.5])) / model.sigma_z_m(0.5), [1.0, 9.0])


@pytest.mark.parametrize("sigma", [0.0, 0.08])
def test_output_disparity_is_a_multiple_of_the_step(sigma: float) -> None:
    step = 1.0 / 32.0
    model = d435(subpixel_sigma_px=sigma, subpixel_step_px=step, occlusion=False)
    depth = np.tile(np.linspace(0.4, 2.0, W), (H, 1))
    result = stereo_frame(gray(), depth, K, model, np.random.default_rng(4))
    valid = ~result.invalid
    disparity = model.focal_px * model.baseline_m / result.depth_m[valid]
    steps = disparity / step
    assert np.allclose(steps, np.round(steps), atol=1e-6)
    # Quantisation changed the depth: it is not the exact input any more, but within half a step of it.
    assert not np.allclose(result.depth_m[valid], depth[valid], rtol=1e-9, atol=0.0)
    exact_disparity = model.focal_px * model.baseline_m / depth[valid]
    if sigma == 0.0:
        assert np.all(np.abs(disparity - exact_disparity) <= step / 2 + 1e-9)


def test_occlusion_band_lies_left_of_a_near_box() -> None:
    model = exact()
    result = stereo_frame(gray(), box_scene(), K, model, np.random.default_rng(5))
    band_px = FX * model.baseline_m * (1.0 / BOX_Z - 1.0 / TABLE_Z)
    assert band_px > 5.0  # the scene is meant to give a band several pixels wide
    for v in range(BOX_ROWS.start, BOX_ROWS.stop):
        row = result.invalid[v]
        width = 0
        while row[BOX_U0 - 1 - width]:
            width += 1
        assert abs(width - band_px) <= 1.5, (v, width, band_px)
        assert not row[: BOX_U0 - width].any()
        assert not row[BOX_U0:].any()  # the box itself and the table right of it are seen
    assert not result.invalid[: BOX_ROWS.start].any()
    assert not result.invalid[BOX_ROWS.stop :].any()
    assert np.isnan(result.depth_m[result.invalid]).all()
    assert np.isfinite(result.depth_m[~result.invalid]).all()


def test_occlusion_off_gives_no_band() -> None:
    result = stereo_frame(gray(), box_scene(), K, exact(occlusion=False), np.random.default_rng(5))
    assert not result.invalid.any()
    assert np.allclose(result.depth_m, box_scene())


def test_occlusion_band_scales_with_baseline() -> None:
    widths = []
    for baseline in (0.3, 0.6):
        result = stereo_frame(gray(), box_scene(), K, exact(baseline_m=baseline), np.random.default_rng(6))
        widths.append(int(result.invalid[BOX_ROWS.start].sum()))
    expected = [FX * b * (1.0 / BOX_Z - 1.0 / TABLE_Z) - OCCLUSION_TOLERANCE_PX for b in (0.3, 0.6)]
    assert widths[1] > widths[0]
    assert np.allclose(widths, expected, atol=1.0)


def test_depth_outside_range_is_invalid() -> None:
    model = exact(min_range_m=0.3, max_range_m=2.0, occlusion=False)
    depth = plane(1.0)
    depth[:, :40] = 0.2
    depth[:, 120:] = 3.0
    depth[0, 50] = np.nan
    depth[0, 51] = np.inf
    depth[0, 52] = 0.0
    depth[0, 53] = -1.0
    result = stereo_frame(gray(), depth, K, model, np.random.default_rng(7))
    assert result.invalid[:, :40].all()
    assert result.invalid[:, 120:].all()
    assert result.invalid[0, 50:54].all()
    middle = result.invalid[1:, 40:120]
    assert not middle.any()
    assert np.isnan(result.depth_m[:, :40]).all()
    assert result.depth_m.dtype == np.float64


def test_range_applies_to_the_noisy_depth() -> None:
    # A plane right at max range: the noise pushes about half of it beyond, and those pixels go.
    model = d435(subpixel_step_px=TINY_STEP, occlusion=False, max_range_m=1.0)
    result = stereo_frame(gray(), plane(1.0), K, model, np.random.default_rng(8))
    share = result.invalid.mean()
    assert 0.4 < share < 0.6
    assert np.nanmax(result.depth_m) <= 1.0


def test_same_seed_same_frame_different_seed_different_noise() -> None:
    model = PRESETS["d415"]
    rgb = gray()
    depth = box_scene()
    a = stereo_frame(rgb, depth, K, model, np.random.default_rng(11))
    b = stereo_frame(rgb, depth, K, model, np.random.default_rng(11))
    c = stereo_frame(rgb, depth, K, model, np.random.default_rng(12))
    assert np.array_equal(a.rgb, b.rgb)
    assert np.array_equal(a.depth_m, b.depth_m, equal_nan=True)
    assert np.array_equal(a.invalid, b.invalid)
    assert not np.array_equal(a.rgb, c.rgb)
    assert not np.array_equal(a.depth_m, c.depth_m, equal_nan=True)
    assert np.array_equal(a.invalid, c.invalid)  # occlusion is geometric; the range is far from these depths


def test_depth_noise_is_drawn_before_colour_noise() -> None:
    quiet = stereo_frame(gray(), box_scene(), K, d435(rgb_noise_sigma=0.0), np.random.default_rng(13))
    noisy = stereo_frame(gray(), box_scene(), K, d435(rgb_noise_sigma=2.0), np.random.default_rng(13))
    assert np.array_equal(quiet.depth_m, noisy.depth_m, equal_nan=True)
    assert np.array_equal(quiet.rgb, gray())
    assert not np.array_equal(noisy.rgb, gray())


def test_colour_noise_level_and_clipping() -> None:
    sigma = 2.0
    rgb = gray(128)
    rgb[:, :10] = 0
    rgb[:, -10:] = 255
    result = stereo_frame(rgb, plane(1.0), K, d435(rgb_noise_sigma=sigma), np.random.default_rng(14))
    assert result.rgb.dtype == np.uint8 and result.rgb.shape == rgb.shape
    middle = result.rgb[:, 10:-10].astype(np.float64)
    assert middle.mean() == pytest.approx(128.0, abs=0.05)
    assert middle.std() == pytest.approx(sigma, rel=0.05)
    # Clipped at the ends: black only brightens and white only darkens.
    assert result.rgb[:, :10].min() == 0 and result.rgb[:, :10].max() > 0
    assert result.rgb[:, -10:].max() == 255 and result.rgb[:, -10:].min() < 255


def test_fusing_nine_frames_cuts_the_noise() -> None:
    model = d435(subpixel_step_px=TINY_STEP, occlusion=False)
    rng = np.random.default_rng(15)
    frames = [stereo_frame(gray(), plane(TABLE_Z), K, model, rng).depth_m for _ in range(9)]
    fused, count = fused_depth(np.stack(frames))
    assert fused.shape == (H, W) and fused.dtype == np.float64
    assert count.shape == (H, W)
    assert (count == 9).all()
    ratio = fused.std() / frames[0].std()
    assert 0.30 < ratio < 0.50
    assert fused.mean() == pytest.approx(TABLE_Z, abs=1e-4)


def test_fusing_skips_invalid_frames_per_pixel() -> None:
    values = [1.0, 2.0, 7.0, 3.0, 4.0]
    frames = [np.full((2, 3), v) for v in values]
    for frame in frames:
        frame[0, 0] = np.nan  # invalid in every frame
    frames[2][1, 2] = np.nan  # invalid in one frame: the median of 1, 2, 3, 4
    frames[0][0, 1] = np.nan
    frames[4][0, 1] = np.nan  # invalid in two frames: the median of 2, 7, 3
    with np.testing.assert_no_warnings():
        fused, count = fused_depth(np.stack(frames))
    assert np.isnan(fused[0, 0]) and count[0, 0] == 0
    assert fused[1, 2] == pytest.approx(2.5) and count[1, 2] == 4
    assert fused[0, 1] == pytest.approx(3.0) and count[0, 1] == 3
    assert fused[1, 0] == pytest.approx(3.0) and count[1, 0] == 5
    assert np.isnan(fused).sum() == 1


def test_fuse_needs_a_frame() -> None:
    with pytest.raises(ValueError):
        fuse([])


def test_the_sensor_setting_picks_the_model() -> None:
    base = load_settings()
    assert base.scene.camera.sensor == "ideal" and sensor_model("ideal", base.scene.camera.stereo) is None
    assert sensor_model("d415", base.scene.camera.stereo) is PRESETS["d415"]
    custom = load_settings(overrides=["scene.camera.sensor=stereo", "scene.camera.stereo.baseline_m=0.1"])
    model = sensor_model(custom.scene.camera.sensor, custom.scene.camera.stereo)
    assert model is not None and model.baseline_m == 0.1 and model.focal_px == base.scene.camera.stereo.focal_px


def test_presets_follow_the_datasheet() -> None:
    d435_model, d415_model = PRESETS["d435"], PRESETS["d415"]
    assert d435_model.focal_px == pytest.approx(674.5, abs=0.1)
    assert d415_model.focal_px == pytest.approx(1004.6, abs=0.1)
    sigma_435 = float(d435_model.sigma_z_m(0.84))
    assert sigma_435 == pytest.approx(0.84**2 * 0.08 / (674.5 * 0.05), rel=0.01)
    assert sigma_435 == pytest.approx(1.67e-3, abs=0.01e-3)
    assert float(d415_model.sigma_z_m(0.84)) < sigma_435
    for name in ("d415", "d435"):
        stream = COLOUR_STREAMS[name]
        assert (stream.width_px, stream.height_px) == (1280, 720)
        assert PRESETS[name].min_range_m < TABLE_Z < PRESETS[name].max_range_m


def test_bad_parameters_are_refused() -> None:
    with pytest.raises(ValueError):
        exact(baseline_m=0.0)
    with pytest.raises(ValueError):
        exact(min_range_m=2.0, max_range_m=1.0)
    with pytest.raises(ValueError):
        stereo_frame(gray(), np.zeros((H, W + 1)), K, exact(), np.random.default_rng(0))
