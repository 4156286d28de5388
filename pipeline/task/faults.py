"""Faults injected into a cycle (the ``faults`` config section): a noisy sensor, a miscalibrated
camera model, a heavier or slipperier object, a weaker grip, an object nudged after the capture.

Every fault is off at its neutral value (0, or a scale of 1) and then draws nothing from the
random generator, so a run without faults is the run it was before faults existed. A fault that is
on draws from the cycle's generator (``world.rng``), in a fixed order, so a seeded run stays
reproducible. Where each applies:

* :func:`corrupt_frame`, on the frame the camera returns (the sensor):

  - ``exposure_fraction`` e: the image's brightness times a gain drawn from U(1 - e, 1 + e);
  - ``rgb_noise_sigma``: Gaussian noise on every RGB channel, gray levels (0-255);
  - ``salt_pepper_fraction``: that share of pixels turned black or white (half each);
  - ``depth_noise_m``: Gaussian noise on depth, metres;
  - ``depth_missing_fraction``: that share of depth pixels lost (NaN, as a sensor's holes).

* :func:`miscalibrated`, on the camera model the pipeline trusts (not the mounted camera):
  ``camera_pose_mm`` (a shift in a random direction), ``camera_pose_deg`` (a turn about a random
  axis through the optical centre) and ``intrinsics_pct`` (both focal lengths off by that percent,
  one random sign).
* :func:`apply_to_world`: ``mass_scale`` and ``friction_scale`` on the object, ``grip_force_scale``
  on the gripper's force.
* :func:`nudge`: ``nudge_m``, the object pushed that far in a random horizontal direction after the
  capture, before the grasp (the detector's picture is stale by that much).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..camera import PinholeCamera, RGBDFrame
from ..frames import make_T
from ..robot.arm import Robot
from ..settings import FaultSettings
from ..sim.world import World


def any_active(f: FaultSettings) -> bool:
    """Whether any fault is on."""
    return f.active_names() != ()


def corrupt_frame(frame: RGBDFrame, f: FaultSettings, rng: np.random.Generator) -> RGBDFrame:
    """``frame`` as a faulty sensor returns it (module notes); the same frame when no sensor fault is on."""
    rgb, depth = frame.rgb, frame.depth_m
    if f.exposure_fraction > 0 or f.rgb_noise_sigma > 0 or f.salt_pepper_fraction > 0:
        img = rgb.astype(np.float64)
        if f.exposure_fraction > 0:
            img *= rng.uniform(1.0 - f.exposure_fraction, 1.0 + f.exposure_fraction)
        if f.rgb_noise_sigma > 0:
            img += rng.normal(0.0, f.rgb_noise_sigma, img.shape)
        img = np.clip(np.round(img), 0, 255)
        if f.salt_pepper_fraction > 0:
            hit = rng.random(img.shape[:2]) < f.salt_pepper_fraction
            white = rng.random(img.shape[:2]) < 0.5
            img[hit & white] = 255
            img[hit & ~white] = 0
        rgb = img.astype(np.uint8)
    if f.depth_noise_m > 0 or f.depth_missing_fraction > 0:
        depth = depth.astype(np.float64, copy=True)
        if f.depth_noise_m > 0:
            depth += rng.normal(0.0, f.depth_noise_m, depth.shape)
        if f.depth_missing_fraction > 0:
            depth[rng.random(depth.shape) < f.depth_missing_fraction] = np.nan
    if rgb is frame.rgb and depth is frame.depth_m:
        return frame
    return dataclasses.replace(frame, rgb=rgb, depth_m=depth)


def _random_unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _axis_angle(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """(3, 3) rotation by ``angle_rad`` about the unit ``axis`` (Rodrigues)."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle_rad) * k + (1.0 - math.cos(angle_rad)) * (k @ k)


def miscalibrated(camera: PinholeCamera, f: FaultSettings, rng: np.random.Generator) -> PinholeCamera:
    """The camera model with the pose and intrinsics errors of ``f`` (module notes); ``camera``
    itself when none is on."""
    if f.camera_pose_mm == 0 and f.camera_pose_deg == 0 and f.intrinsics_pct == 0:
        return camera
    T = camera.T_world_cam.copy()
    if f.camera_pose_mm > 0:
        T[:3, 3] += _random_unit(rng) * f.camera_pose_mm / 1000.0
    if f.camera_pose_deg > 0:
        T[:3, :3] = _axis_angle(_random_unit(rng), math.radians(f.camera_pose_deg)) @ T[:3, :3]
    K = camera.K.copy()
    if f.intrinsics_pct > 0:
        sign = 1.0 if rng.random() < 0.5 else -1.0
        K[0, 0] *= 1.0 + sign * f.intrinsics_pct / 100.0
        K[1, 1] *= 1.0 + sign * f.intrinsics_pct / 100.0
    return dataclasses.replace(camera, K=K, T_world_cam=T)


def apply_to_world(world: World, robot: Robot, body: int, f: FaultSettings) -> None:
    """Object mass and friction, and the gripper's force, scaled as ``f`` says (no draws)."""
    if f.mass_scale != 1.0 or f.friction_scale != 1.0:
        world.scale_dynamics(body, f.mass_scale, f.friction_scale)
    if f.grip_force_scale != 1.0:
        robot.grip_force_n = robot.spec.grip_force_n * f.grip_force_scale


def nudge(world: World, body: int, f: FaultSettings, rng: np.random.Generator) -> np.ndarray:
    """Push the object ``nudge_m`` in a random horizontal direction (a teleport: same height and
    orientation, velocities zeroed); the (2,) shift, world metres (zero when off)."""
    if f.nudge_m <= 0:
        return np.zeros(2)
    angle = rng.uniform(0.0, 2.0 * math.pi)
    shift = f.nudge_m * np.array([math.cos(angle), math.sin(angle)])
    T = world.body_pose(body)
    world.set_body_pose(body, make_T(T[:3, :3], T[:3, 3] + np.array([shift[0], shift[1], 0.0])))
    return shift


__all__ = ["any_active", "apply_to_world", "corrupt_frame", "miscalibrated", "nudge"]
