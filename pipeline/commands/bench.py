"""``pickdemo bench``: many seeded pick cycles in worker processes, with a summary table."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..atomic import check_output_dir
from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from ..settings import ASSET_SOURCES, LAYOUTS, check_scene_count
from .common import (
    add_calibration_argument,
    add_config_arguments,
    add_cycle_set_arguments,
    add_detector_argument,
    add_robot_argument,
    cycle_set_from,
    info,
    print_json,
    settings_from,
)

NAME = "bench"
if TYPE_CHECKING:
    from ..runs.conditions import Condition
    from ..runs.ray_backend import RayOptions
    from ..settings import Settings

EXIT_INTERRUPTED = 130  # Ctrl-C, as cli.main returns it
DEFAULT_SCENES = 50  # --task clear without --scenes: 50 scenes, a figure with a +-14 % interval at worst


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_robot_argument(p)
    add_calibration_argument(p)
    add_detector_argument(p)
    add_cycle_set_arguments(p)
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="K",
        help="worker processes (default: CPU count; never more than the trials still to run)",
    )
    p.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="local: forked worker processes (the default); ray: Ray tasks, on a local Ray with --workers CPUs "
        "or on the cluster of --address / RAY_ADDRESS (needs pip install 'pickdemo[ray]')",
    )
    p.add_argument(
        "--address",
        metavar="auto|HOST:PORT",
        help="--backend ray: join this running Ray cluster (auto: the one `ray start` started here; default "
        "RAY_ADDRESS, else a local Ray is started); the code and object files are shipped, at most --workers "
        "(default 2 per cluster CPU) trials in flight",
    )
    p.add_argument("--out", metavar="DIR", help="results folder (default logs/bench_<UTC time>)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the bench in --out: run its missing trials and those whose file is unreadable; "
        "the configuration (--config/--set) must be the one it was run with; objects, trials and seeds may grow",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="with --resume: go on even if the configuration differs from the folder's config.json (says how)",
    )
    p.add_argument(
        "--min-success",
        type=float,
        default=0.0,
        metavar="RATE",
        help="exit 1 when the overall success rate is below RATE (0-1; default 0)",
    )
    p.add_argument(
        "--faults",
        metavar="SPEC",
        help="run every cycle under each fault condition: presets (faults.presets, or all), none (no fault), "
        "KEY=LEVEL or KEY=L1/L2/... (a grid), comma-separated; e.g. --faults none,camera_pose,rgb_noise_sigma=4/8",
    )
    p.add_argument(
        "--grid",
        metavar="KEY=V1,V2,...",
        help="run every cycle once per value of one setting, e.g. --grid detector.grade_deg=1,2,5,10,20 "
        "(the paper's Grade trade-off as pick success); not with --faults",
    )
    p.add_argument(
        "--calibrate",
        choices=("handeye",),
        help="calibrate the camera before the trials, once per condition (each --grid/--faults value), with "
        "pickdemo calibrate handeye's rehearsal seeded by --first-seed, and let the trials trust that "
        "calibration; calibrations/ and calibrations.json beside the results give each one's error "
        "(docs/calibration.md); not with --calibration",
    )
    p.add_argument(
        "--task",
        choices=("pick", "clear"),
        default="pick",
        help="pick: one object per cycle (the default); clear: scenes of several objects cleared into the bin",
    )
    p.add_argument(
        "--scenes",
        type=int,
        metavar="N",
        help=f"--task clear: scenes (seeds from --first-seed; default {DEFAULT_SCENES})",
    )
    p.add_argument("--count", type=int, metavar="N", help="--task clear: objects per scene (default clear.count)")
    p.add_argument(
        "--from",
        dest="source",
        choices=ASSET_SOURCES,
        default="catalog",
        help="--task clear: objects drawn from",
    )
    p.add_argument(
        "--layout",
        choices=LAYOUTS,
        help="--task clear: the scenes' layout (default clear.layout)",
    )
    p.add_argument(
        "--videos",
        type=int,
        default=0,
        metavar="N",
        help="after the trials, re-run up to N of them (failures first) with the side camera and show the "
        "videos in report.html (default 0; a re-run costs about 10 s of rendering each)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from ..runs import runlog
    from ..runs.bench import BenchInterrupted, run_bench
    from ..runs.clear_bench import scene_ref
    from ..runs.summary import format_summary
    from ..runs.trial_plan import trials_for

    if not 0.0 <= args.min_success <= 1.0:
        raise InputError(f"--min-success {args.min_success}: must be between 0 and 1")
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"--workers {workers}: must be at least 1")
    if args.videos < 0:
        raise InputError(f"--videos {args.videos}: must be 0 or more")
    if args.resume and not args.out:
        raise InputError("--resume needs the --out folder of the bench to continue")
    if args.force and not args.resume:
        raise InputError("--force only applies with --resume")
    ray_options = _ray_options(args)
    if args.out is not None:
        check_output_dir(args.out, "--out")
    settings = settings_from(args)
    objects = cycle_set_from(args, settings)
    out = Path(args.out) if args.out else runlog.logs_dir() / f"bench_{runlog.utc_stamp()}"
    conditions = _conditions(args, settings, out)
    if args.task == "clear":
        scenes = DEFAULT_SCENES if args.scenes is None else args.scenes
        count = settings.clear.count if args.count is None else args.count
        if scenes < 1:
            raise InputError(f"--scenes {scenes}: must be at least 1")
        check_scene_count(count, f"--count {count}")
        objects = [scene_ref(args.layout or settings.clear.layout, args.source, count)]
        trials = trials_for(objects, scenes, args.first_seed, conditions, kind="clear")
    else:
        if args.scenes is not None or args.count is not None or args.layout is not None:
            raise InputError("--scenes, --count and --layout need --task clear")
        trials = trials_for(objects, args.trials, args.first_seed, conditions)
    bar = tqdm(total=len(trials), desc="bench", unit="cycle", disable=None)

    def progress(done: int, total: int) -> None:
        bar.n = done
        bar.refresh()

    interrupted = False
    try:
        summary = run_bench(
            settings,
            trials,
            out,
            workers,
            args.backend,
            args.resume,
            progress,
            force=args.force,
            notify=info,
            videos=args.videos,
            ray_options=ray_options,
        )
    except BenchInterrupted as stop:
        summary, interrupted = stop.summary, True
    finally:
        bar.close()
    if args.json:
        print_json(summary)
    else:
        print(format_summary(summary), flush=True)
    if interrupted:
        done = summary["overall"]["trials"]
        info(
            f"pickdemo bench: interrupted: {done} of {len(trials)} trials finished, kept in {out} "
            f"(--resume --out {out} runs the rest)"
        )
        return EXIT_INTERRUPTED
    if not args.json:
        info(f"results: {out} (open {out / 'report.html'} in a browser; one row per trial in {out / 'trials.csv'})")
    rate = summary["overall"]["success_rate"] or 0.0
    return EXIT_OK if rate >= args.min_success else EXIT_TASK_FAILED


def _conditions(args: argparse.Namespace, settings: Settings, out: Path) -> list[Condition]:
    """The bench's conditions from ``--faults`` or ``--grid``, each calibrated first with ``--calibrate``."""
    from ..runs.conditions import parse_conditions, parse_grid

    if args.faults is not None and args.grid is not None:
        raise InputError("--faults and --grid: give one of them")
    conditions = parse_conditions(args.faults, settings.faults) if args.faults is not None else []
    if args.grid is not None:
        conditions = parse_grid(args.grid, settings)
    if args.calibrate is None:
        return conditions
    from ..runs.calibrated import calibrate_conditions

    if args.calibration is not None:
        raise InputError("--calibrate and --calibration: give one of them (a bench calibrates, or trusts a file)")
    return calibrate_conditions(settings, conditions, out, args.first_seed, args.resume, info)


def _ray_options(args: argparse.Namespace) -> RayOptions | None:
    """``--backend ray``: Ray is installed and the cluster to join (``--address``, else RAY_ADDRESS)
    answers; None for the local backend (where ``--address`` is a usage error)."""
    if args.backend != "ray":
        if args.address is not None:
            raise InputError("--address needs --backend ray")
        return None
    from ..runs.ray_backend import RayOptions, check_reachable, cluster_address, require_ray  # the Ray backend only

    require_ray()
    if args.address is not None and not args.address.strip():
        raise InputError("--address: give auto or HOST:PORT")
    address, source = cluster_address(args.address)
    if address is not None:
        check_reachable(address, source)
    return RayOptions(address=address, in_flight=args.workers)
