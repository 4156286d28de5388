"""``pickdemo record``: expert pick-and-place episodes as a LeRobot v3.0 dataset (docs/episodes.md)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ..errors import EXIT_OK, InputError
from .common import add_config_arguments, add_robot_argument, info, print_json, settings_from

NAME = "record"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_robot_argument(p)
    p.add_argument(
        "--objects",
        default="paper",
        help="objects the episodes cycle through (bench's spelling: paper, primitives:A-B, names, paths)",
    )
    p.add_argument("--episodes", type=int, default=10, metavar="N", help="episodes to record (default 10)")
    p.add_argument("--first-seed", type=int, default=0, help="the first episode's seed (default 0)")
    p.add_argument("--fps", type=float, default=None, help="frames per simulated second (default record.fps, 30)")
    p.add_argument("--cameras", default="top,wrist", help="cameras, of top, wrist, side (default top,wrist)")
    p.add_argument("--workers", type=int, default=None, metavar="K", help="worker processes (default: CPU count)")
    p.add_argument("--keep-failures", action="store_true", help="also keep the episodes the cell scored as failed")
    p.add_argument("--out", metavar="DIR", help="the dataset folder, new (default logs/episodes_<UTC time>)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object on stdout")


def _robot_type(name: str) -> str:
    """LeRobot's robot type for the shipped SO-101 (its follower arm); else the spec's name."""
    return "so101_follower" if name == "so101" else name


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from ..episodes.cameras import CAMERAS
    from ..episodes.lerobot_writer import check_new_dataset
    from ..episodes.session import record_dataset
    from ..objects.source import resolve
    from ..runs import runlog
    from ..runs.trial import Trial
    from .common import expand_objects

    if args.episodes < 1:
        raise InputError(f"--episodes {args.episodes}: must be at least 1")
    if args.first_seed < 0:
        raise InputError(f"--first-seed {args.first_seed}: must be 0 or more")
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"--workers {workers}: must be at least 1")
    cameras = tuple(c.strip() for c in args.cameras.split(",") if c.strip())
    unknown = [c for c in cameras if c not in CAMERAS]
    if not cameras or unknown or len(set(cameras)) != len(cameras):
        raise InputError(f"--cameras {args.cameras}: a list of distinct cameras of {', '.join(CAMERAS)}")
    if args.fps is not None:
        args.overrides = [*args.overrides, f"record.fps={args.fps}"]
    settings = settings_from(args)
    objects = expand_objects(args.objects)
    if not objects:
        raise InputError("--objects: no object named")
    for ref in objects:
        try:
            resolve(ref, settings.objects)
        except ValueError as exc:  # an object that cannot be built (an InputError passes through as it is)
            raise InputError(f"--objects: {ref}: {exc}") from None
    out = Path(args.out) if args.out else runlog.logs_dir() / f"episodes_{runlog.utc_stamp()}"
    check_new_dataset(out, settings.record)  # before any episode is recorded (the writer checks again)
    robot = load_robot_name(settings)
    extra = {"command": ["pickdemo", *sys.argv[1:]], "robot": robot, "objects": objects, "first_seed": args.first_seed}
    trials = [Trial(objects[i % len(objects)], args.first_seed + i) for i in range(args.episodes)]
    bar = tqdm(total=args.episodes, desc="record", unit="episode", disable=None)

    def progress(done: int) -> None:
        bar.n = done
        bar.refresh()

    try:
        summary = record_dataset(
            settings, trials, out, cameras, _robot_type(robot), workers, args.keep_failures, extra, progress
        )
    finally:
        bar.close()
    if args.json:
        print_json(summary)
    else:
        print(
            f"{args.episodes} episodes, {summary['successes']} succeeded ({100 * summary['success_rate']:.1f} %), "
            f"{summary['kept']} kept: {summary['frames']} frames ({summary['frames_per_episode']:.0f} per episode), "
            f"{summary['size_mb']:.1f} MB; "
            f"{summary['episodes_per_core_minute']:.1f} episodes per core-minute, "
            f"{100 * summary['render_share']:.0f} % of it rendering ({workers} worker{'s' if workers != 1 else ''})",
            flush=True,
        )
    if summary["failure_reasons"] and not args.json:
        info("record: failed: " + "; ".join(f"{n} x {why}" for why, n in summary["failure_reasons"].items()))
    for line in summary["errors"]:
        info(f"record: no episode: {line}")
    info(f"dataset: {out} (LeRobot v3.0: meta/, data/, videos/)")
    return EXIT_OK


def load_robot_name(settings) -> str:
    """The robot spec's name (what ``--robot`` chose)."""
    from ..robot.description import load_robot_description

    return load_robot_description(settings.robot.description).spec.name


__all__ = ["NAME", "add_arguments", "run"]
