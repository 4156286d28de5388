"""The table's print (scene.table_texture) and the validated table and light settings."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.errors import ConfigError
from pipeline.settings import TABLE_TEXTURES, load_settings
from pipeline.sim.table import NONE, PRINTS, TexelGrid, texture_image
from pipeline.sim.world import World

TEXTURES = sorted(PRINTS)
LUMA = np.array([0.299, 0.587, 0.114])


def scene_with(*overrides: str):
    return load_settings(overrides=list(overrides)).scene


def top_down_gray(scene) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) gray of a top-down capture of the empty table and (H, W) True where it shows the table."""
    with World(scene, np.random.default_rng(0)) as world:
        frame = world.capture()
        return frame.gray, frame.seg == world.table_id


def expected_gray(scene, world: World) -> np.ndarray:
    """(H, W) gray of the texture texel each camera pixel's ray meets on the table top."""
    cam = world.camera
    v, u = np.mgrid[0 : cam.height, 0 : cam.width]
    p = cam.pixel_to_plane(np.stack([u.ravel(), v.ravel()], axis=1).astype(float), scene.table_height_m)
    grid = TexelGrid.for_table(scene.table_size_m[:2])
    x = p[:, 0] - scene.table_center_xy_m[0] + grid.size_xy_m[0] / 2
    y = grid.size_xy_m[1] / 2 - (p[:, 1] - scene.table_center_xy_m[1])
    col = np.floor(x / grid.texel_m[0]).astype(int)
    row = np.floor(y / grid.texel_m[1]).astype(int)
    bgr = texture_image(scene)[row, col].astype(float)
    return (bgr[:, ::-1] @ LUMA / 255.0).reshape(cam.height, cam.width)


@pytest.mark.parametrize("texture", TEXTURES)
def test_each_print_shows_on_the_table_with_its_metric_scale(texture):
    scene = scene_with(f"scene.table_texture={texture}", "scene.table_texture_seed=3")
    with World(scene, np.random.default_rng(0)) as world:
        frame = world.capture()
        assert set(np.unique(frame.seg)) == {world.table_id}
        gray = frame.gray
        assert gray.std() > 0.03 and np.percentile(gray, 99) - np.percentile(gray, 1) > 0.15
        # Each pixel shows the texel under it: orientation, metric scale and phase as documented.
        np.testing.assert_allclose(gray, expected_gray(scene, world), atol=2.5 / 255)


def test_checker_squares_have_the_configured_size():
    scene = scene_with("scene.table_texture=checker", "scene.table_texture_scale_m=0.03")
    gray, _ = top_down_gray(scene)
    with World(scene, np.random.default_rng(0)) as world:
        px_m = world.camera.metres_per_pixel(world.camera.position_m[2] - world.table_top_z)
    row = gray[gray.shape[0] // 2] > 0.65
    edges = np.nonzero(np.diff(row.astype(int)))[0]
    widths_m = np.diff(edges) * px_m
    assert len(widths_m) >= 10
    np.testing.assert_allclose(widths_m, 0.03, atol=1.5 * px_m)


@pytest.mark.parametrize("texture", TEXTURES)
def test_same_seed_same_image_other_seed_differs(texture):
    a, _ = top_down_gray(scene_with(f"scene.table_texture={texture}", "scene.table_texture_seed=1"))
    b, _ = top_down_gray(scene_with(f"scene.table_texture={texture}", "scene.table_texture_seed=1"))
    c, _ = top_down_gray(scene_with(f"scene.table_texture={texture}", "scene.table_texture_seed=2"))
    assert np.array_equal(a, b)
    assert np.abs(a - c).mean() > 0.01


def test_table_rgba_tints_the_print():
    scene = scene_with("scene.table_texture=checker", "scene.table_rgba=[1.0,0.5,0.25,1.0]")
    with World(scene, np.random.default_rng(0)) as world:
        rgb = world.capture().rgb.astype(int)
    light = rgb[..., 0] > 200
    assert light.mean() > 0.3
    np.testing.assert_allclose(rgb[light].mean(axis=0), [255, 128, 64], atol=2)


def test_the_plain_table_is_a_uniform_box_and_the_texture_file_goes_on_close():
    with World(scene_with(), np.random.default_rng(0)) as world:
        b = world.bullet
        assert b.getVisualShapeData(world.table_id)[0][2] == b.GEOM_BOX
        assert np.ptp(world.capture().gray) == 0.0
    world = World(scene_with("scene.table_texture=wood"), np.random.default_rng(0))
    files = list(Path(world._texture_dir.name).iterdir())
    assert len(files) == 1 and files[0].suffix == ".png"
    assert world.bullet.getVisualShapeData(world.table_id)[0][2] == world.bullet.GEOM_MESH
    world.close()
    assert not files[0].exists()
    world.close()  # still idempotent


def test_a_print_does_not_draw_from_the_run_generator():
    with World(scene_with("scene.table_texture=noise"), np.random.default_rng(5)) as world:
        assert world.rng.uniform() == np.random.default_rng(5).uniform()


@pytest.mark.parametrize(
    "override, needle",
    [
        ("scene.table_rgba=[1.5,1,1,1]", "scene.table_rgba = [1.5, 1.0, 1.0, 1.0]: every value must be in [0, 1]"),
        ("scene.table_rgba=[1,1,-0.1,1]", "scene.table_rgba"),
        ("scene.light_direction=[0,0,0]", "scene.light_direction = [0.0, 0.0, 0.0]: must not be the zero vector"),
        ("scene.table_size_m=[.nan,1.0,0.05]", "scene.table_size_m.0 = nan: Input should be a finite number"),
        ("scene.table_size_m=[1.2,0,0.05]", "scene.table_size_m = [1.2, 0.0, 0.05]: every side must be positive"),
        ("scene.light_direction=[0,.inf,1]", "scene.light_direction.1 = inf"),
        ("scene.light_ambient=.nan", "scene.light_ambient = nan"),
        (
            "scene.camera.position_m=[.nan,0,0.84]",
            "scene.camera.position_m.0 = nan: Input should be a finite number",
        ),
        ("scene.table_texture=marble", "scene.table_texture = 'marble'"),
        ("scene.table_texture_scale_m=0", "scene.table_texture_scale_m = 0"),
        ("scene.table_texture_seed=-1", "scene.table_texture_seed = -1"),
    ],
)
def test_bad_table_and_light_values_are_refused_with_one_line(override, needle):
    with pytest.raises(ConfigError) as exc:
        load_settings(overrides=[override])
    assert needle in str(exc.value)
    assert "\n" not in str(exc.value)


def test_every_texture_setting_has_a_print():
    assert sorted(TABLE_TEXTURES) == sorted([NONE, *PRINTS])


def test_scene_defaults_are_the_plain_white_table():
    s = load_settings().scene
    assert (s.table_texture, s.table_texture_scale_m, s.table_texture_seed) == ("none", 0.04, 0)
    assert s.table_rgba == (1.0, 1.0, 1.0, 1.0) and s.light_direction == (0.0, 0.0, 1.0)
