"""report.html of a bench from synthetic trial reports: sections, rates, gallery order, the trial
table, self-containment and the atomic write."""

from __future__ import annotations

import re

import cv2
import numpy as np
import pytest

from pipeline.errors import InputError
from pipeline.runs.bench_videos import BenchVideo
from pipeline.runs.pages.bench_page import bench_page, write_bench_report
from pipeline.runs.pages.bench_sections import STAGE_CHART_MIN_SAMPLES, gallery_selection, grid_key
from pipeline.runs.summary import summarise

from ..report_data import clear, errored, key, pick


def _items(reports):
    return [(key(r), r) for r in reports]


def _page(tmp_path, reports, report_settings, videos=()):
    items = _items(reports)
    return bench_page(items, summarise(reports) | {"trials_planned": len(reports)}, tmp_path, report_settings, videos)


def _trial_rows(page: str) -> list[str]:
    table = re.search(r'<table id="trials">.*?<tbody>(.*?)</tbody>', page, re.S)
    assert table is not None
    return re.findall(r'<tr(?: class="(fail)")? id="t-([^"]+)">', table.group(1))


def _tiles(page: str) -> list[tuple[str, str]]:
    return re.findall(r'<div class="(tile(?: fail)?)"><a href="#t-([^"]+)">', page)


def _png(path, value=0):
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.full((20, 20, 3), value, np.uint8))


def test_every_trial_is_one_row_of_the_table_with_failures_marked(tmp_path, settings):
    reports = [pick(o, s, ok=(s + len(o)) % 3 != 0) for s in range(6) for o in ("a", "bb")] + [errored("c", 0)]
    page = _page(tmp_path, reports, settings.report)
    rows = _trial_rows(page)
    assert [k for _, k in rows] == [key(r) for r in reports]
    assert [c == "fail" for c, _ in rows] == [not r["success"] for r in reports]
    assert "error: RuntimeError: boom" in page


def test_success_per_object_has_wilson_intervals(tmp_path, settings):
    reports = [pick("a", s, ok=s < 19) for s in range(20)] + [pick("b", s, ok=True, first=s < 5) for s in range(10)]
    page = _page(tmp_path, reports, settings.report)
    assert "Success per object" in page
    assert "19 / 20 = 95 % (76-99 %)" in page  # a: final, Wilson 95 %
    assert "10 / 10 = 100 % (72-100 %)" in page  # b: final
    assert "5 / 10 = 50 % (24-76 %)" in page  # b: first attempt
    assert "Success per fault condition" not in page and "Grade trade-off" not in page


def test_grade_grid_gets_the_grade_tradeoff(tmp_path, settings):
    reports = [
        pick("a", s, condition=f"detector.grade_deg={g}", n=int(500 / g), detect_s=0.1 / g, ok=g < 20 or s == 0)
        for s in range(3)
        for g in (1, 5, 20)
    ]
    page = _page(tmp_path, reports, settings.report)
    assert "Success per grid value (detector.grade_deg)" in page
    assert "Grade trade-off" in page
    trade = page[page.index('id="grade"') :]
    assert "<td>1 deg</td><td>100</td><td>500</td>" in trade  # median detect ms and median n at Grade 1
    assert "<td>20 deg</td><td>5</td><td>25</td><td>1 / 3 = 33 %" in trade


def test_other_grids_and_faults_get_a_condition_section_without_grade(tmp_path, settings):
    stride = [pick("a", s, condition=f"detector.stride={v}") for s in range(2) for v in (5, 10)]
    page = _page(tmp_path, stride, settings.report)
    assert "Success per grid value (detector.stride)" in page and "Grade trade-off" not in page
    faults = [pick("a", s, condition=c, first=c == "none") for s in range(2) for c in ("none", "camera_pose")]
    page = _page(tmp_path, faults, settings.report)
    assert "Success per fault condition" in page and "Grade trade-off" not in page
    assert "2 / 2 = 100 % (34-100 %)" in page and "0 / 2 = 0 % (0-66 %)" in page  # final / first of camera_pose
    assert grid_key(["detector.grade_deg=1", "detector.grade_deg=5"]) == "detector.grade_deg"
    assert grid_key(["rgb_noise_sigma=4", "rgb_noise_sigma=8"]) is None and grid_key(["none", "nudge"]) is None


def test_a_numeric_sweep_gets_a_success_curve(tmp_path, settings):
    # Pick: success falls with the depth noise; the table lists each level in increasing order.
    levels = (0.008, 0, 0.004)
    reports = [pick("a", s, condition=f"depth_noise_m={v}", ok=s < 4 - 400 * v) for s in range(4) for v in levels]
    page = _page(tmp_path, reports, settings.report)
    assert "Success against depth_noise_m" in page and "data:image/svg+xml" in page[page.index('id="sweep"') :]
    curve = page[page.index('id="sweep"') :]
    assert curve.index("<td>0</td>") < curve.index("<td>0.004</td>") < curve.index("<td>0.008</td>")
    assert "<td>0.008</td><td>1 / 4 = 25 %" in curve and "<td>0</td><td>4 / 4 = 100 %" in curve
    # Clearing: objects cleared and picks succeeded per level.
    scenes = [
        dict(clear(s, cleared=3 - int(v > 0)), condition=f"depth_noise_m={v}") for s in range(2) for v in (0, 0.005)
    ]
    page = _page(tmp_path, scenes, settings.report)
    assert "Success against depth_noise_m" in page and "objects cleared (95 % CI)" in page
    # No curve for named conditions or a single level.
    names = [pick("a", s, condition=c) for s in range(2) for c in ("none", "camera_pose")]
    assert "Success against" not in _page(tmp_path, names, settings.report)


def test_gallery_shows_failures_first_up_to_the_caps(tmp_path, settings):
    reports = [pick("a", s, ok=s % 3 != 0) for s in range(15)]  # 5 failures, 10 successes
    for r in reports[:-1]:
        _png(tmp_path / "trials" / f"{key(r)}.png")
    capped = settings.report.model_copy(update={"gallery_failures_max": 2, "gallery_successes_max": 3})
    page = _page(tmp_path, reports, capped)
    tiles = _tiles(page)
    assert [c for c, _ in tiles] == ["tile fail", "tile fail", "tile", "tile", "tile"]
    assert [k for _, k in tiles[:2]] == ["a_0", "a_3"]
    assert "Showing 2 of 5 failed and 3 of 10 successful trials (5 of 15)" in page
    chosen, n_failed, n_ok = gallery_selection(_items(reports), 10, 4)
    assert (n_failed, n_ok, len(chosen)) == (5, 10, 9)
    assert [k for k, _ in chosen[5:]] == ["a_1", "a_4", "a_8", "a_11"]  # spread over the bench


def test_a_missing_picture_is_a_tile_without_image(tmp_path, settings):
    reports = [pick("a", 0, ok=False), pick("a", 1, ok=False)]
    _png(tmp_path / "trials" / "a_0.png")
    page = _page(tmp_path, reports, settings.report)
    assert page.count('alt="grasp overlay of') == 1 and "no picture" in page


def test_the_page_is_self_contained(tmp_path, settings):
    reports = [pick("a", s, ok=s != 1) for s in range(STAGE_CHART_MIN_SAMPLES + 1)]  # enough for the stage chart
    for r in reports:
        _png(tmp_path / "trials" / f"{key(r)}.png")
    video = tmp_path / "videos" / "a_1.mp4"
    video.parent.mkdir()
    video.write_bytes(b"\x00\x00\x00\x18ftypmp42 not really a video")
    page = _page(tmp_path, reports, settings.report, [BenchVideo("a_1", video, False, False, "object not lifted")])
    srcs = re.findall(r'src="([^"]*)"', page)
    assert len(srcs) >= len(reports) + 2 + 1  # thumbnails, plots, the video
    assert all(
        s.startswith(("data:image/png;base64,", "data:image/svg+xml;base64,", "data:video/mp4;base64,")) for s in srcs
    )
    assert all(h.startswith("#") for h in re.findall(r'href="([^"]*)"', page))
    assert "<script" not in page and "<link" not in page and "@import" not in page and "url(" not in page


def test_a_large_video_is_linked_beside_the_page(tmp_path, settings):
    video = tmp_path / "videos" / "a_0.mp4"
    video.parent.mkdir()
    video.write_bytes(b"\x00" * 2048)
    tiny = settings.report.model_copy(update={"video_embed_max_mb": 0.001})
    page = _page(tmp_path, [pick("a", 0)], tiny, [BenchVideo("a_0", video, True, True, None)])
    assert 'src="videos/a_0.mp4"' in page and "data:video/mp4" not in page


def test_clearing_bench_page(tmp_path, settings):
    reports = [clear(0), clear(1, cleared=1), errored("clear:scattered:catalog:3", 2, kind="clear")]
    page = _page(tmp_path, reports, settings.report)
    assert "Clearing per layout" in page and "Stage times per pick" in page and "Every scene" in page
    assert "4 / 6 = 67 %" in page  # objects cleared over the two real scenes
    assert len(_trial_rows(page)) == 3


def test_no_trials_yet(tmp_path, settings):
    page = bench_page([], {"trials_planned": 4, "interrupted": True}, tmp_path, settings.report, [])
    assert "No trial has finished yet" in page and "INTERRUPTED" in page


def test_write_bench_report_writes_both_atomically(tmp_path, settings, monkeypatch):
    reports = [pick("a", 0), pick("a", 1, ok=False)]
    html, csv = write_bench_report(tmp_path, _items(reports), summarise(reports), settings.report, "videos")
    assert html.read_text().startswith("<!DOCTYPE html>") and len(csv.read_text().splitlines()) == 3
    before = html.read_text()

    def refuse(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("pipeline.atomic.os.replace", refuse)
    with pytest.raises(InputError, match="No space left"):
        write_bench_report(tmp_path, _items(reports[:1]), summarise(reports[:1]), settings.report, "videos")
    assert html.read_text() == before  # the old page stays whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html", "trials.csv"]  # no temporary files


def test_tile_labels_wrap_at_underscores_and_the_rate_is_in_cycles(tmp_path, settings):
    reports = [pick("scissors_open", 14001)]
    _png(tmp_path / "trials" / f"{key(reports[0])}.png")
    items = _items(reports)
    summary = summarise(reports) | {"throughput": {"per_minute": 120.0, "trials_run": 1, "wall_s": 0.5, "workers": 1}}
    page = bench_page(items, summary, tmp_path, settings.report, ())
    assert "<div>scissors_<wbr>open_<wbr>14001</div>" in page  # never broken inside a word
    assert "120.0 cycles per minute" in page and "trials per minute" not in page


def test_stage_times_are_box_plots_from_five_trials_and_a_table_alone_below(tmp_path, settings):
    def stages(page: str) -> str:
        found = re.search(r'<section id="stages">.*?</section>', page, re.S)
        assert found is not None
        return found.group(0)

    few = stages(_page(tmp_path, [pick("a", s) for s in range(4)], settings.report))
    many = stages(_page(tmp_path, [pick("a", s) for s in range(5)], settings.report))
    assert "<table" in few and "<img" not in few and "<svg" not in few
    assert "<table" in many and ("<img" in many or "<svg" in many)
