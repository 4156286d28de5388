"""Fault conditions of a bench: parsing ``--faults`` and one bench under two conditions."""

from __future__ import annotations

import json

import pytest

from pipeline.errors import InputError
from pipeline.runs import bench, trial, trial_plan
from pipeline.runs import summary as summary_module
from pipeline.runs.conditions import CLEAN, parse_conditions, parse_grid
from pipeline.settings import load_settings


@pytest.fixture(scope="module")
def faults():
    return load_settings().faults


def test_presets_grids_all_and_none(faults):
    cs = parse_conditions("none,camera_pose,rgb_noise_sigma=4/8", faults)
    assert [c.name for c in cs] == [CLEAN, "camera_pose", "rgb_noise_sigma=4", "rgb_noise_sigma=8"]
    assert cs[0].overrides == ()
    assert dict(cs[1].overrides) == {"faults.camera_pose_mm": 3.0, "faults.camera_pose_deg": 0.5}
    assert cs[3].overrides == (("faults.rgb_noise_sigma", 8.0),)
    assert [c.name for c in parse_conditions("all", faults)] == list(faults.presets)
    assert parse_conditions("faults.nudge_m=0.005", faults)[0].overrides == (("faults.nudge_m", 0.005),)


@pytest.mark.parametrize(
    "spec, fragment",
    [
        ("", "at least one condition"),
        ("nudge,,mass", "empty item"),
        ("wobble", "no such preset"),
        ("wobble_m=1", "unknown fault"),
        ("rgb_noise_sigma=loud", "not a number"),
        ("rgb_noise_sigma=-1", "rgb_noise_sigma"),
        ("mass_scale=0", "mass_scale"),
        ("nudge,nudge", "given twice"),
        ("rgb_noise_sigma=nan", "rgb_noise_sigma"),
    ],
)
def test_bad_specs_are_input_errors(faults, spec, fragment):
    with pytest.raises(InputError, match=fragment):
        parse_conditions(spec, faults)


def test_a_bench_under_two_conditions_sets_each_trials_faults(tmp_path, monkeypatch):
    seen = []

    def fake(data, trial):
        seen.append((trial.condition, data["faults"]["nudge_m"]))
        hit = data["faults"]["nudge_m"] > 0
        return {
            "object": trial.object_ref,
            "object_ref": trial.object_ref,
            "seed": trial.seed,
            "condition": trial.condition,
            "success": not hit or trial.seed % 2 == 0,
            "first_attempt_success": not hit,
            "attempts": [{}] if not hit else [{}, {}],
            "grasp_success": True,
            "place_success": True,
            "failure_reason": None if not hit or trial.seed % 2 == 0 else "object not lifted",
            "timings_s": {"total_wall": 1.0},
            "limits": None,
            "score": {"unwanted_contacts": [], "place_error_mm": 1.0, "grasp_offset_true_mm": 1.0},
        }

    monkeypatch.setattr(trial, "run_trial", fake)
    settings = load_settings()
    conditions = parse_conditions("none,nudge", settings.faults)
    trials = trial_plan.trials_for(["a", "b"], 2, first_seed=0, conditions=conditions)
    assert len(trials) == 8 and {t.key for t in trials} >= {"none__a_0", "nudge__b_1"}
    summary = bench.run_bench(settings, trials, tmp_path / "out", workers=1)
    clean, nudged = summary["conditions"]["none"], summary["conditions"]["nudge"]
    assert (clean["trials"], clean["success"], clean["first_attempt_success"], clean["attempts"]) == (4, 4, 4, 4)
    assert (nudged["trials"], nudged["success"], nudged["first_attempt_success"], nudged["attempts"]) == (4, 2, 0, 8)
    table = summary_module.format_summary(summary)
    assert "nudge" in table and "first" in table
    # Each condition's trial files are its own; a resume finds them all.
    stored = json.loads((tmp_path / "out" / "trials" / "nudge__a_1.json").read_text())
    assert stored["condition"] == "nudge"
    again = bench.run_bench(settings, trials, tmp_path / "out", workers=1, resume=True)
    assert again["conditions"] == summary["conditions"]


def test_a_grid_over_any_setting_is_validated_value_by_value():
    settings = load_settings()
    cs = parse_grid("detector.grade_deg=1,2,5", settings)
    assert [c.name for c in cs] == ["detector.grade_deg=1", "detector.grade_deg=2", "detector.grade_deg=5"]
    assert cs[2].overrides == (("detector.grade_deg", 5.0),)
    assert [c.name for c in parse_grid("detector.grade_deg=+2.50,1e1", settings)] == [
        "detector.grade_deg=2.5",
        "detector.grade_deg=10",
    ]
    assert parse_grid("perception.table_plane=known", settings)[0].overrides == (("perception.table_plane", "known"),)
    for spec, fragment in [
        ("detector.grade_deg", "KEY=V1,V2"),
        ("detector.grade_deg=", "KEY=V1,V2"),
        ("detector.grade_deg=1,,2", "empty value"),
        ("detector.grade_deg=0.01", "grade_deg"),
        ("detector.no_such_key=1", "no setting"),
        ("detector.grade_deg=1,1", "given before"),
        ("detector.grade_deg=5,+5", "given before"),  # one value as parsed: one trial file
        ("detector.grade_deg=5,5.0", "given before"),
    ]:
        with pytest.raises(InputError, match=fragment):
            parse_grid(spec, settings)


def test_a_grid_trial_runs_with_its_value(tmp_path, monkeypatch):
    seen = []

    def fake(data, trial):
        seen.append((trial.condition, data["detector"]["grade_deg"]))
        raise RuntimeError("stop here")  # recorded as a failed trial; the value is what matters

    monkeypatch.setattr(trial, "run_trial", fake)
    settings = load_settings()
    trials = trial_plan.trials_for(["a"], 1, conditions=parse_grid("detector.grade_deg=2,10", settings))
    report = trial.run_trial_safely(settings.model_dump(mode="json"), trials[1])
    assert seen == [("detector.grade_deg=10", 10.0)] and report["success"] is False
    assert settings.detector.grade_deg == 5  # the settings themselves untouched


def test_a_grid_over_robots_names_each_spec_and_refuses_an_unknown_one():
    settings = load_settings()
    conditions = parse_grid("robot=panda,ur5,xarm7", settings)
    assert [c.name for c in conditions] == ["robot=panda", "robot=ur5", "robot=xarm7"]
    assert [dict(c.overrides)["robot.description"] for c in conditions] == [
        "robots/panda.yaml",
        "robots/ur5.yaml",
        "robots/xarm7.yaml",
    ]
    with pytest.raises(InputError, match="unknown robot 'ur9'"):
        parse_grid("robot=panda,ur9", settings)
    with pytest.raises(InputError, match="given twice"):
        parse_grid("robot=ur5,ur5", settings)


def test_the_bench_page_names_the_robots():
    from pathlib import Path

    from pipeline.runs.pages import bench_page

    items = [("a_0", {"robot": {"name": "ur5"}}), ("a_1", {"robot": {"name": "panda"}}), ("a_2", {})]
    assert "robots: panda, ur5" in bench_page._header(items, {}, Path("/tmp/x"), "trials")
    assert "robot: ur5" in bench_page._header(items[:1], {}, Path("/tmp/x"), "trials")
