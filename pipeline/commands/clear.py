"""``pickdemo clear``: clear the table of several objects into the bin, written to ``logs/<run>/``."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..atomic import check_output_dir
from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from ..settings import ASSET_SOURCES as SOURCES
from ..settings import LAYOUTS, check_scene_count
from .common import (
    add_calibration_argument,
    add_config_arguments,
    add_detector_argument,
    add_robot_argument,
    expand_objects,
    info,
    print_json,
    settings_from,
)

NAME = "clear"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_robot_argument(p)
    add_calibration_argument(p)
    add_detector_argument(p)
    p.add_argument("--objects", metavar="A,B,...", help="the objects: names, paths or groups (2-10 objects)")
    p.add_argument("--count", type=int, metavar="N", help="or N objects drawn from --from (default clear.count)")
    p.add_argument("--from", dest="source", choices=SOURCES, default="catalog", help="where --count draws from")
    p.add_argument(
        "--layout", choices=LAYOUTS, help="scattered (apart), packed (touching), pile (dropped); default clear.layout"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the scene and the run (default 0)")
    p.add_argument("--out", metavar="DIR", help="parent folder of the run folder (default logs/)")
    p.add_argument("--video", action="store_true", help="also write video.mp4 from a side camera (slower)")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object on stdout")


def object_refs(args: argparse.Namespace, settings) -> list[str]:
    """The objects of the scene: ``--objects``, else ``--count`` (or ``clear.count``) drawn from ``--from``."""
    import numpy as np

    from ..objects.scene import draw_assets

    if args.objects is not None and args.count is not None:
        raise InputError("give --objects or --count, not both")
    if args.objects is not None:
        refs = expand_objects(args.objects)
    else:
        count = settings.clear.count if args.count is None else args.count
        check_scene_count(count, f"--count {count}")
        refs = draw_assets(count, args.source, settings, np.random.default_rng(args.seed))
    check_scene_count(len(refs), f"--objects: {len(refs)} objects")
    return refs


def run(args: argparse.Namespace) -> int:
    from ..runs import runlog
    from ..runs.clear_report import write_clear
    from ..task.clear import run_clear

    if args.seed < 0:
        raise InputError(f"--seed {args.seed}: must be 0 or more")
    if args.out is not None:
        check_output_dir(args.out, "--out")
    settings = settings_from(args)
    refs = object_refs(args, settings)
    layout = args.layout or settings.clear.layout
    recorder = None
    if args.video:
        from ..sim.video import VideoRecorder

        recorder = VideoRecorder(settings.video, settings.scene.physics_hz)
    t0 = time.perf_counter()
    result = run_clear(settings, refs, args.seed, layout, on_step=recorder)
    wall = time.perf_counter() - t0
    folder = runlog.run_dir(f"clear_{layout}", args.seed, Path(args.out) if args.out else None)
    if recorder is not None and recorder.frames:
        recorder.write(folder / "video.mp4")
    report = write_clear(result, folder, wall)
    if args.json:
        print_json(report)
    else:
        gsr = "-" if result.grasp_success_rate is None else f"{100 * result.grasp_success_rate:.0f} %"
        print(  # the result on stdout, as every command prints its own
            f"clear {layout}, seed {args.seed}: {len(result.cleared)}/{len(result.objects)} cleared "
            f"({result.percent_cleared:.0f} %), {len(result.grasp_attempts)} attempts, grasp success {gsr}; "
            f"ended: {result.end_reason}; wall {wall:.1f} s",
            flush=True,
        )
        for p in result.picks:
            print(f"  pick {p.index}: {p.target or '-'}: {'in the bin' if p.success else p.failure_reason}", flush=True)
        if result.knocked_off or result.out_of_view:
            print(
                f"  knocked off: {', '.join(result.knocked_off) or '-'}; out of view: {', '.join(result.out_of_view) or '-'}",
                flush=True,
            )
        info(f"  logs: {folder}")
    return EXIT_OK if report["success"] else EXIT_TASK_FAILED
