"""Step 3's three rules (detector.binarization): fixed (the paper), otsu and border."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pipeline.detector import NO_BACKGROUND, detect, load_image
from pipeline.detector import synthetic as syn
from pipeline.detector.binarize import BORDER, FIXED, OTSU, BorderModel, binarize, binarize_with
from pipeline.errors import ConfigError
from pipeline.resources import data_path
from pipeline.settings import BINARIZATIONS, load_settings
from tests.conftest import with_params

NOISE = 0.02  # gray standard deviation added to the synthetic scenes
EXAMPLES = [data_path("objects", "images", f"{name}.png") for name in ("scissors", "pliers")]


def scene(object_gray: float, background_gray: float, noise_sd: float = NOISE, seed: int = 0) -> np.ndarray:
    """(220, 220) float32 gray: the synthetic scissors at ``object_gray`` on ``background_gray``, plus
    Gaussian noise of standard deviation ``noise_sd``."""
    obj = syn.scissors() == syn.BLACK
    noise = np.random.default_rng(seed).normal(0.0, noise_sd, obj.shape)
    return np.clip(np.where(obj, object_gray, background_gray) + noise, 0.0, 1.0).astype(np.float32)


def truth() -> np.ndarray:
    """imHB of the noise-free scissors on white with the paper's rule."""
    return (syn.scissors() == syn.BLACK).astype(np.uint8)


def test_default_is_the_papers_fixed_threshold(detector_params):
    assert detector_params.binarization == "fixed" and detector_params.threshold == 0.9
    g = detect(syn.scissors(), detector_params)
    explicit = detect(syn.scissors(), with_params(detector_params, binarization="fixed"))
    assert g.binarized.rule.mode == "fixed" and g.binarized.rule.level == 0.9
    assert np.array_equal(g.binarized.im_hb, explicit.binarized.im_hb) and g.candidates == explicit.candidates
    # binarize() without a mode is the fixed rule, as before.
    assert np.array_equal(binarize(syn.scissors(), 220, 0.9).im_hb, g.binarized.im_hb)


def test_dark_object_on_light_grey_fails_fixed_but_is_found_by_otsu_and_border(detector_params):
    img = scene(0.3, 0.8)
    fixed = detect(img, detector_params)
    assert not fixed.found and fixed.reason == NO_BACKGROUND  # every pixel is below 0.9
    for mode in ("otsu", "border"):
        g = detect(img, with_params(detector_params, binarization=mode))
        assert g.found, mode
        assert np.array_equal(g.binarized.im_hb, truth()), mode


@pytest.mark.parametrize("mode", ["border", "otsu"])
def test_light_object_on_dark_background(detector_params, mode):
    img = scene(0.85, 0.15)
    assert not detect(img, detector_params).found
    g = detect(img, with_params(detector_params, binarization=mode))
    assert g.found
    assert np.array_equal(g.binarized.im_hb, truth())
    if mode == "otsu":
        assert g.binarized.rule.dark_background


def test_border_model_reads_median_and_mad_of_the_edge():
    gray = np.full((60, 60), 0.5, np.float32)
    gray[:, :2] = 0.4  # left edge darker: a quarter of the edge samples ...
    gray[20:40, 20:40] = 0.0  # ... the object stays out of it
    border = BorderModel(width_px=2, k=4.0, floor=0.05)
    samples = border.samples(gray)
    assert samples.size == 60 * 60 - 56 * 56
    median, spread = border.statistics(gray)
    assert median == pytest.approx(0.5) and spread == 0.0  # robust: the minority does not move them
    b = binarize(gray, 60, 0.9, "border", border)
    assert b.rule.tolerance == 0.05  # the floor, as the spread is 0
    assert b.im_hb[20:40, 20:40].all() and b.im_hb[:, :2].all()  # |0.4 - 0.5| > 0.05: object
    assert b.im_hb.sum() == 20 * 20 + 2 * 60


def test_border_tolerance_grows_with_a_noisy_background(detector_params):
    p = with_params(detector_params, binarization="border")
    quiet, noisy = detect(scene(0.3, 0.8), p), detect(scene(0.3, 0.8, noise_sd=0.05), p)
    assert quiet.binarized.rule.tolerance == p.border_floor  # 4 x 0.02 is under the floor
    rule = noisy.binarized.rule
    assert rule.spread == pytest.approx(0.05, rel=0.15)  # MAD x 1.4826 estimates the noise
    assert rule.tolerance == pytest.approx(p.border_k * rule.spread)
    assert noisy.found and int(noisy.binarized.im_hb.sum()) == pytest.approx(int(truth().sum()), rel=0.01)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_white_background_otsu_matches_fixed_near_the_outline(detector_params, path):
    image = load_image(path)
    fixed = binarize_with(image, detector_params).im_hb
    otsu = binarize_with(image, with_params(detector_params, binarization="otsu")).im_hb
    border = binarize_with(image, with_params(detector_params, binarization="border")).im_hb
    kernel = np.ones((5, 5), np.uint8)
    outline = cv2.dilate(fixed, kernel) - cv2.erode(fixed, kernel)  # within 2 px of the fixed outline
    differ = fixed != otsu
    assert not (differ & (outline == 0)).any()  # only the anti-aliased edge pixels change side
    assert differ.sum() <= 0.1 * fixed.sum()
    assert (fixed != border).sum() <= 5  # floor 0.1 on white is the paper's 0.9


@pytest.mark.parametrize("mode", ["otsu", "border"])
def test_fast_and_reference_agree_on_the_new_rules(detector_params, mode):
    p = with_params(detector_params, binarization=mode, stride=3)
    img = scene(0.3, 0.8)
    ref, fast = detect(img, p, "reference"), detect(img, p, "fast")
    assert ref.found and fast.candidates == ref.candidates
    a, b = ref.to_json(), fast.to_json()
    for key in ("time_s", "impl"):
        a.pop(key), b.pop(key)
    assert a == b and a["binarization"]["mode"] == mode


@pytest.mark.parametrize("mode", ["otsu", "border"])
def test_the_border_defines_the_background_so_a_uniform_image_has_no_object(detector_params, mode):
    # With fixed an all-black image is "no background"; here black is the background: no object.
    g = detect(np.zeros((64, 64), np.uint8), with_params(detector_params, binarization=mode))
    assert not g.found and g.reason != NO_BACKGROUND and g.binarized.im_hb.sum() == 0


def test_non_square_input_is_padded_with_the_border_background(detector_params):
    img = np.full((100, 200), 0.2, np.float32)  # dark background
    img[40:60, 50:150] = 0.9
    b = binarize_with(img, with_params(detector_params, work_size=50, binarization="border"))
    assert b.im_hb[:12].sum() == 0 and b.im_hb[-12:].sum() == 0  # padding is background, not object
    assert b.im_hb[22:28, 15:35].all()


def test_settings_offer_exactly_the_implemented_rules():
    assert BINARIZATIONS == (FIXED, OTSU, BORDER)


def test_unknown_rule_is_refused():
    with pytest.raises(ConfigError, match="detector.binarization = 'median'"):
        load_settings(overrides=["detector.binarization=median"])
    with pytest.raises(ValueError, match="needs a BorderModel"):
        binarize(syn.scissors(), 220, 0.9, "otsu")
    with pytest.raises(ValueError, match="unknown binarization"):
        binarize(syn.scissors(), 220, 0.9, "median", BorderModel(3, 4.0, 0.1))
