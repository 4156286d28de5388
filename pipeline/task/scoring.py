"""Score one pick-and-place cycle from its execution log, its plan and the simulator's truth.

Grasp success: after the lift and the hold, the object's lowest point is at least
``task.lift_min_m`` above the table and both finger pads touch it. Place success: at the end, the
object is at rest with its footprint centroid within ``task.place_tolerance_m`` (horizontally) of
``task.place_pose``. The place's yaw error is the object's turn about the vertical from the capture
to the end, less the turn the tool was commanded (:func:`placed_pose`): what the place did to the
object, whatever the detector's angle step. Distances are reported in millimetres, angles in
degrees (report edge); the detector's distance in its work-frame pixels, as in the paper.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..frames import yaw_of
from ..motion.execution_log import ExecutionLog
from ..motion.planning import LIMIT_KINDS, LIMIT_SLACK, Limits, Segment, peak_values
from ..perception.locate import fold_yaw
from ..settings import TaskSettings
from .in_hand import HandChecks

PLACE_PHASE = "set_down"
"""The phase that ends with the object set down (slip is measured from the hold to its end)."""


@dataclass(frozen=True)
class PlacedPose:
    """Where the placed object ended up (simulator truth).

    Attributes:
        footprint_xy_m: (2,) its footprint centroid at the end, world, m.
        yaw_error_rad: its turn about the vertical since the capture less the commanded turn, rad,
            folded into (-pi/2, pi/2].
    """

    footprint_xy_m: np.ndarray
    yaw_error_rad: float


def placed_pose(
    T_world_obj_before: np.ndarray, T_world_obj_after: np.ndarray, footprint_xy_m: np.ndarray, turn_rad: float
) -> PlacedPose:
    """The :class:`PlacedPose` of an object that was at ``T_world_obj_before`` (4, 4) when grasped,
    is at ``T_world_obj_after`` now with its footprint centroid at ``footprint_xy_m`` (2,) (world,
    m), the tool commanded to turn ``turn_rad`` about the vertical between the two."""
    turned = yaw_of(T_world_obj_after) - yaw_of(T_world_obj_before)
    return PlacedPose(np.asarray(footprint_xy_m, dtype=float), fold_yaw(turned - turn_rad))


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
    yaw_error_deg: float
    touched_down: bool
    at_rest: bool
    slip_mm: float | None  # None when nothing was grasped (JSON null, not NaN)
    grasp_offset_true_mm: float
    grasp_arrival_error_mm: float
    tracking_error_max_rad: float
    unwanted_contacts: list[dict]
    limits: dict
    limits_respected: bool
    trajectory_duration_s: float
    place_turn: dict | None = None  # the turn at the lift: turn_deg, gap_change_mm, slipped (cycle_plan.TurnCheck)
    release: dict | None = None  # the release check: left the fingers, shakes, loads (task/in_hand.py)
    carry: dict | None = None  # the transport's check: gap change, dropped (task/in_hand.py)

    def to_json(self) -> dict:
        return asdict(self)


def joint_limit_report(segments: list[Segment], allowed: Limits, dt_s: float, joint_names: list[str]) -> dict:
    """Largest |velocity|, |acceleration|, |jerk| commanded per joint, next to the allowed value; each
    kind's largest ratio to its bound; whether all are within their bounds up to the relative
    ``tolerance`` (:data:`~pipeline.motion.planning.LIMIT_SLACK`, reported with them: a ratio of
    1.0000000000000002 is float noise, not a violation)."""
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
    out["tolerance"] = LIMIT_SLACK  # a peak counts as within its bound up to this relative excess (float noise)
    return out


def score_cycle(
    log: ExecutionLog,
    *,
    allowed: Limits,
    joint_names: list[str],
    task: TaskSettings,
    table_z: float,
    T_world_tcp_grasp: np.ndarray,
    true_centroid_xy: np.ndarray,
    final_speed_m_s: float,
    placed: PlacedPose,
    failure_reason: str | None = None,
    checks: HandChecks | None = None,
) -> Score:
    """Score an executed cycle.

    Args:
        log: what happened (the commanded limits are checked on its executed segments).
        allowed: the joint limits the plan had to respect.
        task: success thresholds and the place target.
        table_z: table top, world z, m.
        T_world_tcp_grasp: (4, 4) the grasp pose that was planned.
        true_centroid_xy: (2,) the object's true centroid at the capture, world, m.
        final_speed_m_s: the object's speed at the end, m/s.
        placed: where the object ended up (:func:`placed_pose`).
        failure_reason: the cycle's own verdict, before the score's (an object set back down).
        checks: what the cycle's checks found (:mod:`~pipeline.task.in_hand`): the turn at the lift,
            the transport, the release; an object still in the hand at the end fails the place
            ("object still in the hand after the release").

    Slip is the object's move in the TCP frame from the end of the lift (before any turn) to the
    end of the set-down: what the fingers let it do while carried (simulator truth).
    """
    segments = list(log.segments)
    i_hold = log.last_index("hold")
    tcp_hold, min_z_hold = log.at_end("hold")
    lift = float(min_z_hold - table_z)
    pads = bool(log.pads_on_object[i_hold].all())
    grasp_ok = lift >= task.lift_min_m and pads
    place_err = float(np.linalg.norm(placed.footprint_xy_m - np.asarray(task.place_pose.xy_m)))
    at_rest = final_speed_m_s <= task.rest_speed_m_s
    place_ok = grasp_ok and at_rest and place_err <= task.place_tolerance_m
    placed_down = any(p.name == PLACE_PHASE for p in log.phases)  # not after a drop on the way
    rel_hold = log.in_tcp_frame("lift")
    rel_place = log.in_tcp_frame(PLACE_PHASE) if placed_down else None
    tcp_desc = log.at_end("descend")[0]
    limits = joint_limit_report(segments, allowed, log.dt_s, joint_names)
    reason = failure_reason
    if reason is None and not grasp_ok:
        reason = "object not lifted" if lift < task.lift_min_m else "object not held between the pads"
    checks = checks or HandChecks()
    release = checks.release
    stuck = release is not None and release.get("held_after_release") and not release.get("freed")
    place_ok = place_ok and not stuck
    if reason is None and stuck:
        reason = "object still in the hand after the release"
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
        yaw_error_deg=math.degrees(placed.yaw_error_rad),
        touched_down=log.touchdown_index is not None,
        at_rest=at_rest,
        slip_mm=float(np.linalg.norm(rel_place - rel_hold)) * 1000 if grasp_ok and rel_place is not None else None,
        grasp_offset_true_mm=float(np.linalg.norm(T_world_tcp_grasp[:2, 3] - true_centroid_xy)) * 1000,
        grasp_arrival_error_mm=float(np.linalg.norm(tcp_desc - T_world_tcp_grasp[:3, 3])) * 1000,
        tracking_error_max_rad=float(np.abs(log.q_cmd - log.q_meas).max()),
        unwanted_contacts=[asdict(c) for c in log.unwanted],
        limits=limits,
        limits_respected=bool(limits["respected"]),
        trajectory_duration_s=float(sum(s.duration_s for s in segments)),
        place_turn=checks.place_turn,
        release=release,
        carry=checks.carry,
    )
