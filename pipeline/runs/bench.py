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
import statistics
import time
import traceback
from collections import Counter
from collections.abc import Callable, Generator, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import atomic
from ..errors import InputError
from ..settings import Settings, validate_settings
from . import runlog
from .clear_bench import format_clear, parse_scene_ref, run_clear_trial, summarise_clear
from .clock import RunClock
from .conditions import Condition, with_values
from .pages import thumbnails
from .trials_table import is_clear
from .trials_table import reason_kind as _reason_kind
from .workers import run_in_workers, sigint_ignored

if TYPE_CHECKING:
    from .ray_backend import RayOptions


@dataclass(frozen=True)
class Trial:
    """One cycle to run: an object reference and a seed, under a condition (``condition`` names it,
    ``overrides`` are its (dotted settings key, value) pairs, e.g. a fault level or a grid value;
    none: the configuration as it is)."""

    object_ref: str
    seed: int
    condition: str = ""
    overrides: tuple[tuple[str, Any], ...] = ()

    @property
    def key(self) -> str:
        """``[<condition>__]<object>_<seed>``: the name of the trial's result file (the object's file
        name for a path)."""
        base = f"{atomic.safe_name(Path(self.object_ref).name, 'object')}_{self.seed}"
        return f"{atomic.safe_name(self.condition, 'condition')}__{base}" if self.condition else base


_Results = Generator[tuple[Trial, dict[str, Any]], None, None]


def trials_for(
    objects: Iterable[str], n: int, first_seed: int = 0, conditions: Sequence[Condition] = ()
) -> list[Trial]:
    """``n`` seeds per object (per condition, if any), interleaved so partial results cover every
    object and condition."""
    objects = list(objects)
    if not conditions:
        return [Trial(o, first_seed + k) for k in range(n) for o in objects]
    return [Trial(o, first_seed + k, c.name, c.overrides) for k in range(n) for c in conditions for o in objects]


def run_trial(settings_data: dict, trial: Trial) -> dict[str, Any]:
    """Run one cycle in this process and return its compact report (no config; its grasp overlay as
    base64 PNG under :data:`~pipeline.runs.pages.thumbnails.OVERLAY_KEY`, which the driver pops)."""
    from ..task.cycle import run_cycle
    from .report import build_report

    settings = validate_settings(settings_data)
    if parse_scene_ref(trial.object_ref) is not None:  # a clearing scene (bench --task clear)
        return run_clear_trial(settings, trial.object_ref, trial.seed) | {
            "object_ref": trial.object_ref,
            "condition": trial.condition,
        }
    t0 = time.perf_counter()
    result = run_cycle(settings, trial.object_ref, trial.seed)
    report = build_report(result, None, time.perf_counter() - t0)
    report.pop("config")
    report.pop("versions")
    report["object_ref"] = trial.object_ref
    report["condition"] = trial.condition
    return thumbnails.attach(report, thumbnails.cycle_thumbnail(result, settings.report.thumbnail_px))


def _median(values: list[float]) -> float | None:
    return statistics.median(values) if values else None


def summarise(reports: list[dict[str, Any]]) -> dict[str, Any]:
    """Success rates, failure reasons, limits and contacts, and median wall times per stage
    (clearing scenes: :func:`~pipeline.runs.clear_bench.summarise_clear`)."""
    if reports and all(is_clear(r) for r in reports):  # scenes, and scenes that raised
        return summarise_clear(reports)

    def block(rs: list[dict[str, Any]]) -> dict[str, Any]:
        n = len(rs)
        ok = [r for r in rs if r["success"]]
        stages = sorted({k for r in rs for k in r["timings_s"]})
        return {
            "trials": n,
            "success": len(ok),
            "success_rate": len(ok) / n if n else None,
            "first_attempt_success": sum(bool(r.get("first_attempt_success", r["success"])) for r in rs),
            "first_attempt_success_rate": (
                sum(bool(r.get("first_attempt_success", r["success"])) for r in rs) / n if n else None
            ),
            "attempts": sum(len(r.get("attempts") or [None]) for r in rs),
            "grasp_success_rate": sum(r["grasp_success"] for r in rs) / n if n else None,
            "place_success_rate": sum(r["place_success"] for r in rs) / n if n else None,
            "failure_reasons": dict(Counter(_reason_kind(r["failure_reason"]) for r in rs if not r["success"])),
            "limits_exceeded": sum(1 for r in rs if r["limits"] is not None and not r["limits"]["respected"]),
            "unwanted_contacts_in_successes": sum(len(r["score"]["unwanted_contacts"]) for r in ok),
            "median_wall_s": {k: _median([r["timings_s"][k] for r in rs if k in r["timings_s"]]) for k in stages},
            "median_place_error_mm": _median([r["score"]["place_error_mm"] for r in ok]),
            "median_grasp_offset_true_mm": _median([r["score"]["grasp_offset_true_mm"] for r in ok]),
            "median_candidates": _median([float(c) for c in map(_candidates, rs) if c is not None]),
        }

    objects = sorted({r["object"] for r in reports})
    out = {"overall": block(reports), "objects": {o: block([r for r in reports if r["object"] == o]) for o in objects}}
    conditions = list(dict.fromkeys(r.get("condition", "") for r in reports))
    if conditions != [""] and conditions:
        out["conditions"] = {c: block([r for r in reports if r.get("condition", "") == c]) for c in conditions}
    return out


def _candidates(report: dict[str, Any]) -> int | None:
    """The paper's n (candidates stored by step 12) of a trial's last detection, if it had one."""
    pixel = (report.get("grasp") or {}).get("pixel") or {}
    n = pixel.get("n_candidates")
    return n if isinstance(n, int) else None


def format_summary(summary: dict[str, Any]) -> str:
    """A plain-text table: one row per object and the overall row."""
    if summary.get("task") == "clear":
        text = format_clear(summary)
        return text + ("\n" + format_throughput(summary["throughput"], "scenes") if "throughput" in summary else "")
    head = f"{'object':<18} {'trials':>6} {'success':>8} {'grasp':>6} {'place':>6} {'limits':>6} {'contacts':>8} {'wall s':>7}  failures"
    lines = [head, "-" * len(head)]
    rows = list(summary["objects"].items()) + [("overall", summary["overall"])]
    for name, b in rows:
        pct = lambda x: "-" if x is None else f"{100 * x:.0f}%"  # noqa: E731
        wall = b["median_wall_s"].get("total_wall")
        fails = ", ".join(f"{k} x{v}" for k, v in b["failure_reasons"].items()) or "-"
        lines.append(
            f"{name:<18} {b['trials']:>6} {pct(b['success_rate']):>8} {pct(b['grasp_success_rate']):>6} "
            f"{pct(b['place_success_rate']):>6} {b['limits_exceeded']:>6} {b['unwanted_contacts_in_successes']:>8} "
            f"{'-' if wall is None else f'{wall:.2f}':>7}  {fails}"
        )
    if summary.get("conditions"):
        lines += ["", format_conditions(summary["conditions"])]
    if "throughput" in summary:
        lines.append(format_throughput(summary["throughput"]))
    return "\n".join(lines)


def format_conditions(conditions: dict[str, Any]) -> str:
    """One row per condition: trials, success at the first attempt and after retries, attempts, the
    median detection time and the paper's n (the Grade trade-off of its Fig. 21, as pick success)."""
    head = f"{'condition':<26} {'trials':>6} {'first':>6} {'final':>6} {'grasp':>6} {'attempts':>8} {'detect ms':>9} {'n':>6}  failures"
    lines = [head, "-" * len(head)]
    for name, b in conditions.items():
        pct = lambda x: "-" if x is None else f"{100 * x:.0f}%"  # noqa: E731
        fails = ", ".join(f"{k} x{v}" for k, v in b["failure_reasons"].items()) or "-"
        detect = b["median_wall_s"].get("detect")
        n = b.get("median_candidates")
        lines.append(
            f"{name or 'as configured':<26} {b['trials']:>6} {pct(b['first_attempt_success_rate']):>6} "
            f"{pct(b['success_rate']):>6} {pct(b['grasp_success_rate']):>6} {b['attempts']:>8} {'-' if detect is None else f'{1000 * detect:.0f}':>9} "
            f"{'-' if n is None else f'{n:g}':>6}  {fails}"
        )
    return "\n".join(lines)


def run_bench(
    settings: Settings,
    trials: list[Trial],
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

    ``workers`` is capped at the number of trials still to run. With ``resume``, the folder's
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
    finished = 0
    todo: list[Trial] = []
    rerun: list[str] = []
    for t in trials:
        path = trial_dir / f"{t.key}.json"
        if load_trial(path, t) is not None:
            finished += 1
        else:
            todo.append(t)
            if path.exists():
                rerun.append(path.name)
    if rerun and notify:
        notify(f"running {len(rerun)} unreadable or mismatched trial file(s) again: {_shortlist(rerun)}")
    workers = max(1, min(workers, len(todo)))
    atomic.write_json(out / "config.json", record)
    from .pages import plots as report_plots

    report_plots.load()  # before the trials: the page after a Ctrl-C should not wait for matplotlib's import
    interrupted = False
    ran, clock = 0, RunClock(workers)
    try:
        if progress:
            progress(finished, len(trials))
        with contextlib.closing(_execute(data, todo, workers, backend, clock, ray_options)) as results:
            for trial, report in results:
                write_trial(trial_dir, trial, report)
                finished += 1
                ran += 1
                if progress:
                    progress(finished, len(trials))
        wall_s = clock.elapsed()
        if videos > 0:
            from .bench_videos import record_videos

            done = {t.key: r for t in trials if (r := load_trial(trial_dir / f"{t.key}.json", t)) is not None}
            record_videos(data, trials, done, out / VIDEO_DIR, videos, notify)
    except KeyboardInterrupt:
        interrupted = True
        wall_s = clock.elapsed()
    with sigint_ignored():  # a second Ctrl-C must not lose the summary
        atomic.remove_temporaries(trial_dir)  # a write cut off mid-way (its process killed)
        loaded = [(t.key, r) for t in trials if (r := load_trial(trial_dir / f"{t.key}.json", t)) is not None]
        summary = summarise([r for _, r in loaded]) | {
            "out": str(out),
            "workers": clock.workers,
            "backend": backend,
            "trials_planned": len(trials),
            "interrupted": interrupted,
        }
        summary["throughput"] = throughput(ran, wall_s, clock.workers)
        atomic.write_json(out / "summary.json", summary)
        from .pages.bench_page import write_bench_report

        write_bench_report(out, loaded, summary, settings.report, VIDEO_DIR)
    if interrupted:
        raise BenchInterrupted(summary)
    return summary


def throughput(trials_run: int, wall_s: float, workers: int) -> dict[str, Any]:
    """The trials run by this invocation (not those a resume found done), its wall time and the
    trials per wall-minute."""
    return {
        "trials_run": trials_run,
        "wall_s": wall_s,
        "workers": workers,
        "per_minute": 60.0 * trials_run / wall_s if trials_run and wall_s > 0 else None,
    }


def format_throughput(t: dict[str, Any], unit: str = "cycles") -> str:
    """``throughput: 52.3 cycles per minute (100 in 114.7 s, 2 workers)``."""
    if not t.get("per_minute"):
        return f"throughput: no {unit} run"
    return f"throughput: {t['per_minute']:.1f} {unit} per minute ({t['trials_run']} in {t['wall_s']:.1f} s, {t['workers']} workers)"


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


def write_trial(trial_dir: Path, trial: Trial, report: dict[str, Any]) -> None:
    """Write a finished trial: its picture (popped from ``report``, :mod:`~pipeline.runs.pages.thumbnails`)
    as ``<key>.png``, then its report as ``<key>.json`` (the file that marks the trial done), both
    atomically. A trial without a picture leaves no PNG (a stale one from an earlier run is removed)."""
    png = thumbnails.detach(report)
    picture = trial_dir / f"{trial.key}.png"
    if png is not None:
        atomic.write_bytes(picture, png)
    else:
        picture.unlink(missing_ok=True)
    atomic.write_json(trial_dir / f"{trial.key}.json", report)


PRESENTATION_KEYS = ("report.",)
"""Settings that shape only the report page, not a trial: a resume does not compare them (a folder
from before the ``report`` section resumes unchanged)."""

VIDEO_DIR = "videos"
"""Sub-folder of a bench's re-run videos (``bench --videos N``)."""

REPORT_KEYS = frozenset(
    {"success", "grasp_success", "place_success", "failure_reason", "object", "object_ref", "seed"}
    | {"timings_s", "limits", "score"}
)
"""The fields every trial file has (:func:`load_trial` checks them; :func:`failure_report` fills them)."""


def load_trial(path: Path, trial: Trial) -> dict[str, Any] | None:
    """The report in ``path`` if it is a complete report of ``trial`` (its object reference and
    seed, with every field :func:`summarise` reads), else None (missing, not JSON, truncated, ...)."""
    try:
        report = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(report, dict) or not REPORT_KEYS <= report.keys():
        return None
    seed = report["seed"]
    if report["object_ref"] != trial.object_ref or isinstance(seed, bool) or seed != trial.seed:
        return None
    if report.get("condition", "") != trial.condition:
        return None
    if not all(isinstance(report[k], bool) for k in ("success", "grasp_success", "place_success")):
        return None
    if not isinstance(report["object"], str) or not isinstance(report["timings_s"], dict):
        return None
    try:
        summarise([report])  # every figure the summary takes from it is there and has the right type
    except (KeyError, TypeError, ValueError, AttributeError, statistics.StatisticsError):
        return None
    return report


def _check_config(out: Path, data: dict, force: bool, notify: Callable[[str], None] | None) -> dict | None:
    """Compare ``out/config.json`` with the current settings ``data`` before a resume.

    "Configuration" means the validated settings (``--config`` and ``--set``); the objects, trials
    and seeds are not part of it (a resume may add some). Package versions are recorded, not
    compared. A folder without results needs no record. Returns the recorded configuration when it
    differs and ``force`` accepts it, else None.
    """
    path = out / "config.json"
    recorded: dict | None = None
    try:
        loaded = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(loaded, dict) or not isinstance(loaded.get("config"), dict):
            raise ValueError
        recorded = loaded["config"]
    except FileNotFoundError:
        if not any((out / "trials").glob("*.json")):
            return None
        problem = f"--resume: {out} has trial results but no config.json"
    except (OSError, ValueError):
        problem = f"--resume: {path} is unreadable"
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
    data: dict, todo: list[Trial], workers: int, backend: str, clock: RunClock, ray_options: RayOptions | None
) -> _Results:
    if not todo:
        return
    if backend == "ray":
        from .ray_backend import execute

        yield from execute(data, todo, workers, run_trial_safely, _dead, clock, ray_options)
        return
    yield from _execute_local(data, todo, workers)


def _execute_local(data: dict, todo: list[Trial], workers: int) -> _Results:
    """``todo`` in ``workers`` forked processes (:func:`pipeline.runs.workers.run_in_workers`)."""
    from ..task import cycle  # noqa: F401  (imported once here, shared by the forked workers)

    yield from run_in_workers(data, todo, workers, run_trial_safely, _dead)


def _dead(trial: Trial, reason: str) -> dict[str, Any]:
    return failure_report(trial, reason, 0.0)


def with_overrides(data: dict, trial: Trial) -> dict:
    """The settings data of ``trial``: ``data`` with the trial's (dotted key, value) overrides."""
    return with_values(data, trial.overrides) if trial.overrides else data


def run_trial_safely(data: dict, trial: Trial) -> dict[str, Any]:
    """:func:`run_trial` on the trial's settings (:func:`with_overrides`), with an exception (InputError
    included) turned into a failed trial's report."""
    t0 = time.perf_counter()
    try:
        return run_trial(with_overrides(data, trial), trial)
    except Exception as exc:
        return failure_report(trial, _error_reason(exc), time.perf_counter() - t0, traceback.format_exc())


def _error_reason(exc: BaseException) -> str:
    message = " ".join(str(exc).split())
    return f"error: {type(exc).__name__}: {message}" if message else f"error: {type(exc).__name__}"


def failure_report(trial: Trial, reason: str, wall_s: float, trace: str | None = None) -> dict[str, Any]:
    """The report of a trial that gave no cycle result (it raised, or its worker died): a failure with
    every field the summary reads; the object is named by its reference (the file's stem for a path,
    as a cycle names a user's URDF or mesh)."""
    report: dict[str, Any] = {
        "success": False,
        "grasp_success": False,
        "place_success": False,
        "failure_reason": reason,
        "object": Path(trial.object_ref).stem or trial.object_ref,
        "seed": trial.seed,
        "grasp": None,
        "timings_s": {"total_wall": wall_s},
        "planning_time_s": None,
        "limits": None,
        "score": None,
        "log_dir": None,
        "object_ref": trial.object_ref,
        "condition": trial.condition,
        "first_attempt_success": False,
        "attempts": [],
    }
    if trace is not None:
        report["traceback"] = trace
    return report
