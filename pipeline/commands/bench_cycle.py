"""``pickdemo bench-cycle``: what a pick cycle costs, and the same cycles on another commit."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import EXIT_OK, InputError
from .common import (
    add_config_arguments,
    add_cycle_set_arguments,
    add_detector_argument,
    add_robot_argument,
    info,
    print_json,
)

NAME = "bench-cycle"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_robot_argument(p)
    add_detector_argument(p)
    add_cycle_set_arguments(p)
    p.add_argument(
        "--compare",
        metavar="REV",
        help="also run every cycle on git commit REV (a temporary worktree), back to back, and print both",
    )
    p.add_argument(
        "--baseline-set",
        dest="baseline_overrides",
        metavar="K=V",
        action="append",
        default=[],
        help="also run every cycle on this checkout with these overrides (repeatable): a setting, side by side",
    )
    p.add_argument("--out", metavar="FILE", help="write every cycle's record and the summaries to this JSON file")
    p.add_argument("--json", action="store_true", help="print the summaries as one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    from contextlib import ExitStack

    from tqdm import tqdm

    from .. import atomic
    from ..runs.checkouts import PACKAGE_ROOT, Worker, worktree
    from ..runs.cycle_bench import format_table, summarise
    from ..runs.trial_plan import trials_for
    from .common import cycle_set_from, settings_from

    if args.out is not None:
        atomic.check_output_file(args.out, "--out", atomic.JSON_SUFFIXES)
    if args.robot is not None:  # every side (and its worker) runs this robot
        from ..robot.spec import robot_path

        args.overrides.insert(0, f"robot.description={robot_path(args.robot)}")
        args.robot = None
    settings = settings_from(args)  # bad --config / --set: exit 2 here, before any worker starts
    objects = cycle_set_from(args, settings)
    jobs = [(t.object_ref, t.seed) for t in trials_for(objects, args.trials, args.first_seed)]
    records: dict[str, list[dict[str, Any]]] = {}
    with ExitStack() as stack:
        sides: list[tuple[str, Path, list[str]]] = []
        if args.compare and args.baseline_overrides:
            raise InputError("--compare and --baseline-set: give one of them")
        if args.compare:
            root, _ = stack.enter_context(worktree(args.compare))
            sides.append((args.compare[:12], root, list(args.overrides)))
        elif args.baseline_overrides:
            settings_from(argparse.Namespace(config=args.config, overrides=args.overrides + args.baseline_overrides))
            sides.append(("baseline-set", PACKAGE_ROOT, list(args.overrides) + list(args.baseline_overrides)))
        sides.append(("this checkout", PACKAGE_ROOT, list(args.overrides)))
        workers = []
        for label, root, overrides in sides:
            info(f"bench-cycle: starting the worker for {label} ({root})")
            w = Worker(label, root, args.config, overrides)
            stack.callback(w.close)
            w.run(*jobs[0])  # warm-up (imports, caches), not counted
            workers.append(w)
            records[label] = []
        for k, (obj, seed) in enumerate(tqdm(jobs, desc="bench-cycle", unit="cycle", disable=None)):
            order = workers if k % 2 == 0 else workers[::-1]  # alternate who goes first
            for w in order:
                records[w.label].append(w.run(obj, seed))
    summaries = {label: summarise(rs) for label, rs in records.items()}
    if args.out:
        atomic.write_json(Path(args.out), {"jobs": jobs, "summaries": summaries, "records": records})
    if args.json:
        print_json(summaries)
    else:
        print(
            f"{len(jobs)} cycles ({', '.join(objects[:6])}{' ...' if len(objects) > 6 else ''}; seeds "
            f"{args.first_seed}-{args.first_seed + args.trials - 1}), one worker each, back to back",
            flush=True,
        )
        print(format_table(summaries), flush=True)
    return EXIT_OK
