"""Turn a :class:`~pipeline.task.cycle.CycleResult` into the run report and the pictures of a run folder.

``report.json`` (keys: success, grasp_success, place_success, failure_reason, object,
seed, grasp (pixel and world), perception (sensor, frames fused, the share of pixels without depth
after fusion and in one frame, the table's measured height noise and the height threshold it set),
timings per stage, limits (max reached vs allowed), log_dir, plus
the score, the resolved config and package versions), ``camera.png``, ``binary.png``, ``grasp.png``
(the paper's Fig. 11 view with world coordinates), ``attempt_<k>.png`` (each attempt's view, when a
failed grasp was retried), ``trajectory.svg`` and ``report.html`` (all of it on one page). The report's ``attempts`` lists every attempt
(grasp, outcome, stage times) and ``first_attempt_success`` says whether the first alone succeeded.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import atomic
from ..input_files import FolderFiles
from ..settings import Settings
from ..task.cycle import Attempt, CycleResult
from . import runlog
from .pages.run_page import write_run_page
from .trajectory_plot import trajectory_svg


def _grasp_json(r: CycleResult) -> dict[str, Any] | None:
    g = r.grasp_px
    if g is None and r.seam is None:
        return None
    if r.seam is not None:
        pixel = r.seam.to_json()
    else:
        assert g is not None
        pixel = g.to_json(params=r.detector.model_dump() if r.detector else None)
    out: dict[str, Any] = {"pixel": pixel}
    if r.grasp is not None:
        T = r.grasp.T_world_tcp
        out["world"] = {
            "x_m": float(T[0, 3]),
            "y_m": float(T[1, 3]),
            "z_m": float(T[2, 3]),
            "yaw_deg": math.degrees(r.grasp.yaw_rad),
            "opening_m": r.grasp.opening_m,
            "surface_m": [float(v) for v in r.grasp.surface_world],
            "object_height_m": r.grasp.object_height_m,
            "pad_end_height_m": r.grasp.pad_end_height_m,
        }
        if r.true_centroid_world is not None:
            out["world"]["true_centroid_m"] = [float(v) for v in r.true_centroid_world]
    return out


def _attempt_json(a: Attempt) -> dict[str, Any]:
    g = a.grasp_px
    seam = a.seam.grasp if a.seam is not None else None
    pixel = (
        {"u": seam.u, "v": seam.v, "angle_deg": seam.angle_deg, "score": seam.score}
        if seam is not None
        else None
        if g is None or not g.found
        else {"u": g.u, "v": g.v, "angle_deg": g.angle_deg}
    )
    out: dict[str, Any] = {
        "index": a.index,
        "success": a.success,
        "grasp_success": bool(a.score and a.score.grasp_success),
        "failure_reason": a.failure_reason,
        "pixel": pixel,
        "world": None,
        "nudge_xy_m": [float(v) for v in a.nudge_xy_m],
        "timings_s": dict(a.timings_s),
    }
    if a.grasp is not None:
        T = a.grasp.T_world_tcp
        out["world"] = {"x_m": float(T[0, 3]), "y_m": float(T[1, 3]), "yaw_deg": math.degrees(a.grasp.yaw_rad)}
    return out


def _perception_json(r: CycleResult) -> dict[str, Any] | None:
    """What the sensor gave and perception made of it (the last attempt's capture)."""
    if r.capture is None or r.scene is None:
        return None
    return {
        "sensor": r.settings.scene.camera.sensor,
        "frames": r.capture.n_frames,
        "invalid_fraction": r.capture.invalid_fraction,
        "frame_invalid_fraction": r.capture.single_invalid_fraction,
        "table_noise_m": r.scene.table_noise_m,
        "height_threshold_m": r.scene.height_threshold_m,
    }


def robot_json(settings: Settings) -> dict[str, Any]:
    """Which robot ran: its name, spec file, gripper kind and arm joints (``report.json``)."""
    from ..robot.spec import load_spec

    spec = load_spec(settings.robot.description)
    return {
        "name": spec.name,
        "spec": settings.robot.description,
        "gripper": spec.gripper.kind,
        "arm_joints": list(spec.arm_joints),
    }


def build_report(r: CycleResult, log_dir: Path | None, wall_s: float) -> dict[str, Any]:
    """The run report as a JSON-ready dict."""
    score = r.score.to_json() if r.score is not None else None
    limits = score.pop("limits") if score else None
    planning_s = r.timings_s.get("plan")
    return {
        "success": r.success,
        "grasp_success": bool(r.score and r.score.grasp_success),
        "place_success": bool(r.score and r.score.place_success),
        "failure_reason": r.failure_reason,
        "first_attempt_success": r.first_attempt_success,
        "attempts": [_attempt_json(a) for a in r.attempts],
        "faults": list(r.settings.faults.active_names()),
        "object": r.object_name,
        "object_physics": None
        if r.object_inertia is None
        else {"inertia": r.object_inertia, "flags": list(r.object_flags)},
        "seed": r.seed,
        "robot": robot_json(r.settings),
        "grasp": _grasp_json(r),
        "perception": _perception_json(r),
        "place_target_xy_m": list(r.settings.task.place_pose.xy_m),
        "place_target_yaw_deg": r.settings.task.place_pose.yaw_deg,
        "place_error_mm": r.score.place_error_mm if r.score else None,
        "yaw_error_deg": r.score.yaw_error_deg if r.score else None,
        "place_tcp_xy_m": None if r.place_tcp_xy is None else [float(v) for v in r.place_tcp_xy],
        "timings_s": dict(r.timings_s) | {"total_wall": wall_s},
        "planning_time_s": planning_s,
        "limits": limits,
        "score": score,
        "log_dir": None if log_dir is None else str(log_dir),
        "config": r.settings.model_dump(mode="json"),
        "versions": runlog.package_versions(),
    }


def grasp_picture(r: CycleResult | Attempt) -> np.ndarray | None:
    """The paper's Fig. 11 view, with the grasp's world coordinates added below (of the cycle's
    last attempt, or of one attempt)."""
    from ..detector.overlay import draw_detection

    if r.grasp_px is None and (r.seam is None or r.frame is None):
        return None
    extra: tuple[str, ...] = ()
    if isinstance(r, Attempt):
        extra = (f"attempt {r.index}",)
    if r.grasp is not None:
        T = r.grasp.T_world_tcp
        extra += (
            f"world: x={T[0, 3]:.3f} y={T[1, 3]:.3f} z={T[2, 3]:.3f} m  yaw={math.degrees(r.grasp.yaw_rad):.1f} deg"
            f"  opening={r.grasp.opening_m * 1000:.0f} mm",
        )
        if r.score is not None:
            extra += (
                f"grasp offset from true centroid {r.score.grasp_offset_true_mm:.1f} mm;  "
                f"{'SUCCESS' if r.success else 'FAILED: ' + str(r.failure_reason)}",
            )
    elif r.failure_reason:
        extra += (f"FAILED: {r.failure_reason}",)
    if r.grasp_px is None:
        return _seam_picture(r, extra)
    return draw_detection(r.grasp_px, extra)


def _seam_picture(r: CycleResult | Attempt, extra: tuple[str, ...]) -> np.ndarray:
    """A seam detector's grasps on the camera image (:func:`~pipeline.detector.seam_overlay.draw_seam`)."""
    from ..detector.seam_overlay import draw_seam

    assert r.seam is not None and r.frame is not None
    cam, seam = r.frame.camera, r.seam
    height = r.grasp.object_height_m if r.grasp is not None else 0.0
    table_z = r.scene.table_z if r.scene is not None else 0.0
    px_per_m = 1.0 / cam.metres_per_pixel(float(cam.T_world_cam[2, 3]) - table_z - height)
    g = seam.grasp
    head = f"detector {seam.name}: {len(seam.grasps)} grasps in {seam.time_s * 1000:.1f} ms; " + (
        f"executed #{seam.chosen} (u={g.u:.1f} v={g.v:.1f} angle={g.angle_deg:.1f} deg score={g.score:.3g})"
        if g is not None
        else str(seam.failure)
    )
    return draw_seam(
        r.frame.rgb, seam.grasps, seam.chosen, px_per_m, seam.pad_width_m, seam.pad_thickness_m, (head, *extra)
    )


def trajectory_picture(r: CycleResult) -> str | None:
    """Joint position/velocity/acceleration/jerk of the executed plan against the limits (SVG text;
    None without an executed plan)."""
    if not r.segments or r.allowed is None:
        return None
    dt = (
        r.segments[0].t_s[1] - r.segments[0].t_s[0] if len(r.segments[0].t_s) > 1 else 1.0 / r.settings.scene.physics_hz
    )
    q = np.concatenate([s.q for s in r.segments])
    qd = np.concatenate([s.qd for s in r.segments])
    qdd = np.concatenate([s.qdd for s in r.segments])
    jerk = np.concatenate([s.jerk(dt) for s in r.segments])
    t = np.arange(len(q)) * dt
    phases, start = [], 0.0
    for s in r.segments:
        phases.append((s.name, start, start + len(s.t_s) * dt))
        start += len(s.t_s) * dt
    limits = {"velocity": r.allowed.velocity, "acceleration": r.allowed.acceleration, "jerk": r.allowed.jerk}
    return trajectory_svg(t, (q, qd, qdd, jerk), limits, r.joint_names, phases)


def write_run(r: CycleResult, folder: Path, wall_s: float) -> dict[str, Any]:
    """Write the pictures, then ``report.json`` (atomically), then ``report.html`` (the folder at a
    glance, :mod:`pipeline.runs.pages.run_page`; a ``video.mp4`` must already be there); returns the report."""
    folder = Path(folder)
    if r.frame is not None:
        atomic.write_image(folder / "camera.png", r.frame.bgr)
    if r.grasp_px is not None and r.grasp_px.binarized is not None:
        atomic.write_image(folder / "binary.png", (r.grasp_px.binarized.im_hn * 255).astype(np.uint8))
    pic = grasp_picture(r)
    if pic is not None:
        atomic.write_image(folder / "grasp.png", pic)
    if len(r.attempts) > 1:  # a retried cycle: every attempt's view, grasp.png being the last
        for a in r.attempts:
            view = grasp_picture(a)
            if view is not None:
                atomic.write_image(folder / f"attempt_{a.index}.png", view)
    svg = trajectory_picture(r)
    if svg is not None:
        atomic.write_text(folder / "trajectory.svg", svg)
    report = build_report(r, folder, wall_s)
    runlog.write_report(folder, report)
    pages = r.settings.report
    write_run_page(folder, report, pages.video_embed_max_mb, FolderFiles(folder, pages.picture_embed_max_mb))
    return report


__all__ = ["build_report", "write_run"]
