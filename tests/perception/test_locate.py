"""Locate: detector pixels -> TCP pose; the yaw sign pinned with a bar at a known world yaw."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.detector import detect
from pipeline.errors import InputError
from pipeline.frames import make_T, rot_z
from pipeline.perception.locate import fold_yaw, locate, locate_uv, pad_end_height_m
from pipeline.perception.segmentation import segment
from pipeline.robot.description import load_robot_description
from pipeline.robot.gripper import gripper_geometry
from pipeline.settings import load_settings
from pipeline.sim.world import World
from pipeline.task.detector_box import detector_settings

BAR_HALF = (0.09, 0.012, 0.01)  # 18 cm x 2.4 cm x 2 cm


@pytest.fixture(scope="module")
def cell():
    # The detector's box comes from config here (A=50, B=30): the derived Panda box is narrow (B=9).
    settings = load_settings(overrides=["robot.detector_box=config"])
    world = World(settings.scene, np.random.default_rng(0))
    gripper = gripper_geometry(load_robot_description(settings.robot.description))
    yield settings, world, gripper
    world.close()


@pytest.mark.parametrize("bar_yaw_deg", [30.0, 120.0, -60.0])
def test_jaws_close_across_a_bar_at_a_known_world_yaw(cell, bar_yaw_deg):
    settings, world, gripper = cell
    yaw = math.radians(bar_yaw_deg)
    centre = np.array([0.52, 0.03, BAR_HALF[2]])
    bar = world.add_box(BAR_HALF, make_T(rot_z(yaw), centre), rgba=(0.1, 0.1, 0.1, 1.0))
    try:
        frame = world.capture()
        scene = segment(frame, settings.scene.table_height_m, settings.perception)
        p = detector_settings(settings, gripper, frame.camera)
        grasp = detect(scene.gray, p)
        assert grasp.found
        pose = locate(grasp, frame, scene, gripper=gripper, p=settings.locate, work_size=p.work_size)
    finally:
        world.remove_body(bar)
    bar_axis = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    # Perpendicular up to the detector's own tolerance (inc_max 15 deg); a flipped yaw sign would
    # give |cos| = sin(2 * yaw) far above it for these yaws.
    assert abs(pose.closing_axis @ bar_axis) < math.sin(math.radians(settings.detector.inc_max_deg))
    assert abs(pose.section_axis @ bar_axis) > math.cos(math.radians(settings.detector.inc_max_deg))
    assert pose.T_world_tcp[2, 2] == pytest.approx(-1.0)  # top-down
    # On the bar, its height measured, and the pads placed by the height rule.
    d = pose.position_m[:2] - centre[:2]
    assert abs(d @ bar_axis[:2]) < BAR_HALF[0] and abs(d @ np.array([-bar_axis[1], bar_axis[0]])) < BAR_HALF[1]
    assert pose.object_height_m == pytest.approx(2 * BAR_HALF[2], abs=5e-4)
    pads = pose.position_m[2] - gripper.pad_below_tcp_m
    assert pads == pytest.approx(pad_end_height_m(2 * BAR_HALF[2], gripper, settings.locate), abs=1e-6)


def test_pad_height_rule_thin_plates_tall_blocks_and_the_hand(cell):
    settings, _, gripper = cell
    p = settings.locate
    # A thin plate: the pads go down to the table (clearance 0).
    assert pad_end_height_m(0.003, gripper, p) == pytest.approx(p.table_clearance_m)
    # A 4 cm block: the pads' centre at half its height.
    assert pad_end_height_m(0.04, gripper, p) == pytest.approx(0.02 - gripper.pad_length_m / 2)
    # A tall block: held as deep as the hand allows, the hand clear of its top.
    tall = 0.08
    end = pad_end_height_m(tall, gripper, p)
    assert end + gripper.finger_reach_m == pytest.approx(tall + p.hand_clearance_m)
    # Never below the table, never above (top - min depth).
    for h in np.linspace(0.0, 0.1, 41):
        e = pad_end_height_m(h, gripper, p)
        assert e >= p.table_clearance_m - 1e-12
        if h - p.min_grip_depth_m >= p.table_clearance_m:
            assert e <= h - p.min_grip_depth_m + 1e-12


def test_image_angle_maps_to_world_yaw_through_the_camera(cell):
    """Image up is world +x, image right world -y: a section at 90 deg (vertical in the image) lies
    along world x, one at 45 deg (up and right) along (+x, -y)."""
    settings, world, gripper = cell
    frame = world.capture()
    scene = segment(frame, settings.scene.table_height_m, settings.perception)
    centre = np.array([(frame.camera.width - 1) / 2.0, (frame.camera.height - 1) / 2.0])
    for angle_deg, yaw_deg in [(90.0, 0.0), (0.0, 90.0), (45.0, -45.0), (135.0, 45.0)]:
        pose = locate_uv(centre, angle_deg, frame, scene, gripper, settings.locate)
        assert math.degrees(pose.yaw_rad) == pytest.approx(yaw_deg, abs=1e-6)
        # Empty table under the grasp: pads stop table_clearance above it.
        assert pose.position_m[2] == pytest.approx(
            settings.locate.table_clearance_m + gripper.pad_below_tcp_m, abs=1e-4
        )
        assert np.allclose(pose.position_m[:2], [0.5, 0.0], atol=1e-4)


def test_fold_yaw():
    assert fold_yaw(math.pi) == pytest.approx(0.0, abs=1e-12)
    assert fold_yaw(-math.pi / 2) == pytest.approx(math.pi / 2)
    assert fold_yaw(math.radians(100)) == pytest.approx(math.radians(-80))


def test_a_grasp_not_found_cannot_be_located(cell):
    settings, world, gripper = cell
    frame = world.capture()
    scene = segment(frame, settings.scene.table_height_m, settings.perception)
    grasp = detect(scene.gray, settings.detector)
    assert not grasp.found
    with pytest.raises(InputError):
        locate(grasp, frame, scene, gripper=gripper, p=settings.locate, work_size=settings.detector.work_size)


@pytest.mark.parametrize("offset_m", [0.0, 0.005, -0.008])
def test_jaws_descend_centred_on_the_object_and_opened_to_its_width(cell, offset_m):
    # A 24 mm wide bar along world x; the grasp pixel lies offset_m beside its middle line (along the
    # closing axis, world y). The jaws move onto the middle and open to 24 mm + clearance + a sample.
    settings, world, gripper = cell
    p = settings.locate
    centre = np.array([0.52, 0.03, BAR_HALF[2]])
    bar = world.add_box(BAR_HALF, make_T(t=centre), rgba=(0.1, 0.1, 0.1, 1.0))
    try:
        frame = world.capture()
        scene = segment(frame, settings.scene.table_height_m, settings.perception)
        uv = frame.camera.project(np.array([[0.52, 0.03 + offset_m, 0.0]]))[0]
        pose = locate_uv(uv, 90.0, frame, scene, gripper, p, opening_m=0.05)
        wide = locate_uv(uv, 90.0, frame, scene, gripper, p.model_copy(update={"preshape_clearance_m": None}), 0.05)
    finally:
        world.remove_body(bar)
    px_m = 0.0015  # about one camera pixel at the table: the mask's own rounding
    assert pose.position_m[1] == pytest.approx(0.03, abs=px_m)
    width = 2 * BAR_HALF[1] + 2 * p.preshape_clearance_m + p.height_sample_m
    assert pose.opening_m == pytest.approx(width, abs=2 * px_m + p.height_sample_m)
    # Without the pre-shape: the approach opening, at the pixel as given.
    assert wide.opening_m == pytest.approx(0.05)
    assert wide.position_m[1] == pytest.approx(0.03 + offset_m, abs=px_m)


def test_jaws_never_open_beyond_the_approach_opening_nor_shift_past_it(cell):
    # A 60 mm wide block under 50 mm jaws fills their span: nothing to shift, the approach opening kept.
    settings, world, gripper = cell
    block = world.add_box((0.04, 0.03, 0.01), make_T(t=[0.5, 0.0, 0.01]), rgba=(0.1, 0.1, 0.1, 1.0))
    try:
        frame = world.capture()
        scene = segment(frame, settings.scene.table_height_m, settings.perception)
        uv = frame.camera.project(np.array([[0.5, 0.0, 0.0]]))[0]
        pose = locate_uv(uv, 90.0, frame, scene, gripper, settings.locate, opening_m=0.05)
    finally:
        world.remove_body(block)
    assert pose.opening_m == pytest.approx(0.05)
    assert np.allclose(pose.position_m[:2], [0.5, 0.0], atol=1e-3)


def _grasp_height_under_noise(cell, sigma_m: float, spikes: int, seed: int) -> tuple[float, float]:
    """(estimated, true) height of a 30 mm box between the jaws, from 5 fused frames of depth noise
    ``sigma_m`` with ``spikes`` single pixels thrown 50 mm up (flying pixels)."""
    import dataclasses

    from pipeline.perception.fusion import fuse
    from pipeline.perception.locate import height_between_jaws

    settings, world, _ = cell
    height, centre = 0.03, np.array([0.5, 0.0])
    box = world.add_box((0.02, 0.03, height / 2), make_T(rot_z(0.2), [*centre, height / 2]), rgba=(0.7, 0.7, 0.7, 1))
    try:
        frame = world.capture()
    finally:
        world.remove_body(box)
    rng = np.random.default_rng(seed)
    frames = []
    for _ in range(settings.perception.noisy_frames):
        depth = frame.depth_m + rng.normal(0.0, sigma_m, frame.depth_m.shape)
        vs, us = rng.integers(0, depth.shape[0], spikes), rng.integers(0, depth.shape[1], spikes)
        depth[vs, us] -= 0.05
        frames.append(dataclasses.replace(frame, depth_m=depth))
    scene = segment(fuse(frames).frame, world.table_top_z, settings.perception)
    estimate = height_between_jaws(scene, world.camera, centre, 0.2, 0.06, 0.02, settings.locate.height_sample_m)
    return estimate, height


@pytest.mark.parametrize("sigma_m", [0.002, 0.005, 0.008])
def test_the_grasp_height_from_noisy_fused_depth_is_close_and_never_low(cell, sigma_m):
    # The highest point of the 5 x 5 median of the fused height map: noise lifts it a little
    # (about 0.35 sigma), it does not sink below the top, where the hand would meet the object.
    for seed in range(3):
        estimate, truth = _grasp_height_under_noise(cell, sigma_m, spikes=0, seed=seed)
        assert truth - 0.0005 <= estimate <= truth + 0.5 * sigma_m


def test_flying_pixels_do_not_raise_the_grasp_height(cell):
    # 200 single pixels per frame thrown 50 mm above the surface: the median of the frames and the
    # 5 x 5 median drop them.
    estimate, truth = _grasp_height_under_noise(cell, 0.002, spikes=200, seed=7)
    assert estimate <= truth + 0.002


def test_a_fin_thinner_than_the_median_still_raises_the_grasp_height(cell):
    # A carton's sealed fin on top, 1.5 mm thick and 10 mm tall: the 5 x 5 median erases it from
    # the mask's heights, the exact depth does not, and the hand must pass over it.
    from pipeline.perception.locate import height_between_jaws

    settings, world, _ = cell
    body, fin, centre = 0.03, 0.01, np.array([0.5, 0.0])
    T = make_T(rot_z(0.3), [*centre, body / 2])
    a = world.add_box((0.02, 0.02, body / 2), T, rgba=(0.7, 0.3, 0.3, 1))
    b = world.add_box((0.00075, 0.018, fin / 2), make_T(rot_z(0.3), [*centre, body + fin / 2]), rgba=(0.7, 0.3, 0.3, 1))
    try:
        frame = world.capture()
    finally:
        world.remove_body(a)
        world.remove_body(b)
    scene = segment(frame, world.table_top_z, settings.perception)
    estimate = height_between_jaws(scene, world.camera, centre, 0.3, 0.06, 0.02, settings.locate.height_sample_m)
    assert body + fin - 0.001 <= estimate <= body + fin + 0.0005
