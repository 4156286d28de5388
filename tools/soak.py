"""Soak: one long bench against the same trials as many short ones, and whether the workers grow.

``python -m tools.soak [--objects paper] [--trials 400] [--first-seed 16000] [--pieces 20] [--workers 2]``
runs ``objects x trials`` cycles as one bench (``OUT/long``), then the same trials as ``--pieces``
benches of consecutive seeds (``OUT/short_<k>``). It prints:

* each worker's resident memory and open file descriptors after the long bench's trial 100, 1,000
  and its last (in the order the trials finished; every trial file records its worker's state,
  :func:`pipeline.runs.trial.worker_state`), and the growth from trial 100 to the end;
* the long bench's folder size per trial;
* the success of the long bench against the short ones together (the same trials: they must agree).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pipeline.commands.common import expand_objects
from pipeline.runs import runlog
from pipeline.runs.bench import run_bench
from pipeline.runs.trial_plan import trials_for
from pipeline.settings import load_settings

CHECKPOINTS = (100, 1000)
"""Trial counts (in finishing order) at which each worker's state is read, besides the last."""


def _finished_in_order(out: Path) -> list[dict]:
    """The bench's trial reports in the order they finished (their files' modification times)."""
    files = sorted((out / "trials").glob("*.json"), key=lambda p: p.stat().st_mtime_ns)
    return [json.loads(p.read_text()) for p in files]


def worker_growth(reports: list[dict]) -> dict[int, dict[str, float | None]]:
    """Per worker pid: its RSS (MB) and open fds as of each checkpoint and at the end, and the RSS
    growth from the first checkpoint to the end."""
    out: dict[int, dict[str, float | None]] = {}
    last: dict[int, dict] = {}
    marks: dict[int, dict[int, dict]] = {c: {} for c in CHECKPOINTS}
    for k, r in enumerate(reports, start=1):
        w = r.get("worker") or {}
        if w.get("pid") is None:
            continue
        last[w["pid"]] = w
        if k in marks:
            marks[k] = {pid: dict(state) for pid, state in last.items()}
    for pid, end in last.items():
        row: dict[str, float | None] = {}
        for c in CHECKPOINTS:
            state = marks[c].get(pid) or {}
            row[f"rss_mb_at_{c}"], row[f"fds_at_{c}"] = state.get("rss_mb"), state.get("fds")
        row["rss_mb_at_end"], row["fds_at_end"] = end.get("rss_mb"), end.get("fds")
        first = row[f"rss_mb_at_{CHECKPOINTS[0]}"]
        row["rss_growth_mb"] = None if first is None or end.get("rss_mb") is None else end["rss_mb"] - first
        out[pid] = row
    return out


def _size_bytes(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.soak", description=__doc__.splitlines()[0])
    p.add_argument("--objects", default="paper")
    p.add_argument(
        "--trials", type=int, default=400, help="seeds per object (default 400: 2,000 trials of the paper's five)"
    )
    p.add_argument("--first-seed", type=int, default=16000)
    p.add_argument("--pieces", type=int, default=20, help="short benches the same trials are split into (default 20)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, help="folder for the benches (default logs/soak_<UTC time>)")
    args = p.parse_args(argv)
    settings = load_settings()
    objects = expand_objects(args.objects)
    out = args.out or runlog.logs_dir() / f"soak_{runlog.utc_stamp()}"
    trials = trials_for(objects, args.trials, args.first_seed)
    long_summary = run_bench(settings, trials, out / "long", args.workers)
    per = -(-args.trials // args.pieces)
    short_success = short_trials = 0
    for k in range(args.pieces):
        first = args.first_seed + k * per
        n = min(per, args.first_seed + args.trials - first)
        if n <= 0:
            break
        s = run_bench(settings, trials_for(objects, n, first), out / f"short_{k:02d}", args.workers)
        short_success += s["overall"]["success"]
        short_trials += s["overall"]["trials"]
    reports = _finished_in_order(out / "long")
    print(f"long bench: {long_summary['overall']['success']}/{long_summary['overall']['trials']} succeeded")
    print(f"{args.pieces} short benches: {short_success}/{short_trials} succeeded")
    size = _size_bytes(out / "long")
    print(f"long bench folder: {size / 2**20:.1f} MB, {size / max(1, len(reports)) / 1024:.1f} KB per trial")
    for pid, row in worker_growth(reports).items():
        cells = ", ".join(f"{k} {'-' if v is None else f'{v:.1f}'}" for k, v in row.items())
        print(f"worker {pid}: {cells}")
    same = long_summary["overall"]["success"] == short_success and long_summary["overall"]["trials"] == short_trials
    print("the long bench and the short ones agree" if same else "the long bench and the short ones DIFFER")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
