"""One flat row per bench trial: the rows of report.html's trial table and of ``trials.csv``.

A pick trial's row (:data:`PICK_COLUMNS`) has its key, condition, object, seed, the outcome (final
and first-attempt success, grasp and place success, failure reason and its kind), attempts, the
paper's n, the score's place error and grasp offset, limits and unwanted contacts, then the wall
time of every stage in milliseconds (``<stage>_ms``, :data:`STAGE_ORDER` first). A clearing scene's
row (:data:`CLEAR_COLUMNS`) has its layout, objects, cleared, picks and end reason instead. A trial
that gave no result (it raised, its worker died) fills what it has; the rest stays empty.

``trials.csv`` is written with the csv module (comma-separated, one header line, booleans as
``True``/``False``, empty cells for missing values), so ``pandas.read_csv`` loads it as it is.
Text cells a spreadsheet would run as a formula (an object named ``=1+1``) start with a single quote
(:mod:`pipeline.csv_cells`).
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from .. import atomic
from ..csv_cells import safe_cell
from ..task.in_hand import DROPPED, EMPTY, TURNED
from .trial_report import ClearTrialReport, PickTrialReport, TrialReport

STAGE_ORDER = ("setup", "capture", "perceive", "detect", "locate", "plan", "execute", "score", "total_wall")
"""The cycle's stages in the order they run (any other stage a report has follows, sorted)."""

PICK_COLUMNS = (
    "key",
    "condition",
    "object",
    "object_ref",
    "seed",
    "success",
    "first_attempt_success",
    "grasp_success",
    "place_success",
    "failure_reason",
    "failure_kind",
    "attempts",
    "n_candidates",
    "place_error_mm",
    "yaw_error_deg",
    "slip_mm",
    "place_turn_deg",
    "turn_gap_change_mm",
    "set_back",
    "dropped",
    "held_after_release",
    "release_shakes",
    "physics_flags",
    "grasp_offset_true_mm",
    "limits_respected",
    "unwanted_contacts",
)
"""A pick trial's columns before its stage times. ``place_turn_deg`` and ``turn_gap_change_mm``: the
last attempt's turn at the lift and what the pad gap did in it; ``set_back``: an attempt turned the
object in the pads and set it back down; ``dropped``: one lost it on the way; ``physics_flags``:
the object file's implausible properties (``;``-separated names)."""

CLEAR_COLUMNS = (
    "key",
    "condition",
    "layout",
    "seed",
    "success",
    "failure_reason",
    "failure_kind",
    "objects",
    "n_objects",
    "n_cleared",
    "percent_cleared",
    "attempts",
    "successful_picks",
    "grasp_success_rate",
    "knocked_off",
    "out_of_view",
    "left_in_hand_after_release",
    "median_pick_wall_ms",
)
"""A clearing scene's columns before its stage times (totals over its picks)."""

LIST_SEPARATOR = ";"
"""Between the names of a list in one csv cell (a scene's objects)."""


def reason_kind(reason: str | None) -> str:
    """A failure reason with every number replaced by ``#``, so reasons that differ only in numbers
    ("placed 57 mm from the target") group together; ``"unknown"`` for none."""
    if reason is None:
        return "unknown"
    return re.sub(r"\d+", "#", reason)


def stage_columns(reports: Iterable[TrialReport]) -> list[str]:
    """``<stage>_ms`` for every stage any report timed, in :data:`STAGE_ORDER` first."""
    stages = {k for r in reports for k in (r.get("timings_s") or {})}
    ordered = [s for s in STAGE_ORDER if s in stages] + sorted(stages - set(STAGE_ORDER))
    return [f"{s}_ms" for s in ordered]


def _ms(seconds: Any) -> float | None:
    return 1000.0 * float(seconds) if isinstance(seconds, int | float) and not isinstance(seconds, bool) else None


def _pick_row(key: str, r: PickTrialReport) -> dict[str, Any]:
    score = r.get("score") or {}
    limits = r.get("limits") or {}
    pixel = (r.get("grasp") or {}).get("pixel") or {}
    contacts = score.get("unwanted_contacts")
    turn, release = score.get("place_turn") or {}, score.get("release") or {}
    physics = r.get("object_physics") or {}
    reasons = [a.get("failure_reason") or "" for a in r.get("attempts") or []]
    return {
        "key": key,
        "condition": r.get("condition", ""),
        "object": r.get("object"),
        "object_ref": r.get("object_ref"),
        "seed": r.get("seed"),
        "success": bool(r.get("success")),
        "first_attempt_success": bool(r.get("first_attempt_success", r.get("success"))),
        "grasp_success": bool(r.get("grasp_success")),
        "place_success": bool(r.get("place_success")),
        "failure_reason": r.get("failure_reason"),
        "failure_kind": None if r.get("success") else reason_kind(r.get("failure_reason")),
        "attempts": len(r.get("attempts") or []),
        "n_candidates": pixel.get("n_candidates"),
        "place_error_mm": score.get("place_error_mm"),
        "yaw_error_deg": score.get("yaw_error_deg"),
        "slip_mm": score.get("slip_mm"),
        "place_turn_deg": turn.get("turn_deg"),
        "turn_gap_change_mm": turn.get("gap_change_mm"),
        "set_back": any(reason.startswith(TURNED) for reason in reasons),
        "dropped": any(reason.startswith((DROPPED, EMPTY)) for reason in reasons),
        "held_after_release": release.get("held_after_release"),
        "release_shakes": release.get("shakes"),
        "physics_flags": LIST_SEPARATOR.join(sorted({f.split(" ", 1)[0] for f in physics.get("flags") or []})),
        "grasp_offset_true_mm": score.get("grasp_offset_true_mm"),
        "limits_respected": limits.get("respected"),
        "unwanted_contacts": None if contacts is None else len(contacts),
    }


def _clear_row(key: str, r: ClearTrialReport) -> dict[str, Any]:
    picks = r.get("picks") or []
    median = r.get("median_pick_wall_s")
    return {
        "key": key,
        "condition": r.get("condition", ""),
        "layout": r.get("layout"),
        "seed": r.get("seed"),
        "success": bool(r.get("success")),
        "failure_reason": r.get("failure_reason"),
        "failure_kind": None if r.get("success") else reason_kind(r.get("failure_reason")),
        "objects": LIST_SEPARATOR.join(r.get("objects") or []),
        "n_objects": r.get("n_objects"),
        "n_cleared": r.get("n_cleared"),
        "percent_cleared": r.get("percent_cleared"),
        "attempts": len(picks),
        "successful_picks": sum(bool(p.get("success")) for p in picks),
        "grasp_success_rate": r.get("grasp_success_rate"),
        "knocked_off": len(r.get("knocked_off") or []),
        "out_of_view": len(r.get("out_of_view") or []),
        "left_in_hand_after_release": r.get("left_in_hand_after_release"),
        "median_pick_wall_ms": _ms(median),
    }


def trial_rows(trials: Sequence[tuple[str, TrialReport]]) -> tuple[list[str], list[dict[str, Any]]]:
    """The columns and one row per (trial key, report), in the given order. A bench whose trials are
    all clearing scenes gets :data:`CLEAR_COLUMNS`, any other :data:`PICK_COLUMNS`; both end with
    the stage times in ms."""
    reports = [r for _, r in trials]
    clear = bool(reports) and all(r["kind"] == "clear" for r in reports)
    stages = stage_columns(reports)
    rows = []
    for key, r in trials:
        if r["kind"] == "clear":
            row = _clear_row(key, r)
        else:
            row = _pick_row(key, r)
        timings = r.get("timings_s") or {}
        row |= {c: _ms(timings.get(c.removesuffix("_ms"))) for c in stages}
        rows.append(row)
    return [*(CLEAR_COLUMNS if clear else PICK_COLUMNS), *stages], rows


def csv_text(columns: Sequence[str], rows: Iterable[dict[str, Any]]) -> str:
    """The rows as CSV text (header line first; None as an empty cell; text that a spreadsheet
    would run escaped, :func:`~pipeline.csv_cells.safe_cell`)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns), extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: "" if row.get(k) is None else safe_cell(row[k]) for k in columns})
    return buf.getvalue()


def write_csv(path: Path, columns: Sequence[str], rows: Iterable[dict[str, Any]]) -> Path:
    """Atomically write ``trials.csv``."""
    return atomic.write_text(path, csv_text(columns, rows))


__all__ = ["CLEAR_COLUMNS", "PICK_COLUMNS", "STAGE_ORDER", "csv_text", "reason_kind", "trial_rows"]
