"""Clearing benches: ``pickdemo bench --task clear --scenes N``.

A scene is a trial of the bench runner (:mod:`pipeline.runs.bench`) whose object reference is a
scene spec ``clear:<layout>:<source>:<count>`` (:func:`scene_ref`); its seed draws the objects
(``source`` catalog or primitives) and lays them out. The trial file holds the clearing report
(:func:`pipeline.runs.clear_report.build_clear_report`, without config and versions) plus the
fields the runner checks; :func:`summarise_clear` aggregates like the clutter-removal benchmarks:
percent cleared and grasp success rate (successful picks / attempts) per layout and overall, with
the median wall time per pick and its per-stage split.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any, cast

import numpy as np

from .medians import median_or_none
from .pages import thumbnails
from .trial_report import ClearTrialReport

PREFIX = "clear:"


def scene_ref(layout: str, source: str, count: int) -> str:
    """The object reference of a clearing trial."""
    return f"{PREFIX}{layout}:{source}:{count}"


def parse_scene_ref(ref: str) -> tuple[str, str, int] | None:
    """(layout, source, count) of a clearing trial's reference; None for a pick trial's."""
    if not ref.startswith(PREFIX):
        return None
    layout, source, count = ref[len(PREFIX) :].split(":")
    return layout, source, int(count)


def run_clear_trial(settings: Any, ref: str, seed: int) -> ClearTrialReport:
    """Run one clearing scene in this process; its compact report (runner fields included, and its
    picks' detections as a picture for the driver, :mod:`~pipeline.runs.pages.thumbnails`)."""
    from ..objects.scene import draw_assets
    from ..task.clear import run_clear
    from .clear_report import build_clear_report

    spec = parse_scene_ref(ref)
    assert spec is not None
    layout, source, count = spec
    refs = draw_assets(count, source, settings, np.random.default_rng(seed))
    t0 = time.perf_counter()
    result = run_clear(settings, refs, seed, layout)
    run_report = build_clear_report(result, None, time.perf_counter() - t0)
    del run_report["config"], run_report["versions"]
    run_report |= {
        "object": f"clear_{layout}",
        "kind": "clear",
        "grasp_success": bool(run_report["grasp_success_rate"]),
        "place_success": run_report["success"],
        "limits": None,
        "score": None,
    }
    report = cast(ClearTrialReport, run_report)  # a clear run's report less its config and versions
    return thumbnails.attach(report, thumbnails.clear_thumbnail(result, settings.report.thumbnail_px))


def summarise_clear(reports: Sequence[ClearTrialReport]) -> dict[str, Any]:
    """Per layout and overall: scenes, objects, cleared, percent cleared, grasp attempts (every
    pick but a last look that found no grasp, :attr:`~pipeline.task.clear.ClearResult.grasp_attempts`),
    grasp success rate, knocked off, out of view, end reasons, median pick wall time and its stages. A scene that
    raised (its report from :func:`~pipeline.runs.trial.failure_report`) counts as a scene with no
    object cleared and no pick, ended by its error."""

    from ..task.clear import NO_GRASP

    def block(rs: Sequence[ClearTrialReport]) -> dict[str, Any]:
        objects = sum(r.get("n_objects", 0) for r in rs)
        cleared = sum(r.get("n_cleared", 0) for r in rs)
        picks = [p for r in rs for p in r.get("picks", [])]
        tried = [p for p in picks if p.get("reason") != NO_GRASP]  # a look that found no grasp tried none
        walls = [sum(p["timings_s"].values()) for p in picks]
        stages = sorted({k for p in picks for k in p["timings_s"]})
        ends: dict[str, int] = {}
        for r in rs:
            end = str(r["end_reason"] if "end_reason" in r else r.get("failure_reason"))
            ends[end] = ends.get(end, 0) + 1
        return {
            "scenes": len(rs),
            "objects": objects,
            "cleared": cleared,
            "percent_cleared": 100.0 * cleared / objects if objects else None,
            "attempts": len(tried),
            "grasp_success_rate": sum(p["success"] for p in tried) / len(tried) if tried else None,
            "knocked_off": sum(len(r.get("knocked_off", [])) for r in rs),
            "out_of_view": sum(len(r.get("out_of_view", [])) for r in rs),
            "end_reasons": ends,
            "median_pick_wall_s": median_or_none(walls),
            "median_pick_stage_s": {k: median_or_none([p["timings_s"].get(k, 0.0) for p in picks]) for k in stages},
        }

    layouts = sorted({_layout(r) for r in reports})
    overall: dict[str, Any] = block(reports) | {"trials": len(reports), "success_rate": _rate(reports)}
    by_layout = {k: block([r for r in reports if _layout(r) == k]) for k in layouts}
    return {"task": "clear", "overall": overall, "layouts": by_layout}


def _layout(report: ClearTrialReport) -> str:
    """The scene's layout (from its reference for a scene that raised: its report has no layout)."""
    spec = parse_scene_ref(str(report.get("object_ref", "")))
    return report.get("layout") or (spec[0] if spec else "?")


def _rate(reports: Sequence[ClearTrialReport]) -> float | None:
    return sum(r["success"] for r in reports) / len(reports) if reports else None


def format_clear(summary: dict[str, Any]) -> str:
    """One row per layout and the overall row."""
    head = f"{'layout':<12} {'scenes':>6} {'objects':>7} {'cleared':>8} {'attempts':>8} {'grasp':>6} {'off':>4} {'unseen':>6} {'s/pick':>7}"
    lines = [head, "-" * len(head)]
    for name, b in [*summary["layouts"].items(), ("overall", summary["overall"])]:
        pct = "-" if b["percent_cleared"] is None else f"{b['percent_cleared']:.0f}%"
        gsr = "-" if b["grasp_success_rate"] is None else f"{100 * b['grasp_success_rate']:.0f}%"
        wall = "-" if b["median_pick_wall_s"] is None else f"{b['median_pick_wall_s']:.2f}"
        lines.append(
            f"{name:<12} {b['scenes']:>6} {b['objects']:>7} {pct:>8} {b['attempts']:>8} {gsr:>6} "
            f"{b['knocked_off']:>4} {b['out_of_view']:>6} {wall:>7}"
        )
    stages = summary["overall"]["median_pick_stage_s"]
    if stages:
        lines.append("median per pick: " + ", ".join(f"{k} {v:.3f} s" for k, v in stages.items()))
    return "\n".join(lines)


__all__ = ["format_clear", "parse_scene_ref", "run_clear_trial", "scene_ref", "summarise_clear"]
