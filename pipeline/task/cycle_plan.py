"""The cycle's motion plan: from home to the pre-grasp, down to the grasp, close, lift, hold,
transport, place and the guarded set-down, then (planned where the set-down stopped) the stop,
release, retreat and home (:func:`plan_cycle`), within the robot's joint limits and the straight
lines' Cartesian limits; and the TCP place target that puts the object's footprint centroid on the
place pose (:func:`place_tcp_target`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..frames import make_T, rot_z
from ..motion import planning
from ..motion.execution import StopState, Tail
from ..motion.planning import Limits, PlanningError, Segment
from ..perception.locate import GraspPose
from ..robot.arm import Robot
from ..robot.kinematics import Kinematics
from ..settings import Settings


def joint_limits(robot: Robot, speed_factor: float) -> Limits:
    """The robot's joint limits scaled by ``speed_factor`` (velocity f, acceleration f^2, jerk f^3)."""
    s = robot.spec
    base = Limits(
        np.asarray(s.max_velocity_rad_s), np.asarray(s.max_acceleration_rad_s2), np.asarray(s.max_jerk_rad_s3)
    )
    return base.scaled(speed_factor)


def cartesian_limits(settings: Settings) -> Limits:
    """Limits on (x, y, z, yaw) of straight TCP lines: m/s, m/s^2, m/s^3 and rad/s, rad/s^2, rad/s^3."""
    m = settings.motion
    lin = lambda v: [v, v, v]  # noqa: E731
    return Limits(
        np.array(lin(m.cartesian_speed_m_s) + [math.radians(m.yaw_speed_deg_s)]),
        np.array(lin(m.cartesian_accel_m_s2) + [math.radians(m.yaw_accel_deg_s2)]),
        np.array(lin(m.cartesian_jerk_m_s3) + [math.radians(m.yaw_jerk_deg_s3)]),
    )


def _path_solver(kinematics: Kinematics, settings: Settings) -> planning.PathSolver:
    """Straight lines on ``kinematics``: IK of one knot, warm-started from the previous one (no
    restarts: a restart could jump to another branch mid-line); a knot farther than
    ``motion.path_ik_max_error_m`` / ``path_ik_max_error_deg`` from its target is out of reach
    (:class:`PlanningError`). Knot spacing and the spline's allowed deviation from ``motion``."""
    r, m = settings.robot, settings.motion
    tol_m, tol_rad = r.ik_tolerance_m, math.radians(r.ik_tolerance_deg)
    max_m, max_rad = m.path_ik_max_error_m, math.radians(m.path_ik_max_error_deg)

    def ik(T: np.ndarray, seed: np.ndarray) -> np.ndarray:
        q, dp, dr = kinematics.ik(T, seed, tol_m, tol_rad, r.ik_max_iterations)
        if dp > max_m or dr > max_rad:
            raise PlanningError(f"TCP pose at ({T[0, 3]:.3f}, {T[1, 3]:.3f}, {T[2, 3]:.3f}) m is out of reach")
        return q

    return planning.PathSolver(
        ik=ik,
        fk=kinematics.fk,
        knot_spacing_m=m.path_knot_spacing_m,
        knot_spacing_rad=math.radians(m.path_knot_spacing_deg),
        max_deviation_m=m.path_max_deviation_m,
        max_deviation_rad=math.radians(m.path_max_deviation_deg),
        max_refinements=m.path_max_refinements,
    )


def _endpoint(kinematics: Kinematics, T: np.ndarray, seed: np.ndarray, what: str, settings: Settings) -> np.ndarray:
    """(7,) joints of an isolated target ``T_world_tcp`` (pre-grasp, place): warm start from ``seed``,
    then ``robot.ik_restarts`` cold restarts; :class:`PlanningError` when none reaches it."""
    q = kinematics.reach(T, seed, settings.robot)
    if q is None:
        raise PlanningError(f"{what} at ({T[0, 3]:.3f}, {T[1, 3]:.3f}, {T[2, 3]:.3f}) m is out of reach")
    return q


def _raised(T: np.ndarray, dz: float) -> np.ndarray:
    out = T.copy()
    out[2, 3] += dz
    return out


@dataclass(frozen=True)
class CyclePlan:
    """The cycle's motion: ``segments`` from home to the guarded set-down, then ``tail``, planned
    by the executor from where the set-down stopped (:class:`~pipeline.motion.execution.StopState`):
    a stop, the release, the retreat and the way home; ``allowed``: the joint limits all respect."""

    segments: list[Segment]
    tail: Tail
    allowed: Limits


def plan_cycle(
    robot: Robot,
    kinematics: Kinematics,
    grasp: GraspPose,
    place_tcp_xy: np.ndarray,
    settings: Settings,
    place_surface_z: float | None = None,
    place_turn_rad: float = 0.0,
    obstacle_top_m: float = 0.0,
) -> CyclePlan:
    """The cycle from home back to home (:class:`CyclePlan`), within the joint limits.

    The place: the object is carried to ``motion.lift_height_m`` above where it should touch down,
    the tool turned by ``place_turn_rad`` about the vertical from its grasp yaw (during the
    transport), lowered to ``motion.place_approach_m`` above that, then set down on a guarded line
    at ``motion.set_down_speed_m_s`` until the fingers feel the touch-down (at most
    ``motion.place_overtravel_m`` lower). It touches down when the TCP is as high above
    ``place_surface_z`` (default: the table top; a bin's floor) as it was above the table at the
    grasp, where the object stood on the table. Then the fingers open by ``motion.release_clearance_m``
    on each side of the gap they held it with, and the tool rises straight.

    Other objects up to ``obstacle_top_m`` above the table (the tallest neighbour in the view; 0:
    none): the pre-grasp is high enough that the pad ends pass ``motion.obstacle_clearance_m``
    above them, reached straight down from ``motion.approach_drop_m`` higher (the joint move's
    turn of the hand, 21 cm long on the Panda, happens there, not among the objects), and the lift
    raises the object's bottom that far above them before the transport.

    ``kinematics`` (usually ``robot.kinematics``) solves the endpoints and every straight-line sample.
    """
    m = settings.motion
    dt = robot.world.time_step_s
    allowed = joint_limits(robot, m.speed_factor)
    cart = cartesian_limits(settings)
    path = _path_solver(kinematics, settings)
    home = robot.spec.home_rad
    open_m = grasp.opening_m
    T_grasp = grasp.T_world_tcp
    table_z = float(grasp.surface_world[2] - grasp.object_height_m)
    rise = 0.0 if place_surface_z is None else float(place_surface_z) - table_z
    above = obstacle_top_m + m.obstacle_clearance_m if obstacle_top_m > 0.0 else 0.0
    pads_above_grasp = table_z + above + robot.gripper.pad_below_tcp_m - T_grasp[2, 3]
    T_pre = _raised(T_grasp, max(m.pregrasp_height_m, pads_above_grasp))
    lift_m = max(m.lift_height_m, above)
    T_lift = _raised(T_grasp, lift_m)
    T_touch = make_T(rot_z(place_turn_rad) @ T_grasp[:3, :3], [place_tcp_xy[0], place_tcp_xy[1], T_grasp[2, 3] + rise])
    T_preplace = _raised(T_touch, m.lift_height_m)  # nothing else stands at the place
    T_approach = _raised(T_touch, m.place_approach_m)
    q_pre = _endpoint(kinematics, T_pre, home, "the pre-grasp pose", settings)
    q_preplace = _endpoint(kinematics, T_preplace, q_pre, "the place target", settings)

    def line(name, T0, T1, q0, gripper, limits=cart, until=None):
        return planning.cartesian_line(
            name,
            T0,
            T1,
            q0,
            path,
            limits,
            allowed,
            dt,
            gripper,
            replan_scale=m.replan_speed_scale,
            max_replans=m.max_replans,
            until=until,
        )

    if obstacle_top_m > 0.0:  # among others: turn high above them, then come straight down
        T_above = _raised(T_pre, m.approach_drop_m)
        q_above = _endpoint(kinematics, T_above, q_pre, "the pose above the pre-grasp", settings)
        segs = [planning.joint_move("approach", home, q_above, allowed, dt, open_m)]
        segs.append(line("drop", T_above, T_pre, q_above, open_m))
        q_pre = segs[-1].q[-1]
    else:
        segs = [planning.joint_move("approach", home, q_pre, allowed, dt, open_m)]
    segs.append(line("descend", T_pre, T_grasp, q_pre, open_m))
    q_grasp = segs[-1].q[-1]
    segs.append(planning.hold("close", q_grasp, m.close_max_s, dt, None, until="gripped"))
    try:
        segs.append(line("lift", T_grasp, T_lift, q_grasp, None))
    except PlanningError:  # clear of everything in view is out of reach: as high as the pre-grasp
        lift_m = max(m.lift_height_m, float(T_pre[2, 3] - T_grasp[2, 3]))
        segs.append(line("lift", T_grasp, _raised(T_grasp, lift_m), q_grasp, None))
    q_lift = segs[-1].q[-1]
    segs.append(planning.hold("hold", q_lift, m.hold_s, dt, None))
    segs.append(planning.joint_move("transport", q_lift, q_preplace, allowed, dt, None))
    segs.append(line("place", T_preplace, T_approach, q_preplace, None))
    slow = Limits(np.array([m.set_down_speed_m_s] * 3 + [float(cart.velocity[3])]), cart.acceleration, cart.jerk)
    T_bottom = _raised(T_touch, -m.place_overtravel_m)
    segs.append(line("set_down", T_approach, T_bottom, segs[-1].q[-1], None, slow, until="contact"))

    def tail(stop: StopState) -> list[Segment]:
        out = []
        q_stop = stop.q
        if stop.touched_down:  # stop and come back to where it touched: resting, not pressed down
            out.append(planning.joint_move_from("stop", stop.q, stop.qd, stop.qdd, stop.q, allowed, dt, None))
            q_stop = out[-1].q[-1]
        release_m = min(stop.opening_m + 2.0 * m.release_clearance_m, robot.gripper.max_opening_m)
        out.append(
            planning.hold(
                "release", q_stop, m.release_max_s, dt, release_m, until="opened", gripper_speed_m_s=m.release_speed_m_s
            )
        )
        T_stop = kinematics.fk(q_stop)
        # Rising, the fingers go on opening to the full width, no faster: an object that turned or
        # wedged in the hand is let go instead of carried off.
        wide = robot.gripper.max_opening_m
        retreat = line("retreat", T_stop, _raised(T_stop, m.retreat_height_m), q_stop, wide)
        out.append(dataclasses.replace(retreat, gripper_speed_m_s=m.release_speed_m_s))
        out.append(planning.joint_move("home", out[-1].q[-1], home, allowed, dt, wide))
        return out

    return CyclePlan(segs, tail, allowed)


def place_tcp_target(
    grasp: GraspPose, centroid_xy: np.ndarray, place_xy: tuple[float, float], turn_rad: float = 0.0
) -> np.ndarray:
    """TCP (x, y) that puts the object's footprint centroid, seen at ``centroid_xy`` (world, m)
    when it was grasped, on ``place_xy``: the coupled fingers keep the object where they closed on
    it, so its offset from the TCP is the one seen, turned by ``turn_rad`` about the vertical when
    the tool turns that much before the place."""
    offset = np.asarray(centroid_xy, dtype=float)[:2] - grasp.T_world_tcp[:2, 3]
    c, s = math.cos(turn_rad), math.sin(turn_rad)
    return np.asarray(place_xy, dtype=float) - np.array([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1]])


__all__ = ["CyclePlan", "cartesian_limits", "joint_limits", "place_tcp_target", "plan_cycle"]
