"""A calibrate folder's report.html: PASSED or FAILED, each figure against its limit, and
calibration.png (``pickdemo report DIR`` on a ``pickdemo calibrate`` folder)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from typing_extensions import TypedDict

from ... import atomic
from ...input_files import FolderFiles
from . import html as h

PAGE_NAME = "report.html"
PICTURE = "calibration.png"


class CalibrationFigures(TypedDict, total=False):
    """What the page reads of a ``pickdemo calibrate`` report beside the figures themselves."""

    passed: bool
    failures: list[Any]
    limits: dict[str, float]


def calibration_problem(report: Any) -> str | None:
    """What is wrong with the types of a calibrate report read back (one line), or None."""
    from ..trial_report import typed_problem

    return typed_problem(report, CalibrationFigures)


def is_calibration(report: dict[str, Any]) -> bool:
    """A ``pickdemo calibrate`` report (its figures checked against ``limits``)."""
    return "passed" in report and isinstance(report.get("limits"), dict) and "touch_max_mm" in report


def calibration_page(folder: Path, report: dict[str, Any], files: FolderFiles | None = None) -> str:
    """The calibrate folder's page; ``calibration.png`` read through ``files`` (by default a
    :class:`~pipeline.input_files.FolderFiles` of ``folder``, no size cap)."""
    files = files or FolderFiles(Path(folder))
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
    if (picture := files.read(PICTURE)) is not None:
        body.append(
            h.section(
                "Picture",
                f"<figure>{h.image(picture, PICTURE)}<figcaption>{PICTURE}: the markers' deprojection and touch errors</figcaption></figure>",
                anchor="pictures",
            )
        )
    return h.document(f"pickdemo calibrate: {Path(folder).name}", "\n".join(body))


def write_calibration_page(folder: Path, report: dict[str, Any], files: FolderFiles | None = None) -> Path:
    """Atomically write the calibrate folder's ``report.html``; returns its path."""
    return atomic.write_text(Path(folder) / PAGE_NAME, calibration_page(folder, report, files))


__all__ = ["CalibrationFigures", "calibration_page", "calibration_problem", "is_calibration", "write_calibration_page"]
