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
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ...errors import InputError
from ...settings import ReportSettings
from ..trial_report import TrialReport


def _json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def rebuild_bench(out: Path, s: ReportSettings, notify: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Write ``out/report.html`` and ``out/trials.csv`` from ``out/trials/*.json``; returns what was
    written (paths, trials, files skipped)."""
    from ..bench import VIDEO_DIR
    from ..summary import summarise
    from ..trial import Trial, load_trial, trial_of
    from .bench_page import write_bench_report

    previous = _json(out / "summary.json")
    previous = previous if isinstance(previous, dict) else {}
    order = {c: i for i, c in enumerate(previous.get("conditions") or {})}
    found: list[tuple[Trial, TrialReport]] = []
    skipped: list[str] = []
    for path in sorted((out / "trials").glob("*.json")):
        if path.name.startswith("."):
            continue
        data = _json(path)
        trial = trial_of(data)
        report = load_trial(path, trial) if trial is not None and trial.key == path.stem else None
        if trial is None or report is None:
            skipped.append(path.name)
        else:
            found.append((trial, report))
    found.sort(key=lambda tr: (tr[0].seed, order.get(tr[0].condition, len(order)), tr[0].condition, tr[0].object_ref))
    if skipped and notify:
        notify(f"left out {len(skipped)} unreadable or incomplete trial file(s): {', '.join(skipped[:5])}")
    items = [(t.key, r) for t, r in found]
    summary = summarise([r for _, r in items]) | {
        k: previous[k] for k in ("trials_planned", "interrupted", "throughput") if k in previous
    }
    html, csv = write_bench_report(out, items, summary, s, VIDEO_DIR)
    return {"report_html": str(html), "trials_csv": str(csv), "trials": len(items), "skipped": skipped}


def rebuild_run(folder: Path, s: ReportSettings) -> dict[str, Any]:
    """Write ``folder/report.html`` from its ``report.json`` and pictures.

    Raises:
        InputError: ``report.json`` is not a JSON object.
    """
    from .calibration_page import is_calibration, write_calibration_page
    from .run_page import write_run_page

    report = _json(folder / "report.json")
    if not isinstance(report, dict):
        raise InputError(f"{folder / 'report.json'}: not a run report (unreadable or not a JSON object)")
    if is_calibration(report):
        return {"report_html": str(write_calibration_page(folder, report)), "kind": "calibrate"}
    return {"report_html": str(write_run_page(folder, report, s.video_embed_max_mb))}


def rebuild(folder: Path, s: ReportSettings, notify: Callable[[str], None] | None = None) -> dict[str, Any]:
    """:func:`rebuild_bench` for a bench folder, :func:`rebuild_run` for a run folder.

    Raises:
        InputError: ``folder`` is neither.
    """
    if (folder / "trials").is_dir():
        return rebuild_bench(folder, s, notify) | {"kind": "bench"}
    if (folder / "report.json").is_file():
        return {"kind": "run"} | rebuild_run(folder, s)
    raise InputError(f"{folder}: neither a bench folder (no trials/) nor a run folder (no report.json)")


__all__ = ["rebuild", "rebuild_bench", "rebuild_run"]
