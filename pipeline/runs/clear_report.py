"""A clearing run on disk: ``report.json``, ``picks.png`` (every pick's detection, a contact sheet) and
``report.html``.

``report.json`` keys (DESIGN.md's contract and more): task ("clear"), layout, seed, objects,
end_reason (why the loop ended), failure_reason (the same, None when every object was cleared),
n_objects, n_cleared, percent_cleared (0-100), attempts (grasps tried: every pick but a last look
that found no object with a grip zone), grasp_success_rate (0-1, of those), success (every
object in the bin), cleared, knocked_off, out_of_view, left_in_view (names), median_pick_wall_s,
timings_s (stage totals), picks (one per attempt: object, success, reason, objects seen, grasp
box centre x, y, stage times), log_dir, config, versions.
"""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from .. import atomic
from ..input_files import FolderFiles
from ..task.clear_result import ClearResult
from . import runlog
from .pages.run_page import write_run_page
from .report import robot_json

SHEET_TILE_PX = 700
"""Height of one pick's picture on the contact sheet, pixels: near the detection view's own (its
captions, drawn at 11 px, stay readable; at 360 px they were 5 px)."""

SHEET_COLUMNS = 3
"""Pictures per row of the contact sheet (three of 700 px: a 2,000 px wide sheet)."""


def build_clear_report(r: ClearResult, log_dir: Path | None, wall_s: float) -> dict[str, Any]:
    """The clearing run's report as a JSON-ready dict (module notes)."""
    walls = [sum(p.timings_s.values()) for p in r.picks]
    return {
        "task": "clear",
        "success": bool(r.objects) and len(r.cleared) == len(r.objects),
        "layout": r.layout,
        "seed": r.seed,
        "robot": robot_json(r.settings),
        "objects": r.objects,
        "end_reason": r.end_reason,
        "failure_reason": None if bool(r.objects) and len(r.cleared) == len(r.objects) else r.end_reason,
        "n_objects": len(r.objects),
        "n_cleared": len(r.cleared),
        "percent_cleared": r.percent_cleared,
        "attempts": len(r.grasp_attempts),
        "grasp_success_rate": r.grasp_success_rate,
        "cleared": r.cleared,
        "knocked_off": r.knocked_off,
        "left_in_hand_after_release": r.left_in_hand,
        "out_of_view": r.out_of_view,
        "left_in_view": r.left_in_view,
        "median_pick_wall_s": statistics.median(walls) if walls else None,
        "timings_s": dict(r.timings_s) | {"total_wall": wall_s},
        "picks": [
            {
                "index": p.index,
                "object": p.target,
                "success": p.success,
                "reason": p.failure_reason,
                "n_objects_seen": p.n_objects_seen,
                "grasp": None
                if p.grasp_xy_m is None
                else {"x_m": float(p.grasp_xy_m[0]), "y_m": float(p.grasp_xy_m[1])},
                "timings_s": dict(p.timings_s),
                "release": p.release,
            }
            for p in r.picks
        ],
        "log_dir": None if log_dir is None else str(log_dir),
        "config": r.settings.model_dump(mode="json"),
        "versions": runlog.package_versions(),
    }


def contact_sheet(pictures: list[np.ndarray]) -> np.ndarray | None:
    """The pictures (BGR) scaled to one height, ``SHEET_COLUMNS`` a row, white-padded."""
    if not pictures:
        return None
    tiles = []
    for pic in pictures:
        scale = SHEET_TILE_PX / pic.shape[0]
        tiles.append(cv2.resize(pic, (round(pic.shape[1] * scale), SHEET_TILE_PX), interpolation=cv2.INTER_AREA))
    width = max(t.shape[1] for t in tiles)
    tiles = [
        cv2.copyMakeBorder(t, 0, 0, 0, width - t.shape[1], cv2.BORDER_CONSTANT, value=(255, 255, 255)) for t in tiles
    ]
    blank = np.full_like(tiles[0], 255)
    rows = []
    for i in range(0, len(tiles), SHEET_COLUMNS):
        row = tiles[i : i + SHEET_COLUMNS]
        row += [blank] * (SHEET_COLUMNS - len(row)) if len(tiles) > SHEET_COLUMNS else []
        rows.append(np.hstack(row))
    return np.vstack(rows)


def write_clear(r: ClearResult, folder: Path, wall_s: float) -> dict[str, Any]:
    """Write ``picks.png``, then ``report.json`` and ``report.html`` (:mod:`pipeline.runs.pages.run_page`),
    atomically; returns the report."""
    folder = Path(folder)
    sheet = contact_sheet([p.picture for p in r.picks if p.picture is not None])
    if sheet is not None:
        atomic.write_image(folder / "picks.png", sheet)
    report = build_clear_report(r, folder, wall_s)
    runlog.write_report(folder, report)
    pages = r.settings.report
    write_run_page(folder, report, pages.video_embed_max_mb, FolderFiles(folder, pages.picture_embed_max_mb))
    return report


__all__ = ["build_clear_report", "contact_sheet", "write_clear"]
