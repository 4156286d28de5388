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
from ..motion.execution import Tail
from ..motion.planning import Limits, PlanningError, Segment
from ..perception.locate import GraspPose
from ..robot.arm import Robot
from ..robot.kinematics import Kinematics
from ..settings import Settings
from .cycle_tails import Mover, Tails, raised
from .in_hand import CarryCheck, DescentCheck, ReleaseCheck, TurnCheck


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


@dataclass(frozen=True)
class CyclePlan:
    """The cycle's motion: ``segments`` from home to the guarded set-down, then ``tail``, planned
    by the executor from where the set-down stopped (:class:`~pipeline.motion.execution.StopState`):
    a stop, the release, the retreat and the way home; ``allowed``: the joint limits all respect.
    ``segments`` end with the descent; ``tail`` judges it (``descent``: on to the close, or, the open
    fingers pushed, back up and home), then the turn at the lift (``turn``: on to the transport, or,
    the object turned in the pads, set it back down), then the transport (``carry``: on to the
    place, or, dropped, home) and last the release (``release``)."""

    segments: list[Segment]
    tail: Tail
    allowed: Limits
    turn: TurnCheck | None = None
    release: ReleaseCheck | None = None
    carry: CarryCheck | None = None
    descent: DescentCheck | None = None


def plan_cycle(
    robot: Robot,
    kinematics: Kinematics,
    grasp: GraspPose,
    place_tcp_xy: np.ndarray,
    settings: Settings,
    place_surface_z: float | None = None,
    place_turn_rad: float = 0.0,
    obstacle_top_m: float = 0.0,
    turn_at_lift: bool | None = None,
    steady_yaw: bool = False,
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

    The turn (``turn_at_lift``, default ``motion.turn_at_lift``; only a turn of more than
    ``motion.turn_check_min_deg``): the tool turns to the place yaw right after the lift, where the
    object was, then holds for what is left of ``motion.hold_s`` (at least ``turn_settle_s``). An
    object that turns with the pads leaves their gap as it was; one the pads rub round (in Bullet:
    a file whose inertia about the vertical is zero or huge) pushes them apart or lets them close.
    If the gap changed by more than ``motion.turn_slip_gap_m`` (:class:`TurnCheck`), the object is
    set back down where it was lifted and let go; the cycle grasps it again and places it without
    the turn (:mod:`pipeline.task.cycle`). Then ``steady_yaw``: the transport is a straight line
    that holds the tool's yaw, not a joint move, whose yaw swings between its ends (an object that
    cannot turn is rubbed round by that too); a joint move still where the line is out of reach.

    ``kinematics`` (usually ``robot.kinematics``) solves the endpoints and every straight-line sample.
    """
    m = settings.motion
    allowed = joint_limits(robot, m.speed_factor)
    mv = Mover(robot, kinematics, m, allowed, cartesian_limits(settings), _path_solver(kinematics, settings))
    home = robot.spec.home_rad
    open_m = grasp.opening_m
    T_grasp = grasp.T_world_tcp
    table_z = float(grasp.surface_world[2] - grasp.object_height_m)
    rise = 0.0 if place_surface_z is None else float(place_surface_z) - table_z
    above = obstacle_top_m + m.obstacle_clearance_m if obstacle_top_m > 0.0 else 0.0
    pads_above_grasp = table_z + above + robot.gripper.pad_below_tcp_m - T_grasp[2, 3]
    T_pre = raised(T_grasp, max(m.pregrasp_height_m, pads_above_grasp))
    T_touch = make_T(rot_z(place_turn_rad) @ T_grasp[:3, :3], [place_tcp_xy[0], place_tcp_xy[1], T_grasp[2, 3] + rise])
    T_preplace = raised(T_touch, m.lift_height_m)  # nothing else stands at the place
    q_pre = _endpoint(kinematics, T_pre, home, "the pre-grasp pose", settings)
    q_preplace = _endpoint(kinematics, T_preplace, q_pre, "the place target", settings)

    if obstacle_top_m > 0.0:  # among others: turn high above them, then come straight down
        T_above = raised(T_pre, m.approach_drop_m)
        q_above = _endpoint(kinematics, T_above, q_pre, "the pose above the pre-grasp", settings)
        segs = [mv.joint("approach", home, q_above, open_m), mv.line("drop", T_above, T_pre, q_above, open_m)]
        q_pre = segs[-1].q[-1]
    else:
        segs = [mv.joint("approach", home, q_pre, open_m)]
    segs.append(mv.line("descend", T_pre, T_grasp, q_pre, open_m, until="bumped"))
    grip = [planning.hold("close", segs[-1].q[-1], m.close_max_s, mv.dt, None, until="gripped")]
    T_lift = _lift(mv, grip, T_grasp, max(m.lift_height_m, above), float(T_pre[2, 3] - T_grasp[2, 3]))
    at_lift = m.turn_at_lift if turn_at_lift is None else turn_at_lift
    turn = None
    hold_s = m.hold_s
    if at_lift and abs(place_turn_rad) > math.radians(m.turn_check_min_deg):
        turn = TurnCheck(place_turn_rad, m.turn_slip_gap_m)
        T_turned = make_T(rot_z(place_turn_rad) @ T_lift[:3, :3], T_lift[:3, 3])
        grip.append(mv.line("turn", T_lift, T_turned, grip[-1].q[-1], None))
        hold_s = max(m.hold_s - grip[-1].duration_s, m.turn_settle_s)
    grip.append(dataclasses.replace(planning.hold("hold", grip[-1].q[-1], hold_s, mv.dt, None), weighs=True))
    to_carry = _carry(mv, grip[-1].q[-1], T_preplace, q_preplace, steady_yaw)
    to_carry[-1] = dataclasses.replace(to_carry[-1], sense_load=True)  # the carry check weighs at its end
    to_place = mv.guarded_down("place", T_preplace, T_touch, to_carry[-1].q[-1])
    descent = DescentCheck()
    release = ReleaseCheck(m.release_load_fraction, m.release_load_min_n, m.release_retries)
    carry = CarryCheck(m.drop_gap_m, m.empty_gap_m, m.release_load_fraction, m.release_load_min_n)
    checks = (descent, turn, carry, release)
    to_grip = grip if turn is not None else grip + to_carry
    tails = Tails(mv, T_grasp, place_turn_rad, to_grip, to_carry, to_place, checks, (T_pre, open_m))
    return CyclePlan(segs, tails.judge_descent, allowed, turn, release, carry, descent)


def _lift(mv: Mover, segs: list[Segment], T_grasp: np.ndarray, lift_m: float, pre_m: float) -> np.ndarray:
    """Append the lift by ``lift_m`` (clear of everything in view) to ``segs``, or, that being out
    of reach, by as much as the pre-grasp was above the grasp (``pre_m``); the lifted TCP pose."""
    q_grasp = segs[-1].q[-1]
    try:
        T_lift = raised(T_grasp, lift_m)
        segs.append(mv.line("lift", T_grasp, T_lift, q_grasp, None))
    except PlanningError:
        T_lift = raised(T_grasp, max(mv.motion.lift_height_m, pre_m))
        segs.append(mv.line("lift", T_grasp, T_lift, q_grasp, None))
    return T_lift


def _carry(
    mv: Mover, q_lift: np.ndarray, T_preplace: np.ndarray, q_preplace: np.ndarray, steady_yaw: bool
) -> list[Segment]:
    """The transport from ``q_lift`` to above the place: a joint move, or with ``steady_yaw`` a
    straight line at the lift's height that holds the tool's yaw and a line down to ``T_preplace``
    (a joint move still where the line is out of reach)."""
    if steady_yaw:
        try:
            T_from = mv.kinematics.fk(q_lift)
            T_over = make_T(T_from[:3, :3], [T_preplace[0, 3], T_preplace[1, 3], T_from[2, 3]])
            out = [mv.line("transport", T_from, T_over, q_lift, None)]
            if abs(T_over[2, 3] - T_preplace[2, 3]) > 1e-6:
                out.append(mv.line("lower", T_over, T_preplace, out[-1].q[-1], None))
            return out
        except PlanningError:
            pass
    return [mv.joint("transport", q_lift, q_preplace, None)]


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
