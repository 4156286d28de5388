"""``pickdemo dataset``: scenes labelled on workers (:mod:`pipeline.dataset.scene`), written here.

The layout, close to the Jacquard dataset's::

    DIR/
      dataset.json              the settings, the counts, the success balance, grasps per core-minute
      index.csv                 one row per scene
      scenes/<key>/             <key> = <object>_<seed>
        <key>_RGB.png           the colour image
        <key>_depth.tiff        depth along the optical axis, metres, float32, NaN where invalid
        <key>_mask.png          255 on the camera pixels perception called object
        <key>_camera.json       K, T_world_cam (OpenCV axes), the table's z
        <key>_grasps.txt        the successful grasps, Jacquard's "x;y;theta;opening;jaw size" (pixels, degrees)
        <key>_labels.csv        every candidate: its source, pixel, angles, opening, labels, failure reason
        <key>.json              the scene's report; written last, it marks the scene done

In ``_grasps.txt`` theta is the jaws' closing direction (Jacquard's rectangle orientation: its
opening runs along it), degrees counter-clockwise from image +u as displayed; ``_labels.csv`` also
gives the project's ``angle_deg`` (the section's direction, theta - 90). Text cells of the CSV
files that a spreadsheet would run as a formula start with a single quote (:mod:`pipeline.csv_cells`). Every file is written
atomically; ``--resume`` labels only the scenes without their ``<key>.json``.
"""

from __future__ import annotations

import base64
import contextlib
import csv
import io
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import atomic
from ..csv_cells import safe_dict_row, safe_row
from ..errors import InputError, OutputError, disk_of
from ..input_files import read_json_object
from ..runs.clock import RunClock
from ..runs.trial import Trial
from ..runs.trials_table import reason_kind
from ..settings import Settings
from .scene import failed_scene, label_scene_safely

if TYPE_CHECKING:
    from ..runs.ray_backend import RayOptions

SCENES_DIR = "scenes"
LABEL_COLUMNS = (
    "index",
    "source",
    "u",
    "v",
    "angle_deg",
    "theta_deg",
    "opening_m",
    "opening_px",
    "jaw_px",
    "score",
    "grasp_success",
    "success",
    "failure_reason",
)
"""The columns of ``<key>_labels.csv``."""


def scene_dir(out: Path, key: str) -> Path:
    return out / SCENES_DIR / key


SCENE_RECORD_MAX_MB = 16.0
"""Largest scene record read back on a resume (the tool writes a few kilobytes; its pictures are files of their own)."""


def load_scene(out: Path, trial: Trial) -> dict[str, Any] | None:
    """The finished scene of ``trial`` in ``out`` (its report), or None (not done, unreadable)."""
    path = scene_dir(out, trial.key) / f"{trial.key}.json"
    try:
        report = read_json_object(path, SCENE_RECORD_MAX_MB, "scene record")
    except InputError:
        return None
    return report if report.get("key") == trial.key else None


def write_scene(out: Path, report: dict[str, Any]) -> dict[str, Any]:
    """Write a labelled scene's files (module notes); returns its report without them."""
    key = report["key"]
    folder = scene_dir(out, key)
    folder.mkdir(parents=True, exist_ok=True)
    files = report.pop("files", None)
    if files:
        atomic.write_bytes(folder / f"{key}_RGB.png", base64.b64decode(files["rgb"]))
        atomic.write_bytes(folder / f"{key}_depth.tiff", base64.b64decode(files["depth"]))
        atomic.write_bytes(folder / f"{key}_mask.png", base64.b64decode(files["mask"]))
        atomic.write_json(folder / f"{key}_camera.json", files["camera"])
    grasps = report.get("grasps", [])
    for g in grasps:
        g["theta_deg"] = (g["angle_deg"] + 90.0) % 180.0
    jacquard = "".join(
        f"{g['u']:.2f};{g['v']:.2f};{g['theta_deg']:.2f};{g['opening_px']:.2f};{g['jaw_px']:.2f}\n"
        for g in grasps
        if g["grasp_success"]
    )
    atomic.write_text(folder / f"{key}_grasps.txt", jacquard)
    table = io.StringIO()
    writer = csv.DictWriter(table, LABEL_COLUMNS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(safe_dict_row(g) for g in grasps)
    atomic.write_text(folder / f"{key}_labels.csv", table.getvalue())
    atomic.write_json(folder / f"{key}.json", report)
    return report


def summarise(reports: list[dict[str, Any]], wall_s: float, workers: int) -> dict[str, Any]:
    """The dataset's counts: scenes, grasps, the balance of success and failure, the reasons, and
    grasps per core-minute (each scene's labelling runs on one core)."""
    grasps = [g for r in reports for g in r.get("grasps", [])]
    held = sum(bool(g["grasp_success"]) for g in grasps)
    placed = sum(bool(g["success"]) for g in grasps)
    core_s = sum(float(r.get("wall_s", 0.0)) for r in reports)
    return {
        "scenes": len(reports),
        "scenes_failed": sum(1 for r in reports if r.get("error")),
        "grasps": len(grasps),
        "grasp_success": held,
        "grasp_failure": len(grasps) - held,
        "grasp_success_share": held / len(grasps) if grasps else None,
        "placed": placed,
        "by_source": {
            s: {"grasps": n, "grasp_success": sum(bool(g["grasp_success"]) for g in grasps if g["source"] == s)}
            for s, n in Counter(g["source"] for g in grasps).items()
        },
        "failure_reasons": dict(Counter(reason_kind(g["failure_reason"]) for g in grasps if not g["grasp_success"])),
        "grasps_per_core_minute": 60.0 * len(grasps) / core_s if core_s > 0 else None,
        "grasps_per_minute": 60.0 * len(grasps) / wall_s if wall_s > 0 else None,
        "workers": workers,
    }


def run_dataset(
    settings: Settings,
    trials: list[Trial],
    out: Path,
    workers: int,
    backend: str = "local",
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
    ray_options: RayOptions | None = None,
) -> dict[str, Any]:
    """Label every scene of ``trials`` into ``out`` (the rest of them, with ``resume``); returns
    the summary, also in ``out/dataset.json``.

    Raises:
        InputError: scenes in ``out`` without ``resume``; a folder that cannot be made.
    """
    out = Path(out)
    if not resume and any((out / SCENES_DIR).glob("*/*.json")):
        raise InputError(f"{out} already holds a dataset: use --resume to continue it, or another --out")
    try:
        (out / SCENES_DIR).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create folder {out / SCENES_DIR}: {exc.strerror}") from None
    data = settings.model_dump(mode="json")
    todo = [t for t in trials if load_scene(out, t) is None]
    done = len(trials) - len(todo)
    workers = max(1, min(workers, len(todo) or 1))
    clock = RunClock(workers)
    if progress:
        progress(done, len(trials))
    disk_error: OSError | None = None
    try:
        with contextlib.closing(_execute(data, todo, workers, backend, clock, ray_options)) as results:
            for _, report in results:
                try:
                    write_scene(out, report)
                except OSError as exc:  # the disk filled: stop, keep every scene already marked done
                    disk_error = exc
                    break
                done += 1
                if progress:
                    progress(done, len(trials))
    finally:
        wall_s = clock.elapsed()
        reports = [r for t in trials if (r := load_scene(out, t)) is not None]
        summary = summarise(reports, wall_s, clock.workers) | {"out": str(out), "scenes_planned": len(trials)}
        try:
            atomic.write_json(out / "dataset.json", summary | {"config": data})
            _write_index(out, reports)
        except OSError as exc:
            disk_error = disk_error or exc
    if disk_error is not None:
        raise OutputError(
            f"cannot write in {out}: {disk_error.strerror or disk_error} (the disk of {disk_of(out)}); "
            f"{len(reports)} of {len(trials)} scenes finished and kept; free space, then --resume --out {out}"
        )
    return summary


def _write_index(out: Path, reports: list[dict[str, Any]]) -> None:
    table = io.StringIO()
    w = csv.writer(table, lineterminator="\n")
    w.writerow(["key", "object", "seed", "grasps", "grasp_success", "success", "error"])
    for r in reports:
        g = r.get("grasps", [])
        w.writerow(
            safe_row(
                [
                    r["key"],
                    r["object"],
                    r["seed"],
                    len(g),
                    sum(bool(x["grasp_success"]) for x in g),
                    sum(bool(x["success"]) for x in g),
                    r.get("error") or "",
                ]
            )
        )
    atomic.write_text(out / "index.csv", table.getvalue())


def _execute(data: dict, todo: list[Trial], workers: int, backend: str, clock: RunClock, ray_options):
    if not todo:
        return
    dead = lambda trial, reason: failed_scene(trial, reason)  # noqa: E731 - the executors' signature
    if backend == "ray":
        from ..runs.ray_backend import execute

        yield from execute(data, todo, todo, workers, label_scene_safely, dead, clock, ray_options)
        return
    from ..runs.workers import run_in_workers
    from ..task import cycle  # noqa: F401  (imported once here, shared by the forked workers)

    yield from run_in_workers(data, todo, workers, label_scene_safely, dead)


__all__ = ["LABEL_COLUMNS", "load_scene", "run_dataset", "scene_dir", "summarise", "write_scene"]
