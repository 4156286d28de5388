"""Many pick cycles, in worker processes: ``pickdemo bench``.

Each trial is one :func:`~pipeline.task.cycle.run_cycle` call (object, seed); its compact report is written
atomically to ``<out>/trials/<object>_<seed>.json`` the moment it finishes, so an interrupted bench
loses nothing and ``--resume`` runs only the missing trials. ``summary.json`` (rewritten atomically
at the end) aggregates per object and overall. Backends: ``local`` (a process pool) or ``ray``
(``ray.remote`` tasks, if the optional ``ray`` package is installed).
"""

from __future__ import annotations

import json
import multiprocessing as mp
import re
import statistics
import time
from collections import Counter
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import atomic
from ..errors import InputError
from ..settings import Settings, validate_settings
from . import runlog


@dataclass(frozen=True)
class Trial:
    """One cycle to run: an object reference and a seed."""

    object_ref: str
    seed: int

    @property
    def key(self) -> str:
        """``<object>_<seed>``: the name of the trial's result file (the object's file name for a path)."""
        return f"{atomic.safe_name(Path(self.object_ref).name, 'object')}_{self.seed}"


def trials_for(objects: Iterable[str], n: int, first_seed: int = 0) -> list[Trial]:
    """``n`` seeds per object, objects interleaved so partial results cover every object."""
    return [Trial(o, first_seed + k) for k in range(n) for o in objects]


def run_trial(settings_data: dict, trial: Trial) -> dict[str, Any]:
    """Run one cycle in this process and return its compact report (no config, no pictures)."""
    from ..task.cycle import run_cycle
    from .report import build_report

    settings = validate_settings(settings_data)
    t0 = time.perf_counter()
    result = run_cycle(settings, trial.object_ref, trial.seed)
    report = build_report(result, None, time.perf_counter() - t0)
    report.pop("config")
    report.pop("versions")
    report["object_ref"] = trial.object_ref
    return report


def _median(values: list[float]) -> float | None:
    return statistics.median(values) if values else None


def summarise(reports: list[dict[str, Any]]) -> dict[str, Any]:
    """Success rates, failure reasons, limits and contacts, and median wall times per stage."""

    def block(rs: list[dict[str, Any]]) -> dict[str, Any]:
        n = len(rs)
        ok = [r for r in rs if r["success"]]
        stages = sorted({k for r in rs for k in r["timings_s"]})
        return {
            "trials": n,
            "success": len(ok),
            "success_rate": len(ok) / n if n else None,
            "grasp_success_rate": sum(r["grasp_success"] for r in rs) / n if n else None,
            "place_success_rate": sum(r["place_success"] for r in rs) / n if n else None,
            "failure_reasons": dict(Counter(_reason_kind(r["failure_reason"]) for r in rs if not r["success"])),
            "limits_exceeded": sum(1 for r in rs if r["limits"] is not None and not r["limits"]["respected"]),
            "unwanted_contacts_in_successes": sum(len(r["score"]["unwanted_contacts"]) for r in ok),
            "median_wall_s": {k: _median([r["timings_s"][k] for r in rs if k in r["timings_s"]]) for k in stages},
            "median_place_error_mm": _median([r["score"]["place_error_mm"] for r in ok]),
            "median_grasp_offset_true_mm": _median([r["score"]["grasp_offset_true_mm"] for r in ok]),
        }

    objects = sorted({r["object"] for r in reports})
    return {"overall": block(reports), "objects": {o: block([r for r in reports if r["object"] == o]) for o in objects}}


def _reason_kind(reason: str | None) -> str:
    """Group failure reasons that differ only in numbers ("placed 57 mm from the target")."""
    if reason is None:
        return "unknown"
    return re.sub(r"\d+", "#", reason)


def format_summary(summary: dict[str, Any]) -> str:
    """A plain-text table: one row per object and the overall row."""
    head = f"{'object':<18} {'trials':>6} {'success':>8} {'grasp':>6} {'place':>6} {'limits':>6} {'contacts':>8} {'wall s':>7}  failures"
    lines = [head, "-" * len(head)]
    rows = list(summary["objects"].items()) + [("overall", summary["overall"])]
    for name, b in rows:
        pct = lambda x: "-" if x is None else f"{100 * x:.0f}%"  # noqa: E731
        wall = b["median_wall_s"].get("total_wall")
        fails = ", ".join(f"{k} x{v}" for k, v in b["failure_reasons"].items()) or "-"
        lines.append(
            f"{name:<18} {b['trials']:>6} {pct(b['success_rate']):>8} {pct(b['grasp_success_rate']):>6} "
            f"{pct(b['place_success_rate']):>6} {b['limits_exceeded']:>6} {b['unwanted_contacts_in_successes']:>8} "
            f"{'-' if wall is None else f'{wall:.2f}':>7}  {fails}"
        )
    return "\n".join(lines)


def run_bench(
    settings: Settings,
    trials: list[Trial],
    out: Path,
    workers: int,
    backend: str = "local",
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """Run (or finish, with ``resume``) ``trials``; returns the summary (also in ``out/summary.json``)."""
    out = Path(out)
    trial_dir = out / "trials"
    if out.exists() and any(trial_dir.glob("*.json")) and not resume:
        raise InputError(f"{out} already holds bench results: use --resume to continue it, or another --out")
    trial_dir.mkdir(parents=True, exist_ok=True)
    todo = [t for t in trials if not (trial_dir / f"{t.key}.json").exists()]
    data = settings.model_dump(mode="json")
    atomic.write_json(out / "config.json", {"config": data, "versions": runlog.package_versions()})
    done = len(trials) - len(todo)
    if progress:
        progress(done, len(trials))
    for trial, report in _execute(data, todo, workers, backend):
        atomic.write_json(trial_dir / f"{trial.key}.json", report)
        done += 1
        if progress:
            progress(done, len(trials))
    wanted = {t.key for t in trials}
    reports = [json.loads(p.read_text()) for p in sorted(trial_dir.glob("*.json")) if p.stem in wanted]
    summary = summarise(reports) | {"out": str(out), "workers": workers, "backend": backend}
    atomic.write_json(out / "summary.json", summary)
    return summary


def _execute(data: dict, todo: list[Trial], workers: int, backend: str):
    if not todo:
        return
    if backend == "ray":
        yield from _execute_ray(data, todo, workers)
        return
    if workers <= 1:
        for t in todo:
            yield t, run_trial(data, t)
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("fork")) as pool:
        futures = {pool.submit(run_trial, data, t): t for t in todo}
        for fut in as_completed(futures):
            yield futures[fut], fut.result()


def _execute_ray(data: dict, todo: list[Trial], workers: int):
    try:
        import ray
    except ImportError:
        raise InputError("--backend ray needs the optional 'ray' package (pip install ray)") from None
    if not ray.is_initialized():
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    remote = ray.remote(run_trial)
    pending = {remote.remote(data, t): t for t in todo}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            yield pending.pop(ref), ray.get(ref)
