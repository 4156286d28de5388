"""Steps 2-3 and image loading: sizes, thresholds, the work frame, bad files."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pipeline.detector.binarize import binarize, load_image, to_gray
from pipeline.errors import ImageError
from pipeline.frames import WorkFrame


def test_threshold_and_inverse():
    g = np.array([[1.0, 0.95, 0.9, 0.2]], dtype=np.float32).repeat(4, axis=0)
    b = binarize(g, 4, 0.9)
    assert b.im_hb[0].tolist() == [0, 0, 1, 1]  # 0.9 itself is not brighter than the threshold
    assert np.array_equal(b.im_hn, 1 - b.im_hb)


def test_non_square_input_is_padded_with_background():
    g = np.zeros((100, 200), np.float32)  # all object
    b = binarize(g, 50, 0.9)
    assert b.im_hb.shape == (50, 50)
    assert b.im_hb[:12].sum() == 0 and b.im_hb[-12:].sum() == 0  # padding rows are background
    assert b.im_hb[13:37].all()


def test_work_frame_round_trip_and_centres():
    f = WorkFrame(width=640, height=480, size=220)
    uv = np.array([[0.0, 0.0], [639.0, 479.0], [321.3, 17.2]])
    np.testing.assert_allclose(f.to_input(f.to_work(uv)), uv, atol=1e-12)
    # The centre of the input maps to the centre of the work image.
    np.testing.assert_allclose(f.to_work(np.array([319.5, 239.5])), [109.5, 109.5], atol=1e-12)


def test_alpha_is_composited_over_white():
    bgra = np.zeros((4, 4, 4), np.uint8)  # black but fully transparent
    assert np.allclose(to_gray(bgra), 1.0)


def test_missing_file(tmp_path):
    with pytest.raises(ImageError, match="not found"):
        load_image(tmp_path / "nope.png")


def test_not_an_image(tmp_path):
    p = tmp_path / "text.png"
    p.write_text("hello")
    with pytest.raises(ImageError, match="not a readable image"):
        load_image(p)


def test_empty_file(tmp_path):
    p = tmp_path / "empty.png"
    p.write_bytes(b"")
    with pytest.raises(ImageError, match="empty"):
        load_image(p)


def test_zero_size_array():
    with pytest.raises(ImageError, match="no pixels"):
        to_gray(np.zeros((0, 5), np.uint8))


def test_loads_color_png(tmp_path):
    img = np.full((10, 20, 3), 255, np.uint8)
    img[3:6, 4:9] = (0, 0, 255)  # red object
    p = tmp_path / "c.png"
    cv2.imwrite(str(p), img)
    g = load_image(p)
    assert g.shape == (10, 20) and g.dtype == np.float32
    assert g[4, 5] < 0.9 < g[0, 0]
