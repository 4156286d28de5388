"""A trial's picture travels in its report as base64 PNG and the driver writes it beside the trial
file; the trial file holds no image bytes, and a missing picture is not a broken trial."""

from __future__ import annotations

import json
import pickle

import cv2
import numpy as np

from pipeline.resources import data_path
from pipeline.runs.pages import thumbnails
from pipeline.runs.trial import Trial, load_trial, write_trial

from ..report_data import pick

PLIERS = data_path("objects", "images", "pliers.png")


def test_attach_and_detach_round_trip_through_pickle_and_json():
    picture = np.zeros((40, 60, 3), np.uint8)
    picture[10:20, 5:25] = (0, 0, 220)
    report = thumbnails.attach({"success": True}, picture)
    assert isinstance(report[thumbnails.OVERLAY_KEY], str)
    for carried in (pickle.loads(pickle.dumps(report)), json.loads(json.dumps(report))):
        png = thumbnails.detach(carried)
        assert png is not None and thumbnails.OVERLAY_KEY not in carried
        back = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
        assert np.array_equal(back, picture)  # PNG is lossless
    assert thumbnails.attach({}, None) == {}
    assert thumbnails.detach({thumbnails.OVERLAY_KEY: "not base64 !"}) is None


def test_write_trial_puts_the_picture_beside_the_report(tmp_path):
    trial = Trial("a", 0)
    report = thumbnails.attach(pick("a", 0), np.full((8, 8, 3), 255, np.uint8))
    write_trial(tmp_path, trial, report)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_0.json", "a_0.png"]
    saved = json.loads((tmp_path / "a_0.json").read_text())
    assert thumbnails.OVERLAY_KEY not in saved and "base64" not in (tmp_path / "a_0.json").read_text()
    assert (tmp_path / "a_0.png").read_bytes().startswith(b"\x89PNG")
    assert load_trial(tmp_path / "a_0.json", trial) == saved


def test_a_trial_without_picture_removes_a_stale_one_and_loads(tmp_path):
    trial = Trial("a", 1)
    (tmp_path / "a_1.png").write_bytes(b"old picture")
    write_trial(tmp_path, trial, pick("a", 1))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_1.json"]
    assert load_trial(tmp_path / "a_1.json", trial) is not None  # a missing PNG is not a corrupt trial


def test_thumbnail_of_a_detection(settings):
    from pipeline.detector import detect, load_image

    g = detect(load_image(PLIERS), settings.detector)
    assert g.found
    side = settings.report.thumbnail_px
    thumb = thumbnails.cycle_thumbnail(_Result([_Attempt(g), _Attempt(g)]), side)
    assert thumb is not None and thumb.shape == (side, 2 * side + thumbnails.GAP_PX, 3)
    red = (thumb[..., 2] > 150) & (thumb[..., 1] < 80) & (thumb[..., 0] < 80)
    assert red[:, :side].any() and red[:, side + thumbnails.GAP_PX :].any()  # the grasp box in each attempt
    assert thumbnails.cycle_thumbnail(_Result([]), side) is None


class _Attempt:
    def __init__(self, g):
        self.grasp_px, self.frame = g, None


class _Result:
    def __init__(self, attempts):
        self.attempts, self.frame = attempts, None
