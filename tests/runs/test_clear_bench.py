"""Clearing benches: the scene reference and the clutter-removal figures of the summary."""

from __future__ import annotations

import pytest

from pipeline.runs.clear_bench import parse_scene_ref, scene_ref
from pipeline.runs.summary import format_summary, summarise


def _scene(layout, cleared, n, picks, knocked=0, unseen=0):
    return {
        "kind": "clear",
        "task": "clear",
        "layout": layout,
        "success": cleared == n,
        "n_objects": n,
        "n_cleared": cleared,
        "knocked_off": ["x"] * knocked,
        "out_of_view": ["y"] * unseen,
        "end_reason": "view clear" if cleared == n else "consecutive failed picks",
        "picks": [{"success": ok, "timings_s": {"detect": 0.1, "execute": 1.0}} for ok in picks],
    }


def test_scene_refs_round_trip_and_pick_refs_are_not_scenes():
    assert parse_scene_ref(scene_ref("packed", "primitives", 7)) == ("packed", "primitives", 7)
    assert parse_scene_ref("pliers") is None


def test_a_trial_kind_matches_its_reference_and_reports_carry_it(tmp_path):
    from pipeline.runs.trial import Trial, failure_report, load_trial, report_kind, trial_of
    from pipeline.runs.trial_plan import trials_for

    ref = scene_ref("packed", "primitives", 4)
    with pytest.raises(ValueError, match="a pick trial names an object"):
        Trial(ref, 1)
    with pytest.raises(ValueError, match="a clear trial names a scene reference"):
        Trial("pliers", 1, kind="clear")
    with pytest.raises(ValueError, match="trial kind 'sort'"):
        Trial("pliers", 1, kind="sort")  # type: ignore[arg-type]
    trials = trials_for([ref], 2, 7, kind="clear")
    assert [t.kind for t in trials] == ["clear", "clear"] and trials[1].seed == 8
    report = failure_report(trials[0], "error: InputError: no room", 0.1)
    assert report["kind"] == "clear" and report_kind(report) == "clear" and trial_of(report) == trials[0]
    path = tmp_path / "t.json"
    path.write_text(__import__("json").dumps(report))
    assert load_trial(path, trials[0]) == report
    assert load_trial(path, Trial("pliers", 7)) is None  # another trial's file is not this one's
    # reports written before trials carried a kind: told by the clearing task's marks
    legacy = {k: v for k, v in report.items() if k != "kind"}
    assert report_kind(legacy) == "clear" and report_kind({"object_ref": "pliers"}) == "pick"
    assert report_kind({"task": "clear", "object_ref": "x"}) == "clear"
    assert trial_of({"object_ref": "pliers", "seed": True}) is None  # a bool is not a seed


def test_percent_cleared_and_grasp_success_rate_per_layout_and_overall():
    reports = [
        _scene("scattered", 5, 5, [True] * 5),
        _scene("scattered", 4, 5, [True, True, False, True, True, False, False], unseen=1),
        _scene("packed", 3, 5, [True, False, True, True, False, False], knocked=1),
    ]
    s = summarise(reports)
    sc, pk, all_ = s["layouts"]["scattered"], s["layouts"]["packed"], s["overall"]
    assert (sc["objects"], sc["cleared"], sc["attempts"]) == (10, 9, 12)
    assert sc["percent_cleared"] == pytest.approx(90.0) and sc["grasp_success_rate"] == pytest.approx(9 / 12)
    assert (pk["knocked_off"], sc["out_of_view"]) == (1, 1)
    assert all_["percent_cleared"] == pytest.approx(100 * 12 / 15)
    assert all_["grasp_success_rate"] == pytest.approx(12 / 18)
    assert all_["median_pick_wall_s"] == pytest.approx(1.1) and all_["median_pick_stage_s"]["execute"] == pytest.approx(
        1.0
    )
    assert all_["success_rate"] == pytest.approx(1 / 3) and all_["trials"] == 3
    table = format_summary(s)
    assert "scattered" in table and "90%" in table and "75%" in table


def test_the_clear_report_has_the_design_contract_keys():
    import numpy as np

    from pipeline.runs.clear_report import SHEET_TILE_PX, build_clear_report, contact_sheet
    from pipeline.settings import load_settings
    from pipeline.task.clear_result import TOO_MANY_FAILURES, ClearResult, Pick

    picks = [
        Pick(1, "key", True, None, 2, np.array([0.5, 0.1]), np.zeros((40, 60, 3), np.uint8), {"execute": 1.0}),
        Pick(2, "pliers", False, "object not in the bin", 1, np.array([0.4, 0.0]), None, {"execute": 1.2}),
    ]
    r = ClearResult(
        load_settings(), 3, "scattered", ["key", "pliers"], picks, TOO_MANY_FAILURES, ["key"], [], [], ["pliers"]
    )
    report = build_clear_report(r, None, 5.0)
    contract = {"objects", "n_objects", "cleared", "attempts", "grasp_success_rate", "percent_cleared", "knocked_off"}
    assert contract | {"failure_reason", "picks", "log_dir"} <= set(report)
    assert (report["n_objects"], report["attempts"], report["percent_cleared"]) == (2, 2, 50.0)
    assert report["grasp_success_rate"] == 0.5 and report["failure_reason"] == TOO_MANY_FAILURES
    assert {"object", "grasp", "success", "reason", "timings_s"} <= set(report["picks"][1])
    assert report["picks"][1]["reason"] == "object not in the bin" and report["picks"][0]["grasp"] == {
        "x_m": 0.5,
        "y_m": 0.1,
    }
    sheet = contact_sheet([p.picture for p in picks if p.picture is not None])
    assert sheet is not None and sheet.shape[0] == SHEET_TILE_PX  # one row: the pictures at the sheet's height


def test_a_scene_that_raised_counts_as_a_failed_scene_of_its_layout():
    """A clearing bench whose scene raised (no objects, no picks) still has a clearing summary."""
    from pipeline.runs.trial import Trial, failure_report

    failed = failure_report(Trial(scene_ref("pile", "catalog", 5), 3, kind="clear"), "error: InputError: no room", 0.1)
    s = summarise([_scene("pile", 5, 5, [True] * 5), failed])
    assert s["task"] == "clear" and s["overall"]["trials"] == 2 and s["overall"]["success_rate"] == 0.5
    assert s["layouts"]["pile"]["end_reasons"] == {"view clear": 1, "error: InputError: no room": 1}
    assert s["overall"]["objects"] == 5 and s["overall"]["attempts"] == 5


@pytest.mark.slow
def test_a_real_clearing_bench_ends_with_its_report_and_csv(tmp_path):
    """bench --task clear: one scene of two objects; its picture, report.html and trials.csv."""
    import csv

    from pipeline.cli import main

    out = tmp_path / "clear"
    argv = ["bench", "--task", "clear", "--scenes", "1", "--count", "2", "--workers", "1", "--out", str(out), "--json"]
    assert main(argv) in (0, 1)
    (png,) = (out / "trials").glob("*.png")
    assert png.read_bytes().startswith(b"\x89PNG") and png.with_suffix(".json").is_file()
    (row,) = list(csv.DictReader((out / "trials.csv").open()))
    assert row["layout"] == "scattered" and row["n_objects"] == "2" and int(row["attempts"]) >= 1
    page = (out / "report.html").read_text()
    assert "Clearing per layout" in page and "Every scene" in page and page.count('id="t-') == 1
