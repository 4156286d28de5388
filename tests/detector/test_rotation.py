"""Steps 4-5: the canvas keeps the whole image, and pixel mappings invert each other."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.detector import synthetic as syn
from pipeline.detector.binarize import binarize
from pipeline.detector.rotation import Canvas, plan_rotations


def test_canvas_fits_the_rotated_image():
    c = Canvas(220)
    corners = np.array([[-0.5, -0.5], [219.5, -0.5], [-0.5, 219.5], [219.5, 219.5]])
    for M in c.forward([0, 17, 45, 90, 133]):
        rot = corners @ M[:, :2].T + M[:, 2]
        assert rot.min() >= -0.5 and rot.max() <= c.side - 0.5


@pytest.mark.parametrize("angle", [0.0, 5.0, 33.0, 90.0, 145.0])
def test_forward_and_to_work_are_inverse(angle):
    c = Canvas(220)
    M = c.forward([angle])[0]
    uv = np.random.default_rng(0).uniform(0, 219, (20, 2))
    uv_rot = uv @ M[:, :2].T + M[:, 2]
    np.testing.assert_allclose(c.to_work(uv_rot, angle), uv, atol=1e-9)


def test_rotation_direction_makes_the_ang_direction_horizontal():
    # A bar at 30 deg CCW (as displayed) becomes horizontal on the canvas rotated by Ang = 30.
    im = binarize(syn.bar(30, length=150, thickness=6), 220, 0.9).im_hb
    c = Canvas(220)
    plan = plan_rotations(im, c, (30.0, 120.0), (50, 30, 10))
    flat = plan.rotate_canvas(im, 0)
    steep = plan.rotate_canvas(im, 1)
    rows_flat = np.flatnonzero(flat.any(axis=1))
    rows_steep = np.flatnonzero(steep.any(axis=1))
    assert rows_flat.size < 12 < rows_steep.size


@pytest.mark.parametrize("angle", [0.0, 90.0])
def test_quarter_turns_are_exact(angle):
    im = binarize(syn.scissors(), 220, 0.9).im_hb
    plan = plan_rotations(im, Canvas(220), (angle,), (50, 30, 10))
    rot = plan.rotate_canvas(im, 0)
    pad = Canvas(220).pad
    inner = rot[pad : pad + 220, pad : pad + 220]
    expected = im if angle == 0 else np.rot90(im, k=-1)  # content turns clockwise as displayed
    assert np.array_equal(inner, expected)


def test_rotation_keeps_the_object_area():
    im = binarize(syn.pliers(), 220, 0.9).im_hb
    plan = plan_rotations(im, Canvas(220), tuple(range(0, 180, 15)), (50, 30, 10))
    for k in range(len(plan.angles_deg)):
        area = plan.rotate_canvas(im, k).sum()
        assert abs(int(area) - int(im.sum())) <= 0.03 * im.sum()  # nearest-neighbour resampling


def test_empty_image_has_no_plan():
    assert plan_rotations(np.zeros((220, 220), np.uint8), Canvas(220), (0.0,), (50, 30, 10)) is None
