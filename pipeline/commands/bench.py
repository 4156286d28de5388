"""``pickdemo bench``: many seeded pick cycles in worker processes, with a summary table."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..atomic import check_output_dir
from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from .common import add_config_arguments, add_cycle_set_arguments, cycle_set_from, info, print_json, settings_from

NAME = "bench"
HELP = "run many seeded pick cycles (objects x trials) in parallel and summarise them"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_cycle_set_arguments(p)
    p.add_argument("--workers", type=int, default=None, metavar="K", help="worker processes (default: CPU count)")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument("--out", metavar="DIR", help="results folder (default logs/bench_<UTC time>)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted bench in --out")
    p.add_argument(
        "--min-success",
        type=float,
        default=0.0,
        metavar="RATE",
        help="exit 1 when the overall success rate is below RATE (0-1; default 0)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from ..runs import runlog
    from ..runs.bench import format_summary, run_bench, trials_for

    if not 0.0 <= args.min_success <= 1.0:
        raise InputError(f"--min-success {args.min_success}: must be between 0 and 1")
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"--workers {workers}: must be at least 1")
    if args.resume and not args.out:
        raise InputError("--resume needs the --out folder of the bench to continue")
    if args.out is not None:
        check_output_dir(args.out, "--out")
    settings = settings_from(args)
    objects = cycle_set_from(args, settings)
    out = Path(args.out) if args.out else runlog.LOGS_DIR / f"bench_{runlog.utc_stamp()}"
    trials = trials_for(objects, args.trials, args.first_seed)
    bar = tqdm(total=len(trials), desc="bench", unit="cycle", disable=None)

    def progress(done: int, total: int) -> None:
        bar.n = done
        bar.refresh()

    try:
        summary = run_bench(settings, trials, out, workers, args.backend, args.resume, progress)
    finally:
        bar.close()
    if args.json:
        print_json(summary)
    else:
        print(format_summary(summary), flush=True)
        info(f"results: {out}")
    rate = summary["overall"]["success_rate"] or 0.0
    return EXIT_OK if rate >= args.min_success else EXIT_TASK_FAILED
