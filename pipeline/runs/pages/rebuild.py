"""report.html (and a bench's trials.csv) built again from a folder on disk: ``pickdemo report DIR``.

A **bench folder** (it has ``trials/``) gets :func:`~pipeline.runs.pages.bench_page.write_bench_report`
over every trial file that is a complete report of its trial (the same test as ``--resume``,
:func:`~pipeline.runs.trial.load_trial`, with the trial named by the file's own object, seed and
condition); ``summary.json``, if readable, gives the trials planned, whether the bench was
interrupted and its throughput. Trials are ordered as a bench runs them: by seed, then condition
(in ``summary.json``'s order when it has them), then object. A **run folder** (it has ``report.json``:
``pickdemo run`` or ``clear``) gets its page again (:mod:`pipeline.runs.pages.run_page`), and a
**calibrate folder** its own (:mod:`pipeline.runs.pages.calibration_page`). Nothing else in the
folder is touched.

Only the folder's own files are read (:mod:`pipeline.input_files`): regular files inside it, a JSON
file of at most ``report.max_json_mb``, a picture of at most ``report.picture_embed_max_mb``. A
run folder's ``report.json`` that is not one (a FIFO, a link out of the folder, too large, not JSON,
a field of the wrong type: ``robot: "x"``) is an :class:`~pipeline.errors.InputError` naming the
file and the problem (exit 2). In a bench folder a trial file like that is left out, and so is a
picture or video that is not the folder's own; ``notify`` hears of each kind in one line.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ...errors import InputError
from ...input_files import FolderFiles, read_json_file
from ...settings import ReportSettings
from ..summary import SUMMARY_NAME, carried_over
from ..trial_report import TrialReport, run_report_problem, trial_report_problem

PAGE_FACTS = ("trials_planned", "interrupted", "throughput")
"""What the page shows of an earlier ``summary.json`` (its ``conditions`` give the order only)."""
TRIALS_DIR = "trials"
"""The bench folder's sub-folder of trial files (``<key>.json``) and pictures (``<key>.png``)."""


def _trial_files(out: Path, s: ReportSettings) -> tuple[list[tuple[str, Any, TrialReport]], list[str]]:
    """The complete trial reports of ``out/trials`` as (file stem, trial, report): each file that
    :func:`~pipeline.runs.trial.load_trial` takes as a report of the trial it names, after the file
    and type checks of this module, one per trial (the file named by the trial's key first: a folder
    written before trial keys changed keeps its files' names); and ``name (why)`` of each left out."""
    from ..trial import load_trial, trial_of

    files = FolderFiles(out)
    chosen: dict[str, tuple[str, Any, TrialReport]] = {}
    skipped: list[str] = []
    for path in sorted((out / TRIALS_DIR).glob("*.json"), key=lambda p: p.name):
        if path.name.startswith("."):
            continue
        try:
            data = read_json_file(files.require(f"{TRIALS_DIR}/{path.name}", "trial file"), s.max_json_mb, "trial file")
        except InputError as exc:
            skipped.append(f"{path.name} ({str(exc).rpartition(': ')[2]})")
            continue
        trial = trial_of(data)
        problem = "not a trial report" if trial is None else trial_report_problem(data, trial.kind)
        report = load_trial(path, trial) if trial is not None and problem is None else None
        if trial is None or report is None:
            skipped.append(f"{path.name} ({problem or 'incomplete'})")
            continue
        held = chosen.get(trial.key)
        if held is not None and (held[0] == trial.key or path.stem != trial.key):
            skipped.append(f"{path.name} (the same trial as {held[0]}.json)")
            continue
        if held is not None:
            skipped.append(f"{held[0]}.json (the same trial as {path.name})")
        chosen[trial.key] = (path.stem, trial, report)
    return list(chosen.values()), skipped


def _previous_summary(out: Path, files: FolderFiles, s: ReportSettings) -> tuple[dict[str, Any], str | None]:
    """What the bench's earlier ``summary.json`` hands the page (:func:`~pipeline.runs.summary.carried_over`;
    nothing when there is none) and what is wrong with it, in one line."""
    if not os.path.lexists(out / SUMMARY_NAME):
        return {}, None
    try:
        data = read_json_file(files.require(SUMMARY_NAME, "summary"), s.max_json_mb, "summary")
    except InputError as exc:
        return {}, str(exc)
    previous, problem = carried_over(data)
    return previous, None if problem is None else f"summary {out / SUMMARY_NAME}: {problem}"


def rebuild_bench(out: Path, s: ReportSettings, notify: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Write ``out/report.html`` and ``out/trials.csv`` from ``out/trials/*.json``; returns what was
    written (paths, trials, the trial files left out by name)."""
    from ..bench import VIDEO_DIR
    from ..summary import summarise
    from .bench_page import write_bench_report

    files = FolderFiles(out, s.picture_embed_max_mb)
    previous, problem = _previous_summary(out, files, s)
    if problem and notify:
        notify(f"{problem}; the page is built without it")
    order = {c: i for i, c in enumerate(previous.get("conditions") or {})}
    found, skipped = _trial_files(out, s)
    found.sort(key=lambda f: (f[1].seed, order.get(f[1].condition, len(order)), f[1].condition, f[1].object_ref))
    if skipped and notify:
        more = f", and {len(skipped) - 5} more" if len(skipped) > 5 else ""
        notify(f"left out {len(skipped)} unreadable or incomplete trial file(s): {', '.join(skipped[:5])}{more}")
    items = [(stem, r) for stem, _, r in found]
    summary = summarise([r for _, r in items]) | {k: previous[k] for k in PAGE_FACTS if k in previous}
    html, csv = write_bench_report(out, items, summary, s, VIDEO_DIR, files)
    if (notice := files.notice()) and notify:
        notify(notice)
    return {
        "report_html": str(html),
        "trials_csv": str(csv),
        "trials": len(items),
        "skipped": [entry.partition(" (")[0] for entry in skipped],
        "files_left_out": list(files.skipped),
    }


def rebuild_run(folder: Path, s: ReportSettings, notify: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Write ``folder/report.html`` from its ``report.json`` and pictures.

    Raises:
        InputError: ``report.json`` is not the folder's own regular file, is too large, is not a
            JSON object, or has a field of the wrong type (one line naming the file and the field).
    """
    from .calibration_page import calibration_problem, is_calibration, write_calibration_page
    from .run_page import write_run_page

    files = FolderFiles(folder, s.picture_embed_max_mb)
    path = Path(folder) / "report.json"
    report = read_json_file(files.require("report.json", "run report"), s.max_json_mb, "run report")
    if not isinstance(report, dict):
        raise InputError(f"{path}: not a run report (a JSON {type(report).__name__}, not an object)")
    calibration = is_calibration(report)
    problem = calibration_problem(report) if calibration else run_report_problem(report)
    if problem:
        raise InputError(f"{path}: not a run report ({problem})")
    if calibration:
        done = {"report_html": str(write_calibration_page(folder, report, files)), "kind": "calibrate"}
    else:
        done = {"report_html": str(write_run_page(folder, report, s.video_embed_max_mb, files))}
    if (notice := files.notice()) and notify:
        notify(notice)
    return done | {"files_left_out": list(files.skipped)}


def rebuild(folder: Path, s: ReportSettings, notify: Callable[[str], None] | None = None) -> dict[str, Any]:
    """:func:`rebuild_bench` for a bench folder, :func:`rebuild_run` for a run folder.

    Raises:
        InputError: ``folder`` is neither, or its report.json is unusable (:func:`rebuild_run`).
    """
    if (folder / TRIALS_DIR).is_dir():
        return rebuild_bench(folder, s, notify) | {"kind": "bench"}
    if os.path.lexists(folder / "report.json"):
        return {"kind": "run"} | rebuild_run(folder, s, notify)
    raise InputError(f"{folder}: neither a bench folder (no trials/) nor a run folder (no report.json)")


__all__ = ["rebuild", "rebuild_bench", "rebuild_run"]
