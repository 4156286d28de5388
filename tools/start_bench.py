"""What a command costs before and after its work: the start-up figures of issue 23, side by side.

``python -m tools.start_bench [--reps 5] [--compare REV] [--object pliers] [--seed 7]``

Per side (this checkout, and with ``--compare`` a git worktree of REV, run with the same
interpreter and libraries), ``--reps`` times each, the sides alternating which goes first:

* ``help``: the wall time of ``pickdemo --help``;
* ``run fixed``: the wall time of one ``pickdemo run`` less its cycle's ``total_wall`` (its
  report.json): importing, parsing the config, set-up not inside the cycle, the run folder;
* ``bench fixed``: the wall time of a one-trial ``pickdemo bench`` less the trial's
  ``total_wall``: the same, plus the workers, the summary and report.html.

Medians are printed, and with ``--compare`` the ratio this / REV. One unmeasured rep per side
first fills its caches (a fresh worktree builds the object). Both sides are byte-compiled
first: a machine that sets ``PYTHONDONTWRITEBYTECODE`` would otherwise compile the package on every
start, on both sides alike, and hide what the code itself costs.
"""

from __future__ import annotations

import argparse
import compileall
import json
import statistics
import subprocess
import sys
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

from pipeline.runs.checkouts import PACKAGE_ROOT, worktree

FIGURES = ("help", "run fixed", "bench fixed")


def _timed(cmd: list[str], root: Path) -> float:
    """Wall seconds of ``python -m pipeline <cmd>`` run in ``root`` (so it imports that checkout)."""
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "pipeline", *cmd], cwd=root, capture_output=True, text=True, check=False
    )
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 1):  # 1: a cycle that ran and failed still measures the start
        tail = proc.stderr.strip().splitlines()[-1:] or ["(no stderr)"]
        raise SystemExit(f"start_bench: {' '.join(cmd[:1])} in {root} exited {proc.returncode}: {tail[0]}")
    return wall


def _total_wall(report: Path) -> float:
    return float(json.loads(report.read_text(encoding="utf-8"))["timings_s"]["total_wall"])


def measure(root: Path, work: Path, k: int, obj: str, seed: int) -> dict[str, float]:
    """One rep of every figure in ``root``, seconds (``work``: a scratch folder)."""
    out: dict[str, float] = {"help": _timed(["--help"], root)}
    runs = work / f"run_{k}"
    wall = _timed(["run", "--object", obj, "--seed", str(seed), "--out", str(runs)], root)
    out["run fixed"] = wall - _total_wall(next(runs.glob("*/report.json")))
    bench = work / f"bench_{k}"
    wall = _timed(["bench", "--objects", obj, "--trials", "1", "--first-seed", str(seed), "--out", str(bench)], root)
    out["bench fixed"] = wall - _total_wall(next((bench / "trials").glob("*.json")))
    return out


def _table(sides: dict[str, dict[str, list[float]]]) -> str:
    names = list(sides)
    head = f"{'figure (median s)':<20}" + "".join(f"{n:>14}" for n in names)
    if len(names) == 2:
        head += f"{'ratio':>9}"
    lines = [head, "-" * len(head)]
    for fig in FIGURES:
        meds = [statistics.median(sides[n][fig]) for n in names]
        row = f"{fig:<20}" + "".join(f"{m:>14.3f}" for m in meds)
        if len(names) == 2:
            row += f"{meds[0] / meds[1]:>9.2f}"
        lines.append(row)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.start_bench", description=__doc__.split("\n\n")[0])
    p.add_argument("--reps", type=int, default=5, help="repetitions per figure and side (default 5)")
    p.add_argument("--compare", metavar="REV", help="also measure this commit (a git worktree), alternating")
    p.add_argument("--object", default="pliers", help="the object of the run and the bench (default pliers)")
    p.add_argument("--seed", type=int, default=7, help="their seed (default 7)")
    args = p.parse_args(argv)
    if args.reps < 1:
        p.error(f"--reps {args.reps}: must be at least 1")
    with ExitStack() as stack:
        roots = {"this": PACKAGE_ROOT}
        if args.compare:
            root, sha = stack.enter_context(worktree(args.compare))
            roots[sha[:7]] = root
        work = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="start_bench_")))
        for root in roots.values():
            compileall.compile_dir(root / "pipeline", quiet=1)
        for name, root in roots.items():  # unmeasured: each side's caches (objects, robot descriptions)
            measure(root, work / name, -1, args.object, args.seed)
        sides: dict[str, dict[str, list[float]]] = {n: {f: [] for f in FIGURES} for n in roots}
        order: list[str] = list(roots)
        for k in range(args.reps):
            for name in order if k % 2 == 0 else order[::-1]:
                figures = measure(roots[name], work / name, k, args.object, args.seed)
                for fig, value in figures.items():
                    sides[name][fig].append(value)
            print(f"rep {k + 1}/{args.reps} done", file=sys.stderr, flush=True)
        print(_table(sides))
    return 0


__all__ = ["main", "measure"]


if __name__ == "__main__":
    sys.exit(main())
