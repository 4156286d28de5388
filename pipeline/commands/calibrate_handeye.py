"""``pickdemo calibrate handeye``: eye-to-hand calibration rehearsed in the cell, judged against the truth.

The arm shows a ChArUco board on its flange to the fixed camera in ``--poses`` poses, the camera
captures each through its sensor model, OpenCV solves the camera in the base and the board on the
flange (:mod:`pipeline.calibration.handeye_cell`). Writes ``calibration.yaml``
(:mod:`pipeline.calibration.calibration_file`) and ``report.json`` into ``--out`` (default
``logs/calibrate_handeye_<UTC time>/``), prints the errors (or, with ``--json``, one object), and
exits 0 when every figure is within its ``calibration.max_handeye_*`` limit, 1 when not, 2 on bad
input.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import atomic
from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from ..runs import runlog
from .common import add_config_arguments, add_robot_argument, info, print_json, settings_from

NAME = "calibrate handeye"

ROWS = (
    ("cam_translation_mm", "T_base_cam, translation", "mm", "{:.3f}"),
    ("cam_rotation_deg", "T_base_cam, rotation", "deg", "{:.4f}"),
    ("mount_translation_mm", "T_flange_board, translation", "mm", "{:.3f}"),
    ("mount_rotation_deg", "T_flange_board, rotation", "deg", "{:.4f}"),
    ("reprojection_rms_px", "reprojection RMS (chain)", "px", "{:.3f}"),
    ("intrinsics_rms_px", "reprojection RMS (per view)", "px", "{:.3f}"),
    ("intrinsics_max_rel_error", "intrinsics, max relative error", "%", "{:.3f}"),
    ("residual_max_mm", "pose residual, max", "mm", "{:.3f}"),
    ("residual_max_deg", "pose residual, max", "deg", "{:.4f}"),
)
PERCENT_KEYS = {"intrinsics_max_rel_error"}


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_robot_argument(p)
    p.add_argument("--poses", type=int, metavar="N", help="board poses (default calibration.handeye_poses)")
    p.add_argument("--seed", type=int, metavar="S", help="seed of the poses and the noise (default calibration.seed)")
    p.add_argument(
        "--out",
        metavar="DIR",
        help="folder for calibration.yaml and report.json (default logs/calibrate_handeye_<UTC>/)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def format_table(report: dict) -> str:
    """One row per figure with its limit and verdict, then PASSED or FAILED."""
    figures, limits, failures = report["figures"], report["limits"], report["failures"]
    lines = [f"{'figure':32s} {'value':>10s} {'limit':>10s}  unit  ok", "-" * 64]
    for key, label, unit, fmt in ROWS:
        scale = 100.0 if key in PERCENT_KEYS else 1.0
        limit = limits.get(key)
        lim = fmt.format(limit * scale) if limit is not None else "-"
        ok = "-" if limit is None else ("NO" if key in failures else "yes")
        lines.append(f"{label:32s} {fmt.format(figures[key] * scale):>10s} {lim:>10s}  {unit:4s}  {ok}")
    lines.append("-" * 64)
    lines.append(f"views: {report['views_found']} of {report['views']} found; seed {report['seed']}")
    lines.append("PASSED" if report["passed"] else "FAILED: " + ", ".join(failures))
    return "\n".join(lines)


def _json(rep, calibration_path: Path, out_dir: Path, robot: str, sensor: str) -> dict:
    r = rep.result
    return {
        "passed": rep.passed,
        "failures": rep.failures,
        "figures": rep.figures,
        "limits": rep.limits,
        "robot": robot,
        "sensor": sensor,
        "seed": rep.seed,
        "method": r.method,
        "views": rep.views,
        "views_found": rep.views_found,
        "T_base_cam_estimated": r.T_base_cam,
        "T_base_cam_true": rep.T_base_cam_true,
        "T_flange_board_estimated": r.T_flange_board,
        "T_flange_board_true": rep.T_flange_board_true,
        "T_flange_board_nominal": rep.T_flange_board_nominal,
        "K_estimated": r.K,
        "K_true": rep.K_true,
        "residuals": [x.to_json() for x in r.residuals],
        "timings_s": rep.timings_s,
        "calibration": str(calibration_path),
        "log_dir": str(out_dir),
    }


def run(args: argparse.Namespace) -> int:
    from ..calibration.calibration_file import build, write_calibration
    from ..calibration.charuco import CharucoSpec
    from ..calibration.handeye_cell import run_handeye

    if args.poses is not None:
        args.overrides = [*args.overrides, f"calibration.handeye_poses={args.poses}"]
    settings = settings_from(args)
    seed = settings.calibration.seed if args.seed is None else args.seed
    if seed < 0:
        raise InputError(f"--seed {seed}: must be 0 or more")
    out_dir = (
        atomic.check_output_dir(args.out, "--out")
        if args.out is not None
        else runlog.logs_dir() / f"calibrate_handeye_{runlog.utc_stamp()}"
    )
    robot = Path(settings.robot.description).stem
    sensor = settings.scene.camera.sensor
    c = settings.calibration
    info(f"calibrate handeye: {robot}, {c.handeye_poses} board poses, {sensor} sensor, seed {seed} ...")
    rep = run_handeye(settings, seed)
    calibration = build(rep.result, robot, c.handeye_depth_scale, CharucoSpec.from_settings(c))
    path = write_calibration(out_dir / "calibration.yaml", calibration)
    result = _json(rep, path, out_dir, robot, sensor)
    atomic.write_json(out_dir / "report.json", result)
    if args.json:
        print_json(result)
    else:
        print(format_table(result), flush=True)
        info(f"calibration.yaml and report.json written to {out_dir}")
    return EXIT_OK if rep.passed else EXIT_TASK_FAILED
