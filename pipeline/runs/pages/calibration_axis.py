"""The calibrated bench's section of report.html (``pickdemo bench --calibrate handeye``): each
condition's calibration error against the truth beside its success and place error, and the plot
of both against the T_base_cam translation error (:mod:`pipeline.runs.calibrated`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..medians import median_or_none
from . import html as h
from . import plots as report_plots
from .bench_sections import rate_cell
from .items import Item, final_rate, group


def _place_mm(items: Sequence[Item]) -> float | None:
    """Median place error of the successes of ``items``, mm (None: no success)."""
    errors = [(r.get("score") or {}).get("place_error_mm") for _, r in items if r.get("success")]
    return median_or_none([float(e) for e in errors if isinstance(e, int | float)])


def calibration_section(items: Sequence[Item], calibrations: Sequence[dict[str, Any]]) -> str:
    """The section (module notes); empty without calibrations."""
    if not calibrations:
        return ""
    groups = group(items, lambda r: str(r.get("condition", "")))
    rows, xs, rates, places = [], [], [], []
    for c in calibrations:
        trials = groups.get(str(c.get("condition")), [])
        rate, place = final_rate(trials), _place_mm(trials)
        xs.append(float(c["cam_translation_mm"]))
        rates.append(rate)
        places.append(place)
        rows.append(
            [
                h.esc(c.get("condition")),
                f"{c['cam_translation_mm']:.2f}",
                f"{c['cam_rotation_deg']:.3f}",
                f"{c['mount_translation_mm']:.2f}",
                f"{c['reprojection_rms_px']:.2f}",
                h.esc(f"{c.get('views_found')} of {c.get('views')}"),
                rate_cell(rate),
                "-" if place is None else f"{place:.2f}",
                h.esc(c.get("file")),
            ]
        )
    parts = []
    if len(calibrations) > 1:
        chart = report_plots.calibration_error_chart(xs, rates, places)
        parts.append(h.figure(chart, "Success and place error against the calibration's translation error"))
    head = [
        "condition",
        "T_base_cam error, mm",
        "deg",
        "mount error, mm",
        "reprojection RMS, px",
        "views found",
        "picked and placed (95 % CI)",
        "median place error, mm",
        "calibration",
    ]
    parts.append(h.table(head, rows, text_columns=(0, 5, 8)))
    return h.section("Picks against the calibration's error", *parts, anchor="calibration")


__all__ = ["calibration_section"]
