"""``pickdemo dataset``: a labelled grasp dataset, every candidate executed in physics."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..atomic import check_output_dir
from ..errors import EXIT_OK, InputError
from .common import add_config_arguments, add_robot_argument, info, print_json, settings_from

NAME = "dataset"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_robot_argument(p)
    p.add_argument(
        "--objects",
        default="paper",
        help="the objects the scenes cycle through (bench's spelling: paper, primitives:FIRST-LAST, names, paths)",
    )
    p.add_argument("--scenes", type=int, default=10, metavar="N", help="scenes to label (default 10)")
    p.add_argument("--first-seed", type=int, default=0, help="the first scene's seed (default 0)")
    p.add_argument(
        "--grasps", type=int, default=None, metavar="K", help="candidates per scene (default dataset.grasps_per_scene)"
    )
    p.add_argument("--workers", type=int, default=None, metavar="K", help="worker processes (default: CPU count)")
    p.add_argument("--backend", choices=("local", "ray"), default="local", help="local worker processes, or Ray")
    p.add_argument("--address", metavar="auto|HOST:PORT", help="--backend ray: join this running Ray cluster")
    p.add_argument("--out", metavar="DIR", help="the dataset folder (default logs/dataset_<UTC time>)")
    p.add_argument("--resume", action="store_true", help="label only the scenes --out does not have yet")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from ..dataset.writer import run_dataset
    from ..runs import runlog
    from ..runs.trial import Trial
    from .bench import _ray_options
    from .common import expand_objects

    if args.scenes < 1:
        raise InputError(f"--scenes {args.scenes}: must be at least 1")
    if args.first_seed < 0:
        raise InputError(f"--first-seed {args.first_seed}: must be 0 or more")
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"--workers {workers}: must be at least 1")
    if args.resume and not args.out:
        raise InputError("--resume needs the --out folder of the dataset to continue")
    ray_options = _ray_options(args)
    if args.out is not None:
        check_output_dir(args.out, "--out")
    if args.grasps is not None:
        args.overrides = [*args.overrides, f"dataset.grasps_per_scene={args.grasps}"]
    settings = settings_from(args)
    objects = expand_objects(args.objects)
    if not objects:
        raise InputError("--objects: no object named")
    from ..objects.source import resolve

    for ref in objects:
        resolve(ref, settings.objects)
    trials = [Trial(objects[i % len(objects)], args.first_seed + i) for i in range(args.scenes)]
    out = Path(args.out) if args.out else runlog.logs_dir() / f"dataset_{runlog.utc_stamp()}"
    bar = tqdm(total=len(trials), desc="dataset", unit="scene", disable=None)

    def progress(done: int, total: int) -> None:
        bar.n = done
        bar.refresh()

    try:
        summary = run_dataset(settings, trials, out, workers, args.backend, args.resume, progress, ray_options)
    finally:
        bar.close()
    if args.json:
        print_json(summary)
    else:
        share = summary["grasp_success_share"]
        rate = summary["grasps_per_core_minute"]
        print(
            f"{summary['scenes']} scenes, {summary['grasps']} labelled grasps: {summary['grasp_success']} held, "
            f"{summary['grasp_failure']} not ({'-' if share is None else f'{100 * share:.1f} %'} success); "
            f"{'-' if rate is None else f'{rate:.1f}'} grasps per core-minute",
            flush=True,
        )
        info(f"dataset: {out} (dataset.json, index.csv, scenes/<key>/)")
    return EXIT_OK
