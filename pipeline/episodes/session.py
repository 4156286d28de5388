"""A recording session (``pickdemo record``): episodes run in forked workers
(:func:`pipeline.runs.workers.run_in_workers`: one episode a worker at a time, a worker that dies
replaced, every worker gone with the parent) and written in seed order into one dataset
(:class:`~.lerobot_writer.LeRobotWriter`), with the session's figures.

Episodes finish out of order; each is held until the ones before it are written, so episode k of the
dataset is always the k-th trial (those the cell failed are skipped unless kept).
"""

from __future__ import annotations

import resource
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..runs.trial import Trial
from ..runs.trials_table import reason_kind
from ..settings import Settings
from .lerobot_writer import LeRobotWriter
from .recorder import Episode, record_episode


def _record(data: dict, trial: Trial) -> dict[str, Any]:
    """A worker's job: ``{"episode": Episode}``, or ``{"error": one line}`` (the workers carry dicts)."""
    try:
        return {"episode": record_episode(data["settings"], trial.object_ref, trial.seed, data["cameras"])}
    except Exception as exc:  # noqa: BLE001 - a trial's failure, reported by the session
        return {"error": f"{trial.key}: {type(exc).__name__}: {exc}"}


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def record_dataset(
    settings: Settings,
    trials: list[Trial],
    out: Path,
    cameras: tuple[str, ...],
    robot_type: str,
    workers: int,
    keep_failures: bool,
    extra: dict,
    progress: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Record ``trials`` into the new dataset ``out``; the session's summary (counts, frames, size,
    episodes per core-minute and the share rendering took, the failures by reason, errors)."""
    from ..runs.workers import run_in_workers
    from ..task import cycle  # noqa: F401  (imported once here, shared by the forked workers)

    data = {"settings": settings, "cameras": cameras}
    t_cpu, t_wall, t_children = time.process_time(), time.perf_counter(), _children_cpu_s()
    order = {t.key: k for k, t in enumerate(trials)}
    held: dict[int, dict[str, Any]] = {}
    writer: LeRobotWriter | None = None
    s: dict[str, Any] = {"successes": 0, "kept": 0, "frames": 0, "render_cpu_s": 0.0, "errors": [], "places": []}
    failures: Counter[str] = Counter()
    written = 0

    def write(report: dict[str, Any]) -> None:
        nonlocal writer
        if "error" in report:
            s["errors"].append(report["error"])
            return
        result: Episode = report["episode"]
        s["render_cpu_s"] += result.render_cpu_s
        s["successes"] += result.success
        if result.success and result.place_error_mm is not None:
            s["places"].append(result.place_error_mm)
        if not result.success:
            failures[reason_kind(result.failure_reason or "no reason")] += 1
        if (result.success or keep_failures) and result.length > 0:
            if writer is None:
                writer = LeRobotWriter(out, robot_type, result.names, cameras, settings.record, extra)
            writer.add(result)
            s["kept"] += 1
            s["frames"] += result.length

    try:
        dead = lambda trial, reason: {"error": f"{trial.key}: {reason}"}  # noqa: E731 - the workers' signature
        for trial, result in run_in_workers(data, trials, workers, _record, dead):
            held[order[trial.key]] = result
            while written in held:
                write(held.pop(written))
                written += 1
                if progress is not None:
                    progress(written)
        if writer is None:
            why = f" (the first: {s['errors'][0]})" if s["errors"] else " (--keep-failures keeps them)"
            raise InputError(f"no episode to write: every one failed{why}")
        writer.close()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    # The workers' CPU and the encoders' (children, waited for) with this process's own.
    cpu = time.process_time() - t_cpu + _children_cpu_s() - t_children
    n = len(trials)
    places = sorted(s["places"])
    return {
        "dataset": str(out),
        "episodes": n,
        "kept": s["kept"],
        "successes": s["successes"],
        "success_rate": s["successes"] / n,
        "frames": s["frames"],
        "frames_per_episode": s["frames"] / s["kept"] if s["kept"] else None,
        "median_place_error_mm": places[len(places) // 2] if places else None,
        "size_mb": sum(f.stat().st_size for f in out.rglob("*") if f.is_file()) / 2**20,
        "episodes_per_core_minute": 60.0 * n / cpu if cpu > 0 else None,
        "render_share": s["render_cpu_s"] / cpu if cpu > 0 else None,
        "workers": workers,
        "wall_s": time.perf_counter() - t_wall,
        "cpu_s": cpu,
        "failure_reasons": dict(failures.most_common()),
        "errors": s["errors"],
    }


__all__ = ["record_dataset"]
