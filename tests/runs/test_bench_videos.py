"""Which trials a bench films (--videos N): failures first, never a trial that gave no cycle, and
the videos already there count; the real re-run is checked in test_report_browser.py."""

from __future__ import annotations

import json

from pipeline.runs.bench_videos import load_videos, video_choice
from pipeline.runs.trial import Trial

from .report_data import errored, pick


def test_failures_first_then_successes_in_bench_order():
    trials = [Trial("a", s) for s in range(6)]
    reports = {t.key: pick("a", t.seed, ok=t.seed not in (2, 4)) for t in trials}
    reports["a_5"] = errored("a", 5)
    assert [t.key for t in video_choice(trials, reports, 3, set())] == ["a_2", "a_4", "a_0"]
    assert [t.key for t in video_choice(trials, reports, 10, set())] == ["a_2", "a_4", "a_0", "a_1", "a_3"]
    assert video_choice(trials, reports, 0, set()) == []


def test_videos_already_there_count_towards_n():
    trials = [Trial("a", s) for s in range(4)]
    reports = {t.key: pick("a", t.seed, ok=t.seed != 1) for t in trials}
    assert [t.key for t in video_choice(trials, reports, 2, {"a_1"})] == ["a_0"]
    assert video_choice(trials, reports, 1, {"a_1"}) == []


def test_load_videos_reads_the_records(tmp_path):
    (tmp_path / "a_1.mp4").write_bytes(b"x")
    (tmp_path / "a_1.json").write_text(json.dumps({"success": False, "recorded_success": False, "failure_reason": "r"}))
    (tmp_path / "b_0.mp4").write_bytes(b"x")  # no record
    (tmp_path / ".a_2.tmp.mp4").write_bytes(b"half")  # an encoding cut short
    videos = load_videos(tmp_path)
    assert [v.key for v in videos] == ["a_1", "b_0"]
    assert (videos[0].success, videos[0].failure_reason, videos[1].success) == (False, "r", None)
    assert load_videos(tmp_path / "none") == []
