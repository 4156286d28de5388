"""``pickdemo bench``: many seeded pick cycles in worker processes, with a summary table."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from .common import add_config_arguments, info, print_json, settings_from

NAME = "bench"
HELP = "run many seeded pick cycles (objects x trials) in parallel and summarise them"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    p.add_argument(
        "--objects",
        default=None,
        help="comma-separated objects, paths or groups: paper (the paper's five, the default), "
        "catalog (every registered object), primitives:N or primitives:FIRST-LAST (generated)",
    )
    p.add_argument("--trials", type=int, default=20, metavar="N", help="seeds per object (default 20)")
    p.add_argument("--first-seed", type=int, default=0, metavar="S", help="first seed (default 0)")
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

    from ..objects.catalog import PAPER_OBJECTS
    from ..runs import runlog
    from ..runs.bench import format_summary, run_bench, trials_for

    if args.trials < 1:
        raise InputError(f"--trials {args.trials}: must be at least 1")
    if args.first_seed < 0:
        raise InputError(f"--first-seed {args.first_seed}: must be 0 or more")
    if not 0.0 <= args.min_success <= 1.0:
        raise InputError(f"--min-success {args.min_success}: must be between 0 and 1")
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"--workers {workers}: must be at least 1")
    if args.resume and not args.out:
        raise InputError("--resume needs the --out folder of the bench to continue")
    settings = settings_from(args)
    objects = expand_objects(args.objects) if args.objects else list(PAPER_OBJECTS)
    if not objects:
        raise InputError("--objects: no object named")
    _check_objects(objects, settings)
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


def expand_objects(text: str) -> list[str]:
    """``--objects`` -> object references: names and paths as given, groups expanded in place.

    Groups: ``paper`` (the paper's five), ``catalog`` (every registered spec), ``primitives:N``
    (generated primitives 0..N-1) and ``primitives:FIRST-LAST`` (inclusive).
    """
    from ..objects.catalog import PAPER_OBJECTS, names

    out: list[str] = []
    for item in (o.strip() for o in text.split(",")):
        if not item:
            continue
        if item == "paper":
            out.extend(PAPER_OBJECTS)
        elif item == "catalog":
            out.extend(names())
        elif item.startswith("primitives:"):
            spec = item.split(":", 1)[1]
            try:
                first, last = (int(x) for x in spec.split("-", 1)) if "-" in spec else (0, int(spec) - 1)
            except ValueError:
                raise InputError(f"--objects {item}: expected primitives:N or primitives:FIRST-LAST") from None
            if first < 0 or last < first:
                raise InputError(f"--objects {item}: need 0 <= FIRST <= LAST (or N >= 1)")
            out.extend(f"primitive_{k}" for k in range(first, last + 1))
        else:
            out.append(item)
    return list(dict.fromkeys(out))


def _check_objects(objects: list[str], settings) -> None:
    """Fail fast (exit 2) on an unknown object name or a missing file, before any worker starts."""
    from ..objects.source import resolve

    for ref in objects:
        resolve(ref, settings.objects)
