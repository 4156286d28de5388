"""The Ray backend: the submission loop (with fakes), the staging of user files, the address checks,
and benches on a two-node Ray cluster on this machine (``ray.cluster_utils.Cluster``, one CPU per
node, every node on 127.0.0.1): the same results as the local backend trial by trial, a user's URDF
and meshes shipped, a trial that raises or kills its worker recorded, the in-flight bound, Ctrl-C.

The cluster tests share one cluster (module scope, one xdist group). Runners defined inside a test
are pickled by value, so the cluster's workers, which import only the shipped package, can run them.
"""

from __future__ import annotations

import os

os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # before ray is imported: every node on 127.0.0.1

import json
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pipeline.errors import InputError
from pipeline.runs import ray_backend
from pipeline.runs.bench import BenchInterrupted, run_bench
from pipeline.runs.ray_backend import RayOptions, check_reachable, stream
from pipeline.runs.shipping import PACKAGE, stage_user_files
from pipeline.runs.trial import Trial
from pipeline.runs.trial_plan import trials_for
from tools.scaling import comparable, loopback_cluster

REPO = Path(__file__).resolve().parents[2]
# The fields the summary reads, for fake runners (a plain dict: a runner pickled by value for the
# cluster's workers carries it along; a module-level helper function would be pickled by reference).
FAKE_REPORT = {
    "success": True,
    "grasp_success": True,
    "place_success": True,
    "failure_reason": None,
    "limits": {"respected": True},
    "score": {"unwanted_contacts": [], "place_error_mm": 1.0, "grasp_offset_true_mm": 1.0},
}
COMPARED = ("success", "failure_reason", "attempts", "grasp", "object", "object_ref", "seed", "condition")
"""Trial report fields that must be equal between backends (not timings)."""


# --- the submission loop, with fakes ------------------------------------------------------------------


class FakeTasks:
    """Handles are trial keys; ``wait`` finishes the oldest ``batch`` tasks out."""

    def __init__(self, batch: int = 1) -> None:
        self.batch = batch
        self.out: list[str] = []
        self.submitted: list[str] = []
        self.max_out = 0
        self.cancelled: list[str] = []
        self.out_when_yielded: list[int] = []

    def submit(self, trial: Trial) -> str:
        self.out.append(trial.key)
        self.submitted.append(trial.key)
        self.max_out = max(self.max_out, len(self.out))
        return trial.key

    def wait(self, handles: list[str]) -> list[str]:
        assert sorted(handles) == sorted(self.out)
        done, self.out = self.out[: self.batch], self.out[self.batch :]
        return done

    def collect(self, trial: Trial, handle: str) -> dict:
        return {"key": handle}

    def cancel(self, handles: list[str]) -> None:
        self.cancelled.extend(handles)


def test_stream_keeps_at_most_in_flight_tasks_out_and_yields_every_trial():
    todo = trials_for(["a", "b"], 50)
    fake = FakeTasks(batch=2)
    got = []
    for trial, report in stream(todo, 3, fake.submit, fake.wait, fake.collect, fake.cancel):
        got.append((trial.key, report["key"]))
        fake.out_when_yielded.append(len(fake.out))
    assert [k for k, _ in got] == [t.key for t in todo] and all(k == r for k, r in got)
    assert fake.max_out == 3 and fake.submitted == [t.key for t in todo]
    # replacements are out before a result is handed on (no CPU idles while the driver writes files)
    assert fake.out_when_yielded[:10] == [3] * 10
    assert fake.cancelled == []


def test_stream_waits_again_when_nothing_finished_and_cancels_what_is_out_when_stopped():
    todo = trials_for(["a"], 10)
    fake = FakeTasks()
    idle = iter([[], []])
    wait = lambda handles: next(idle, None) or fake.wait(handles)  # noqa: E731  (two empty polls first)
    results = stream(todo, 4, fake.submit, wait, fake.collect, fake.cancel)
    assert next(results)[0] == todo[0]
    results.close()  # Ctrl-C or the caller stopping
    assert fake.cancelled == [t.key for t in todo[1:5]]


def test_a_task_out_past_the_trial_deadline_is_cancelled_and_failed():
    # "b" never finishes; the clock moves 4 s per wait: at 10 s it is cancelled and failed.
    todo = trials_for(["a", "b"], 2)
    fake = FakeTasks()
    now = [0.0]

    def wait(handles):
        now[0] += 4.0
        done = [h for h in handles if not h.startswith("b")][:1]
        fake.out = [h for h in fake.out if h not in done]
        return done

    def cancel(handles):
        fake.cancelled.extend(handles)
        fake.out = [h for h in fake.out if h not in handles]

    failed = lambda trial, why: {"key": trial.key, "why": why}  # noqa: E731
    got = list(stream(todo, 2, fake.submit, wait, fake.collect, cancel, 10.0, failed, lambda: now[0]))
    by_key = {t.key: r for t, r in got}
    assert sorted(by_key) == sorted(t.key for t in todo)
    assert by_key["b_0"]["why"].startswith("timed out: still running after 10 s")
    assert by_key["b_1"]["why"].startswith("timed out") and "why" not in by_key["a_1"]
    assert sorted(fake.cancelled) == ["b_0", "b_1"]


# --- staging the user's files ---------------------------------------------------------------------


def test_a_urdf_is_shipped_with_its_meshes_materials_and_textures(tmp_path):
    user = tmp_path / "user"
    (user / "meshes").mkdir(parents=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (user / "meshes" / "visual.obj").write_text("mtllib visual.mtl\nv 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nf 1 2 3\n")
    (user / "meshes" / "visual.mtl").write_text("newmtl m\nmap_Kd tex/wood.png\n")
    (user / "meshes" / "tex").mkdir()
    (user / "meshes" / "tex" / "wood.png").write_bytes(b"png")
    (elsewhere / "collision.obj").write_text("v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nf 1 2 3\n")
    (user / "tool.urdf").write_text(
        '<robot name="tool"><link name="base">'
        '<visual><geometry><mesh filename="meshes/visual.obj"/></geometry></visual>'
        f'<collision><geometry><mesh filename="file://{elsewhere}/collision.obj"/></geometry></collision>'
        '<visual><geometry><mesh filename="package://robot/x.obj"/></geometry></visual>'
        "</link></robot>"
    )
    (user / "part.stl").write_text("solid x\nendsolid x\n")
    refs = [str(user / "tool.urdf"), "pliers", "primitive_3", str(user / "part.stl"), str(user / "tool.urdf")]
    package, shipped = stage_user_files(refs, tmp_path / "stage")
    assert package.name == PACKAGE and (package / "__init__.py").is_file()
    assert list(shipped) == [str(user / "tool.urdf"), str(user / "part.stl")]  # names are not files
    urdf = package / shipped[str(user / "tool.urdf")]
    assert urdf.name == "tool.urdf" and (package / shipped[str(user / "part.stl")]).name == "part.stl"
    shutil.rmtree(user)
    shutil.rmtree(elsewhere)
    # the copy stands alone: its relative names, the OBJ's material and texture, the absolute name rewritten
    assert (urdf.parent / "meshes" / "visual.mtl").is_file() and (urdf.parent / "meshes/tex/wood.png").is_file()
    from pipeline.objects.source import user_urdf

    assert user_urdf(urdf).name == "tool"  # every mesh it names is there
    text = urdf.read_text()
    assert str(elsewhere) not in text and "package://robot/x.obj" in text


def test_a_file_that_cannot_be_read_is_a_clear_input_error(tmp_path):
    unreadable = tmp_path / "part.stl"
    unreadable.mkdir()  # a folder where the mesh should be
    with pytest.raises(InputError, match="cannot ship object file"):
        stage_user_files([str(unreadable)], tmp_path / "stage")


# --- the scaling measurement's CPU accounting ------------------------------------------------------


def test_own_cpu_counts_this_process_and_a_child_that_ended():
    from tools.scaling import OwnCpu

    spin = "import time\nt = time.process_time()\nwhile time.process_time() - t < 0.6: pass\n"
    with OwnCpu() as own:
        subprocess.run([sys.executable, "-c", spin], check=True)  # gone before the block ends
        t = time.process_time()
        while time.process_time() - t < 0.3:
            pass
    assert 0.85 < own.seconds < 1.6, own.seconds


# --- the address ---------------------------------------------------------------------------------


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_dead_address_is_a_quick_one_line_error():
    port = _closed_port()
    t0 = time.monotonic()
    with pytest.raises(InputError, match=f"--address 127.0.0.1:{port}: no Ray cluster answers"):
        check_reachable(f"127.0.0.1:{port}")
    with pytest.raises(InputError, match="RAY_ADDRESS=127.0.0.1"):
        check_reachable(f"127.0.0.1:{port}", "RAY_ADDRESS")
    assert time.monotonic() - t0 < ray_backend.CONNECT_TIMEOUT_S
    for bad in ("nowhere", "host:", "host:99999", ":6379"):
        with pytest.raises(InputError, match="expected auto, HOST:PORT"):
            check_reachable(bad)


def test_ray_address_in_the_environment_is_used_and_checked(tmp_path, monkeypatch, capsys):
    from pipeline.cli import main

    monkeypatch.setenv("RAY_ADDRESS", f"127.0.0.1:{_closed_port()}")
    code = main(["bench", "--backend", "ray", "--objects", "pliers", "--trials", "1", "--out", str(tmp_path / "b")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "RAY_ADDRESS=127.0.0.1" in err[0] and "no Ray cluster answers" in err[0]
    assert not (tmp_path / "b").exists()  # refused before any work
    monkeypatch.delenv("RAY_ADDRESS")
    assert main(["bench", "--objects", "pliers", "--address", "auto", "--out", str(tmp_path / "b")]) == 2
    assert "--address needs --backend ray" in capsys.readouterr().err


def test_without_ray_the_ray_backend_says_how_to_install_it(tmp_path, monkeypatch, capsys):
    from pipeline.cli import main

    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    code = main(["bench", "--backend", "ray", "--objects", "pliers", "--trials", "1", "--out", str(tmp_path / "b")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "pip install 'pickdemo[ray]'" in err[0]


# --- on a two-node cluster ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cluster():
    """A head node and a worker node, one CPU each, on 127.0.0.1, without a dashboard."""
    with loopback_cluster(2) as c:
        yield c


def _reports(out: Path) -> dict[str, dict]:
    return {p.name: json.loads(p.read_text()) for p in sorted((out / "trials").glob("*.json"))}


def _same_trials(a: Path, b: Path) -> None:
    ra, rb = _reports(a), _reports(b)
    assert list(ra) == list(rb) and ra
    for name in ra:
        assert comparable({k: ra[name].get(k) for k in COMPARED}) == comparable({k: rb[name].get(k) for k in COMPARED})


pytestmark = pytest.mark.xdist_group("ray")


@pytest.mark.slow
def test_a_bench_on_a_two_node_cluster_equals_the_local_backend_trial_by_trial(cluster, tmp_path):
    """The CI version: the paper's five x 4 seeds (the acceptance run, 40 trials, is
    ``python -m tools.scaling``, which compares all four runs the same way)."""
    args = ["bench", "--objects", "paper", "--trials", "4", "--first-seed", "4100", "--json"]
    pickdemo = [sys.executable, "-m", "pipeline"]
    local = subprocess.run(
        [*pickdemo, *args, "--workers", "2", "--out", str(tmp_path / "local")], cwd=REPO, capture_output=True, text=True
    )
    assert local.returncode in (0, 1), local.stderr
    ray = subprocess.run(
        [*pickdemo, *args, "--backend", "ray", "--address", cluster.address, "--out", str(tmp_path / "ray")],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert ray.returncode in (0, 1), ray.stderr
    summary = json.loads(ray.stdout)
    assert summary["backend"] == "ray" and summary["workers"] == 2 and summary["overall"]["trials"] == 20
    assert summary["throughput"]["per_minute"] > 0
    _same_trials(tmp_path / "local", tmp_path / "ray")
    assert "Traceback" not in ray.stderr
    assert check_reachable(cluster.address) == cluster.address  # still up: a bench stops only a Ray it started


@pytest.mark.slow
def test_a_users_urdf_and_meshes_are_shipped_and_the_code_too(cluster, tmp_path, settings, monkeypatch):
    build = next((REPO / "objects" / "build").glob("pliers-*"), None)
    if build is None:  # the catalogue builds it on first use
        from pipeline.objects.source import resolve

        build = resolve("pliers", settings.objects).urdf_path.parent
    user = tmp_path / "user"
    (user / "meshes").mkdir(parents=True)
    for name in ("visual.obj", "collision.obj"):
        shutil.copy(build / name, user / "meshes" / name)
    urdf_text = (build / "pliers.urdf").read_text().replace('filename="', 'filename="meshes/')
    (user / "tool.urdf").write_text(urdf_text)
    trials = [Trial(str(user / "tool.urdf"), 7), Trial("no_such_object", 1)]
    run_bench(settings, trials, tmp_path / "local", workers=2)

    staged, warmed = [], []
    real_stage, real_warm = ray_backend.stage_user_files, ray_backend.warm_workers

    def stage_then_hide_the_originals(refs, dest):
        got = real_stage(refs, dest)
        user.rename(tmp_path / "hidden")  # the workers can only use the shipped copy
        staged.append(got)
        return got

    monkeypatch.setattr(ray_backend, "stage_user_files", stage_then_hide_the_originals)
    monkeypatch.setattr(ray_backend, "warm_workers", lambda ray, n: warmed.extend(real_warm(ray, n)) or warmed)
    summary = run_bench(
        settings, trials, tmp_path / "ray", workers=2, backend="ray", ray_options=RayOptions(cluster.address)
    )
    assert staged and not user.exists()
    _same_trials(tmp_path / "local", tmp_path / "ray")
    reports = _reports(tmp_path / "ray")
    tool = reports[f"{Trial(str(user / 'tool.urdf'), 7).key}.json"]
    assert tool["success"] is True and tool["object"] == "tool" and tool["object_ref"] == str(user / "tool.urdf")
    missing = reports["no_such_object_1.json"]
    assert missing["success"] is False and missing["failure_reason"].startswith("error: InputError")
    assert summary["overall"]["trials"] == 2
    # the workers imported the shipped package, not this checkout
    assert len(warmed) == 2 and all("runtime_resources" in w and not w.startswith(str(REPO)) for w in warmed)


@pytest.mark.slow
def test_a_trial_that_raises_or_kills_its_worker_is_recorded_and_one_task_at_a_time_when_asked(
    cluster, tmp_path, settings, monkeypatch
):
    from pipeline.runs import bench

    log = tmp_path / "log"
    log.mkdir()

    def runner(data, trial):  # runs on the cluster's workers (pickled by value)
        import os as _os
        import signal as _signal
        import time as _time

        t0 = _time.time()
        marker = log / f"started_{trial.key}"
        first = not marker.exists()
        marker.touch()
        if trial.seed == 1:
            raise RuntimeError(f"crash in {trial.key}")
        if trial.seed == 3 or (trial.seed == 2 and first):
            _os.kill(_os.getpid(), _signal.SIGKILL)
        _time.sleep(0.3)
        (log / f"span_{trial.key}").write_text(f"{t0} {_time.time()}")
        return FAKE_REPORT | {
            "object": trial.object_ref,
            "object_ref": trial.object_ref,
            "seed": trial.seed,
            "condition": trial.condition,
            "timings_s": {"total_wall": 0.3},
        }

    monkeypatch.setattr(bench, "run_trial_safely", runner)
    trials = trials_for(["a"], 6)
    summary = run_bench(
        settings,
        trials,
        tmp_path / "ray",
        workers=2,
        backend="ray",
        ray_options=RayOptions(cluster.address, in_flight=1),
    )
    reports = _reports(tmp_path / "ray")
    assert len(reports) == 6 and summary["overall"]["trials"] == 6 and summary["workers"] == 1
    assert reports["a_1.json"]["failure_reason"] == "error: RuntimeError: crash in a_1"
    assert reports["a_2.json"]["success"] is True  # killed once, run again
    assert reports["a_3.json"]["success"] is False
    assert reports["a_3.json"]["failure_reason"] == "worker died twice: WorkerCrashedError"
    assert all(reports[f"a_{k}.json"]["success"] for k in (0, 4, 5))
    spans = sorted(tuple(map(float, p.read_text().split())) for p in log.glob("span_*"))
    assert len(spans) == 4 and all(a[1] <= b[0] for a, b in zip(spans, spans[1:], strict=False))  # one at a time


@pytest.mark.slow
def test_ctrl_c_cancels_the_tasks_out_and_keeps_the_finished_trials(cluster, tmp_path, settings, monkeypatch):
    from pipeline.runs import bench

    log = tmp_path / "log"
    log.mkdir()

    def runner(data, trial):
        import time as _time

        _time.sleep(0.2 if trial.seed == 0 else 5.0)
        (log / f"done_{trial.key}").touch()
        return FAKE_REPORT | {
            "object": trial.object_ref,
            "object_ref": trial.object_ref,
            "seed": trial.seed,
            "condition": trial.condition,
            "timings_s": {"total_wall": 0.2},
        }

    pressed = []

    def ctrl_c_after_the_first(done, total):
        if done == 1:
            pressed.append(time.monotonic())
            raise KeyboardInterrupt

    monkeypatch.setattr(bench, "run_trial_safely", runner)
    out = tmp_path / "ray"
    with pytest.raises(BenchInterrupted) as stop:
        run_bench(
            settings,
            trials_for(["a"], 8),
            out,
            workers=2,
            backend="ray",
            progress=ctrl_c_after_the_first,
            ray_options=RayOptions(cluster.address),
        )
    assert time.monotonic() - pressed[0] < 10.0  # cancelled, disconnected and summarised promptly
    assert stop.value.summary["interrupted"] is True and stop.value.summary["overall"]["trials"] == 1
    assert json.loads((out / "summary.json").read_text())["interrupted"] is True
    assert sorted(p.name for p in (out / "trials").iterdir()) == ["a_0.json"]
    time.sleep(6.0)  # long enough for a task still running to finish
    assert sorted(p.name for p in log.iterdir()) == ["done_a_0"]


@pytest.mark.slow
def test_ctrl_c_on_the_command_line_stops_promptly_and_leaves_the_cluster_running(cluster, tmp_path):
    out = tmp_path / "bench"
    args = ["bench", "--backend", "ray", "--address", cluster.address, "--objects", "paper", "--trials", "8"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "pipeline", *args, "--json", "--out", str(out)],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        end = time.monotonic() + 120
        while len(list((out / "trials").glob("*.json"))) < 2:
            assert proc.poll() is None and time.monotonic() < end, "the bench ended or stalled before Ctrl-C"
            time.sleep(0.05)
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=30)
        elapsed = time.monotonic() - t0
    finally:
        proc.kill()
    # about a second on a free machine; the bound leaves room for a machine busy with other work
    assert proc.returncode == 130 and elapsed < 10.0, (proc.returncode, elapsed, stderr)
    partial = json.loads(stdout)  # exactly one JSON object
    finished = sorted(p.name for p in (out / "trials").glob("*.json"))
    assert partial["interrupted"] is True and partial["overall"]["trials"] == len(finished) < 40
    assert "interrupted" in stderr.strip().splitlines()[-1] and "Traceback" not in stderr
    assert sorted(p.name for p in out.rglob(".*")) == []  # no temporary files
    assert check_reachable(cluster.address) == cluster.address


@pytest.mark.slow
def test_without_an_address_a_local_ray_is_started_for_the_bench_and_stopped(tmp_path, settings, monkeypatch):
    import ray

    from pipeline.runs import bench

    def runner(data, trial):
        return FAKE_REPORT | {
            "success": trial.seed == 0,
            "place_success": trial.seed == 0,
            "failure_reason": None if trial.seed == 0 else "object not placed",
            "object": trial.object_ref,
            "object_ref": trial.object_ref,
            "seed": trial.seed,
            "condition": trial.condition,
            "timings_s": {"total_wall": 0.1},
        }

    monkeypatch.setattr(bench, "run_trial_safely", runner)
    monkeypatch.setenv("RAY_ADDRESS", "127.0.0.1:1")  # ignored: no --address means a Ray of its own
    summary = run_bench(settings, trials_for(["a"], 3), tmp_path / "b", workers=1, backend="ray")
    assert summary["backend"] == "ray" and summary["workers"] == 1 and summary["overall"]["success"] == 1
    assert sorted(_reports(tmp_path / "b")) == ["a_0.json", "a_1.json", "a_2.json"]
    assert not ray.is_initialized()


USER_DETECTOR = '''
import numpy as np


def centroid(rgb, depth_m, mask):
    """The mask's centroid, the section along its major axis, 6 cm open."""
    v, u = np.nonzero(mask)
    if len(u) == 0:
        return []
    w, e = np.linalg.eigh(np.cov(np.vstack([u, v])))
    angle = float(np.degrees(np.arctan2(-e[1, 1], e[0, 1])))
    return [(float(u.mean()), float(v.mean()), angle, 0.06, 1.0)]


def boom(rgb, depth_m, mask):
    raise RuntimeError("model weights missing")
'''


@pytest.mark.slow
def test_a_users_detector_file_runs_on_ray_and_locally_as_in_process(cluster, tmp_path, settings, monkeypatch):
    """A detector in a file outside the checkout: its trials in this process, on two local workers
    and on the cluster (which has only the shipped copy) are the same; one that raises is each
    trial's failure, and the bench goes on."""
    from pipeline.runs.trial import run_trial_safely
    from pipeline.settings import load_settings

    user = tmp_path / "elsewhere"
    user.mkdir()
    (user / "my_detector.py").write_text(USER_DETECTOR)
    spec = f"{user / 'my_detector.py'}:centroid"
    mine = load_settings(overrides=[f"task.detector={spec}"])
    trials = [
        Trial("pliers", 15001),
        Trial("scissors_open", 15002),
        Trial("pliers", 15003, "boom", (("task.detector", f"{user / 'my_detector.py'}:boom"),)),
    ]
    data = mine.model_dump(mode="json")
    in_process = {t.key: run_trial_safely(data, t) for t in trials}
    run_bench(mine, trials, tmp_path / "local", workers=2)

    real_stage = ray_backend.stage_detector_files

    def stage_then_hide_the_original(specs, package):
        got = real_stage(specs, package)
        user.rename(tmp_path / "hidden")  # the workers can only use the shipped copy
        return got

    monkeypatch.setattr(ray_backend, "stage_detector_files", stage_then_hide_the_original)
    run_bench(mine, trials, tmp_path / "ray", workers=2, backend="ray", ray_options=RayOptions(cluster.address))
    assert not user.exists()
    _same_trials(tmp_path / "local", tmp_path / "ray")
    reports = _reports(tmp_path / "ray")
    for t in trials:
        assert comparable({k: in_process[t.key].get(k) for k in COMPARED}) == comparable(
            {k: reports[f"{t.key}.json"].get(k) for k in COMPARED}
        )
    assert reports["pliers_15001.json"]["grasp"]["pixel"]["detector"] == spec  # named as the user gave it
    boom = reports["boom__pliers_15003.json"]
    assert boom["success"] is False and boom["failure_reason"] == "detector: raised RuntimeError: model weights missing"


@pytest.mark.slow
def test_a_node_lost_mid_bench_loses_no_trial_and_resume_completes_it(tmp_path, settings):
    """A worker node of a two-node cluster dies while a bench runs: every trial ends with a report
    (finished on the head, or lost with its node and its reason), and --resume runs the lost ones."""
    import threading

    trials = trials_for(["pliers", "scissors_open"], 6, first_seed=16500)
    out = tmp_path / "bench"
    with loopback_cluster(2) as own:
        worker_node = next(n for n in own.list_all_nodes() if n is not own.head_node)
        done: dict[str, object] = {}

        def bench() -> None:
            done["summary"] = run_bench(
                settings, trials, out, workers=2, backend="ray", ray_options=RayOptions(own.address)
            )

        thread = threading.Thread(target=bench)
        thread.start()
        deadline = time.monotonic() + 240
        while len(list((out / "trials").glob("*.json"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.2)
        own.remove_node(worker_node)  # the node and its workers gone mid-bench
        thread.join(600)
        assert not thread.is_alive() and "summary" in done
        reports = _reports(out)
        assert len(reports) == len(trials)  # every trial has its file
        lost = [r for r in reports.values() if r.get("lost")]
        for r in lost:
            assert r["failure_reason"].startswith(("worker died twice", "error: ray"))
        summary = run_bench(
            settings, trials, out, workers=2, backend="ray", ray_options=RayOptions(own.address), resume=True
        )
    assert summary["overall"]["trials"] == len(trials)
    assert not any(r.get("lost") for r in _reports(out).values())  # the resume ran every lost trial
