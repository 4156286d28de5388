"""Perception: object masks from depth (flattened onto the table) and colour where depth cannot tell."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.detector.binarize import binarize
from pipeline.frames import make_T, rot_z
from pipeline.perception.segmentation import height_above_table, segment
from pipeline.settings import load_settings
from pipeline.sim.world import World


def _world(*overrides: str) -> tuple[World, object]:
    settings = load_settings(overrides=list(overrides))
    return World(settings.scene, np.random.default_rng(0)), settings


def _footprint_px(world: World, centre_xy, half_xy, yaw_rad: float) -> np.ndarray:
    """The true footprint of a box drawn in camera pixels at the table plane, (H, W) bool."""
    cam = world.camera
    h, w = cam.height, cam.width
    vv, uu = np.mgrid[0:h, 0:w]
    pts = cam.pixel_to_plane(np.stack([uu, vv], -1).reshape(-1, 2).astype(float), world.table_top_z)
    d = pts[:, :2] - np.asarray(centre_xy)
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    x, y = d @ np.array([c, s]), d @ np.array([-s, c])
    return ((np.abs(x) <= half_xy[0]) & (np.abs(y) <= half_xy[1])).reshape(h, w)


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


def test_height_above_table_is_zero_on_the_table_and_the_box_height_on_its_top():
    world, settings = _world()
    try:
        box = world.add_box([0.03, 0.02, 0.015], make_T(t=[0.5, 0.0, 0.015]), rgba=(0.5, 0.5, 0.5, 1))
        frame = world.capture()
        height = height_above_table(frame, world.table_top_z)
        assert abs(float(height[5, 5])) < 2e-4  # a table corner of the view
        u, v = (int(round(c)) for c in world.camera.project(np.array([0.5, 0.0, 0.03])))
        assert height[v, u] == pytest.approx(0.03, abs=3e-4)
        world.remove_body(box)
    finally:
        world.close()


def test_a_white_object_on_the_white_table_is_segmented_where_the_gray_threshold_sees_nothing():
    world, settings = _world()
    try:
        half, centre, yaw = (0.04, 0.012), (0.52, 0.04), 0.4
        world.add_box([*half, 0.01], make_T(rot_z(yaw), [*centre, 0.01]), rgba=(1, 1, 1, 1))
        frame = world.capture()
        scene = segment(frame, world.table_top_z, settings.perception)
        truth = _footprint_px(world, centre, half, yaw)
        assert _iou(scene.mask.astype(bool), truth) > 0.95
        # The paper's step 3 on the camera image finds (almost) nothing: white on white.
        assert binarize(frame.gray, 220, 0.9).im_hb.sum() < 0.1 * binarize(scene.gray, 220, 0.9).im_hb.sum()
    finally:
        world.close()


@pytest.mark.parametrize("table", ["[0.2, 0.2, 0.2, 1.0]", "[0.1, 0.5, 0.15, 1.0]"])
def test_an_object_on_a_dark_table_is_segmented_where_the_gray_threshold_calls_everything_object(table):
    world, settings = _world(f"scene.table_rgba={table}")
    try:
        half, centre = (0.05, 0.01), (0.48, -0.05)
        world.add_box([*half, 0.005], make_T(t=[*centre, 0.005]), rgba=(0.6, 0.3, 0.2, 1))
        frame = world.capture()
        scene = segment(frame, world.table_top_z, settings.perception)
        assert _iou(scene.mask.astype(bool), _footprint_px(world, centre, half, 0.0)) > 0.95
        assert binarize(frame.gray, 220, 0.9).im_hb.mean() > 0.95  # step 3 alone: all object
    finally:
        world.close()


def test_a_tall_box_off_the_axis_is_flattened_to_its_footprint():
    """A 6 cm box 0.17 m off the optical axis shows a side wall; the flattened mask is its footprint."""
    world, settings = _world()
    try:
        half, centre = (0.02, 0.015), (0.66, 0.08)
        world.add_box([*half, 0.03], make_T(t=[*centre, 0.03]), rgba=(0.3, 0.3, 0.8, 1))
        frame = world.capture()
        scene = segment(frame, world.table_top_z, settings.perception)
        truth = _footprint_px(world, centre, half, 0.0)
        raw = height_above_table(frame, world.table_top_z) > settings.perception.min_height_m
        assert _iou(scene.mask.astype(bool), truth) > 0.93
        assert _iou(raw, truth) < 0.8  # the camera's own silhouette is much larger (perspective)
        inside = truth & scene.mask.astype(bool)
        assert np.median(scene.height_m[inside]) == pytest.approx(0.06, abs=1e-3)
    finally:
        world.close()


def test_a_flake_standing_on_its_edge_is_object_under_an_exact_depth():
    # 1.5 mm thick, 15 mm long and tall, the colour of the table: one or two pixels wide from
    # above. The 5 x 5 median erases it and colour cannot see it; the exact depth keeps it.
    world, settings = _world()
    try:
        yaw = 0.4
        flake = world.add_box([0.00075, 0.0075, 0.0075], make_T(rot_z(yaw), [0.5, 0.02, 0.0075]), rgba=(1, 1, 1, 1))
        frame = world.capture()
        world.remove_body(flake)
    finally:
        world.close()
    scene = segment(frame, world.table_top_z, settings.perception)
    truth = _footprint_px(world, (0.5, 0.02), (0.0015, 0.0075), yaw)
    assert scene.mask.sum() >= settings.perception.min_blob_px
    assert (scene.mask.astype(bool) & truth).sum() >= 0.5 * scene.mask.sum()
    assert scene.height_m.max() == pytest.approx(0.015, abs=0.0015)


def test_a_flat_printed_part_is_found_by_colour_and_a_shadow_is_not():
    world, settings = _world("scene.shadows=true", "scene.light_direction=[1.0, 0.6, 1.0]")
    try:
        # A 0.3 mm printed label (below min_height_m) and a tall box that casts a shadow.
        world.add_box([0.03, 0.02, 0.00015], make_T(t=[0.45, 0.08, 0.00015]), rgba=(0.8, 0.1, 0.1, 1), collide=False)
        world.add_box([0.02, 0.02, 0.04], make_T(t=[0.55, -0.06, 0.04]), rgba=(0.2, 0.2, 0.9, 1))
        frame = world.capture()
        scene = segment(frame, world.table_top_z, settings.perception)
        label = _footprint_px(world, (0.45, 0.08), (0.03, 0.02), 0.0)
        box = _footprint_px(world, (0.55, -0.06), (0.02, 0.02), 0.0)
        mask = scene.mask.astype(bool)
        assert scene.colour_used and scene.n_colour_px > 0
        assert _iou(mask & label, label) > 0.9
        assert (mask & ~label & ~box).sum() < 0.05 * box.sum()  # the shadow stays out
        off = segment(frame, world.table_top_z, settings.perception.model_copy(update={"colour": False}))
        assert (off.mask.astype(bool) & label).sum() < 0.05 * label.sum()
    finally:
        world.close()


# --- a noisy depth sensor ----------------------------------------------------------------------------


def _noisy(frame, sigma_m: float, rng: np.random.Generator):
    import dataclasses

    return dataclasses.replace(frame, depth_m=frame.depth_m + rng.normal(0.0, sigma_m, frame.depth_m.shape))


def test_the_height_threshold_follows_the_measured_table_noise():
    world, settings = _world()
    try:
        frame = world.capture()
        exact = segment(frame, world.table_top_z, settings.perception)
        assert exact.table_noise_m < 1e-4 and exact.height_threshold_m == settings.perception.min_height_m
        noisy = segment(_noisy(frame, 0.005, np.random.default_rng(1)), world.table_top_z, settings.perception)
        # The 5 x 5 median leaves about 5 mm x 1.25 / 5 of the noise; the threshold is 4 x that.
        assert 0.001 < noisy.table_noise_m < 0.002
        assert noisy.height_threshold_m == pytest.approx(settings.perception.noise_k * noisy.table_noise_m)
        assert not noisy.mask.any()  # an empty table stays empty
    finally:
        world.close()


def test_a_thin_tool_is_still_segmented_at_5_mm_noise_with_fused_frames():
    from pipeline.perception.fusion import fuse

    world, settings = _world()
    try:
        half, centre, yaw = (0.06, 0.004), (0.5, 0.02), 0.3  # 8 mm wide, 5 mm thick
        world.add_box([*half, 0.0025], make_T(rot_z(yaw), [*centre, 0.0025]), rgba=(1, 1, 1, 1))
        frame = world.capture()
        truth = _footprint_px(world, centre, half, yaw)
        rng = np.random.default_rng(2)
        one = segment(_noisy(frame, 0.005, rng), world.table_top_z, settings.perception)
        fused = fuse([_noisy(frame, 0.005, rng) for _ in range(settings.perception.noisy_frames)]).frame
        many = segment(fused, world.table_top_z, settings.perception)
        assert many.table_noise_m < 0.7 * one.table_noise_m  # five frames: about 1 / sqrt(5) of it
        assert many.height_threshold_m < 0.003  # well below the tool's 5 mm
        assert _iou(many.mask.astype(bool), truth) > 0.7
        assert _iou(many.mask.astype(bool), truth) > _iou(one.mask.astype(bool), truth)
    finally:
        world.close()


def test_pixels_without_depth_are_left_to_colour():
    import dataclasses

    world, settings = _world()
    try:
        half, centre = (0.03, 0.02), (0.5, 0.0)
        world.add_box([*half, 0.01], make_T(t=[*centre, 0.01]), rgba=(0.8, 0.2, 0.2, 1))
        frame = world.capture()
        truth = _footprint_px(world, centre, half, 0.0)
        holes = frame.depth_m.copy()
        holes[truth] = np.nan  # the box's depth lost (e.g. too dark for the stereo match)
        scene = segment(dataclasses.replace(frame, depth_m=holes), world.table_top_z, settings.perception)
        assert scene.invalid_px == int(truth.sum())
        assert _iou(scene.mask.astype(bool), truth) > 0.9  # its colour still tells
    finally:
        world.close()


def test_depth_edges_stay_sharp_under_noise():
    # The 5 x 5 median that removes the noise is edge-preserving: the footprint of a 20 mm box from
    # five fused frames at sigma 5 mm keeps its outline to about a pixel (a mean filter of that size
    # would spread each edge over 2 px either side).
    from pipeline.perception.fusion import fuse

    world, settings = _world()
    try:
        half, centre, yaw = (0.03, 0.02), (0.5, 0.0), 0.4
        world.add_box([*half, 0.01], make_T(rot_z(yaw), [*centre, 0.01]), rgba=(1, 1, 1, 1))
        frame = world.capture()
        truth = _footprint_px(world, centre, half, yaw)
        rng = np.random.default_rng(3)
        fused = fuse([_noisy(frame, 0.005, rng) for _ in range(settings.perception.noisy_frames)]).frame
        mask = segment(fused, world.table_top_z, settings.perception).mask.astype(bool)
        perimeter_px = 2 * (2 * half[0] + 2 * half[1]) / world.camera.metres_per_pixel(0.84)
        wrong_px = int((mask ^ truth).sum())
        assert wrong_px < 1.0 * perimeter_px
    finally:
        world.close()


def test_edges_are_re_judged_only_under_a_noisy_depth():
    world, _ = _world()
    try:
        world.add_box([0.03, 0.02, 0.01], make_T(rot_z(0.4), [0.5, 0.0, 0.01]), rgba=(1, 1, 1, 1))
        frame = world.capture()
        masks = [
            segment(frame, world.table_top_z, load_settings(overrides=[f"perception.edge_passes={n}"]).perception).mask
            for n in (0, 2)
        ]
        assert np.array_equal(masks[0], masks[1])  # an exact depth: untouched
        rng = np.random.default_rng(4)
        noisy = _noisy(frame, 0.005, rng)
        grown, kept = (
            segment(noisy, world.table_top_z, load_settings(overrides=[f"perception.edge_passes={n}"]).perception).mask
            for n in (0, 2)
        )
        assert kept.sum() < grown.sum()
    finally:
        world.close()
