"""Benches that survive their trials: a trial that raises, a worker killed by the OS, Ctrl-C, corrupt
trial files, a configuration that changed between a bench and its resume, and the worker cap.

Most use the fake cycle runner (tests/runs/conftest.py); the end-to-end ones run real pick cycles
of the pliers in ``pickdemo bench`` subprocesses."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pipeline.runs.bench import run_bench
from pipeline.runs.trial import Trial
from pipeline.runs.trial_plan import trials_for


def trial_files(out):
    """The trial reports (not their pictures, ``<key>.png``)."""
    return sorted(p.name for p in (out / "trials").iterdir() if p.suffix != ".png")


def per_trial(out):
    """``{file: (success, failure_reason)}`` for every trial file."""
    return {
        p.name: (r["success"], r["failure_reason"])
        for p in sorted((out / "trials").glob("*.json"))
        for r in [json.loads(p.read_text())]
    }


def counts(summary):
    """The summary without its wall times and run details (these differ between equal benches)."""

    def block(b):
        return {k: v for k, v in b.items() if k != "median_wall_s"}

    return {"overall": block(summary["overall"]), "objects": {o: block(b) for o, b in summary["objects"].items()}}


# --- a trial that raises ---------------------------------------------------------------------------


def test_a_trial_that_raises_is_recorded_and_the_bench_goes_on(settings, tmp_path, fake_runner):
    from pipeline.runs.summary import format_summary

    fake_runner.fail_on.add("a_1")
    out = tmp_path / "bench"
    summary = run_bench(settings, trials_for(["a", "b"], 3), out, workers=2)
    assert len(trial_files(out)) == 6
    failed = json.loads((out / "trials" / "a_1.json").read_text())
    assert failed["success"] is False and failed["failure_reason"] == "error: RuntimeError: crash in a_1"
    assert failed["object"] == "a" and failed["seed"] == 1 and "RuntimeError" in failed["traceback"]
    assert summary["overall"]["trials"] == 6
    assert summary["objects"]["a"]["failure_reasons"] == {"error: RuntimeError: crash in a_#": 1}
    assert "error: RuntimeError" in format_summary(summary)
    fake_runner.clear()  # a recorded failure is a result: resume does not run it again
    assert run_bench(settings, trials_for(["a", "b"], 3), out, workers=2, resume=True)["overall"]["trials"] == 6
    assert fake_runner.calls == []


def test_an_object_too_large_for_the_scene_is_a_failed_trial_not_a_fatal_error(settings, tmp_path):
    """A real cycle (no fake runner): the scene refuses the object with InputError inside the worker."""
    urdf = tmp_path / "slab.urdf"
    urdf.write_text(
        '<robot name="slab"><link name="base"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
        '<collision><geometry><box size="2 2 0.02"/></geometry></collision></link></robot>'
    )
    out = tmp_path / "bench"
    summary = run_bench(settings, [Trial(str(urdf), 0)], out, workers=1)
    report = json.loads((out / "trials" / f"{Trial(str(urdf), 0).key}.json").read_text())
    assert report["success"] is False and report["failure_reason"].startswith("error: InputError: ")
    assert summary["overall"]["trials"] == 1 and summary["overall"]["success"] == 0


# --- a worker killed by the OS ---------------------------------------------------------------------


def test_a_killed_worker_loses_nothing_and_its_trial_runs_again(settings, tmp_path, fake_runner):
    trials = trials_for(["a", "b"], 3)
    reference = run_bench(settings, trials, tmp_path / "ref", workers=2)
    fake_runner.clear()
    fake_runner.kill_once.add("b_1")
    out = tmp_path / "bench"
    summary = run_bench(settings, trials, out, workers=2)
    assert fake_runner.calls.count(Trial("b", 1)) == 2  # killed once, then run again
    assert per_trial(out) == per_trial(tmp_path / "ref")
    assert counts(summary) == counts(reference)


def test_a_trial_that_kills_its_worker_twice_is_a_failure(settings, tmp_path, fake_runner):
    fake_runner.kill_always.add("a_1")
    out = tmp_path / "bench"
    summary = run_bench(settings, trials_for(["a"], 3), out, workers=2)
    assert fake_runner.calls.count(Trial("a", 1)) == 2
    assert per_trial(out)["a_1.json"] == (False, "worker died twice: killed by SIGKILL")
    assert per_trial(out)["a_0.json"] == (True, None) and summary["overall"]["trials"] == 3
    # Lost with its worker, it has no verdict: a resume runs it again (and only it).
    fake_runner.kill_always.clear()
    fake_runner.clear()
    notes: list[str] = []
    run_bench(settings, trials_for(["a"], 3), out, workers=2, resume=True, notify=notes.append)
    assert (
        fake_runner.calls == [Trial("a", 1)] and per_trial(out)["a_1.json"][1] != "worker died twice: killed by SIGKILL"
    )
    assert any("lost with their worker or node" in n for n in notes)


# --- corrupt trial files and the recorded configuration ---------------------------------------------


def test_resume_runs_corrupt_trial_files_again(settings, tmp_path, fake_runner):
    trials = trials_for(["a", "b"], 3)
    out = tmp_path / "bench"
    reference = run_bench(settings, trials, out, workers=1)
    d = out / "trials"
    d.joinpath("a_0.json").write_text("not json")
    d.joinpath("a_1.json").write_text(d.joinpath("a_1.json").read_text()[:40])  # truncated
    d.joinpath("b_0.json").write_text("{}")
    r = json.loads(d.joinpath("b_1.json").read_text())
    del r["timings_s"]
    d.joinpath("b_1.json").write_text(json.dumps(r))  # a required key missing
    d.joinpath("a_2.json").write_text(d.joinpath("b_2.json").read_text())  # another object's report
    d.joinpath(".a_0.json.x1y2.json").write_text("{")  # a temporary file a killed bench left
    fake_runner.clear()
    notes = []
    summary = run_bench(settings, trials, out, workers=2, resume=True, notify=notes.append)
    assert sorted(fake_runner.calls, key=lambda t: t.key) == [
        Trial("a", 0),
        Trial("a", 1),
        Trial("a", 2),
        Trial("b", 0),
        Trial("b", 1),
    ]
    assert counts(summary) == counts(reference)
    assert len(notes) == 1 and "5 unreadable or mismatched" in notes[0]
    assert trial_files(out) == ["a_0.json", "a_1.json", "a_2.json", "b_0.json", "b_1.json", "b_2.json"]


def _bench_cli(out, *extra):
    return ["bench", "--objects", "pliers", "--trials", "2", "--workers", "1", "--out", str(out), "--json", *extra]


def test_resume_refuses_another_configuration_unless_forced(tmp_path, fake_runner, capsys):
    from pipeline.cli import main

    out = tmp_path / "bench"
    assert main(_bench_cli(out)) in (0, 1)
    capsys.readouterr()
    fake_runner.clear()
    other = ["--set", "scene.light_ambient=0.3", "--trials", "3", "--resume"]
    assert main(_bench_cli(out, *other)) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and len(cap.err.strip().splitlines()) == 1 and "Traceback" not in cap.err
    assert "scene.light_ambient: 0.6 -> 0.3" in cap.err and "--force" in cap.err
    assert fake_runner.calls == []  # nothing ran

    assert main(_bench_cli(out, *other, "--force")) in (0, 1)
    cap = capsys.readouterr()
    assert json.loads(cap.out)["overall"]["trials"] == 3 and fake_runner.calls == [Trial("pliers", 2)]
    assert "scene.light_ambient: 0.6 -> 0.3" in cap.err and "--force" in cap.err
    config = json.loads((out / "config.json").read_text())
    assert config["config"]["scene"]["light_ambient"] == 0.3
    assert config["replaced_config"]["scene"]["light_ambient"] == 0.6

    # the same configuration again (now the recorded one), more seeds: accepted without --force
    assert main(_bench_cli(out, "--set", "scene.light_ambient=0.3", "--trials", "4", "--resume")) in (0, 1)
    assert json.loads(capsys.readouterr().out)["overall"]["trials"] == 4


def test_resume_without_a_readable_config_record_is_refused(settings, tmp_path, fake_runner):
    from pipeline.errors import InputError

    out = tmp_path / "bench"
    run_bench(settings, trials_for(["a"], 1), out, workers=1)
    (out / "config.json").write_text("{")
    with pytest.raises(InputError, match=r"config.json: not valid JSON"):
        run_bench(settings, trials_for(["a"], 2), out, workers=1, resume=True)
    assert run_bench(settings, trials_for(["a"], 2), out, workers=1, resume=True, force=True)["overall"]["trials"] == 2


# --- the worker cap ----------------------------------------------------------------------------------


def test_workers_are_capped_at_the_trials_to_run(settings, tmp_path, fake_runner, monkeypatch, capsys):
    from pipeline.cli import main
    from pipeline.runs import workers

    started = []
    real = workers._Worker.__init__

    def counting(self, *args):
        started.append(1)
        real(self, *args)

    monkeypatch.setattr(workers._Worker, "__init__", counting)
    out = tmp_path / "bench"
    assert run_bench(settings, trials_for(["a"], 2), out, workers=1000)["workers"] == 2
    assert len(started) == 2
    started.clear()
    summary = run_bench(settings, trials_for(["a"], 3), out, workers=1000, resume=True)
    assert summary["workers"] == 1 and len(started) == 1  # one trial left to run

    assert main(["bench", "--help"]) == 0
    assert "never more than the trials still to run" in " ".join(capsys.readouterr().out.split())


# --- end to end: real cycles, a SIGKILLed worker and Ctrl-C, then --resume ---------------------------

PICKDEMO = [sys.executable, "-m", "pipeline"]
E2E_TRIALS = ["--objects", "pliers", "--trials", "6", "--first-seed", "40", "--workers", "2", "--json"]


def _children(pid: int) -> list[int]:
    try:
        return [int(p) for p in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def _wait_for(predicate, timeout: float, proc: subprocess.Popen) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        assert proc.poll() is None, "the bench ended too early"
        assert time.monotonic() < end, "timed out"
        time.sleep(0.02)


@pytest.mark.slow
def test_a_killed_worker_and_ctrl_c_lose_no_finished_trial_and_resume_gives_the_same_summary(tmp_path):
    ref, out = tmp_path / "ref", tmp_path / "bench"
    cwd = Path(__file__).resolve().parents[2]
    done = subprocess.run([*PICKDEMO, "bench", *E2E_TRIALS, "--out", str(ref)], cwd=cwd, capture_output=True, text=True)
    assert done.returncode in (0, 1), done.stderr
    reference = json.loads(done.stdout)

    proc = subprocess.Popen(
        [*PICKDEMO, "bench", *E2E_TRIALS, "--out", str(out)],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        n_files = lambda: len(list((out / "trials").glob("*.json")))  # noqa: E731
        _wait_for(lambda: n_files() >= 1 and len(_children(proc.pid)) == 2, 120, proc)
        os.kill(_children(proc.pid)[0], signal.SIGKILL)  # a worker, holding a trial
        kept = set(trial_files(out))
        _wait_for(lambda: n_files() >= len(kept) + 1, 120, proc)  # the bench goes on
        assert n_files() < 6, "finished before Ctrl-C: use more trials"
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=10)
        elapsed = time.monotonic() - t0
    finally:
        proc.kill()
    assert proc.returncode == 130 and elapsed < 2.0, (proc.returncode, elapsed, stderr)  # report.html included
    assert kept <= set(trial_files(out))  # no finished trial lost
    partial = json.loads(stdout)  # exactly one JSON object
    assert partial["interrupted"] is True and partial["overall"]["trials"] == len(trial_files(out)) < 6
    assert json.loads((out / "summary.json").read_text()) == partial
    assert [line for line in stderr.splitlines() if "interrupted" in line] == [stderr.strip().splitlines()[-1]]
    assert sorted(p.name for p in out.rglob(".*")) == []  # no temporary files
    assert _children(proc.pid) == []
    page = (out / "report.html").read_text()  # the partial results at a glance
    assert "INTERRUPTED" in page and page.count('id="t-') == len(trial_files(out))
    assert len((out / "trials.csv").read_text().splitlines()) == 1 + len(trial_files(out))

    finished = set(trial_files(out))
    resumed = subprocess.run(
        [*PICKDEMO, "bench", *E2E_TRIALS, "--out", str(out), "--resume"], cwd=cwd, capture_output=True, text=True
    )
    assert resumed.returncode in (0, 1), resumed.stderr
    summary = json.loads(resumed.stdout)
    assert summary["interrupted"] is False and summary["workers"] == min(2, 6 - len(finished))
    assert per_trial(out) == per_trial(ref)  # the killed worker's trial ran again, with the same result
    page = (out / "report.html").read_text()
    assert "INTERRUPTED" not in page and page.count('id="t-') == 6
    assert sorted(p.name for p in (out / "trials").glob("*.png")) == [f"pliers_{s}.png" for s in range(40, 46)]
    assert counts(summary) == counts(reference)


def test_resume_does_not_compare_the_report_settings(settings, tmp_path, fake_runner):
    """``report.*`` only shapes report.html: a resume with other caps goes on without --force."""
    out = tmp_path / "bench"
    run_bench(settings, trials_for(["a"], 2), out, workers=1)
    other = settings.model_copy(update={"report": settings.report.model_copy(update={"gallery_successes_max": 1})})
    assert other.report.gallery_successes_max == 1
    summary = run_bench(other, trials_for(["a"], 3), out, workers=1, resume=True)
    assert summary["overall"]["trials"] == 3
    page = (out / "report.html").read_text()
    assert "and 1 of 2 successful trials" in page  # the new cap (seeds 0 and 2 succeed)
