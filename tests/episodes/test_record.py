"""``pickdemo record``: one expert episode recorded end to end and read back; bad input exits 2."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pipeline.cli import main
from pipeline.episodes.lerobot_reader import read_episode, read_info

pytestmark = pytest.mark.slow


def test_one_episode_records_states_actions_and_both_cameras(tmp_path, capsys):
    out = tmp_path / "ds"
    code = main(
        ["record", "--objects", "pliers", "--episodes", "1", "--first-seed", "27000", "--out", str(out), "--json"]
        + ["--set", "record.image_size_px=64"]
    )
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["successes"] == 1 and summary["kept"] == 1 and summary["frames"] > 60
    assert summary["failure_reasons"] == {} and summary["errors"] == []
    info = read_info(out)
    assert info["robot_type"] == "panda" and info["fps"] == 30
    assert info["features"]["observation.state"]["names"][-1] == "gripper.pos"
    ep = read_episode(out, 0)
    assert ep.task == "pick the pliers and place it on the marker"
    assert ep.row["pickdemo/success"] is True and ep.row["pickdemo/place_error_mm"] < 10.0
    # The action leads the state: the controllers' targets, then where the joints got to.
    lag = np.abs(ep.action[:, :-1] - ep.state[:, :-1]).max(axis=1)
    assert lag.max() < 5.0 and lag.max() > 0.01
    # The gripper: commanded open (about 100 %) at the start, closed (0) while gripping.
    assert ep.action[0, -1] > 50.0 and ep.action[:, -1].min() == 0.0
    assert ep.state[:, -1].min() > 0.0  # the pads stop on the object
    for key in ("observation.images.top", "observation.images.wrist"):
        assert ep.frames[key].shape == (len(ep.state), 64, 64, 3)
        assert ep.frames[key].std() > 5.0  # a picture, not a blank


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--cameras", "top,nose"], "--cameras"),
        (["--episodes", "0"], "--episodes"),
        (["--objects", "no-such-object-xyz"], "no-such-object-xyz"),
        (["--fps", "29.5"], "whole number"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, needle):
    code = main(["record", "--out", str(tmp_path / "ds"), "--episodes", "1", *argv])
    err = capsys.readouterr().err
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "ds").exists()


def test_an_existing_out_is_refused_before_any_episode(tmp_path, capsys):
    (tmp_path / "ds").mkdir()
    assert main(["record", "--out", str(tmp_path / "ds"), "--episodes", "1"]) == 2
    assert "already exists" in capsys.readouterr().err


def test_an_independent_reader_passes_the_dataset(tmp_path):
    # lerobot-doctor (its own reader of the published v3.0 format, pure Python): no check fails.
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    doctor = shutil.which("lerobot-doctor") or str(Path(sys.executable).with_name("lerobot-doctor"))
    out = tmp_path / "ds"
    args = ["record", "--objects", "pliers,scalpel", "--episodes", "2", "--first-seed", "27000", "--out", str(out)]
    assert main([*args, "--set", "record.image_size_px=64"]) == 0
    done = subprocess.run(
        [doctor, "check", str(out), "--json", "--fail-on", "fail"], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    report = json.loads(done.stdout[done.stdout.index("{") :])
    assert report["codebase_version"] == "v3.0" and report["total_episodes"] == 2
    assert report["overall_severity"] in ("PASS", "WARN")
    failed = [c["name"] for c in report["checks"] if c["severity"] not in ("PASS", "WARN")]
    assert not failed, failed


def test_two_workers_record_what_one_does_in_seed_order(tmp_path):
    import pyarrow.parquet as pq

    tables = []
    for workers in (1, 2):
        out = tmp_path / f"w{workers}"
        argv = ["record", "--objects", "pliers,scalpel", "--episodes", "2", "--first-seed", "27000"]
        argv += ["--workers", str(workers), "--out", str(out), "--set", "record.image_size_px=32"]
        assert main(argv) == 0
        tables.append(pq.read_table(out / "data" / "chunk-000" / "file-000.parquet"))
        seeds = pq.read_table(out / "meta" / "episodes" / "chunk-000" / "file-000.parquet").column("pickdemo/seed")
        assert seeds.to_pylist() == [27000, 27001]
    assert tables[0].equals(tables[1])


def test_a_failed_episode_is_kept_only_when_asked_and_its_reason_counted(tmp_path, capsys):
    # A 0.1 mm tolerance: the place the cell scores fails, the episode is recorded all the same.
    argv = ["record", "--objects", "pliers", "--episodes", "1", "--first-seed", "27000", "--json"]
    argv += ["--set", "record.image_size_px=32", "--set", "task.place_tolerance_m=0.0001"]
    assert main([*argv, "--out", str(tmp_path / "dropped")]) == 2
    assert "no episode to write" in capsys.readouterr().err and not (tmp_path / "dropped").exists()
    assert main([*argv, "--out", str(tmp_path / "kept"), "--keep-failures"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["successes"] == 0 and summary["kept"] == 1
    assert summary["failure_reasons"] == {"placed # mm from the target": 1}
    assert read_episode(tmp_path / "kept", 0).row["pickdemo/success"] is False
