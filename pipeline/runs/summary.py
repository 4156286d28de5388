"""A bench's summary: success rates, failure reasons, limits, contacts and stage medians, overall,
per object and per condition, as ``summary.json`` holds them and as plain text."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any, cast

from typing_extensions import TypedDict

from ..task.in_hand import DROPPED, EMPTY, TURNED
from .clear_bench import format_clear, summarise_clear
from .medians import median_or_none
from .trial_report import PickTrialReport, TrialReport, typed_problem
from .trials_table import reason_kind as _reason_kind

SUMMARY_NAME = "summary.json"
"""The summary's file in a bench folder."""


def summarise(reports: Sequence[TrialReport]) -> dict[str, Any]:
    """Success rates, failure reasons, limits and contacts, and median wall times per stage
    (clearing scenes: :func:`~pipeline.runs.clear_bench.summarise_clear`)."""
    clears = [r for r in reports if r["kind"] == "clear"]
    if reports and len(clears) == len(reports):  # scenes, and scenes that raised
        return summarise_clear(clears)
    picks = [r for r in reports if r["kind"] == "pick"]

    def block(rs: Sequence[PickTrialReport]) -> dict[str, Any]:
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
            "attempts": sum(max(1, len(r.get("attempts", []))) for r in rs),
            "grasp_success_rate": sum(r["grasp_success"] for r in rs) / n if n else None,
            "place_success_rate": sum(r["place_success"] for r in rs) / n if n else None,
            "failure_reasons": dict(Counter(_reason_kind(r["failure_reason"]) for r in rs if not r["success"])),
            "limits_exceeded": sum(1 for r in rs if r["limits"] is not None and not r["limits"]["respected"]),
            "unwanted_contacts_in_successes": sum(len(_score(r)["unwanted_contacts"]) for r in ok),
            "median_wall_s": {
                k: median_or_none([r["timings_s"][k] for r in rs if k in r["timings_s"]]) for k in stages
            },
            "median_place_error_mm": median_or_none([_score(r)["place_error_mm"] for r in ok]),
            "median_grasp_offset_true_mm": median_or_none([_score(r)["grasp_offset_true_mm"] for r in ok]),
            "median_candidates": median_or_none([float(c) for c in map(_candidates, rs) if c is not None]),
            "median_slip_mm": median_or_none(
                [float(v) for r in rs if isinstance(v := (r["score"] or {}).get("slip_mm"), int | float)]
            ),
            "set_backs": sum(_attempt_reasons(r, TURNED) for r in rs),
            "drops": sum(_attempt_reasons(r, DROPPED, EMPTY) for r in rs),
            "left_in_hand_after_release": sum(
                bool(((r["score"] or {}).get("release") or {}).get("held_after_release")) for r in rs
            ),
        }

    objects = sorted({r["object"] for r in picks})
    out = {"overall": block(picks), "objects": {o: block([r for r in picks if r["object"] == o]) for o in objects}}
    conditions = list(dict.fromkeys(r.get("condition", "") for r in picks))
    if conditions != [""] and conditions:
        out["conditions"] = {c: block([r for r in picks if r.get("condition", "") == c]) for c in conditions}
    return out


def _score(report: PickTrialReport) -> dict[str, Any]:
    """A successful pick's score (a success without one is a broken report: KeyError, refused)."""
    score = report["score"]
    if score is None:
        raise KeyError("score")
    return cast(dict[str, Any], score)  # its figures read as the summary takes them (a wrong type: refused)


def _attempt_reasons(report: PickTrialReport, *starts: str) -> int:
    """How many of a trial's attempts ended for a reason that starts with one of ``starts``."""
    return sum(str(a.get("failure_reason") or "").startswith(starts) for a in report.get("attempts") or [])


def _candidates(report: PickTrialReport) -> int | None:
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
    if summary.get("calibrations"):
        from .calibrated import format_calibrations

        lines += ["", format_calibrations(summary["calibrations"], summary.get("conditions"))]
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


def throughput(trials_run: int, wall_s: float, workers: int) -> dict[str, Any]:
    """The trials run by this invocation (not those a resume found done), its wall time and the
    trials per wall-minute."""
    return {
        "trials_run": trials_run,
        "wall_s": wall_s,
        "workers": workers,
        "per_minute": 60.0 * trials_run / wall_s if trials_run and wall_s > 0 else None,
    }


class Throughput(TypedDict):
    """A bench invocation's pace (:func:`throughput`)."""

    trials_run: int
    wall_s: float
    workers: int
    per_minute: float | None


class CarriedOver(TypedDict, total=False):
    """What a rebuilt page takes from an earlier ``summary.json`` (the rest it computes again)."""

    trials_planned: int
    interrupted: bool
    throughput: Throughput
    conditions: dict[str, Any]


def carried_over(data: Any) -> tuple[dict[str, Any], str | None]:
    """The :class:`CarriedOver` fields of ``data`` (an earlier ``summary.json`` read back) and None,
    or nothing and what is wrong with their types (one line)."""
    problem = typed_problem(data, CarriedOver)
    if problem is not None:
        return {}, problem
    return {k: data[k] for k in CarriedOver.__annotations__ if k in data}, None


def format_throughput(t: dict[str, Any], unit: str = "cycles") -> str:
    """``throughput: 52.3 cycles per minute (100 in 114.7 s, 2 workers)``."""
    if not t.get("per_minute"):
        return f"throughput: no {unit} run"
    return f"throughput: {t['per_minute']:.1f} {unit} per minute ({t['trials_run']} in {t['wall_s']:.1f} s, {t['workers']} worker{'' if t['workers'] == 1 else 's'})"


__all__ = [
    "SUMMARY_NAME",
    "CarriedOver",
    "Throughput",
    "carried_over",
    "format_conditions",
    "format_summary",
    "format_throughput",
    "summarise",
    "throughput",
]
