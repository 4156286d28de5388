"""The cycle benchmark: its summary and table (synthetic records), the step clock on a real cycle,
and ``pickdemo bench-cycle`` end to end, alone and against a commit in a worktree."""

from __future__ import annotations

import json
import shutil

import pytest

from pipeline.cli import main
from pipeline.runs import cycle_bench
from pipeline.runs.checkouts import PACKAGE_ROOT


def _record(success=True, wall=2.0, cpu=1.8, steps=1400, free=4e-4, contact=8e-4, plan=0.1):
    return {
        "object": "pliers",
        "seed": 0,
        "success": success,
        "failure_reason": None if success else "object not lifted",
        "stages_s": {"plan": plan, "execute": wall - plan},
        "wall_s": wall,
        "cpu_s": cpu,
        "steps": steps,
        "exec_steps": steps - 60,
        "free_steps": 700,
        "contact_steps": steps - 760,
        "free_step_s": free,
        "contact_step_s": contact,
    }


def test_summary_medians_and_cycles_per_core_minute():
    s = cycle_bench.summarise([_record(cpu=1.0), _record(cpu=2.0, success=False), _record(cpu=3.0, plan=0.3)])
    assert s["cycles"] == 3 and s["successes"] == 2
    assert s["cycles_per_core_minute"] == pytest.approx(60.0 * 3 / 6.0)
    assert s["cpu_median_s"] == 2.0
    assert s["stage_median_s"]["plan"] == pytest.approx(0.1)
    assert s["free_step_median_s"] == pytest.approx(4e-4)


def test_table_puts_two_sides_and_their_ratio_side_by_side():
    old = cycle_bench.summarise([_record(cpu=2.0, wall=2.0, plan=0.4)])
    new = cycle_bench.summarise([_record(cpu=1.0, wall=1.0, plan=0.1)])
    table = cycle_bench.format_table({"old": old, "new": new})
    rows = {line[:30].strip(): line for line in table.splitlines()}
    assert rows["cycles per core-minute"].rstrip().endswith("2.00x")  # rates: new / old
    assert rows["stage plan median (s)"].rstrip().endswith("4.00x")  # times: old / new
    assert "speed-up" in table.splitlines()[0]


@pytest.mark.slow
def test_step_clock_splits_executed_steps_into_free_and_contact(settings):
    with cycle_bench.StepClock() as clock:
        record = cycle_bench.measure(settings, clock, "pliers", 0)
    assert record["success"]
    assert record["exec_steps"] == record["free_steps"] + record["contact_steps"] > 0
    assert record["steps"] > record["exec_steps"]  # the settle before the capture is a step too
    assert record["contact_steps"] > 240  # the 1 s hold alone is 240 steps in contact
    assert record["free_step_s"] > 0 and record["contact_step_s"] > 0


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("git") is None or not (PACKAGE_ROOT / ".git").exists(), reason="needs a git checkout")
def test_bench_cycle_compares_against_a_commit_back_to_back(tmp_path, capsys):
    out = tmp_path / "cycles.json"
    code = main(["bench-cycle", "--objects", "scalpel", "--trials", "1", "--compare", "HEAD", "--out", str(out)])
    assert code == 0
    table = capsys.readouterr().out
    assert "HEAD" in table and "this checkout" in table and "speed-up" in table
    data = json.loads(out.read_text())
    assert set(data["summaries"]) == {"HEAD", "this checkout"}
    for side in data["records"].values():
        assert len(side) == 1 and side[0]["object"] == "scalpel" and side[0]["steps"] > 0


def test_bench_cycle_rejects_an_unknown_commit_in_one_line(capsys):
    if shutil.which("git") is None or not (PACKAGE_ROOT / ".git").exists():
        pytest.skip("needs a git checkout")
    code = main(["bench-cycle", "--objects", "scalpel", "--trials", "1", "--compare", "no-such-rev-xyz"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "no-such-rev-xyz" in err


def test_bench_cycle_rejects_bad_trials(capsys):
    assert main(["bench-cycle", "--trials", "0"]) == 2
    assert "--trials 0" in capsys.readouterr().err
