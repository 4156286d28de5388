"""What one pick cycle costs: ``pickdemo bench-cycle``.

For each (object, seed) it runs one :func:`run_cycle` in this process and records the stage wall
times, the process CPU time, how many physics steps the cycle took, and the wall time of every
``World.step`` call while the executor runs, split by whether a finger pad touched the object
after that step ("contact") or not ("free"). :func:`summarise` turns the records into medians and
cycles per core-minute (cycles / CPU minutes: one worker, one core).

The same file measures another commit: ``--compare REV`` (:mod:`pipeline.commands.bench_cycle`)
starts this file as a script inside a git worktree of REV, where it imports *that* checkout's
``pipeline``, and hands both sides the same cycles one at a time, alternating which goes first.
It therefore imports the pipeline by absolute names, through the API every commit since the
Pinocchio house (and, for the modules' old flat names, before it) shares: ``load_settings``,
``run_cycle``, ``World.step`` and ``Executor.run``. It wraps those two methods in its own process
to time them; nothing else is changed.

Protocol of ``--serve``: one JSON job per stdin line (``{"object": ..., "seed": ...}``), one line
``@@cycle <json record>`` per job on stdout (other stdout lines, e.g. PyBullet's banner, are not
results); a first line ``@@ready <json>`` names the package it imported.
"""

from __future__ import annotations

import argparse
import importlib
import json
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

RESULT_PREFIX = "@@cycle "
READY_PREFIX = "@@ready "

_MODULES = {  # what the harness needs -> where it lives, newest layout first
    "run_cycle": ("pipeline.task.cycle", "pipeline.cycle"),
    "World": ("pipeline.sim.world", "pipeline.world"),
    "Executor": ("pipeline.motion.execution", "pipeline.execution"),
}


def _find(name: str) -> Any:
    for module in _MODULES[name]:
        try:
            return getattr(importlib.import_module(module), name)
        except ModuleNotFoundError:
            continue
    raise ImportError(f"this checkout has no {name} in {_MODULES[name]}")


class StepClock:
    """Times ``World.step`` (all calls) and marks the steps the executor takes.

    Attributes:
        steps: physics steps since :meth:`reset`.
        exec_step_s: (one float per executor step) wall time of that physics step, s; a call that
            took n steps is shared evenly between them.
    """

    def __init__(self) -> None:
        self.steps = 0
        self.exec_step_s: list[float] = []
        self._in_exec = False

    def reset(self) -> None:
        self.steps, self.exec_step_s, self._in_exec = 0, [], False

    def __enter__(self) -> StepClock:
        """Wrap ``World.step`` and ``Executor.run`` (until :meth:`__exit__` puts them back)."""
        World, Executor = _find("World"), _find("Executor")
        step, execute = World.step, Executor.run
        self._originals = (World, step, Executor, execute)
        clock = self

        def timed_step(world: Any, n: int = 1) -> None:
            t0 = time.perf_counter()
            step(world, n)
            dt = time.perf_counter() - t0
            clock.steps += int(n)
            if clock._in_exec and n > 0:
                clock.exec_step_s.extend([dt / n] * int(n))

        def timed_run(executor: Any, *args: Any, **kwargs: Any) -> Any:
            clock._in_exec = True
            try:
                return execute(executor, *args, **kwargs)
            finally:
                clock._in_exec = False

        World.step, Executor.run = timed_step, timed_run
        return self

    def __exit__(self, *exc: object) -> None:
        World, step, Executor, execute = self._originals
        World.step, Executor.run = step, execute


def measure(settings: Any, clock: StepClock, object_ref: str, seed: int) -> dict[str, Any]:
    """One cycle's cost record (see the module docstring), timed by ``clock`` (entered)."""
    run_cycle = _find("run_cycle")
    clock.reset()
    wall0, cpu0 = time.perf_counter(), time.process_time()
    result = run_cycle(settings, object_ref, seed)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    free: list[float] = []
    contact: list[float] = []
    log = result.log
    if log is not None and len(clock.exec_step_s) == len(log.t_s):
        touching = log.pads_on_object.any(axis=1)
        for dt, c in zip(clock.exec_step_s, touching, strict=True):
            (contact if c else free).append(dt)
    return {
        "object": object_ref,
        "seed": seed,
        "success": bool(result.success),
        "failure_reason": result.failure_reason,
        "stages_s": dict(result.timings_s),
        "wall_s": wall,
        "cpu_s": cpu,
        "steps": clock.steps,
        "exec_steps": len(clock.exec_step_s),
        "free_steps": len(free),
        "contact_steps": len(contact),
        "free_step_s": statistics.median(free) if free else None,
        "contact_step_s": statistics.median(contact) if contact else None,
    }


def _median(values: list[float | None]) -> float | None:
    """:func:`pipeline.runs.medians.median_or_none` of the values that are not None, restated: this
    file runs inside other commits' checkouts too, which have no ``pipeline.runs.medians`` to import."""
    vals = [v for v in values if v is not None]
    return statistics.median(vals) if vals else None


def summarise(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Medians over cycles: stage wall times (s), steps per cycle, cost per step (s, free and
    contact), success count and cycles per core-minute (60 x cycles / total CPU seconds)."""
    stages = sorted({k for r in records for k in r["stages_s"]})
    cpu = sum(r["cpu_s"] for r in records)
    wall = sum(r["wall_s"] for r in records)
    return {
        "cycles": len(records),
        "successes": sum(r["success"] for r in records),
        "stage_median_s": {k: _median([r["stages_s"].get(k) for r in records]) for k in stages},
        "cycle_median_s": _median([r["wall_s"] for r in records]),
        "cpu_median_s": _median([r["cpu_s"] for r in records]),
        "steps_median": _median([r["steps"] for r in records]),
        "exec_steps_median": _median([r["exec_steps"] for r in records]),
        "contact_steps_median": _median([r["contact_steps"] for r in records]),
        "free_step_median_s": _median([r["free_step_s"] for r in records]),
        "contact_step_median_s": _median([r["contact_step_s"] for r in records]),
        "cycles_per_core_minute": 60.0 * len(records) / cpu if cpu > 0 else None,
        "cycles_per_wall_minute": 60.0 * len(records) / wall if wall > 0 else None,
    }


ROWS: tuple[tuple[str, str, Callable[[Any], str]], ...] = (
    ("cycles per core-minute", "cycles_per_core_minute", lambda v: f"{v:.1f}"),
    ("cycles per wall-minute", "cycles_per_wall_minute", lambda v: f"{v:.1f}"),
    ("cycle wall median (s)", "cycle_median_s", lambda v: f"{v:.3f}"),
    ("cycle CPU median (s)", "cpu_median_s", lambda v: f"{v:.3f}"),
    ("physics steps per cycle", "steps_median", lambda v: f"{v:.0f}"),
    ("  of them executed", "exec_steps_median", lambda v: f"{v:.0f}"),
    ("  of them in contact", "contact_steps_median", lambda v: f"{v:.0f}"),
    ("step cost, arm free (us)", "free_step_median_s", lambda v: f"{v * 1e6:.0f}"),
    ("step cost, in contact (us)", "contact_step_median_s", lambda v: f"{v * 1e6:.0f}"),
)


def format_table(columns: dict[str, dict[str, Any]]) -> str:
    """Summaries side by side (one column per label); with two columns a ratio column (first /
    second for times, second / first for rates: > 1 means the second is cheaper)."""
    labels = list(columns)
    first = columns[labels[0]]
    stage_rows = [(f"stage {k} median (s)", k) for k in first["stage_median_s"]]
    header = f"{'':30s}" + "".join(f"{lab:>14s}" for lab in labels) + ("   speed-up" if len(labels) == 2 else "")
    lines = [header]

    def row(name: str, vals: list[Any], fmt: Callable[[Any], str], rate: bool) -> None:
        text = f"{name:30s}" + "".join(f"{fmt(v) if v is not None else '-':>14s}" for v in vals)
        if len(vals) == 2 and all(v for v in vals):
            text += f"   {(vals[1] / vals[0] if rate else vals[0] / vals[1]):8.2f}x"
        lines.append(text)

    sides = [columns[lab] for lab in labels]
    row("successes", [s["successes"] for s in sides], lambda v: f"{v}/{first['cycles']}", rate=True)
    for name, key, fmt in ROWS:
        row(name, [s[key] for s in sides], fmt, rate=key.startswith("cycles_per"))
    for name, key in stage_rows:
        row(name, [s["stage_median_s"].get(key) for s in sides], lambda v: f"{v:.3f}", rate=False)
    return "\n".join(lines)


def serve(config: str | None, overrides: list[str]) -> None:
    """The ``--serve`` loop (see the module docstring)."""
    import pipeline
    from pipeline.settings import load_settings

    settings = load_settings(config, overrides)
    with StepClock() as clock:
        print(READY_PREFIX + json.dumps({"package": pipeline.__file__}), flush=True)
        for line in sys.stdin:
            if not line.strip():
                continue
            job = json.loads(line)
            record = measure(settings, clock, job["object"], int(job["seed"]))
            print(RESULT_PREFIX + json.dumps(record), flush=True)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description="cycle benchmark worker (see pipeline/runs/cycle_bench.py)")
    p.add_argument("--serve", action="store_true", required=True)
    p.add_argument("--config", default=None)
    p.add_argument("--set", dest="overrides", action="append", default=[])
    args = p.parse_args(argv)
    serve(args.config, args.overrides)


if __name__ == "__main__":
    main()
