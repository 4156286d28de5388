"""One trial of a bench: what it is (:class:`Trial`), running it safely in a worker, and its report
on disk (written atomically as ``<out>/trials/<key>.json``, read back only when it is complete).

Workers (:mod:`pipeline.runs.workers`, :mod:`pipeline.runs.ray_backend`) run
:func:`run_trial_safely`; the driver (:mod:`pipeline.runs.bench`) writes and loads the files; the
summary (:mod:`pipeline.runs.summary`) and the pages read the reports.
"""

from __future__ import annotations

import hashlib
import os
import statistics
import time
import traceback
from collections.abc import Generator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast, get_args

from .. import atomic
from ..errors import InputError
from ..input_files import read_json_object
from ..settings import validate_settings
from .clear_bench import parse_scene_ref, run_clear_trial
from .conditions import with_values
from .pages import thumbnails
from .trial_report import (
    ClearTrialReport,
    PickTrialReport,
    RequiredFields,
    TrialKind,
    TrialReport,
    trial_report_problem,
)

TRIAL_KINDS: tuple[TrialKind, ...] = get_args(TrialKind)


@dataclass(frozen=True)
class Trial:
    """One cycle to run: an object reference and a seed, under a condition (``condition`` names it,
    ``overrides`` are its (dotted settings key, value) pairs, e.g. a fault level or a grid value;
    none: the configuration as it is). A ``clear`` trial's reference names its scene
    (:func:`~pipeline.runs.clear_bench.scene_ref`: layout, object source, object count)."""

    object_ref: str
    seed: int
    condition: str = ""
    overrides: tuple[tuple[str, Any], ...] = ()
    kind: TrialKind = "pick"

    def __post_init__(self) -> None:
        if self.kind not in TRIAL_KINDS:
            raise ValueError(f"trial kind {self.kind!r}: not one of {', '.join(TRIAL_KINDS)}")
        if (self.kind == "clear") != (parse_scene_ref(self.object_ref) is not None):
            wanted = "a scene reference (clear:<layout>:<source>:<count>)" if self.kind == "clear" else "an object"
            raise ValueError(f"trial {self.object_ref!r}: a {self.kind} trial names {wanted}")

    @property
    def key(self) -> str:
        """``[<condition>__]<object>_<seed>``: the name of the trial's result file. ``<object>`` is a
        registered name as it is, a path's file name and a hash of the path (two files of one name
        in two folders are two objects)."""
        name = atomic.safe_name(Path(self.object_ref).name, "object")
        if Path(self.object_ref).name != self.object_ref:
            digest = hashlib.sha1(os.path.normpath(self.object_ref).encode("utf-8", "surrogatepass")).hexdigest()
            name = f"{name}-{digest[:8]}"
        base = f"{name}_{self.seed}"
        return f"{atomic.safe_name(self.condition, 'condition')}__{base}" if self.condition else base


Results = Generator[tuple[Trial, TrialReport], None, None]


def report_kind(report: Mapping[str, Any]) -> TrialKind:
    """The kind of the trial a report is of: its ``kind`` field, or for a report written before
    reports carried one, a clearing task's marks (``task: clear``, a scene reference)."""
    kind = report.get("kind")
    if kind in TRIAL_KINDS:
        return kind
    legacy = report.get("task") == "clear" or parse_scene_ref(str(report.get("object_ref", ""))) is not None
    return "clear" if legacy else "pick"


def trial_of(report: Any) -> Trial | None:
    """The trial a report (read back from a trial file) says it is of: its object reference, seed,
    condition and kind (overrides are not kept in reports); None if those fields are not there."""
    if not isinstance(report, dict) or not isinstance(report.get("object_ref"), str):
        return None
    if type(report.get("seed")) is not int:
        return None
    try:
        return Trial(report["object_ref"], report["seed"], str(report.get("condition", "")), kind=report_kind(report))
    except ValueError:
        return None


def run_trial(settings_data: dict, trial: Trial) -> TrialReport:
    """Run one cycle in this process and return its compact report (no config; its grasp overlay as
    base64 PNG under :data:`~pipeline.runs.pages.thumbnails.OVERLAY_KEY`, which the driver pops)."""
    from ..task.cycle import run_cycle
    from .report import build_report

    settings = validate_settings(settings_data)
    if trial.kind == "clear":  # a clearing scene (bench --task clear)
        clear = run_clear_trial(settings, trial.object_ref, trial.seed)
        clear["object_ref"], clear["condition"] = trial.object_ref, trial.condition
        return clear
    t0 = time.perf_counter()
    result = run_cycle(settings, trial.object_ref, trial.seed)
    run_report = build_report(result, None, time.perf_counter() - t0)
    del run_report["config"], run_report["versions"]
    run_report |= {"kind": "pick", "object_ref": trial.object_ref, "condition": trial.condition}
    report = cast(PickTrialReport, run_report)  # a run's report.json less its config and versions
    return thumbnails.attach(report, thumbnails.cycle_thumbnail(result, settings.report.thumbnail_px))


def with_overrides(data: dict, trial: Trial) -> dict:
    """The settings data of ``trial``: ``data`` with the trial's (dotted key, value) overrides."""
    return with_values(data, trial.overrides) if trial.overrides else data


def run_trial_safely(data: dict, trial: Trial) -> TrialReport:
    """:func:`run_trial` on the trial's settings (:func:`with_overrides`), with an exception (InputError
    included) turned into a failed trial's report."""
    t0 = time.perf_counter()
    try:
        report = run_trial(with_overrides(data, trial), trial)
    except Exception as exc:
        report = failure_report(trial, _error_reason(exc), time.perf_counter() - t0, traceback.format_exc())
    report["worker"] = worker_state()
    return report


def worker_state() -> dict[str, Any]:
    """The process a trial ran in, after it: its pid, resident memory (MB) and open file
    descriptors (None where /proc does not tell). A long bench shows whether a worker grows."""
    import os

    rss_mb = fds = None
    try:
        with open("/proc/self/statm", encoding="ascii") as f:
            rss_mb = int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
        fds = len(os.listdir("/proc/self/fd"))
    except (OSError, ValueError, IndexError):
        pass
    return {"pid": os.getpid(), "rss_mb": rss_mb, "fds": fds}


def _error_reason(exc: BaseException) -> str:
    message = " ".join(str(exc).split())
    return f"error: {type(exc).__name__}: {message}" if message else f"error: {type(exc).__name__}"


def failure_report(trial: Trial, reason: str, wall_s: float, trace: str | None = None) -> TrialReport:
    """The report of a trial that gave no cycle result (it raised, or its worker died): a failure with
    every field the summary reads; the object is named by its reference (the file's stem for a path,
    as a cycle names a user's URDF or mesh)."""
    common: RequiredFields = {
        "success": False,
        "grasp_success": False,
        "place_success": False,
        "failure_reason": reason,
        "object": Path(trial.object_ref).stem or trial.object_ref,
        "object_ref": trial.object_ref,
        "seed": trial.seed,
        "condition": trial.condition,
        "timings_s": {"total_wall": wall_s},
        "limits": None,
        "score": None,
    }
    report: TrialReport
    if trial.kind == "clear":  # a scene with no object cleared and no pick, ended by its error
        report = ClearTrialReport(kind="clear", log_dir=None, **common)
    else:
        report = PickTrialReport(
            kind="pick",
            log_dir=None,
            grasp=None,
            planning_time_s=None,
            first_attempt_success=False,
            attempts=[],
            **common,
        )
    if trace is not None:
        report["traceback"] = trace
    return report


def write_trial(trial_dir: Path, trial: Trial, report: TrialReport) -> None:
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


REPORT_KEYS = frozenset(RequiredFields.__required_keys__ - {"condition"})
"""The fields every trial file has (:class:`~pipeline.runs.trial_report.RequiredFields`; :func:`load_trial`
checks them, and reads a file without ``condition``, or ``kind``, as an older one: no condition, the
kind its reference names)."""


def load_trial(path: Path, trial: Trial, max_json_mb: float | None = None) -> TrialReport | None:
    """The report in ``path`` if it is a complete report of ``trial`` (its object reference and
    seed, with every field :func:`summarise` reads, each of its type), else None (missing, not a
    regular file, over ``max_json_mb``, not JSON, truncated, a field of the wrong type, ...)."""
    try:
        report = read_json_object(path, max_json_mb, "trial file")
    except InputError:
        return None
    if trial_report_problem(report, trial.kind) is not None or not REPORT_KEYS <= report.keys():
        return None
    seed = report["seed"]
    if report["object_ref"] != trial.object_ref or isinstance(seed, bool) or seed != trial.seed:
        return None
    if report.get("condition", "") != trial.condition or report_kind(report) != trial.kind:
        return None
    if not all(isinstance(report[k], bool) for k in ("success", "grasp_success", "place_success")):
        return None
    if not isinstance(report["object"], str) or not isinstance(report["timings_s"], dict):
        return None
    try:
        from .summary import summarise

        report["kind"] = trial.kind  # (older files: the kind and condition as found)
        report.setdefault("condition", "")
        summarise([cast(TrialReport, report)])  # every figure the summary takes from it is there and has the right type
    except (KeyError, TypeError, ValueError, AttributeError, statistics.StatisticsError):
        return None
    return cast(TrialReport, report)  # checked above


__all__ = [
    "REPORT_KEYS",
    "TRIAL_KINDS",
    "Results",
    "Trial",
    "TrialKind",
    "failure_report",
    "load_trial",
    "report_kind",
    "run_trial",
    "run_trial_safely",
    "trial_of",
    "with_overrides",
    "write_trial",
]
