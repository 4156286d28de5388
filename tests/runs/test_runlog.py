"""Run folders (UTC stamp, object, seed; unique), report.json (strict JSON with the report's keys,
written atomically), package versions and the trajectory plot, on a synthetic cycle (no physics)."""

from __future__ import annotations

import datetime as dt
import json
import re

import numpy as np
import pytest

from pipeline.frames import make_T
from pipeline.runs import runlog
from pipeline.runs.report import build_report
from pipeline.task.cycle import CycleResult
from pipeline.task.scoring import PlacedPose, score_cycle
from tests.conftest import (
    DOF,
    GRASP_TCP,
    PLACE_XY,
    REPORT_KEYS,
    TABLE_Z,
    cycle_segments,
    execution_log,
    limits,
    synthetic_task,
)

STAMP = re.compile(r"^\d{8}T\d{6}Z$")


def test_utc_stamp_is_sortable_and_filesystem_safe():
    t = dt.datetime(2026, 12, 12, 21, 4, 55, tzinfo=dt.timezone.utc)
    assert runlog.utc_stamp(t) == "20261212T210455Z"
    later = [runlog.utc_stamp(t + dt.timedelta(seconds=s)) for s in (1, 60, 86400)]
    assert [runlog.utc_stamp(t), *later] == sorted([runlog.utc_stamp(t), *later])
    now = runlog.utc_stamp()
    assert STAMP.match(now)
    parsed = dt.datetime.strptime(now, "%Y%m%dT%H%M%SZ").replace(tzinfo=dt.timezone.utc)
    assert abs((dt.datetime.now(dt.timezone.utc) - parsed).total_seconds()) < 5  # UTC, not local time


def test_run_dir_is_stamp_object_seed_and_created(tmp_path):
    path = runlog.run_dir("pliers", 7, tmp_path)
    assert path.is_dir() and path.parent == tmp_path
    stamp, rest = path.name.split("_", 1)
    assert STAMP.match(stamp) and rest == "pliers_7"


@pytest.mark.parametrize(
    "name, safe",
    [
        ("my part/x.stl", "my-part-x.stl"),
        ("scissors_open", "scissors_open"),
        ("/abs/path/../obj", "abs-path-..-obj"),
        ("///", "object"),
        ("", "object"),
    ],
)
def test_run_dir_makes_the_object_name_filesystem_safe(tmp_path, monkeypatch, name, safe):
    monkeypatch.setattr(runlog, "utc_stamp", lambda now=None: "20260101T000000Z")
    path = runlog.run_dir(name, 3, tmp_path)
    assert path.name == f"20260101T000000Z_{safe}_3" and path.parent == tmp_path


def test_runs_in_the_same_second_get_their_own_folders(tmp_path, monkeypatch):
    monkeypatch.setattr(runlog, "utc_stamp", lambda now=None: "20260101T000000Z")
    paths = [runlog.run_dir("pliers", 0, tmp_path) for _ in range(3)]
    assert [p.name for p in paths] == [
        "20260101T000000Z_pliers_0",
        "20260101T000000Z_pliers_0-2",
        "20260101T000000Z_pliers_0-3",
    ]
    assert all(p.is_dir() for p in paths)
    other = runlog.run_dir("pliers", 1, tmp_path)  # another seed is another name, no suffix
    assert other.name == "20260101T000000Z_pliers_1"


def test_two_real_runs_started_at_once_do_not_share_a_folder(tmp_path):
    a, b = runlog.run_dir("pliers", 0, tmp_path), runlog.run_dir("pliers", 0, tmp_path)
    assert a != b and a.is_dir() and b.is_dir()


def test_a_folder_created_by_another_process_meanwhile_is_skipped(tmp_path, monkeypatch):
    monkeypatch.setattr(runlog, "utc_stamp", lambda now=None: "20260101T000000Z")
    real_mkdir = type(tmp_path).mkdir
    raced = []

    def racing_mkdir(self, *args, **kwargs):
        if not raced:  # another process wins the race for this name
            raced.append(self)
            real_mkdir(self)
        return real_mkdir(self, *args, **kwargs)

    monkeypatch.setattr(type(tmp_path), "mkdir", racing_mkdir)
    path = runlog.run_dir("pliers", 0, tmp_path)
    assert path != raced[0] and path.is_dir()


def test_package_versions_name_python_this_package_and_its_installed_requirements():
    import importlib.metadata
    import platform

    v = runlog.package_versions()
    assert v["python"] == platform.python_version()
    assert v[runlog.DISTRIBUTION] == importlib.metadata.version(runlog.DISTRIBUTION)
    required = [
        re.split(r"[\s<>=!~;\[]", r, maxsplit=1)[0]
        for r in importlib.metadata.requires(runlog.DISTRIBUTION) or []
        if "extra ==" not in r
    ]
    assert required and set(required) <= set(v)
    assert "pytest" not in v  # extras are not requirements
    assert v["numpy"] == np.__version__


# --- report.json -----------------------------------------------------------------------------------


def synthetic_result(settings, log=None) -> CycleResult:
    """A scored CycleResult from a synthetic log (no detection pictures, no grasp pose)."""
    task = synthetic_task(settings.task)
    segments, allowed, joints = cycle_segments(), limits(), [f"j{k}" for k in range(DOF)]
    log = log if log is not None else execution_log()
    score = score_cycle(
        log,
        allowed=allowed,
        joint_names=joints,
        task=task,
        table_z=TABLE_Z,
        T_world_tcp_grasp=make_T(t=GRASP_TCP),
        true_centroid_xy=GRASP_TCP[:2],
        final_speed_m_s=0.0,
        placed=PlacedPose(log.obj_pos[-1, :2], 0.0),
    )
    settings = settings.model_copy(update={"task": task})
    return CycleResult(
        object_name="pliers",
        seed=4,
        settings=settings,
        segments=segments,
        allowed=allowed,
        score=score,
        failure_reason=score.failure_reason,
        joint_names=joints,
        timings_s={"plan": 0.125, "execute": 0.5},
    )


def strict_json(text: str):
    """json.loads that refuses NaN and Infinity (not JSON, and refused by most other parsers)."""

    def refuse(name):
        raise ValueError(f"not JSON: {name}")

    return json.loads(text, parse_constant=refuse)


def test_write_report_is_valid_json_with_the_report_keys(settings, tmp_path):
    folder = runlog.run_dir("pliers", 4, tmp_path)
    report = build_report(synthetic_result(settings), folder, wall_s=1.5)
    path = runlog.write_report(folder, report)
    assert path == folder / "report.json" and [p.name for p in folder.iterdir()] == ["report.json"]
    data = strict_json(path.read_text())
    assert REPORT_KEYS <= set(data)
    assert data["success"] is True and data["failure_reason"] is None
    assert (data["object"], data["seed"], data["log_dir"]) == ("pliers", 4, str(folder))
    assert data["timings_s"] == {"plan": 0.125, "execute": 0.5, "total_wall": 1.5}
    assert data["planning_time_s"] == 0.125
    assert data["limits"]["respected"] is True and "velocity_max_ratio" in data["limits"]
    assert "limits" not in data["score"] and data["score"]["success"] is True
    assert [data["config"]["task"]["place_pose"][k] for k in ("x_m", "y_m")] == list(
        PLACE_XY
    )  # the resolved config of this run
    assert data["versions"]["python"]
    # Written again (a re-run into the same folder): replaced, nothing else left.
    runlog.write_report(folder, report | {"seed": 5})
    assert strict_json(path.read_text())["seed"] == 5 and [p.name for p in folder.iterdir()] == ["report.json"]


def test_a_failed_cycle_still_writes_its_report(settings, tmp_path):
    log = execution_log(min_z_end={"hold": TABLE_Z})  # not lifted
    data = json.loads(
        runlog.write_report(tmp_path, build_report(synthetic_result(settings, log), tmp_path, 1.0)).read_text()
    )
    assert data["success"] is False and data["grasp_success"] is False
    assert data["failure_reason"] == "object not lifted"


def test_a_failed_cycles_report_is_strict_json(settings, tmp_path):
    log = execution_log(min_z_end={"hold": TABLE_Z})
    strict_json(runlog.write_report(tmp_path, build_report(synthetic_result(settings, log), tmp_path, 1.0)).read_text())


def test_a_report_that_cannot_be_serialised_leaves_the_previous_one(settings, tmp_path):
    path = runlog.write_report(tmp_path, {"success": True})
    with pytest.raises(TypeError):
        runlog.write_report(tmp_path, {"success": object()})
    assert json.loads(path.read_text()) == {"success": True}
    assert [p.name for p in tmp_path.iterdir()] == ["report.json"]
