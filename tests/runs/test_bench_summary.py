"""Bench bookkeeping: trial order, failure grouping, the summary figures (no simulation)."""

from __future__ import annotations

from pipeline.runs.bench import Trial, _reason_kind, format_summary, summarise, trials_for


def _report(obj, ok, reason=None, wall=1.0, limits_ok=True, contacts=0):
    return {
        "object": obj, "success": ok, "grasp_success": ok, "place_success": ok, "failure_reason": reason,
        "timings_s": {"execute": wall / 2, "total_wall": wall},
        "limits": {"respected": limits_ok},
        "score": {"unwanted_contacts": [{}] * contacts, "place_error_mm": 5.0, "grasp_offset_true_mm": 20.0},
    }


def test_trials_interleave_objects():
    t = trials_for(["a", "b"], 2, first_seed=5)
    assert t == [Trial("a", 5), Trial("b", 5), Trial("a", 6), Trial("b", 6)]
    assert Trial("/x/y/part.urdf", 3).key == "part.urdf_3"


def test_failure_reasons_group_by_kind():
    assert _reason_kind("placed 57 mm from the target") == _reason_kind("placed 208 mm from the target")
    assert _reason_kind("object not lifted") == "object not lifted"


def test_summary_counts():
    reports = [_report("a", True, wall=1.0), _report("a", False, "placed 40 mm from the target", wall=3.0),
               _report("b", True, contacts=2), _report("b", True, limits_ok=False)]
    s = summarise(reports)
    assert s["overall"]["trials"] == 4 and s["overall"]["success"] == 3
    assert s["objects"]["a"]["success_rate"] == 0.5
    assert s["objects"]["a"]["median_wall_s"]["total_wall"] == 2.0
    assert s["objects"]["b"]["unwanted_contacts_in_successes"] == 2
    assert s["overall"]["limits_exceeded"] == 1
    assert list(s["objects"]["a"]["failure_reasons"]) == ["placed # mm from the target"]
    table = format_summary(s)
    assert "overall" in table and "50%" in table


def test_ray_backend_without_ray_is_a_clear_input_error(tmp_path, capsys):
    import importlib.util

    import pytest

    from pipeline.cli import main

    if importlib.util.find_spec("ray") is not None:
        pytest.skip("ray is installed: this checks the message shown without it")
    code = main(["bench", "--backend", "ray", "--objects", "pliers", "--trials", "1", "--out", str(tmp_path / "b")])
    err = capsys.readouterr().err
    assert code == 2 and "pip install ray" in err
