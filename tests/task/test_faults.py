"""Faults: each does what its key says, at its strength, and an unset fault draws nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.camera import RGBDFrame, rig_camera
from pipeline.robot.arm import Robot
from pipeline.robot.description import load_robot_description
from pipeline.settings import FaultSettings, load_settings
from pipeline.sim.world import World
from pipeline.task import faults
from pipeline.task.cycle import run_cycle
from pipeline.task.detection import chosen_box_xy
from pipeline.task.in_hand import DROPPED, EMPTY


@pytest.fixture(scope="module")
def settings():
    return load_settings()


def _faults(settings, **values) -> FaultSettings:
    return settings.faults.model_copy(update=values)


def _frame(settings) -> RGBDFrame:
    cam = rig_camera(settings.scene.camera)
    rgb = np.full((cam.height, cam.width, 3), 128, dtype=np.uint8)
    depth = np.full((cam.height, cam.width), 0.8)
    return RGBDFrame(rgb=rgb, depth_m=depth, seg=np.zeros((cam.height, cam.width), dtype=np.int64), camera=cam)


def test_faults_off_change_nothing_and_draw_nothing(settings):
    f = settings.faults
    assert f.active_names() == () and not faults.any_active(f)
    rng = np.random.default_rng(7)
    state = rng.bit_generator.state
    frame = _frame(settings)
    assert faults.corrupt_frame(frame, f, rng) is frame
    assert faults.miscalibrated(frame.camera, f, rng) is frame.camera
    assert rng.bit_generator.state == state


def test_rgb_noise_salt_pepper_and_exposure_at_their_strength(settings):
    frame = _frame(settings)
    rng = np.random.default_rng(1)
    noisy = faults.corrupt_frame(frame, _faults(settings, rgb_noise_sigma=8.0), rng).rgb.astype(float)
    assert np.std(noisy - 128.0) == pytest.approx(8.0, rel=0.02)
    sp = faults.corrupt_frame(frame, _faults(settings, salt_pepper_fraction=0.01), rng).rgb[..., 0]
    hit = (sp == 0) | (sp == 255)
    assert hit.mean() == pytest.approx(0.01, rel=0.1)
    assert (sp == 0).sum() == pytest.approx((sp == 255).sum(), rel=0.2)
    gains = [
        faults.corrupt_frame(frame, _faults(settings, exposure_fraction=0.25), rng).rgb[0, 0, 0] / 128.0
        for _ in range(200)
    ]
    assert 0.75 - 0.01 <= min(gains) < 0.8 and 1.2 < max(gains) <= 1.25 + 0.01


def test_depth_noise_and_missing_pixels(settings):
    frame = _frame(settings)
    rng = np.random.default_rng(2)
    out = faults.corrupt_frame(frame, _faults(settings, depth_noise_m=0.002, depth_missing_fraction=0.05), rng)
    lost = np.isnan(out.depth_m)
    assert lost.mean() == pytest.approx(0.05, rel=0.1)
    assert np.std(out.depth_m[~lost] - 0.8) == pytest.approx(0.002, rel=0.02)
    assert out.rgb is frame.rgb  # the image untouched


def test_camera_model_errors_are_exactly_the_given_size(settings):
    cam = rig_camera(settings.scene.camera)
    rng = np.random.default_rng(3)
    bad = faults.miscalibrated(cam, _faults(settings, camera_pose_mm=3.0, camera_pose_deg=0.5, intrinsics_pct=1.0), rng)
    assert np.linalg.norm(bad.position_m - cam.position_m) == pytest.approx(0.003, abs=1e-12)
    R = bad.T_world_cam[:3, :3] @ cam.T_world_cam[:3, :3].T
    angle = math.degrees(math.acos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))
    assert angle == pytest.approx(0.5, abs=1e-9)
    ratio = bad.K[0, 0] / cam.K[0, 0]
    assert abs(ratio - 1.0) == pytest.approx(0.01, abs=1e-12) and bad.K[1, 1] / cam.K[1, 1] == pytest.approx(ratio)


def test_mass_friction_grip_force_and_nudge(settings):
    from pipeline.frames import make_T

    with World(settings.scene, np.random.default_rng(0)) as world:
        robot = Robot(world, load_robot_description(settings.robot.description), settings.robot)
        box = world.add_box([0.02, 0.02, 0.01], make_T(t=[0.5, 0.1, 0.01]), mass=0.1)
        before = world.dynamics_info(box)
        friction = world.bullet.getDynamicsInfo(box, -1)[1]
        faults.apply_to_world(
            world, robot, box, _faults(settings, mass_scale=2.0, friction_scale=0.6, grip_force_scale=0.5)
        )
        after = world.dynamics_info(box)
        assert after.mass_kg == pytest.approx(0.2)
        assert np.allclose(after.inertia_diagonal_kg_m2, 2.0 * before.inertia_diagonal_kg_m2)
        assert world.bullet.getDynamicsInfo(box, -1)[1] == pytest.approx(0.6 * friction)
        assert robot.grip_force_n == pytest.approx(0.5 * robot.spec.grip_force_n)
        x0 = world.body_pose(box)[:3, 3]
        shift = faults.nudge(world, box, _faults(settings, nudge_m=0.005), world.rng)
        x1 = world.body_pose(box)[:3, 3]
        assert np.linalg.norm(shift) == pytest.approx(0.005)
        assert np.allclose(x1[:2] - x0[:2], shift, atol=1e-9) and x1[2] == pytest.approx(x0[2])


def test_the_cell_applies_the_faults_once_its_objects_are_in(settings):
    """Cell.apply_faults: the objects' dynamics and the grip force as faults.apply_to_world, and the
    trusted camera model miscalibrated from the world's generator (off: the model camera itself)."""
    from pipeline.camera import model_camera
    from pipeline.frames import make_T
    from pipeline.task.cell import open_cell

    faulty = settings.model_copy(
        update={"faults": _faults(settings, mass_scale=2.0, grip_force_scale=0.5, camera_pose_mm=3.0)}
    )
    with open_cell(faulty, np.random.default_rng(4)) as cell:
        box = cell.world.add_box([0.02, 0.02, 0.01], make_T(t=[0.5, 0.1, 0.01]), mass=0.1)
        camera = cell.apply_faults([box])
        assert cell.world.dynamics_info(box).mass_kg == pytest.approx(0.2)
        assert cell.robot.grip_force_n == pytest.approx(0.5 * cell.robot.spec.grip_force_n)
        model = model_camera(faulty)
        offset_mm = 1000 * np.linalg.norm(camera.T_world_cam[:3, 3] - model.T_world_cam[:3, 3])
        assert offset_mm == pytest.approx(3.0)
    with open_cell(settings, np.random.default_rng(4)) as cell:
        box = cell.world.add_box([0.02, 0.02, 0.01], make_T(t=[0.5, 0.1, 0.01]), mass=0.1)
        camera = cell.apply_faults([box])
        assert cell.world.dynamics_info(box).mass_kg == pytest.approx(0.1)
        assert np.array_equal(camera.T_world_cam, model_camera(settings).T_world_cam)


def test_unknown_fault_in_a_preset_is_a_config_error():
    from pipeline.errors import ConfigError

    with pytest.raises(ConfigError, match="unknown fault"):
        load_settings(overrides=["faults.presets={bad: {not_a_fault: 1}}"])


@pytest.mark.slow
def test_a_failed_grasp_is_retried_away_from_where_it_failed(settings):
    # A 1 N grip cannot hold the pliers: every attempt fails its grasp (not lifted, lifted hanging
    # off a finger, or lost on the way: the pads found empty after the transport), and the next one
    # grasps away from each place where the grasp itself failed (a drop moved the object).
    weak = load_settings(overrides=["faults.grip_force_scale=0.05"])
    r = run_cycle(weak, "pliers", seed=1)
    assert not r.success and not r.first_attempt_success
    assert [a.index for a in r.attempts] == [1, 2, 3]
    grasp_failures = {"object not lifted", "object not held between the pads"}
    assert all(a.failure_reason in grasp_failures or a.failure_reason.startswith((DROPPED, EMPTY)) for a in r.attempts)
    assert any(a.failure_reason in grasp_failures for a in r.attempts)
    cam = r.attempts[0].frame.camera
    places = [chosen_box_xy(a.grasp_px, cam, weak.scene.table_height_m) for a in r.attempts]
    for i in range(3):
        for j in range(i):
            if r.attempts[j].failure_reason in grasp_failures:
                assert np.linalg.norm(places[i] - places[j]) >= weak.task.retry_exclusion_m
    # One attempt allowed: no retry.
    once = run_cycle(weak.model_copy(update={"task": weak.task.model_copy(update={"max_attempts": 1})}), "pliers", 1)
    assert len(once.attempts) == 1 and once.failure_reason == r.attempts[0].failure_reason
    # The same seed without the fault succeeds at the first attempt, in one attempt.
    ok = run_cycle(settings, "pliers", seed=1)
    assert ok.success and ok.first_attempt_success and len(ok.attempts) == 1
