"""A bench (and a run) that no trial can outwait or outlive: deadlines kept from outside, workers that die
with it, SIGTERM taken as Ctrl-C, a plan of millions that starts at once (real processes)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pipeline.runs.trial import Trial
from pipeline.runs.trial_plan import trials_for

pytestmark = pytest.mark.slow

HANGS_IN_C = """
import hashlib, signal

def detect(rgb, depth_m, mask):
    signal.signal(signal.SIGALRM, signal.SIG_IGN)  # and no alarm can stop the loop below
    hashlib.pbkdf2_hmac("sha256", b"x", b"y", 2**31 - 1)
    return []
"""


def _bench(out: Path, *extra: str) -> subprocess.Popen:
    command = [sys.executable, "-m", "pipeline", "bench", "--out", str(out), "--first-seed", "29000", *extra]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(predicate, limit_s: float = 120.0) -> bool:
    """Poll ``predicate`` until it holds or ``limit_s`` passes (a guard against a hang, not a timing)."""
    end = time.monotonic() + limit_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.1)
    return False


def _children(pid: int) -> list[int]:
    out: list[int] = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        out += [int(c) for c in (task / "children").read_text().split()]
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_a_detector_looping_in_c_past_every_alarm_is_stopped_from_outside(tmp_path):
    detector = tmp_path / "hang.py"
    detector.write_text(HANGS_IN_C)
    out = tmp_path / "bench"
    p = _bench(
        out,
        "--objects",
        "pliers",
        "--trials",
        "2",
        "--workers",
        "2",
        "--json",
        "--min-success",
        "1",
        "--set",
        f"task.detector={detector}:detect",
        "--set",
        "task.detector_timeout_s=0.5",
        "--set",
        "task.trial_timeout_s=8",
    )
    stdout, stderr = p.communicate(timeout=300)
    assert p.returncode == 1, stderr  # both trials failed: below --min-success
    summary = json.loads(stdout)
    assert summary["overall"]["trials"] == 2 and summary["overall"]["success"] == 0
    for f in (out / "trials").glob("*.json"):
        report = json.loads(f.read_text())
        assert report["failure_reason"].startswith("timed out: still running after 8 s"), report["failure_reason"]
        assert "lost" not in report  # a verdict: a resume does not run it again


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc for the workers")
def test_workers_die_with_a_bench_killed_by_sigkill(tmp_path):
    p = _bench(tmp_path / "bench", "--objects", "pliers,scalpel", "--trials", "20", "--workers", "2")
    try:
        assert _wait_for(lambda: len(_children(p.pid)) >= 2), "the bench never started its workers"
        workers = _children(p.pid)
        os.kill(p.pid, signal.SIGKILL)
        p.wait(timeout=30)
        assert _wait_for(lambda: not any(_alive(w) for w in workers), 30.0), "a worker outlived its bench"
    finally:
        if p.poll() is None:
            p.kill()


def test_sigterm_stops_a_bench_as_ctrl_c_does_with_its_summary_and_a_message(tmp_path):
    out = tmp_path / "bench"
    p = _bench(out, "--objects", "pliers", "--trials", "20", "--workers", "1")
    try:
        assert _wait_for(lambda: any((out / "trials").glob("*.json")) if (out / "trials").exists() else False)
        p.send_signal(signal.SIGTERM)
        _, stderr = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, stderr
    assert "interrupted:" in stderr and "--resume" in stderr and "Traceback" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["overall"]["trials"] >= 1
    assert (out / "report.html").is_file()


def test_a_plan_of_ten_million_trials_is_made_as_it_is_run(settings, tmp_path, fake_runner, monkeypatch):
    # Nothing is listed or looked up on disk ahead of the trials: the first trial runs after one
    # look at its own file, and the summary reads only the files that are there.
    from pipeline.runs import bench

    plan = trials_for(["a", "b"], 5_000_000, first_seed=3)
    assert len(plan) == 10_000_000 and plan[9_999_999] == Trial("b", 5_000_002)
    looked: list[str] = []
    real = bench.load_trial
    monkeypatch.setattr(bench, "load_trial", lambda path, t, cap: looked.append(path.name) or real(path, t, cap))

    def stop_after_two(done: int, total: int) -> None:
        if done >= 2:
            raise KeyboardInterrupt

    with pytest.raises(bench.BenchInterrupted) as stopped:
        bench.run_bench(settings, plan, tmp_path / "out", workers=1, progress=stop_after_two)
    summary = stopped.value.summary
    assert summary["trials_planned"] == 10_000_000 and summary["overall"]["trials"] == 2
    assert len(fake_runner.calls) <= 3 and len(looked) <= 4


def test_one_file_name_for_two_trials_is_refused_at_the_start(tmp_path):
    from pipeline.errors import InputError

    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    one, two = str(tmp_path / "a" / "part.urdf"), str(tmp_path / "b" / "part.urdf")
    assert len({t.key for t in trials_for([one, two], 1)}) == 2  # same name, two folders: two objects
    with pytest.raises(InputError, match="given twice"):
        trials_for(["pliers", "pliers"], 1)
    with pytest.raises(InputError, match="same file"):
        trials_for([one, str(tmp_path / "a" / ".." / "a" / "part.urdf")], 1)


def test_a_single_run_is_not_outwaited_either_and_a_detectors_exit_is_its_failure(tmp_path):
    hang, leave = tmp_path / "hang.py", tmp_path / "leave.py"
    hang.write_text(HANGS_IN_C)
    leave.write_text("def detect(rgb, depth_m, mask):\n    raise SystemExit(0)\n")
    base = [sys.executable, "-m", "pipeline", "run", "--seed", "29001", "--set", "task.detector_timeout_s=0.5"]
    stuck = subprocess.run(
        [
            *base,
            "--set",
            f"task.detector={hang}:detect",
            "--set",
            "task.trial_timeout_s=5",
            "--out",
            str(tmp_path / "a"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert stuck.returncode == 1 and "took more than 5 s (task.trial_timeout_s)" in stuck.stderr
    assert "Traceback" not in stuck.stderr
    left = subprocess.run(
        [*base, "--set", f"task.detector={leave}:detect", "--json", "--out", str(tmp_path / "b")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert left.returncode == 1, left.stderr  # a failed cycle, reported: not exit 0 with nothing
    report = json.loads(left.stdout)
    assert report["failure_reason"].startswith("detector: raised SystemExit")
    assert (tmp_path / "b").is_dir()
