"""Score one pick-and-place cycle from its execution log, its plan and the simulator's truth.

Grasp success: after the lift and the hold, the object's lowest point is at least
``task.lift_min_m`` above the table and both finger pads touch it. Place success: at the end, the
object is at rest within ``task.place_tolerance_m`` (horizontally) of the place target. Distances
are reported in millimetres, angles in degrees (report edge); the detector's distance in its
work-frame pixels, as in the paper.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..motion.execution import ExecutionLog
from ..motion.planning import LIMIT_KINDS, Limits, Segment, peak_values
from ..settings import TaskSettings


@dataclass(frozen=True)
class Score:
    """The cycle's outcome. Distances mm, angles deg, times s (simulated unless named wall)."""

    success: bool
    grasp_success: bool
    place_success: bool
    failure_reason: str | None
    lift_height_mm: float
    pads_on_object_after_hold: bool
    place_error_mm: float
    at_rest: bool
    slip_mm: float | None  # None when nothing was grasped (JSON null, not NaN)
    grasp_offset_true_mm: float
    grasp_arrival_error_mm: float
    tracking_error_max_rad: float
    unwanted_contacts: list[dict]
    limits: dict
    limits_respected: bool
    trajectory_duration_s: float

    def to_json(self) -> dict:
        return asdict(self)


def joint_limit_report(segments: list[Segment], allowed: Limits, dt_s: float, joint_names: list[str]) -> dict:
    """Largest |velocity|, |acceleration|, |jerk| commanded per joint, next to the allowed value."""
    peaks = [peak_values(s, dt_s) for s in segments]
    reached = {key: np.max([p[key] for p in peaks], axis=0) for key in LIMIT_KINDS}
    ok = allowed.respected(reached)
    out: dict = {}
    for key in LIMIT_KINDS:
        peak, bound = reached[key], getattr(allowed, key)
        out[key] = {
            name: {"max": float(r), "allowed": float(b)} for name, r, b in zip(joint_names, peak, bound, strict=False)
        }
        out[f"{key}_max_ratio"] = float(np.max(peak / bound))
    out["respected"] = all(bool(v.all()) for v in ok.values())
    return out


def score_cycle(
    log: ExecutionLog,
    segments: list[Segment],
    allowed: Limits,
    joint_names: list[str],
    task: TaskSettings,
    table_z: float,
    T_world_tcp_grasp: np.ndarray,
    true_centroid_xy: np.ndarray,
    final_speed_m_s: float,
    failure_reason: str | None = None,
) -> Score:
    """Score an executed cycle.

    Args:
        log: what happened. segments: what was planned (commanded limits are checked on these).
        allowed: the joint limits the plan had to respect.
        task: success thresholds and the place target.
        table_z: table top, world z, m.
        T_world_tcp_grasp: (4, 4) the grasp pose that was planned.
        true_centroid_xy: (2,) the object's true centroid at the capture, world, m.
        final_speed_m_s: the object's speed at the end, m/s.
    """
    i_hold = log.last_index("hold")
    tcp_hold, min_z_hold = log.at_end("hold")
    lift = float(min_z_hold - table_z)
    pads = bool(log.pads_on_object[i_hold].all())
    grasp_ok = lift >= task.lift_min_m and pads
    place_err = float(np.linalg.norm(log.obj_pos[-1, :2] - np.asarray(task.place_xy_m)))
    at_rest = final_speed_m_s <= task.rest_speed_m_s
    place_ok = grasp_ok and at_rest and place_err <= task.place_tolerance_m
    i_place = log.last_index("place")
    rel_hold = log.obj_pos[i_hold] - tcp_hold
    rel_place = log.obj_pos[i_place] - log.at_end("place")[0]
    tcp_desc = log.at_end("descend")[0]
    limits = joint_limit_report(segments, allowed, log.dt_s, joint_names)
    reason = failure_reason
    if reason is None and not grasp_ok:
        reason = "object not lifted" if lift < task.lift_min_m else "object not held between the pads"
    if reason is None and not place_ok:
        reason = "object not at rest" if not at_rest else f"placed {place_err * 1000:.0f} mm from the target"
    return Score(
        success=grasp_ok and place_ok,
        grasp_success=grasp_ok,
        place_success=place_ok,
        failure_reason=None if grasp_ok and place_ok else reason,
        lift_height_mm=lift * 1000,
        pads_on_object_after_hold=pads,
        place_error_mm=place_err * 1000,
        at_rest=at_rest,
        slip_mm=float(np.linalg.norm(rel_place - rel_hold)) * 1000 if grasp_ok else None,
        grasp_offset_true_mm=float(np.linalg.norm(T_world_tcp_grasp[:2, 3] - true_centroid_xy)) * 1000,
        grasp_arrival_error_mm=float(np.linalg.norm(tcp_desc - T_world_tcp_grasp[:3, 3])) * 1000,
        tracking_error_max_rad=float(np.abs(log.q_cmd - log.q_meas).max()),
        unwanted_contacts=[asdict(c) for c in log.unwanted],
        limits=limits,
        limits_respected=bool(limits["respected"]),
        trajectory_duration_s=float(sum(s.duration_s for s in segments)),
    )
