"""End-to-end pick-and-place cycles (slow: each steps physics for several simulated seconds)."""

from __future__ import annotations

import copy
import json
import math

import pytest

from pipeline.cli import main
from pipeline.objects.catalog import PAPER_OBJECTS
from pipeline.runs.report import build_report, write_run
from pipeline.settings import load_settings
from pipeline.task.cycle import run_cycle
from tests.conftest import REPORT_KEYS

pytestmark = pytest.mark.slow

RUN_FILES = {"report.json", "camera.png", "binary.png", "grasp.png", "trajectory.svg"}


@pytest.mark.parametrize("name", PAPER_OBJECTS)
def test_paper_object_is_picked_and_placed(name, tmp_path):
    # Three seeded random poses per object; the bench measures the rate (97 % over 100), this
    # checks every object works end to end: at least two of three succeed, every success meets
    # the task's thresholds and limits, and a success writes the whole run folder.
    settings = load_settings()
    results = [run_cycle(settings, name, seed=seed) for seed in (0, 1, 2)]
    wins = [r for r in results if r.success]
    assert len(wins) >= 2, [r.failure_reason for r in results]
    for r in wins:
        s = r.score
        assert s.lift_height_mm >= 50 and s.place_error_mm <= 10 and s.touched_down
        assert s.limits_respected and s.limits["velocity_max_ratio"] <= 1.0 + 1e-6
        assert s.unwanted_contacts == []
    for r in results:
        assert r.score is None or r.score.limits_respected  # failures stay within the limits too
    report = write_run(wins[0], tmp_path, wall_s=1.0)
    assert REPORT_KEYS <= set(report)
    assert {p.name for p in tmp_path.iterdir()} >= RUN_FILES
    assert json.loads((tmp_path / "report.json").read_text())["success"] is True


def test_the_place_sets_the_object_down_at_the_pose_asked(settings):
    """The place turns the section to the asked yaw, sets the object down until the fingers feel
    it (the guarded line cut short, then a stop back at the touch-down and a slow release planned
    from there),
    and the score's errors are the simulator's truth: the pliers' footprint centroid is its centre
    of mass, so its last logged position must give the reported place error."""
    place = {"x_m": 0.42, "y_m": -0.30, "yaw_deg": 30.0}
    s = settings.model_copy(
        update={"task": settings.task.model_copy(update={"place_pose": type(settings.task.place_pose)(**place)})}
    )
    r = run_cycle(s, "pliers", seed=21)
    assert r.success, r.failure_reason
    score, log = r.score, r.log
    assert score.touched_down and log.touchdown_index is not None
    names = [seg.name for seg in log.segments]
    assert names[-6:] == ["set_down", "stop", "release", "leave", "retreat", "home"]
    assert names[names.index("lift") + 1 : names.index("lift") + 3] == ["turn", "hold"]  # the turn at the lift
    assert score.place_turn is not None and not score.place_turn["slipped"]
    assert score.release is not None and not score.release["held_after_release"] and score.release["freed"]
    set_down = log.phase("set_down")
    assert set_down.start <= log.touchdown_index < set_down.end
    assert len(log.segments[names.index("set_down")].t_s) == set_down.end - set_down.start
    truth = math.hypot(log.obj_pos[-1, 0] - place["x_m"], log.obj_pos[-1, 1] - place["y_m"]) * 1000
    assert score.place_error_mm == pytest.approx(truth, abs=0.5)
    assert score.place_error_mm < 5.0 and abs(score.yaw_error_deg) < 2.0
    # The section now points along 30 deg: the object turned by the commanded turn (yaw error) and
    # the tool's yaw at the set-down is the asked one (mod 180, the jaws being alike).
    k = [p.name for p in log.phases].index("set_down")
    tool = math.degrees(log.tcp_yaw_end[k])
    assert math.remainder(tool - place["yaw_deg"], 180.0) == pytest.approx(0.0, abs=0.5)
    assert score.limits_respected  # the stop and the re-planned tail too


def _comparable(report: dict) -> dict:
    out = copy.deepcopy(report)
    out.pop("timings_s")
    out.pop("planning_time_s")
    out["grasp"]["pixel"].pop("time_s")
    out.pop("log_dir")
    for attempt in out["attempts"]:
        attempt.pop("timings_s")
    return out


def test_same_seed_gives_the_same_report():
    settings = load_settings()
    a = build_report(run_cycle(settings, "pliers", seed=3), None, 0.0)
    b = build_report(run_cycle(settings, "pliers", seed=3), None, 0.0)
    assert _comparable(a) == _comparable(b)
    c = build_report(run_cycle(settings, "pliers", seed=4), None, 0.0)
    assert _comparable(c) != _comparable(a)  # the seed does matter


def test_place_target_out_of_reach_is_refused_before_the_cycle(tmp_path, capsys):
    # A place spot the robot cannot reach is a bad configuration (the workspace check), not a
    # failed pick: exit 2 with one line, and no run folder.
    code = main(
        ["run", "--object", "scissors_closed", "--set", "task.place_pose.x_m=2.5", "--out", str(tmp_path), "--json"]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and "cannot reach the place spot" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_run_command_defaults_and_exit_code(tmp_path, capsys):
    code = main(["run", "--out", str(tmp_path), "--json", "--seed", "1"])
    report = json.loads(capsys.readouterr().out)
    assert REPORT_KEYS <= set(report)
    assert code == (0 if report["success"] else 1)
    assert report["object"] == load_settings().objects.name
    assert set(report["timings_s"]) >= {"setup", "capture", "detect", "locate", "plan", "execute", "score"}


def test_bench_writes_trials_and_resumes(tmp_path, capsys):
    out = tmp_path / "b"
    args = ["bench", "--objects", "pliers", "--trials", "2", "--workers", "1", "--out", str(out), "--json"]
    assert main(args) in (0, 1)
    first = json.loads(capsys.readouterr().out)
    assert first["overall"]["trials"] == 2
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "trials").iterdir()}
    assert main(args) == 2  # refuses to overwrite without --resume
    capsys.readouterr()
    assert main(args + ["--resume", "--trials", "3"]) in (0, 1)
    again = json.loads(capsys.readouterr().out)
    assert again["overall"]["trials"] == 3
    for name, ns in stamps.items():  # finished trials are not run again
        assert (out / "trials" / name).stat().st_mtime_ns == ns


def _first_primitive(predicate) -> str:
    """The name of the first generated primitive (seed order) that ``predicate(spec)`` accepts."""
    from pipeline.objects.primitives import colour_class, generate

    for seed in range(500):
        spec = generate(seed)
        if predicate(spec, colour_class(spec.rgba)):
            return f"primitive_{seed}"
    raise AssertionError("no such primitive in the first 500 seeds")


@pytest.mark.parametrize(
    "what, predicate",
    [
        ("a lying box", lambda s, c: s.kind == "box" and s.pose == "lying" and c != "white"),
        ("a lying cylinder", lambda s, c: s.kind == "cylinder" and s.pose == "lying"),
        ("a white object", lambda s, c: c == "white" and s.kind == "box"),
    ],
)
def test_generated_primitive_is_picked_and_placed(what, predicate):
    """Objects the paper never saw: the depth mask, the edges' step 10 and the height rule at work."""
    name = _first_primitive(predicate)
    settings = load_settings()
    # Any of three seeds: the first lying box is a 7 mm plate held by its edges, and its seeds 0 and 1
    # swing out of the pads in the transport (its seeds 0-9: 8 of 10 placed).
    results = [run_cycle(settings, name, seed=seed) for seed in (0, 1, 2)]
    assert any(r.success for r in results), (what, name, [r.failure_reason for r in results])
    for r in results:
        if r.success:
            assert r.grasp.object_height_m > 0.0
            assert r.score.limits_respected and r.score.unwanted_contacts == []


def test_the_paper_object_on_a_green_table_under_dim_light_is_picked():
    """The paper's step 3 alone calls the whole image object here; the depth mask does not care."""
    settings = load_settings(overrides=["scene.table_rgba=[0.2, 0.55, 0.25, 1.0]", "scene.light_ambient=0.3"])
    r = run_cycle(settings, "pliers", seed=3)
    assert r.success, r.failure_reason


@pytest.mark.parametrize("robot", ["ur5", "xarm7", "so101"])
def test_each_arm_picks_and_places_end_to_end(robot, tmp_path):
    # One short cycle per shipped arm (the Panda's are above): the cell (the SO-101's own, from its
    # spec), the arm's own gripper, and the report names the robot.
    settings = load_settings(overrides=[f"robot.description=robots/{robot}.yaml"])
    r = run_cycle(settings, "pliers", seed=4)
    assert r.success, r.failure_reason
    s = r.score
    assert s.place_error_mm <= 10 and s.limits_respected and s.unwanted_contacts == []
    report = write_run(r, tmp_path, wall_s=1.0)
    assert report["robot"]["name"] == robot
