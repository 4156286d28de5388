"""``pickdemo calibrate``: check the pixel-to-world chain against the simulator's ground truth.

Renders a checkerboard in several poses and markers across the view, estimates the camera with
OpenCV, deprojects the markers, touches them with the TCP, and compares everything with the
configured camera model (see :mod:`pipeline.calibration.accuracy`). Prints a table (or, with ``--json``, one
object), writes ``report.json``, ``calibration.png`` and ``report.html`` into ``--out`` (default
``logs/calibrate_<UTC time>/``), and exits 1 when any figure exceeds its ``calibration.*`` limit.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from .. import atomic
from ..calibration.accuracy import CalibrationReport, run_check
from ..errors import EXIT_OK, EXIT_TASK_FAILED
from ..frames import transform_points
from ..runs import runlog
from . import calibrate_handeye
from .common import add_config_arguments, add_robot_argument, info, print_json, require_display, settings_from

NAME = "calibrate"

ROWS = (
    ("reprojection_rms_px", "reprojection RMS", "px", "{:.4f}"),
    ("intrinsics_max_rel_error", "intrinsics, max relative error", "%", "{:.3f}"),
    ("extrinsic_translation_mm", "extrinsics, translation", "mm", "{:.3f}"),
    ("extrinsic_rotation_deg", "extrinsics, rotation", "deg", "{:.4f}"),
    ("deprojection_mean_mm", "deprojection, mean", "mm", "{:.3f}"),
    ("deprojection_max_mm", "deprojection, max", "mm", "{:.3f}"),
    ("deprojection_mean_px", "deprojection, mean (work px)", "px", "{:.3f}"),
    ("touch_mean_mm", "touch test, mean", "mm", "{:.3f}"),
    ("touch_max_mm", "touch test, max", "mm", "{:.3f}"),
    ("truth_intrinsics_max_rel_error", "method: intrinsics vs truth", "%", "{:.3f}"),
    ("truth_extrinsic_translation_mm", "method: translation vs truth", "mm", "{:.3f}"),
    ("truth_extrinsic_rotation_deg", "method: rotation vs truth", "deg", "{:.4f}"),
)
PERCENT_KEYS = {"intrinsics_max_rel_error", "truth_intrinsics_max_rel_error"}

# calibration.png's drawing (not tuning, so not settings): colours (BGR) and the OpenCV text scale
GREEN, RED, BLUE, YELLOW = (0, 170, 0), (0, 0, 230), (230, 80, 0), (0, 200, 230)
TEXT_SCALE = 0.45


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_robot_argument(p)
    p.add_argument(
        "--out", metavar="DIR", help="folder for report.json and calibration.png (default logs/calibrate_<UTC time>/)"
    )
    p.add_argument("--gui", action="store_true", help="show PyBullet's GUI while checking")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    modes = p.add_subparsers(dest="mode", metavar="[handeye]", parser_class=type(p))
    handeye = modes.add_parser(
        "handeye",
        help="hand-eye calibration (eye-to-hand, a ChArUco board on the flange): in the cell, or from files",
        description="hand-eye calibration (eye-to-hand, a ChArUco board on the flange): in the cell against the "
        "simulator's truth, or from a folder of board images and the robot's flange poses (docs/calibration.md)",
    )
    calibrate_handeye.add_arguments(handeye)


def format_table(report: CalibrationReport) -> str:
    """The human-readable result: one row per figure with its limit and verdict."""
    lines = [f"{'figure':34s} {'value':>10s} {'limit':>10s}  unit  ok", "-" * 66]
    for key, label, unit, fmt in ROWS:
        scale = 100.0 if key in PERCENT_KEYS else 1.0
        value = report.figures[key] * scale
        limit = report.limits.get(key)
        lim = fmt.format(limit * scale) if limit is not None else "-"
        ok = "-" if limit is None else ("yes" if key not in report.failures else "NO")
        lines.append(f"{label:34s} {fmt.format(value):>10s} {lim:>10s}  {unit:4s}  {ok}")
    lines.append("-" * 66)
    if report.timings_s:
        lines.append("stage times: " + ", ".join(f"{k} {v:.2f} s" for k, v in report.timings_s.items()))
    lines.append("PASSED" if report.passed else "FAILED: " + ", ".join(report.failures))
    return "\n".join(lines)


def draw(report: CalibrationReport) -> np.ndarray:
    """(H, 2W, 3) BGR: the flat board with found (green) and model-reprojected (red) corners; the
    markers with found centroids (green), where the model says they are (red) and errors in mm."""
    model = report.model
    view = report.views[0]
    left = cv2.cvtColor(np.round(view.gray * 255).astype(np.uint8), cv2.COLOR_GRAY2BGR)
    board = report.board
    if view.corners_px is not None:
        expected = model.project(transform_points(view.T_world_board, board.corners_board()))
        for found, exp in zip(view.corners_px, expected, strict=False):
            cv2.circle(left, tuple(int(round(x)) for x in found), 4, GREEN, 1, cv2.LINE_AA)
            cv2.drawMarker(left, tuple(int(round(x)) for x in exp), RED, cv2.MARKER_CROSS, 8, 1, cv2.LINE_AA)
    cv2.putText(
        left,
        f"board: reprojection RMS {report.figures['reprojection_rms_px']:.3f} px (all views)",
        (8, 18),
        cv2.FONT_HERSHEY_SIMPLEX,
        TEXT_SCALE,
        BLUE,
        1,
        cv2.LINE_AA,
    )
    assert report.marker_gray is not None
    right = cv2.cvtColor(np.round(report.marker_gray * 255).astype(np.uint8), cv2.COLOR_GRAY2BGR)
    for m in report.markers:
        exp = model.project(m.true_world)
        cv2.drawMarker(right, tuple(int(round(x)) for x in exp), RED, cv2.MARKER_CROSS, 10, 1, cv2.LINE_AA)
        if m.uv is None:
            cv2.putText(right, "not found", tuple(int(x) for x in exp), cv2.FONT_HERSHEY_SIMPLEX, TEXT_SCALE, RED, 1)
            continue
        cv2.circle(right, tuple(int(round(x)) for x in m.uv), 6, GREEN, 1, cv2.LINE_AA)
        touch = "-" if m.touch_error_m is None else f"{m.touch_error_m * 1000:.2f}"
        dep = m.deprojection_error_m
        assert dep is not None  # set whenever the marker was found
        text = f"{dep * 1000:.2f}/{touch}"
        cv2.putText(
            right,
            text,
            (int(m.uv[0]) - 30, int(m.uv[1]) + 22),
            cv2.FONT_HERSHEY_SIMPLEX,
            TEXT_SCALE,
            YELLOW if m.touch_error_m is None else BLUE,
            1,
            cv2.LINE_AA,
        )
    cv2.putText(
        right,
        "markers: deprojection / touch error, mm",
        (8, 18),
        cv2.FONT_HERSHEY_SIMPLEX,
        TEXT_SCALE,
        BLUE,
        1,
        cv2.LINE_AA,
    )
    return np.hstack([left, right])


def default_out_dir() -> Path:
    """``logs/calibrate_<UTC time>``."""
    return runlog.logs_dir() / f"calibrate_{runlog.utc_stamp()}"


def run(args: argparse.Namespace) -> int:
    if getattr(args, "mode", None) == "handeye":
        return calibrate_handeye.run(args)
    if args.gui:
        require_display()
    out_dir = atomic.check_output_dir(args.out, "--out") if args.out is not None else default_out_dir()
    settings = settings_from(args)
    info("calibrate: rendering the checkerboard and markers, estimating the camera, touching the markers ...")
    report = run_check(settings, gui=args.gui)
    image_path = atomic.write_image(out_dir / "calibration.png", draw(report))
    result = report.to_json() | {"log_dir": str(out_dir), "image": str(image_path)}
    atomic.write_json(out_dir / "report.json", result)
    from ..runs.pages.calibration_page import write_calibration_page

    write_calibration_page(out_dir, result)
    if args.json:
        print_json(result)
    else:
        print(format_table(report), flush=True)
        info(f"report, image and report.html written to {out_dir}")
    return EXIT_OK if report.passed else EXIT_TASK_FAILED
