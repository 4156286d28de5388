"""Synthetic trial reports for the report and csv builders (the fields a real trial file has)."""

from __future__ import annotations

from typing import Any

from pipeline.runs.trial import Trial, TrialKind, failure_report, trial_of


def pick(obj: str, seed: int, ok: bool = True, condition: str = "", reason: str | None = None, **kw: Any) -> dict:
    """A pick trial's report: ``first`` (first-attempt success), ``n`` (candidates), ``detect_s``."""
    first = kw.get("first", ok)
    attempts = 1 if first or not ok else 2
    return {
        "kind": "pick",
        "success": ok,
        "grasp_success": ok,
        "place_success": ok,
        "failure_reason": None if ok else (reason or "object not lifted"),
        "first_attempt_success": first,
        "attempts": [{"index": i + 1, "success": ok and i == attempts - 1, "timings_s": {}} for i in range(attempts)],
        "object": obj,
        "object_ref": obj,
        "seed": seed,
        "condition": condition,
        "grasp": {"pixel": {"n_candidates": kw.get("n", 100), "u": 1.0, "v": 2.0, "angle_deg": 5.0}},
        "timings_s": {
            "capture": 0.1,
            "perceive": 0.05,
            "detect": kw.get("detect_s", 0.02),
            "plan": 0.03,
            "execute": 0.5 + seed / 100,
            "total_wall": 0.8,
        },
        "limits": {"respected": True},
        "score": {"unwanted_contacts": [], "place_error_mm": 5.0, "grasp_offset_true_mm": 3.0},
    }


def clear(seed: int, cleared: int = 3, n: int = 3, layout: str = "scattered") -> dict:
    """A clearing scene's trial report."""
    ok = cleared == n
    picks = [
        {"index": i + 1, "object": f"o{i}", "success": i < cleared, "timings_s": {"execute": 0.3}} for i in range(n)
    ]
    return {
        "kind": "clear",
        "task": "clear",
        "success": ok,
        "grasp_success": cleared > 0,
        "place_success": ok,
        "failure_reason": None if ok else "2 failed picks in a row",
        "end_reason": "view clear" if ok else "2 failed picks in a row",
        "layout": layout,
        "seed": seed,
        "object": f"clear_{layout}",
        "object_ref": f"clear:{layout}:catalog:{n}",
        "condition": "",
        "objects": [f"o{i}" for i in range(n)],
        "n_objects": n,
        "n_cleared": cleared,
        "percent_cleared": 100.0 * cleared / n,
        "grasp_success_rate": cleared / n,
        "knocked_off": [],
        "out_of_view": [],
        "median_pick_wall_s": 0.3,
        "picks": picks,
        "timings_s": {"execute": 0.9, "total_wall": 1.2},
        "limits": None,
        "score": None,
    }


def errored(obj: str, seed: int, condition: str = "", kind: TrialKind = "pick") -> dict:
    """The report of a trial that raised (no score, no grasp, no attempts)."""
    return failure_report(Trial(obj, seed, condition, kind=kind), "error: RuntimeError: boom", 0.1, "Traceback ...")


def key(r: dict) -> str:
    """The trial key of a synthetic report."""
    trial = trial_of(r)
    assert trial is not None
    return trial.key
