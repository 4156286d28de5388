"""The measurement tools (tools/) run and print their figures, at tiny sizes."""

from __future__ import annotations

import json

import pytest

from tools import detector_benchmark, env_agreement, step10_study


def test_the_detector_benchmark_prints_a_ratio_table(capsys):
    code = detector_benchmark.main(
        ["--shapes", "pliers", "--grades", "10", "--strides", "8", "--repeat", "1", "--ref-repeat", "1"]
    )
    out = capsys.readouterr().out
    assert code in (0, None) and "pliers" in out and "fast" in out


def test_the_step10_study_prints_both_inclinations(capsys):
    step10_study.main()
    out = capsys.readouterr().out
    assert "edges" in out and "ellipse" in out


@pytest.mark.slow
def test_the_environment_agreement_tool_prints_its_verdict(capsys):
    code = env_agreement.main(["--objects", "pliers", "--trials", "1", "--first-seed", "15200"])
    out = capsys.readouterr().out
    assert code == 0 and "agree: 1/1 trials" in out


def test_the_soak_reads_each_workers_growth_in_finishing_order():
    from tools.soak import worker_growth

    reports = [{"worker": {"pid": 1 + k % 2, "rss_mb": 200.0 + k / 100, "fds": 12}} for k in range(1200)]
    reports.append({"worker": {"pid": 2, "rss_mb": 300.0, "fds": 40}})  # the last trial: worker 2 grew
    growth = worker_growth(reports)
    assert set(growth) == {1, 2}
    assert growth[1]["rss_mb_at_100"] == pytest.approx(200.0 + 98 / 100)  # its latest trial by then
    assert growth[2]["rss_mb_at_end"] == 300.0 and growth[2]["fds_at_end"] == 40
    assert growth[2]["rss_growth_mb"] == pytest.approx(300.0 - (200.0 + 99 / 100))
    assert growth[1]["rss_growth_mb"] == pytest.approx((1198 - 98) / 100)


def test_each_trial_records_its_workers_state():
    import os

    from pipeline.runs.trial import Trial, run_trial_safely

    report = run_trial_safely({}, Trial("no_such_object", 1))  # a failure is recorded with it too
    worker = report["worker"]
    assert worker["pid"] == os.getpid() and worker["rss_mb"] > 10 and worker["fds"] >= 3


@pytest.mark.slow
def test_the_start_benchmark_prints_every_figure(capsys):
    from tools.start_bench import FIGURES, main

    assert main(["--reps", "1"]) == 0
    out = capsys.readouterr().out.splitlines()
    rows = {line[:20].strip(): line[20:].split() for line in out[2:]}
    assert list(rows) == list(FIGURES)
    assert all(len(v) == 1 and 0.0 < float(v[0]) < 60.0 for v in rows.values())  # one side: no ratio


def test_the_hostile_inputs_tool_runs_its_cases_and_stamps_them(tmp_path):
    from tools import hostile

    assert len(hostile.CASES) >= 20
    code = hostile.main(["--out", str(tmp_path), "--only", "grid 5,+5,two root links"])
    record = json.loads((tmp_path / "hostile.json").read_text())
    assert record["total"] == 2 and code == (0 if record["held"] == 2 else 1)
    assert {"commit", "date", "cores", "command"} <= record.keys()
    assert all(c["exit_code"] == 2 and not c["traceback"] for c in record["cases"])


def test_the_grasp_parity_tool_compares_two_scenes_and_stamps_them(tmp_path):
    from tools import grasp_parity

    code = grasp_parity.main(["--out", str(tmp_path), "--scenes", "2", "--first-seed", "26000"])
    record = json.loads((tmp_path / "grasp_parity.json").read_text())
    assert record["scenes"] == 2 and code == (0 if record["agree"] == 2 else 1)
    assert {"commit", "date", "cores", "command"} <= record.keys()
    assert all("position_mm" in r for r in record["rows"])


def test_the_calibration_bench_tables_what_its_parts_wrote(tmp_path, capsys):
    from tools import calibration_bench

    stamp = {"commit": "abc1234", "date": "2026-12-25", "cores": 2, "command": "x"}
    (tmp_path / "handeye.json").write_text(
        json.dumps(
            {
                "stamp": stamp,
                "command": "pickdemo calibrate handeye ...",
                "robots": {
                    "panda": {
                        "seeds": 10,
                        "passed": 10,
                        "translation_median_mm": 0.24,
                        "translation_p95_mm": 0.44,
                        "translation_max_mm": 0.5,
                        "rotation_max_deg": 0.053,
                    }
                },
            }
        )
    )
    rows = [
        {"condition": "a=1", "trials": 20, "success": 19, "success_rate": 0.95, "median_place_error_mm": 2.5}
        | {"cam_translation_mm": 1.5, "cam_rotation_deg": 0.1},
        {"condition": "b", "trials": 20, "success": 0, "success_rate": 0.0, "median_place_error_mm": None}
        | {"cam_translation_mm": None, "cam_rotation_deg": None},
    ]
    (tmp_path / "poses.json").write_text(json.dumps({"stamp": stamp, "command": "pickdemo bench ...", "rows": rows}))
    assert calibration_bench.main(["table", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "| panda | 10/10 | 0.24 | 0.44 | 0.50 | 0.053 |" in text
    assert "| a=1 | 1.50 | 0.100 | 19/20 (95 %) | 2.50 |" in text and "| b | - | - | 0/20 (0 %) | - |" in text
    assert text.count("abc1234") == 2
    with pytest.raises(SystemExit):
        calibration_bench.main(["run", "--only", "nothing", "--out", str(tmp_path)])


@pytest.mark.slow
def test_the_episodes_bench_records_checks_and_stamps(tmp_path, capsys):
    from tools import episodes_bench

    argv = ["run", "--out", str(tmp_path), "--robots", "panda", "--episodes", "1", "--objects", "pliers"]
    assert episodes_bench.main(argv) == 0
    record = json.loads((tmp_path / "episodes_bench.json").read_text())
    assert {"commit", "date", "cores", "command"} <= record.keys()
    row = record["robots"]["panda"]
    assert row["exit_code"] == 0 and row["successes"] == 1 and row["doctor"]["overall"] in ("PASS", "WARN")
    assert "| panda | 1 | 1/1 (100.0 %)" in capsys.readouterr().out
