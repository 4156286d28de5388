"""A bench at a glance: ``report.html`` and ``trials.csv`` beside ``summary.json``.

:func:`write_bench_report` writes both (atomically) from the trial files a bench folder holds, at
the end of every bench (finished, interrupted, resumed, ``--task clear``) and from ``pickdemo report
DIR``. The page (:func:`bench_page`), self-contained (:mod:`pipeline.runs.pages.html`), has:

* success overall, per object and per condition (``--grid`` value or ``--faults`` condition), final
  and first-attempt, each with its 95 % Wilson interval (:mod:`pipeline.runs.pages.rates`);
* the Grade trade-off (median detection time, median n, pick success against Grade) when the grid is
  over ``detector.grade_deg``;
* failure reasons, counted by kind, with the trials that had them;
* the wall-time distribution of every stage (box plots);
* a gallery of the trials' grasp overlays (``trials/<key>.png``), failures first: every failure up
  to ``report.gallery_failures_max``, then ``report.gallery_successes_max`` successes spread over the
  bench, saying how many of how many are shown;
* the re-run videos (``videos/<key>.mp4``, ``bench --videos N``), embedded up to
  ``report.video_embed_max_mb``, else linked beside the page;
* every trial in one table (:mod:`pipeline.runs.trials_table`), failures marked.

Only the folder's own files are embedded (:class:`~pipeline.input_files.FolderFiles`): a picture or a
video that is a link out of the folder, a FIFO, a device or too large is left out, and the caller
hears of it from ``files.skipped``.

A clearing bench (``--task clear``) gets the same page over scenes: scenes cleared, objects cleared
and pick success per layout, end reasons, per-pick stage times, the scenes' pick pictures.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ... import atomic
from ...errors import InputError
from ...input_files import FolderFiles, read_json_object
from ...settings import ReportSettings
from ..bench_videos import BenchVideo
from ..trials_table import stage_columns, trial_rows, write_csv
from . import html as h
from . import plots as report_plots
from .bench_sections import (
    failures_section,
    gallery_section,
    grade_section,
    grid_key,
    natural_key,
    rate_cell,
    rate_section,
    stages_section,
    sweep_section,
    trials_section,
    videos_section,
)
from .calibration_axis import calibration_section
from .items import ClearItem, Item, PickItem, clear_items, final_rate, first_rate, group, pick_items
from .rates import Rate, rate

GRADE_KEY = "detector.grade_deg"
"""The grid key whose conditions get the Grade trade-off plot."""
HTML_NAME, CSV_NAME = "report.html", "trials.csv"


# --- the pages ---------------------------------------------------------------------------------------


def _header(items: Sequence[Item], summary: dict[str, Any], out: Path, what: str) -> str:
    planned = summary.get("trials_planned")
    facts = [f"{len(items)} {what}" + (f" of {planned} planned" if planned else "")]
    robots = sorted({name for _, r in items if (name := (r.get("robot") or {}).get("name"))})
    if robots:
        facts.append(f"{'robots' if len(robots) > 1 else 'robot'}: {', '.join(robots)}")
    if summary.get("interrupted"):
        facts.append("INTERRUPTED: partial results (pickdemo bench --resume --out ... runs the rest)")
    t = summary.get("throughput") or {}
    if t.get("per_minute"):
        unit = "scenes" if what == "scenes" else "cycles"  # the words the command line prints
        facts.append(
            f"{t['per_minute']:.1f} {unit} per minute ({t['trials_run']} run in {t['wall_s']:.1f} s, {t['workers']} worker{'' if t['workers'] == 1 else 's'})"
        )
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    facts.append(f"folder {out}; page written {stamp}")
    return "".join(h.note(f) for f in facts)


def _pick_overall(items: Sequence[PickItem]) -> str:
    n = len(items)
    rows = [
        ["picked and placed (final)", rate_cell(final_rate(items))],
        ["at the first attempt", rate_cell(first_rate(items))],
        ["grasped (final)", rate_cell(rate(sum(bool(r.get("grasp_success")) for _, r in items), n))],
        ["attempts", str(sum(max(1, len(r.get("attempts", []))) for _, r in items))],
        ["limits exceeded", str(sum(1 for _, r in items if (r.get("limits") or {}).get("respected") is False))],
        [
            "unwanted contacts in successes",
            str(sum(len((r.get("score") or {}).get("unwanted_contacts") or []) for _, r in items if r.get("success"))),
        ],
    ]
    return h.section(
        "Overall", h.table(["", "value"], [[h.esc(a), b] for a, b in rows], text_columns=(0,)), anchor="overall"
    )


def _pick_sections(items: Sequence[PickItem]) -> list[str]:
    parts = [_pick_overall(items)]
    parts.append(
        rate_section(
            "Success per object",
            dict(sorted(group(items, lambda r: str(r.get("object"))).items(), key=lambda kv: natural_key(kv[0]))),
            False,
            "objects",
        )
    )
    conditions = group(items, lambda r: str(r.get("condition", "")))
    if list(conditions) != [""]:
        key = grid_key(list(conditions))
        title = f"Success per grid value ({key})" if key else "Success per fault condition"
        parts.append(rate_section(title, conditions, True, "conditions"))
        if key == GRADE_KEY:
            parts.append(grade_section(conditions))
        else:
            parts.append(
                sweep_section(conditions, {"picked and placed": final_rate, "at the first attempt": first_rate})
            )
    parts.append(failures_section(items, "trials"))
    names = [c.removesuffix("_ms") for c in stage_columns(r for _, r in items)]
    stages = {k: [float(r["timings_s"][k]) for _, r in items if k in (r.get("timings_s") or {})] for k in names}
    parts.append(stages_section(stages, "trial"))
    return parts


def _clear_block(items: Sequence[ClearItem]) -> tuple[Rate, Rate, Rate]:
    scenes = final_rate(items)
    objects = rate(
        sum(int(r.get("n_cleared") or 0) for _, r in items), sum(int(r.get("n_objects") or 0) for _, r in items)
    )
    from ...task.clear import NO_GRASP  # (the task's modules load the simulator: only when a clear is shown)

    # Grasps tried: a last look that found no object with a grip zone is none (ClearResult.grasp_attempts).
    picks = [p for _, r in items for p in r.get("picks") or [] if p.get("reason") != NO_GRASP]
    return scenes, objects, rate(sum(bool(p.get("success")) for p in picks), len(picks))


def _clear_sections(items: Sequence[ClearItem]) -> list[str]:
    groups = group(items, lambda r: str(r.get("layout") or r.get("object") or "?"))
    if any(r.get("condition") for _, r in items):
        groups = group(
            items, lambda r: f"{r.get('layout') or r.get('object')} / {r.get('condition') or 'as configured'}"
        )
    rows, labels, picks_rates = [], [], []
    for name, v in [*groups.items(), ("overall", list(items))]:
        scenes, objects, picks = _clear_block(v)
        rows.append([h.esc(name), str(len(v)), rate_cell(scenes), rate_cell(objects), rate_cell(picks)])
        if name != "overall":
            labels.append(name)
            picks_rates.append(picks)
    table = h.table(
        ["layout", "scenes", "cleared whole (95 % CI)", "objects cleared (95 % CI)", "picks succeeded (95 % CI)"],
        rows,
        text_columns=(0,),
    )
    chart = report_plots.rate_chart(labels, picks_rates, None, "Pick success per layout")
    parts = [
        h.section(
            "Clearing per layout",
            h.note("Objects and picks of one scene are not independent trials: read their intervals as rough."),
            table,
            h.figure(chart, "Pick success per layout"),
            anchor="overall",
        ),
        failures_section(items, "scenes"),
    ]
    by_condition = group(items, lambda r: str(r.get("condition", "")))
    if list(by_condition) != [""]:
        parts.insert(
            1,
            sweep_section(
                by_condition,
                {"objects cleared": lambda v: _clear_block(v)[1], "picks succeeded": lambda v: _clear_block(v)[2]},
            ),
        )
    every_pick = [p for _, r in items for p in r.get("picks") or []]
    names = list(dict.fromkeys(k for p in every_pick for k in p.get("timings_s") or {}))
    stage_s = {k: [float(p["timings_s"][k]) for p in every_pick if k in (p.get("timings_s") or {})] for k in names}
    stage_s["pick total"] = [sum((p.get("timings_s") or {}).values()) for p in every_pick]
    parts.append(stages_section(stage_s, "pick"))
    return parts


def bench_page(
    items: Sequence[Item],
    summary: dict[str, Any],
    out: Path,
    s: ReportSettings,
    videos: Sequence[BenchVideo],
    files: FolderFiles | None = None,
) -> str:
    """The bench's report.html (module notes); ``items`` in bench order, pictures in ``out/trials``,
    read through ``files`` (by default a :class:`~pipeline.input_files.FolderFiles` of ``out``
    capped at ``report.picture_embed_max_mb``: the files it leaves out are in its ``skipped``)."""
    files = files or FolderFiles(out, s.picture_embed_max_mb)
    clears = clear_items(items)
    clear = bool(items) and len(clears) == len(items)
    what = "scenes" if clear else "trials"
    body = [_header(items, summary, out, what)]
    if items:
        body += _clear_sections(clears) if clear else _pick_sections(pick_items(items))
        body.append(calibration_section(items, summary.get("calibrations") or []))
        body.append(gallery_section(items, files, s, what))
        body.append(videos_section(videos, files, s.video_embed_max_mb))
        body.append(trials_section(items, clear))
    else:
        body.append(h.note("No trial has finished yet."))
    return h.document(f"pickdemo bench: {out.name}", "\n".join(p for p in body if p))


def folder_videos(files: FolderFiles, video_dir: str, max_json_mb: float) -> list[BenchVideo]:
    """The re-run videos of the folder (``<video_dir>/<key>.mp4``, sorted by key), each with what its
    ``<key>.json`` record says when that is a regular file of the folder, a JSON object of at most
    ``max_json_mb`` MB (as :func:`~pipeline.runs.bench_videos.load_videos`, through ``files``)."""
    folder = Path(files.folder) / video_dir
    out = []
    for mp4 in sorted(folder.glob("*.mp4")) if folder.is_dir() else []:
        if mp4.name.startswith("."):
            continue
        record = files.path(f"{video_dir}/{mp4.stem}.json")
        try:
            meta = {} if record is None else read_json_object(record, max_json_mb, "video record")
        except InputError as exc:
            files.refuse(f"{video_dir}/{mp4.stem}.json", str(exc).rpartition(": ")[2])
            meta = {}
        out.append(
            BenchVideo(mp4.stem, mp4, meta.get("success"), meta.get("recorded_success"), meta.get("failure_reason"))
        )
    return out


def write_bench_report(
    out: Path,
    items: Sequence[Item],
    summary: dict[str, Any],
    s: ReportSettings,
    video_dir: str,
    files: FolderFiles | None = None,
) -> tuple[Path, Path]:
    """Write ``trials.csv`` and ``report.html`` into ``out`` (atomically); returns their paths.
    ``files``: as :func:`bench_page`."""
    out = Path(out)
    columns, rows = trial_rows(items)
    csv_path = write_csv(out / CSV_NAME, columns, rows)
    files = files or FolderFiles(out, s.picture_embed_max_mb)
    page = bench_page(items, summary, out, s, folder_videos(files, video_dir, s.max_json_mb), files)
    return atomic.write_text(out / HTML_NAME, page), csv_path


__all__ = ["bench_page", "folder_videos", "write_bench_report"]
