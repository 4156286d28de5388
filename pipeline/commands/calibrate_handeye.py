"""``pickdemo calibrate handeye``: eye-to-hand calibration rehearsed in the cell, judged against the truth.

The arm shows a ChArUco board on its flange to the fixed camera in ``--poses`` poses, the camera
captures each through its sensor model, OpenCV solves the camera in the base and the board on the
flange (:mod:`pipeline.calibration.handeye_cell`). Writes ``calibration.yaml``
(:mod:`pipeline.calibration.calibration_file`) and ``report.json`` into ``--out`` (default
``logs/calibrate_handeye_<UTC time>/``), prints the errors (or, with ``--json``, one object), and
exits 0 when every figure is within its ``calibration.max_handeye_*`` limit, 1 when not, 2 on bad
input. ``--save-captures DIR`` also writes what the cell captured in the layout of
:mod:`pipeline.calibration.captures` (images, ``poses.csv``, ``intrinsics.json``).

From files (a real cell): ``--images DIR --poses CSV [--intrinsics FILE] [--robot R]`` solves the
same problem from that layout (the flange poses, or with ``--robot`` joint readings); there is no
truth, so only the chain's reprojection RMS is judged.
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
    p.add_argument(
        "--poses",
        metavar="N|CSV",
        help="board poses in the cell (default calibration.handeye_poses); with --images, the poses CSV",
    )
    p.add_argument("--images", metavar="DIR", help="solve from a folder of board images (the captures layout)")
    p.add_argument(
        "--intrinsics", metavar="FILE", help="with --images: the factory intrinsics (default DIR/../intrinsics.json)"
    )
    p.add_argument(
        "--save-captures", metavar="DIR", help="in the cell: also write the images, poses.csv and intrinsics.json"
    )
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


def run(args: argparse.Namespace) -> int:
    from ..calibration.handeye_cell import run_handeye

    if args.images is not None:
        return _from_files(args)
    if args.poses is not None:
        try:
            n = int(args.poses)
        except ValueError:
            raise InputError(f"--poses {args.poses!r}: a number of poses (a CSV only with --images)") from None
        args.overrides = [*args.overrides, f"calibration.handeye_poses={n}"]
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
    rep = run_handeye(settings, seed, keep_images=args.save_captures is not None)
    if args.save_captures is not None:
        from ..calibration.calibration_file import Intrinsics
        from ..calibration.captures import write_captures
        from ..camera import model_camera

        folder = atomic.check_output_dir(args.save_captures, "--save-captures")
        m = model_camera(settings)
        factory = Intrinsics.from_K(m.K, m.width, m.height)
        write_captures(folder, rep.images, rep.q_readings, rep.T_base_flange_readings, factory)
        info(f"captures written to {folder} (images/, poses.csv, intrinsics.json)")
    result = rep.write(out_dir, settings)
    if args.json:
        print_json(result)
    else:
        print(format_table(result), flush=True)
        info(f"calibration.yaml and report.json written to {out_dir}")
    return EXIT_OK if rep.passed else EXIT_TASK_FAILED


def _from_files(args: argparse.Namespace) -> int:
    """``--images DIR --poses CSV``: the calibration from files; no truth, so only the reprojection
    RMS is judged (``calibration.max_handeye_reprojection_px``)."""
    from ..calibration.calibration_file import build, write_calibration
    from ..calibration.captures import solve_from_files
    from ..calibration.charuco import CharucoSpec

    if args.poses is None:
        raise InputError("--images needs --poses CSV (the flange pose or joint readings of each image)")
    settings = settings_from(args)
    c = settings.calibration
    out_dir = (
        atomic.check_output_dir(args.out, "--out")
        if args.out is not None
        else runlog.logs_dir() / f"calibrate_handeye_{runlog.utc_stamp()}"
    )
    intrinsics = Path(args.intrinsics) if args.intrinsics else None
    result, n_images = solve_from_files(
        settings, Path(args.images), Path(args.poses), intrinsics, joints=args.robot is not None
    )
    robot = Path(settings.robot.description).stem if args.robot is not None else "unknown"
    path = write_calibration(
        out_dir / "calibration.yaml", build(result, robot, c.handeye_depth_scale, CharucoSpec.from_settings(c))
    )
    passed = result.reprojection_rms_px <= c.max_handeye_reprojection_px
    out = {
        "passed": passed,
        "failures": [] if passed else ["reprojection_rms_px"],
        "figures": {"reprojection_rms_px": result.reprojection_rms_px, "intrinsics_rms_px": result.intrinsics_rms_px},
        "limits": {"reprojection_rms_px": c.max_handeye_reprojection_px},
        "views": n_images,
        "views_found": result.n_poses,
        "T_base_cam_estimated": result.T_base_cam,
        "T_flange_board_estimated": result.T_flange_board,
        "K_estimated": result.K,
        "residuals": [x.to_json() for x in result.residuals],
        "calibration": str(path),
        "log_dir": str(out_dir),
    }
    atomic.write_json(out_dir / "report.json", out)
    if args.json:
        print_json(out)
    else:
        print(
            f"{result.n_poses} of {n_images} boards found; reprojection RMS {result.reprojection_rms_px:.3f} px "
            f"(limit {c.max_handeye_reprojection_px:g}): {'PASSED' if passed else 'FAILED'}",
            flush=True,
        )
        info(f"calibration.yaml and report.json written to {out_dir}")
    return EXIT_OK if passed else EXIT_TASK_FAILED
