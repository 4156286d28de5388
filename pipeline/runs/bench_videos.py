"""Videos of a bench: a few trials re-run with the side camera (``pickdemo bench --videos N``).

Bench workers record no video (rendering costs more than a cycle). After the trials,
:func:`record_videos` re-runs up to ``N`` of them in the driver with a
:class:`~pipeline.sim.video.VideoRecorder` on every physics step, failures first (in bench order),
then successes, and writes ``videos/<key>.mp4`` (H.264) with ``videos/<key>.json``: what the re-run
gave (success, failure reason, place error) beside what the bench recorded. A cycle is deterministic given its seed and settings, so the
re-run shows the recorded outcome (rendering does not touch the simulation). Trials that raised or
killed their worker are not re-run; videos already in the folder count towards ``N`` (a resume
records only the missing ones).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import atomic
from ..errors import InputError
from ..input_files import read_json_object

if TYPE_CHECKING:
    from .trial import Trial
    from .trial_report import TrialReport

NOT_RERUN = ("error:", "worker died")
"""Failure reasons of trials that are not re-run for a video (they gave no cycle)."""


@dataclass(frozen=True)
class BenchVideo:
    """A re-run video beside the bench: ``path`` (an MP4), the trial it shows and what the re-run gave."""

    key: str
    path: Path
    success: bool | None
    recorded_success: bool | None
    failure_reason: str | None


VIDEO_RECORD_MAX_MB = 1.0
"""Largest video record (``<key>.json`` beside its video; the tool writes a few hundred bytes) read back."""


def load_videos(folder: Path) -> list[BenchVideo]:
    """The videos in ``folder`` (``<key>.mp4``, each with its ``<key>.json`` record if there is one),
    sorted by key."""
    out = []
    for mp4 in sorted(folder.glob("*.mp4")) if folder.is_dir() else []:
        if mp4.name.startswith("."):
            continue
        try:
            meta = read_json_object(mp4.with_suffix(".json"), VIDEO_RECORD_MAX_MB, "video record")
        except InputError:
            meta = {}
        out.append(
            BenchVideo(mp4.stem, mp4, meta.get("success"), meta.get("recorded_success"), meta.get("failure_reason"))
        )
    return out


def video_choice(trials: Sequence[Trial], reports: Mapping[str, TrialReport], n: int, done: set[str]) -> list[Trial]:
    """Up to ``n`` trials to film, less those in ``done``: failures first, then successes, each in
    bench order; trials without a report, that raised or whose worker died are left out."""
    if n <= 0:
        return []
    ok: list[Trial] = []
    failed: list[Trial] = []
    for t in trials:
        r = reports.get(t.key)
        if r is None or str(r.get("failure_reason") or "").startswith(NOT_RERUN):
            continue
        (ok if r.get("success") else failed).append(t)
    return [t for t in failed + ok if t.key not in done][: max(0, n - len(done))]


def _rerun(data: dict, trial: Trial, on_step: Callable) -> dict[str, Any]:
    """Run ``trial`` again in this process with ``on_step`` on every physics step; its outcome."""
    import numpy as np

    from ..objects.scene import draw_assets
    from ..settings import validate_settings
    from ..task.clear import run_clear
    from ..task.cycle import run_cycle
    from .clear_bench import parse_scene_ref
    from .trial import with_overrides

    settings = validate_settings(with_overrides(data, trial))
    if trial.kind == "clear":
        scene = parse_scene_ref(trial.object_ref)
        assert scene is not None  # a clear trial names its scene (Trial checks it)
        layout, source, count = scene
        refs = draw_assets(count, source, settings, np.random.default_rng(trial.seed))
        result = run_clear(settings, refs, trial.seed, layout, on_step=on_step)
        success = bool(result.objects) and len(result.cleared) == len(result.objects)
        return {"success": success, "failure_reason": None if success else result.end_reason}
    cycle = run_cycle(settings, trial.object_ref, trial.seed, on_step=on_step)
    error = None if cycle.score is None else cycle.score.place_error_mm
    return {"success": cycle.success, "failure_reason": cycle.failure_reason, "place_error_mm": error}


def record_videos(
    data: dict,
    trials: Sequence[Trial],
    reports: Mapping[str, TrialReport],
    folder: Path,
    n: int,
    notify: Callable[[str], None] | None = None,
) -> list[Path]:
    """Film up to ``n`` trials (:func:`video_choice`) into ``folder``; returns the videos written.
    ``data`` is the bench's settings (JSON data), ``reports`` the trial reports by key. A re-run that
    raises (anything: the trials are saved, the summary and report are still to be written) is
    reported through ``notify`` and skipped."""
    from ..settings import validate_settings
    from ..sim.video import VideoRecorder

    done = {v.key for v in load_videos(folder)}
    written = []
    settings = validate_settings(data)
    for trial in video_choice(trials, reports, n, done):
        recorder = VideoRecorder(settings.video, settings.scene.physics_hz)
        try:
            outcome = _rerun(data, trial, recorder)
        except Exception as exc:  # a video is extra: the bench's results are already saved, its summary follows
            if notify:
                notify(f"--videos: re-running {trial.key} failed ({type(exc).__name__}: {exc}); no video")
            continue
        if not recorder.frames:
            continue
        folder.mkdir(parents=True, exist_ok=True)
        path = recorder.write(folder / f"{trial.key}.mp4")
        recorded = reports[trial.key]
        atomic.write_json(
            folder / f"{trial.key}.json",
            outcome
            | {
                "key": trial.key,
                "recorded_success": bool(recorded.get("success")),
                "recorded_failure_reason": recorded.get("failure_reason"),
                "recorded_place_error_mm": (recorded.get("score") or {}).get("place_error_mm"),
                "frames": len(recorder.frames),
            },
        )
        if notify and outcome["success"] != bool(recorded.get("success")):
            notify(f"--videos: the re-run of {trial.key} gave another outcome than the bench's run")
        written.append(path)
    return written


__all__ = ["BenchVideo", "load_videos", "record_videos", "video_choice"]
