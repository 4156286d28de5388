"""Many pick cycles, in worker processes: ``pickdemo bench``.

Each trial is one :func:`~pipeline.task.cycle.run_cycle` call (object, seed); its compact report is written
atomically to ``<out>/trials/<object>_<seed>.json`` the moment it finishes, so an interrupted bench
loses nothing and ``--resume`` runs only the missing trials (and those whose file is unreadable or
not a report of its trial). ``summary.json`` (written atomically at the end, or on Ctrl-C with
``"interrupted": true``) aggregates per object and overall; ``config.json`` records the validated
settings, which a resume must match (or ``force``).

Faults stay inside their trial: a trial that raises (InputError included) is recorded as a failure
with ``failure_reason`` ``"error: <Type>: <message>"``; a worker that dies (SIGKILL, OOM) is
replaced and its trial run once more, then recorded as ``"worker died twice: killed by SIGKILL"``.

Backends: ``local`` (forked worker processes, one trial each at a time, at most one per trial to
run) or ``ray`` (Ray tasks on a local Ray or a cluster, with the code and the user's object files
shipped; the optional ``ray`` extra, :mod:`pipeline.runs.ray_backend`).
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import atomic
from ..errors import InputError, OutputError, disk_of
from ..input_files import read_json_object
from ..settings import Settings
from . import runlog
from .calibrated import read_index
from .clock import RunClock
from .summary import summarise, throughput
from .trial import Results, Trial, failure_report, load_trial, run_trial_safely, trial_of, write_trial
from .trial_plan import Plan, as_plan
from .trial_report import TrialReport
from .workers import run_in_workers, sigint_ignored

if TYPE_CHECKING:
    from .ray_backend import RayOptions


def run_bench(
    settings: Settings,
    trials: Plan | list[Trial],
    out: Path,
    workers: int,
    backend: str = "local",
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
    force: bool = False,
    notify: Callable[[str], None] | None = None,
    videos: int = 0,
    ray_options: RayOptions | None = None,
) -> dict[str, Any]:
    """Run (or finish, with ``resume``) ``trials``; returns the summary (also in ``out/summary.json``),
    then writes ``report.html`` and ``trials.csv`` (:mod:`pipeline.runs.pages.bench_page`), interrupted or not.

    Trials are taken from the plan as workers free up (a resume reads a trial's file when its turn
    comes), so a bench of millions starts at once. With ``resume``, the folder's
    ``config.json`` must hold the same configuration (the validated settings) unless ``force``;
    trial files that are unreadable or not a report of their trial are run again. ``notify`` gets
    one-line messages (differences accepted with ``force``, trial files run again). ``videos``: after
    the trials, re-run up to that many (failures first) with the side camera into ``out/videos``
    (:mod:`pipeline.runs.bench_videos`); the throughput does not count them. ``ray_options``: the
    cluster and the tasks in flight of the ``ray`` backend.

    Raises:
        InputError: results in ``out`` without ``resume``, or a configuration mismatch without ``force``.
        BenchInterrupted: on Ctrl-C, after the workers are stopped and ``summary.json`` is written
            for the finished trials (``"interrupted": true``).
    """
    out = Path(out)
    trials = as_plan(trials)
    trial_dir = out / "trials"
    if out.exists() and any(trial_dir.glob("*.json")) and not resume:
        raise InputError(f"{out} already holds bench results: use --resume to continue it, or another --out")
    data = settings.model_dump(mode="json")
    record: dict[str, Any] = {"config": data, "versions": runlog.package_versions()}
    if resume:
        previous = _check_config(out, data, force, notify)
        if previous is not None:
            record["replaced_config"] = previous
    try:
        trial_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create folder {trial_dir}: {exc.strerror}") from None
    _remove_temp_files(out)
    cap_mb = settings.report.max_json_mb
    scan = _ToRun(trials, trial_dir, cap_mb)
    workers = max(1, min(workers, len(trials)))
    atomic.write_json(out / "config.json", record)
    interrupted = False
    disk_error: OSError | None = None
    ran, clock = 0, RunClock(workers)

    def tell() -> None:
        if progress:
            progress(scan.finished + ran, len(trials))

    scan.on_skip = tell
    try:
        tell()
        with contextlib.closing(_execute(data, scan, trials, workers, backend, clock, ray_options)) as results:
            for trial, report in results:
                try:
                    write_trial(trial_dir, trial, report)
                except OSError as exc:  # the disk filled (or went away): stop, keep what is written
                    disk_error = exc
                    break
                ran += 1
                tell()
        wall_s = clock.elapsed()
        clock.workers = max(1, min(clock.workers, ran))  # a worker starts only for a trial to run
        scan.tell(notify)
        if videos > 0:
            from .bench_videos import record_videos

            found = finished_trials(trials, trial_dir, cap_mb)
            record_videos(data, [t for t, _ in found], {t.key: r for t, r in found}, out / VIDEO_DIR, videos, notify)
    except KeyboardInterrupt:
        interrupted = True
        wall_s = clock.elapsed()
    with sigint_ignored():  # a second Ctrl-C must not lose the summary
        atomic.remove_temporaries(trial_dir)  # a write cut off mid-way (its process killed)
        loaded = [(t.key, r) for t, r in finished_trials(trials, trial_dir, cap_mb)]
        summary = summarise([r for _, r in loaded]) | {
            "out": str(out),
            "workers": clock.workers,
            "backend": backend,
            "trials_planned": len(trials),
            "interrupted": interrupted,
        }
        summary["throughput"] = throughput(ran, wall_s, clock.workers)
        calibrations = read_index(out)
        if calibrations is not None:
            summary["calibrations"] = calibrations
        try:
            atomic.write_json(out / "summary.json", summary)
            from .pages.bench_page import write_bench_report

            write_bench_report(out, loaded, summary, settings.report, VIDEO_DIR)
        except OSError as exc:
            disk_error = disk_error or exc
    if disk_error is not None:
        raise OutputError(
            f"cannot write in {out}: {disk_error.strerror or disk_error} (the disk of {disk_of(out)}); "
            f"{len(loaded)} of {len(trials)} trials finished and kept; free space, then "
            f"--resume --out {out} runs the rest"
        )
    if interrupted:
        raise BenchInterrupted(summary)
    return summary


class BenchInterrupted(KeyboardInterrupt):
    """Ctrl-C during a bench: the workers are stopped and ``summary`` (also in ``summary.json``)
    covers the trials that finished."""

    def __init__(self, summary: dict[str, Any]) -> None:
        super().__init__("bench interrupted")
        self.summary = summary


def _remove_temp_files(out: Path) -> None:
    """Temporary files a killed bench left behind (``atomic`` writes ``.<name>.<random><suffix>``)."""
    for pattern in (".config.json.*", ".summary.json.*", ".report.html.*", ".trials.csv.*"):
        for p in out.glob(pattern):
            p.unlink(missing_ok=True)
    for pattern in (".*.json", ".*.png"):
        for p in (out / "trials").glob(pattern):
            p.unlink(missing_ok=True)
    for p in (out / VIDEO_DIR).glob(".*"):
        p.unlink(missing_ok=True)


def _shortlist(names: list[str], n: int = 5) -> str:
    return ", ".join(names[:n]) + (f" and {len(names) - n} more" if len(names) > n else "")


# --- trial files and the recorded configuration ----------------------------------------------------


PRESENTATION_KEYS = ("report.",)
"""Settings that shape only the report page, not a trial: a resume does not compare them (a folder
from before the ``report`` section resumes unchanged)."""

VIDEO_DIR = "videos"
"""Sub-folder of a bench's re-run videos (``bench --videos N``)."""


def _check_config(out: Path, data: dict, force: bool, notify: Callable[[str], None] | None) -> dict | None:
    """Compare ``out/config.json`` with the current settings ``data`` before a resume.

    "Configuration" means the validated settings (``--config`` and ``--set``); the objects, trials
    and seeds are not part of it (a resume may add some). Package versions are recorded, not
    compared. A folder without results needs no record. Returns the recorded configuration when it
    differs and ``force`` accepts it, else None.
    """
    path = out / "config.json"
    recorded: dict | None = None
    if not os.path.lexists(path):
        if not any((out / "trials").glob("*.json")):
            return None
        problem = f"--resume: {out} has trial results but no config.json"
    else:
        try:
            loaded = read_json_object(path, data["report"]["max_json_mb"], "config.json")
        except InputError as exc:
            problem = f"--resume: {exc}"
        else:
            if isinstance(loaded.get("config"), dict):
                recorded = loaded["config"]
            else:
                problem = f'--resume: {path} holds no "config" object'
    if recorded is not None:
        changes = [c for c in config_changes(recorded, data) if not c.startswith(PRESENTATION_KEYS)]
        if not changes:
            return None
        problem = f"--resume: {out} was run with another configuration ({_shortlist(changes, 4)})"
    if not force:
        raise InputError(f"{problem}: use the same --config/--set, --force to resume anyway, or another --out")
    if notify:
        notify(f"{problem}; --force: resuming with the current configuration")
    return recorded


def config_changes(old: dict, new: dict) -> list[str]:
    """``key: old -> new`` for each dotted key whose value differs (added and removed keys too)."""
    flat_old, flat_new = _flatten(old), _flatten(new)
    missing = object()
    out = []
    for key in sorted(flat_old.keys() | flat_new.keys()):
        a, b = flat_old.get(key, missing), flat_new.get(key, missing)
        if a != b:
            show = lambda v: "(none)" if v is missing else json.dumps(v, separators=(",", ":"))  # noqa: E731
            out.append(f"{key}: {show(a)} -> {show(b)}")
    return out


def _flatten(d: dict, prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict) and v:
            flat |= _flatten(v, f"{prefix}{k}.")
        else:
            flat[f"{prefix}{k}"] = v
    return flat


# --- running trials: worker processes, one trial each at a time ------------------------------------


def _execute(
    data: dict,
    todo: Iterable[Trial],
    plan: Plan,
    workers: int,
    backend: str,
    clock: RunClock,
    ray_options: RayOptions | None,
) -> Results:
    from .pages import plots as report_plots  # the page's charts: loaded while the first trials run

    if backend == "ray":
        from .ray_backend import execute

        report_plots.load()
        yield from execute(data, todo, plan, workers, run_trial_safely, _dead, clock, ray_options, _timed_out)
        return
    yield from _execute_local(data, todo, workers, report_plots.load)


def _execute_local(data: dict, todo: Iterable[Trial], workers: int, while_waiting: Callable[[], None]) -> Results:
    """``todo`` in ``workers`` forked processes (:func:`pipeline.runs.workers.run_in_workers`);
    ``while_waiting`` runs here once the first trials are out."""
    from ..task import cycle  # noqa: F401  (imported once here, shared by the forked workers)

    timeout_s = float(data["task"]["trial_timeout_s"])
    yield from run_in_workers(data, todo, workers, run_trial_safely, _dead, while_waiting, timeout_s, _timed_out)


class _ToRun:
    """The trials of a plan still to run, found as they are taken: a trial with a complete report
    in ``trial_dir`` is skipped (``finished`` counts them, ``on_skip`` hears of each); one lost with
    its worker, or whose file is unreadable or of another trial, runs again (:meth:`tell` says so)."""

    def __init__(self, plan: Plan, trial_dir: Path, max_json_mb: float) -> None:
        self.plan, self.trial_dir, self.max_json_mb = plan, trial_dir, max_json_mb
        self.finished = 0
        self.on_skip: Callable[[], None] | None = None
        self.rerun: list[str] = []
        self.lost: list[str] = []

    def __iter__(self) -> Iterator[Trial]:
        for t in self.plan:
            path = self.trial_dir / f"{t.key}.json"
            if not os.path.lexists(path):
                yield t
                continue
            done = load_trial(path, t, self.max_json_mb)
            if done is not None and not done.get("lost"):
                self.finished += 1
                if self.on_skip is not None:
                    self.on_skip()
                continue
            (self.lost if done is not None else self.rerun).append(path.name)
            yield t

    def tell(self, notify: Callable[[str], None] | None) -> None:
        """Say which trial files were run again (unreadable, of another trial, lost)."""
        if self.rerun and notify:
            notify(f"ran {len(self.rerun)} unreadable or mismatched trial file(s) again: {_shortlist(self.rerun)}")
        if self.lost and notify:
            notify(f"ran {len(self.lost)} trial(s) lost with their worker or node again: {_shortlist(self.lost)}")


def finished_trials(plan: Plan, trial_dir: Path, max_json_mb: float) -> list[tuple[Trial, TrialReport]]:
    """The plan's trials that have a complete report in ``trial_dir``, in the plan's order, with
    their reports: read from the files there (not from every trial the plan could make), each
    checked to be of its trial (:func:`~pipeline.runs.trial.load_trial`; regular files of at most
    ``max_json_mb``)."""
    found: list[tuple[int, Trial, TrialReport]] = []
    for path in trial_dir.glob("*.json"):
        if path.name.startswith("."):
            continue
        claimed = _claimed_trial(path, max_json_mb)
        trial = plan.find(claimed) if claimed is not None else None
        if trial is None or trial.key != path.stem:
            continue
        report = load_trial(path, trial, max_json_mb)
        index = plan.index_of(trial)
        if report is not None and index is not None:
            found.append((index, trial, report))
    found.sort(key=lambda f: f[0])
    return [(t, r) for _, t, r in found]


def _claimed_trial(path: Path, max_json_mb: float) -> Trial | None:
    """The trial a trial file says it is of (its object, seed, condition, kind), or None."""
    try:
        return trial_of(read_json_object(path, max_json_mb, "trial file"))
    except InputError:
        return None


def _timed_out(trial: Trial, reason: str) -> TrialReport:
    """The report of a trial stopped from outside at ``task.trial_timeout_s``: a failure with its
    verdict (a resume does not run it again)."""
    return failure_report(trial, reason, 0.0)


def _dead(trial: Trial, reason: str) -> TrialReport:
    """The report of a trial whose worker (or node) died under it: a failure, marked ``lost`` so
    that ``--resume`` runs it again (it has no verdict of its own)."""
    report = failure_report(trial, reason, 0.0)
    report["lost"] = True
    return report
