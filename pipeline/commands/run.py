"""``pickdemo run``: one complete, headless pick-and-place cycle, written to ``logs/<run>/``."""

from __future__ import annotations

import argparse
import time

from .. import atomic
from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from .common import (
    add_calibration_argument,
    add_config_arguments,
    add_detector_argument,
    add_robot_argument,
    deadline,
    info,
    print_json,
    require_display,
    settings_from,
)

NAME = "run"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_arguments(p)
    add_robot_argument(p)
    add_calibration_argument(p)
    add_detector_argument(p)
    p.add_argument(
        "--object", metavar="NAME|PATH", help="registered object, or a .urdf/.obj/.stl (default objects.name)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the run's random generator (default 0)")
    p.add_argument("--out", metavar="DIR", help="parent folder of the run folder (default logs/)")
    p.add_argument("--video", action="store_true", help="also write video.mp4 from a side camera (slower)")
    p.add_argument("--gui", action="store_true", help="open the PyBullet GUI (needs a display), paced to real time")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    from ..runs import runlog
    from ..runs.report import write_run
    from ..task.cycle import run_cycle

    if args.seed < 0:
        raise InputError(f"--seed {args.seed}: must be 0 or more")
    if args.object is not None and not args.object.strip():
        raise InputError("--object: empty object name")
    if args.gui:
        require_display()
    out = atomic.check_output_dir(args.out, "--out") if args.out is not None else None
    settings = settings_from(args)
    on_step = None
    recorder = None
    if args.video:
        from ..sim.video import VideoRecorder

        recorder = VideoRecorder(settings.video, settings.scene.physics_hz)
        on_step = recorder
    if args.gui:
        on_step = _paced(on_step, 1.0 / settings.scene.physics_hz)
    t0 = time.perf_counter()
    if args.gui:  # a person watches: no deadline
        result = run_cycle(settings, args.object, args.seed, gui=True, on_step=on_step)
    else:
        with deadline(settings.task.trial_timeout_s, "the cycle", "task.trial_timeout_s"):
            result = run_cycle(settings, args.object, args.seed, on_step=on_step)
    wall = time.perf_counter() - t0
    if result.object_flags:
        names = sorted({line.split(" ", 1)[0] for line in result.object_flags})
        info(
            f"warning: {result.object_name} has implausible physics ({', '.join(names)}); its inertia "
            f"{'came from its collision shape' if result.object_inertia == 'from_mesh' else 'was kept as given'} "
            "(objects.inertia); report.json's object_physics has the numbers"
        )
    folder = runlog.run_dir(result.object_name, args.seed, out)
    if recorder is not None and recorder.frames:
        recorder.write(folder / "video.mp4")
    report = write_run(result, folder, wall)
    if args.json:
        print_json(report)
    else:
        status = "SUCCESS" if result.success else f"FAILED ({result.failure_reason})"
        stages = ", ".join(f"{k} {v:.2f}" for k, v in result.timings_s.items())
        # The result on stdout, as bench, calibrate and objects print theirs; where it went on stderr.
        video = "; execute includes rendering the video" if recorder is not None else ""
        print(f"{result.object_name} seed {args.seed}: {status}; wall {wall:.2f} s ({stages}{video})", flush=True)
        if len(result.attempts) > 1:
            tried = "; ".join(f"{a.index}: {'success' if a.success else a.failure_reason}" for a in result.attempts)
            print(f"  {len(result.attempts)} attempts ({tried})", flush=True)
        if result.score is not None:
            s = result.score
            print(
                f"  lift {s.lift_height_mm:.0f} mm, place error {s.place_error_mm:.1f} mm, slip {'-' if s.slip_mm is None else f'{s.slip_mm:.1f}'} mm, "
                f"grasp {s.grasp_offset_true_mm:.0f} mm from the true centroid, limits respected: {s.limits_respected}, "
                f"unwanted contacts: {len(s.unwanted_contacts)}",
                flush=True,
            )
        info(f"  logs: {folder}")
    return EXIT_OK if result.success else EXIT_TASK_FAILED


def _paced(inner, dt_s: float):
    """Wrap a step hook so the GUI shows simulated time at real-time speed."""
    start = time.perf_counter()

    def hook(world, i):
        if inner is not None:
            inner(world, i)
        ahead = start + (i + 1) * dt_s - time.perf_counter()
        if ahead > 0:
            time.sleep(ahead)

    return hook
