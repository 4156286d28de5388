"""A calibrate folder's report.html: PASSED or FAILED, each figure against its limit, and
calibration.png (``pickdemo report DIR`` on a ``pickdemo calibrate`` folder)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ... import atomic
from . import html as h

PAGE_NAME = "report.html"
PICTURE = "calibration.png"


def is_calibration(report: dict[str, Any]) -> bool:
    """A ``pickdemo calibrate`` report (its figures checked against ``limits``)."""
    return "passed" in report and isinstance(report.get("limits"), dict) and "touch_max_mm" in report


def calibration_page(folder: Path, report: dict[str, Any]) -> str:
    ok = bool(report.get("passed"))
    failures = report.get("failures") or []
    outcome = "PASSED" if ok else "FAILED: " + ", ".join(str(f) for f in failures)
    rows, classes = [], []
    for key, limit in report["limits"].items():
        value = report.get(key)
        within = isinstance(value, int | float) and value <= limit
        rows.append(
            [
                h.esc(key),
                h.esc(f"{value:.4g}" if isinstance(value, int | float) else str(value)),
                h.esc(f"{limit:g}"),
                "yes" if within else "no",
            ]
        )
        classes.append("" if within else "bad")
    body = [
        f'<p class="{"ok" if ok else "bad"}">{h.esc(outcome)}</p>',
        h.note(f"folder {folder}"),
        h.section(
            "Figures against their limits",
            h.table(["figure", "value", "limit", "within"], rows, classes, text_columns=(0,)),
            anchor="figures",
        ),
    ]
    picture = Path(folder) / PICTURE
    if picture.is_file():
        body.append(
            h.section(
                "Picture",
                f"<figure>{h.image(picture.read_bytes(), PICTURE)}<figcaption>{PICTURE}: the markers' deprojection and touch errors</figcaption></figure>",
                anchor="pictures",
            )
        )
    return h.document(f"pickdemo calibrate: {Path(folder).name}", "\n".join(body))


def write_calibration_page(folder: Path, report: dict[str, Any]) -> Path:
    """Atomically write the calibrate folder's ``report.html``; returns its path."""
    return atomic.write_text(Path(folder) / PAGE_NAME, calibration_page(folder, report))


__all__ = ["calibration_page", "is_calibration", "write_calibration_page"]
