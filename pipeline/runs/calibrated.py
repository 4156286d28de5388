"""A bench that trusts its own hand-eye calibration: ``pickdemo bench --calibrate handeye``.

Before any trial, each condition of the bench (each ``--grid`` or ``--faults`` value; without one, a
single condition named ``handeye``) is calibrated once: the in-cell rehearsal
(:func:`~pipeline.calibration.handeye_cell.run_handeye`) runs under that condition's settings, its
generator seeded by the bench's first seed, and writes ``<out>/calibrations/<condition>/``
``calibration.yaml`` and ``report.json`` (as ``pickdemo calibrate handeye`` does). The condition's
trials then trust that calibration, its intrinsics and ``T_base_cam`` set as ``--calibration FILE``
would set them, while the simulator keeps its true camera. A grid over the procedure's own error
sources (``calibration.handeye_poses``, ``handeye_joint_noise_deg``, ``handeye_image_noise_sigma``,
``handeye_mount_error_mm``) thus gives success and place error against the calibration error each
value produced.

``<out>/calibrations.json`` lists every condition's calibration and its estimated errors against the
simulator's truth (T_base_cam translation in mm and rotation in degrees, the mount's translation, the
reprojection RMS, the views found); ``summary.json`` carries it as ``calibrations`` and
``report.html`` plots success and place error against the translation error.

A resume (``--resume``) reads the calibrations the folder holds, never solving one again: the same
settings and seed give the same calibration, and a folder's trials must keep trusting the camera
they ran with. A folder calibrated with another seed is refused (nothing is overwritten).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .. import atomic
from ..errors import InputError
from ..input_files import read_json_object
from ..settings import Settings, validate_settings
from .conditions import Condition, with_values

CALIBRATIONS_DIR = "calibrations"
"""Sub-folder of a calibrated bench: one folder per condition with its calibration.yaml and report.json."""
INDEX_NAME = "calibrations.json"
"""The calibrated bench's list of calibrations and their estimated errors."""
SINGLE = "handeye"
"""The condition name of a calibrated bench without a grid."""
TRUSTED_KEYS = ("camera.intrinsics", "camera.T_base_cam")
"""The settings a calibration sets (a condition that sets them itself cannot be calibrated)."""
INDEX_FIGURES = ("cam_translation_mm", "cam_rotation_deg", "mount_translation_mm", "reprojection_rms_px")
"""The figures of each calibration that calibrations.json lists (all are in its report.json)."""
MAX_REPORT_MB = 16.0
"""A stored report.json larger than this is not the tool's: refused on resume."""


def calibrate_conditions(
    settings: Settings,
    conditions: Sequence[Condition],
    out: Path,
    seed: int,
    resume: bool,
    notify: Callable[[str], None] | None = None,
) -> list[Condition]:
    """The conditions (one named :data:`SINGLE` when there are none), each with the camera model
    of its own calibration appended to its overrides (module notes); writes or, with ``resume``,
    reads ``out/calibrations/`` and writes ``out/calibrations.json``.

    Raises:
        InputError: a condition sets the trusted camera itself, stored calibrations without
            ``resume`` or made with another seed, or a stored file that is not the tool's.
    """
    from ..calibration.calibration_file import read_calibration, trusted_camera

    if not resume and any((out / "trials").glob("*.json")):
        raise InputError(f"{out} already holds bench results: use --resume to continue it, or another --out")
    todo = list(conditions) or [Condition(SINGLE, ())]
    data = settings.model_dump(mode="json")
    index: list[dict[str, Any]] = []
    calibrated: list[Condition] = []
    for k, condition in enumerate(todo, 1):
        if any(key in TRUSTED_KEYS for key, _ in condition.overrides):
            raise InputError(f"--calibrate: condition {condition.name} sets the camera model itself")
        folder = out / CALIBRATIONS_DIR / atomic.safe_name(condition.name, "condition")
        yaml_path, report_path = folder / "calibration.yaml", folder / "report.json"
        if report_path.exists() or yaml_path.exists():
            if not resume:
                raise InputError(f"{folder} already holds a calibration: use --resume to continue, or another --out")
            report = read_json_object(report_path, MAX_REPORT_MB, "calibration report")
            if report.get("seed") != seed:
                raise InputError(
                    f"{folder}: calibrated with seed {report.get('seed')!r}, not --first-seed {seed}: "
                    "give that seed, or another --out"
                )
        else:
            if notify:
                notify(f"bench --calibrate: calibrating {condition.name} ({k} of {len(todo)}) ...")
            report = _calibrate(validate_settings(with_values(data, condition.overrides)), seed, folder)
        calibration = read_calibration(yaml_path)
        index.append(_index_row(condition.name, report, yaml_path.relative_to(out)))
        if notify:
            row = index[-1]
            notify(
                f"  {condition.name}: T_base_cam off {row['cam_translation_mm']:.2f} mm, "
                f"{row['cam_rotation_deg']:.3f} deg ({row['views_found']} of {row['views']} views)"
            )
        calibrated.append(Condition(condition.name, (*condition.overrides, *trusted_camera(calibration))))
    atomic.write_json(out / INDEX_NAME, {"seed": seed, "calibrations": index})
    return calibrated


def _calibrate(settings: Settings, seed: int, folder: Path) -> dict[str, Any]:
    """One in-cell calibration written into ``folder``; its report (as report.json holds it)."""
    from ..calibration.handeye_cell import run_handeye

    return run_handeye(settings, seed).write(folder, settings)


def _index_row(name: str, report: dict[str, Any], file: Path) -> dict[str, Any]:
    figures = report.get("figures")
    if not isinstance(figures, dict) or not all(isinstance(figures.get(k), int | float) for k in INDEX_FIGURES):
        raise InputError(f"{file.parent}/report.json: not a calibration report (its figures are missing)")
    return {
        "condition": name,
        "file": str(file),
        "passed": bool(report.get("passed")),
        **{k: float(figures[k]) for k in INDEX_FIGURES},
        "views": report.get("views"),
        "views_found": report.get("views_found"),
    }


def read_index(out: Path) -> list[dict[str, Any]] | None:
    """The calibrations of the bench in ``out`` (calibrations.json's list), or None when it is not a
    calibrated bench or the file is not the tool's."""
    path = Path(out) / INDEX_NAME
    if not path.is_file():
        return None
    try:
        rows = read_json_object(path, MAX_REPORT_MB, "calibrations").get("calibrations")
    except InputError:
        return None
    return rows if isinstance(rows, list) and all(isinstance(r, dict) for r in rows) else None


def format_calibrations(rows: Sequence[dict[str, Any]], conditions: dict[str, Any] | None) -> str:
    """One line per calibration: its estimated error against the truth beside its condition's success."""
    head = f"{'calibrated condition':<40} {'cam mm':>7} {'cam deg':>8} {'views':>6} {'success':>8} {'place mm':>8}"
    lines = [head, "-" * len(head)]
    for r in rows:
        block = (conditions or {}).get(r["condition"]) or {}
        rate = block.get("success_rate")
        place = block.get("median_place_error_mm")
        lines.append(
            f"{r['condition'][:40]:<40} {r['cam_translation_mm']:>7.2f} {r['cam_rotation_deg']:>8.3f} "
            f"{r['views_found']!s:>6} {'-' if rate is None else f'{100 * rate:.0f} %':>8} "
            f"{'-' if place is None else f'{place:.2f}':>8}"
        )
    return "\n".join(lines)


__all__ = ["CALIBRATIONS_DIR", "INDEX_NAME", "SINGLE", "calibrate_conditions", "format_calibrations", "read_index"]
