"""Bench bookkeeping: trial order, failure grouping, the summary figures and table, trial files and
--resume (a fake cycle runner; no simulation)."""

from __future__ import annotations

import json

import pytest

from pipeline.runs.summary import _reason_kind, format_summary, summarise
from pipeline.runs.trial import Trial
from pipeline.runs.trial_plan import trials_for

from .conftest import fake_report

_report = fake_report


BENCH_FOLDER = ["config.json", "report.html", "summary.json", "trials", "trials.csv"]
"""What a finished or interrupted bench folder holds (sorted)."""


def test_trials_interleave_objects():
    t = trials_for(["a", "b"], 2, first_seed=5)
    assert list(t) == [Trial("a", 5), Trial("b", 5), Trial("a", 6), Trial("b", 6)]
    assert len(t) == 4 and t[3] == Trial("b", 6) and t[-4] == Trial("a", 5) and t[1:3] == list(t)[1:3]
    assert t.index_of(Trial("b", 6)) == 3 and t.index_of(Trial("c", 6)) is None and t.index_of(Trial("a", 7)) is None
    # A path's file name and a hash of the path: two files of one name in two folders are two objects.
    one, two = Trial("/x/y/part.urdf", 3).key, Trial("/x/z/part.urdf", 3).key
    assert one.startswith("part.urdf-") and one.endswith("_3") and one != two
    assert Trial("/x/y/../y/part.urdf", 3).key == one  # the same path, spelt otherwise
    assert Trial("part.urdf", 3).key == "part.urdf_3" and Trial("pliers", 3).key == "pliers_3"


def test_failure_reasons_group_by_kind():
    assert _reason_kind("placed 57 mm from the target") == _reason_kind("placed 208 mm from the target")
    assert _reason_kind("object not lifted") == "object not lifted"


def test_summary_counts():
    reports = [
        _report("a", True, wall=1.0),
        _report("a", False, "placed 40 mm from the target", wall=3.0),
        _report("b", True, contacts=2),
        _report("b", True, limits_ok=False),
    ]
    s = summarise(reports)
    assert s["overall"]["trials"] == 4 and s["overall"]["success"] == 3
    assert s["objects"]["a"]["success_rate"] == 0.5
    assert s["objects"]["a"]["median_wall_s"]["total_wall"] == 2.0
    assert s["objects"]["b"]["unwanted_contacts_in_successes"] == 2
    assert s["overall"]["limits_exceeded"] == 1
    assert list(s["objects"]["a"]["failure_reasons"]) == ["placed # mm from the target"]
    table = format_summary(s)
    assert "overall" in table and "50%" in table


# --- summary figures -------------------------------------------------------------------------------


def test_rates_count_grasp_and_place_separately():
    dropped = _report("a", False, "placed 57 mm from the target") | {"grasp_success": True}
    reports = [
        _report("a", True),
        dropped,
        _report("a", False, "object not lifted"),
        _report("a", False, "placed 208 mm from the target") | {"grasp_success": True},
    ]
    b = summarise(reports)["objects"]["a"]
    assert (b["trials"], b["success"]) == (4, 1)
    assert b["success_rate"] == 0.25 and b["grasp_success_rate"] == 0.75 and b["place_success_rate"] == 0.25
    assert b["failure_reasons"] == {"placed # mm from the target": 2, "object not lifted": 1}


def test_failure_reasons_collapse_every_number_and_name_a_missing_one():
    assert _reason_kind("placed 5 mm from the target") == "placed # mm from the target"
    assert _reason_kind("placed 1234 mm from the target") == "placed # mm from the target"
    assert _reason_kind("planning: descend: no line after 8 re-plans") == "planning: descend: no line after # re-plans"
    assert _reason_kind(None) == "unknown"
    s = summarise([_report("a", False, None)])
    assert s["overall"]["failure_reasons"] == {"unknown": 1}


def test_long_numbers_collapse_too():
    assert _reason_kind("placed 12345 mm from the target") == "placed # mm from the target"


def test_medians_over_successes_and_stages():
    reports = [
        _report("a", True, wall=1.0),
        _report("a", True, wall=2.0),
        _report("a", True, wall=6.0),
        _report("a", False, "object not lifted", wall=100.0),
    ]
    reports[0]["score"] = reports[0]["score"] | {"place_error_mm": 1.0, "grasp_offset_true_mm": 4.0}
    reports[3]["score"] = reports[3]["score"] | {"place_error_mm": 900.0, "grasp_offset_true_mm": 900.0}
    reports[1]["timings_s"]["plan"] = 0.3  # a stage only one trial has
    b = summarise(reports)["overall"]
    assert b["median_wall_s"]["total_wall"] == 4.0  # all trials: 1, 2, 6, 100
    assert b["median_wall_s"]["execute"] == 2.0
    assert b["median_wall_s"]["plan"] == 0.3
    assert b["median_place_error_mm"] == 5.0  # successes only: 1, 5, 5
    assert b["median_grasp_offset_true_mm"] == 20.0


def test_limits_and_contacts_counts():
    stopped = _report("a", False, "detector: no grip zone") | {"limits": None}  # stopped before planning
    failed_with_contacts = _report("a", False, "object not lifted", contacts=3)
    b = summarise([stopped, failed_with_contacts, _report("a", True, contacts=1), _report("a", True, limits_ok=False)])
    assert b["overall"]["limits_exceeded"] == 1
    assert b["overall"]["unwanted_contacts_in_successes"] == 1  # contacts of failures are not counted


def test_summary_per_object_is_sorted_and_overall_covers_all():
    s = summarise([_report("b", True), _report("a", False, "object not lifted"), _report("b", True)])
    assert list(s["objects"]) == ["a", "b"]
    assert s["overall"]["trials"] == 3 and s["objects"]["b"]["success_rate"] == 1.0


def test_empty_summary_and_table():
    s = summarise([])
    assert s["overall"]["trials"] == 0 and s["overall"]["success_rate"] is None and s["objects"] == {}
    table = format_summary(s).splitlines()
    assert len(table) == 3 and table[-1].split() == ["overall", "0", "-", "-", "-", "0", "0", "-", "-"]


def test_table_rows():
    s = summarise(
        [
            _report("pliers", True, wall=0.5),
            _report("pliers", False, "object not lifted", wall=1.5),
            _report("pliers", False, "object not lifted", wall=1.0),
        ]
    )
    head, rule, row, overall = format_summary(s).splitlines()
    assert head.split()[:2] == ["object", "trials"] and set(rule) == {"-"} and len(rule) == len(head)
    assert row.split() == ["pliers", "3", "33%", "33%", "33%", "0", "0", "1.00", "object", "not", "lifted", "x2"]
    assert overall.split()[0] == "overall" and overall.split()[1:] == row.split()[1:]


# --- run_bench: trial files, resume ------------------------------------------------------------------


def trial_files(out):
    """The trial reports (not their pictures, ``<key>.png``)."""
    return sorted(p.name for p in (out / "trials").iterdir() if p.suffix != ".png")


def test_run_bench_writes_one_file_per_trial_and_the_summary(settings, tmp_path, fake_runner):
    from pipeline.runs.bench import run_bench

    runner = fake_runner
    trials = trials_for(["a", "b"], 2)
    out = tmp_path / "bench"
    seen = []
    summary = run_bench(settings, trials, out, workers=1, progress=lambda done, total: seen.append((done, total)))
    assert runner.calls == list(trials)
    assert trial_files(out) == ["a_0.json", "a_1.json", "b_0.json", "b_1.json"]
    assert json.loads((out / "trials" / "a_1.json").read_text())["failure_reason"] == "object not lifted"
    assert seen == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]
    assert summary["overall"]["trials"] == 4 and summary["overall"]["success_rate"] == 0.5
    assert (summary["workers"], summary["backend"], summary["out"]) == (1, "local", str(out))
    assert json.loads((out / "summary.json").read_text()) == summary
    config = json.loads((out / "config.json").read_text())
    assert config["config"] == settings.model_dump(mode="json") and "python" in config["versions"]
    assert sorted(p.name for p in out.iterdir()) == BENCH_FOLDER  # no temp files


def test_resume_runs_only_the_missing_trials(settings, tmp_path, fake_runner):
    from pipeline.runs.bench import run_bench

    runner = fake_runner
    trials = trials_for(["a", "b"], 3)
    out = tmp_path / "bench"
    run_bench(settings, trials, out, workers=1)
    (out / "trials" / "b_1.json").unlink()
    (out / "trials" / "a_2.json").unlink()
    runner.clear()
    seen = []
    summary = run_bench(settings, trials, out, workers=1, resume=True, progress=lambda d, t: seen.append((d, t)))
    assert runner.calls == [Trial("b", 1), Trial("a", 2)]  # in trial order, nothing else
    assert seen[-1] == (6, 6) and seen == sorted(seen)  # the finished ones counted as they are passed
    assert summary["overall"]["trials"] == 6
    runner.clear()
    assert run_bench(settings, trials, out, workers=1, resume=True)["overall"]["trials"] == 6
    assert runner.calls == []  # complete: nothing to run


def test_without_resume_existing_results_are_refused(settings, tmp_path, fake_runner):
    from pipeline.errors import InputError
    from pipeline.runs.bench import run_bench

    runner = fake_runner
    out = tmp_path / "bench"
    run_bench(settings, trials_for(["a"], 1), out, workers=1)
    before = (out / "trials" / "a_0.json").read_text()
    runner.clear()
    with pytest.raises(InputError, match="--resume"):
        run_bench(settings, trials_for(["a"], 2), out, workers=1)
    assert runner.calls == [] and (out / "trials" / "a_0.json").read_text() == before


def test_an_interrupted_bench_keeps_finished_trials_and_resumes(settings, tmp_path, fake_runner):
    from pipeline.runs.bench import BenchInterrupted, run_bench

    trials = trials_for(["a"], 4)
    out = tmp_path / "bench"

    def ctrl_c_after_two(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(BenchInterrupted) as stop:
        run_bench(settings, trials, out, workers=1, progress=ctrl_c_after_two)
    assert trial_files(out) == ["a_0.json", "a_1.json"]
    partial = json.loads((out / "summary.json").read_text())
    assert partial == stop.value.summary and partial["interrupted"] is True
    assert partial["overall"]["trials"] == 2 and partial["trials_planned"] == 4
    assert sorted(p.name for p in out.iterdir()) == BENCH_FOLDER  # no temp files
    fake_runner.clear()
    summary = run_bench(settings, trials, out, workers=1, resume=True)
    assert fake_runner.calls == [Trial("a", 2), Trial("a", 3)] and summary["overall"]["trials"] == 4
    assert summary["interrupted"] is False


def test_the_summary_counts_only_the_requested_trials(settings, tmp_path, fake_runner):
    from pipeline.runs.bench import run_bench

    out = tmp_path / "bench"
    run_bench(settings, trials_for(["a", "b"], 2), out, workers=1)
    summary = run_bench(settings, trials_for(["a"], 1), out, workers=1, resume=True)
    assert summary["overall"]["trials"] == 1 and list(summary["objects"]) == ["a"]


def test_a_full_disk_stops_the_bench_with_one_line_and_a_resume_finishes_it(
    settings, tmp_path, fake_runner, monkeypatch
):
    import errno

    from pipeline.errors import EXIT_OUTPUT_FAILED, OutputError
    from pipeline.runs import bench

    trials = trials_for(["a", "b"], 3)
    out = tmp_path / "bench"
    real_write = bench.write_trial
    written: list[str] = []

    def fills_up(trial_dir, trial, report):
        if len(written) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        real_write(trial_dir, trial, report)
        written.append(trial.key)

    monkeypatch.setattr(bench, "write_trial", fills_up)
    with pytest.raises(OutputError) as err:
        bench.run_bench(settings, trials, out, workers=1)
    message = str(err.value)
    assert "\n" not in message and err.value.exit_code == EXIT_OUTPUT_FAILED
    assert "No space left on device (the disk of " in message and "2 of 6 trials finished and kept" in message
    assert f"--resume --out {out}" in message
    assert trial_files(out) == sorted(f"{k}.json" for k in written)  # nothing half-written
    monkeypatch.setattr(bench, "write_trial", real_write)  # space freed
    fake_runner.clear()
    summary = bench.run_bench(settings, trials, out, workers=1, resume=True)
    assert len(fake_runner.calls) == 4 and summary["overall"]["trials"] == 6


@pytest.mark.slow
def test_a_report_the_cell_writes_is_read_back_whatever_its_settings(tmp_path):
    # A place yaw of null ("as grasped", as robots init writes for some cells) gives a report whose
    # place_target_yaw_deg is null: still a trial report (read back, not run again on a resume).
    from pipeline.runs.trial import load_trial, run_trial_safely, write_trial
    from pipeline.settings import load_settings

    settings = load_settings(overrides=["task.place_pose={x_m: 0.45, y_m: -0.33, yaw_deg: null}"])
    trial = Trial("pliers", 29000)
    report = run_trial_safely(settings.model_dump(mode="json"), trial)
    assert report["place_target_yaw_deg"] is None and "traceback" not in report
    write_trial(tmp_path, trial, report)
    assert load_trial(tmp_path / f"{trial.key}.json", trial) is not None


def test_the_throughput_line_counts_its_workers_in_words():
    from pipeline.runs.summary import format_throughput

    one = {"per_minute": 52.3, "trials_run": 100, "wall_s": 114.7, "workers": 1}
    assert format_throughput(one).endswith("(100 in 114.7 s, 1 worker)")
    assert format_throughput(one | {"workers": 2}).endswith("(100 in 114.7 s, 2 workers)")
