"""The device presets' colour streams (:mod:`pipeline.devices`) and the camera a preset gives."""

from __future__ import annotations

import math

import pytest

from pipeline.camera import rig_camera
from pipeline.devices import COLOUR_STREAMS
from pipeline.errors import ConfigError
from pipeline.settings import load_settings


def test_the_focal_length_follows_the_published_field_of_view() -> None:
    stream = COLOUR_STREAMS["d435"]
    assert stream.focal_px == pytest.approx(640.0 / math.tan(math.radians(34.5)))
    # The square-pixel focal length spans about the published vertical field of view too.
    assert math.degrees(2 * math.atan(360.0 / stream.focal_px)) == pytest.approx(stream.vfov_deg, abs=0.5)


@pytest.mark.parametrize("sensor", ["d415", "d435"])
def test_a_preset_sees_the_same_table_at_its_own_pixel_density(sensor: str) -> None:
    ideal = rig_camera(load_settings().scene.camera)
    preset = rig_camera(load_settings(overrides=[f"scene.camera.sensor={sensor}"]).scene.camera)
    assert preset.K[0, 0] == pytest.approx(COLOUR_STREAMS[sensor].focal_px)
    assert (preset.width, preset.height) != (ideal.width, ideal.height)
    seen_ideal = ideal.metres_per_pixel(0.84) * ideal.height
    seen_preset = preset.metres_per_pixel(0.84) * preset.height
    assert seen_preset == pytest.approx(seen_ideal, rel=0.005)
    assert preset.K[0, 2] == pytest.approx((preset.width - 1) / 2.0)


def test_the_region_keeps_the_rigs_aspect() -> None:
    settings = load_settings(
        overrides=["scene.camera.sensor=d435", "scene.camera.width=640", "scene.camera.height=480"]
    )
    camera = rig_camera(settings.scene.camera)
    assert camera.width / camera.height == pytest.approx(640 / 480, abs=0.01)
    assert camera.width <= 1280 and camera.height <= 720


def test_a_view_wider_than_the_stream_is_refused() -> None:
    stream = COLOUR_STREAMS["d435"]
    assert stream.max_fov_deg(1.0) == pytest.approx(42.3, abs=0.1)
    with pytest.raises(ConfigError, match="fov_deg"):
        load_settings(overrides=["scene.camera.sensor=d435", "scene.camera.fov_deg=45"])
    with pytest.raises(ValueError, match="wider"):
        stream.region_px(45.0, 1.0)
    # The ideal camera has no stream to fit in.
    assert load_settings(overrides=["scene.camera.fov_deg=45"]).scene.camera.fov_deg == 45
