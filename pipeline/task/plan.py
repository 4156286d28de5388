"""The cycle's motion plan: from home to the pre-grasp, down to the grasp, close, lift, hold,
transport, place, release, retreat and home (:func:`plan_cycle`), within the robot's joint limits
and the straight lines' Cartesian limits; and the TCP place target that puts the detected centroid
on the marked spot (:func:`place_tcp_target`).
"""

from __future__ import annotations

import math

import numpy as np

from ..detector import GraspPx
from ..frames import make_T, rot_z
from ..motion import planning
from ..motion.planning import Limits, PlanningError, Segment
from ..perception.camera import RGBDFrame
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


def plan_cycle(
    robot: Robot,
    kinematics: Kinematics,
    grasp: GraspPose,
    place_tcp_xy: np.ndarray,
    settings: Settings,
    place_rise_m: float = 0.0,
    place_turn_rad: float = 0.0,
) -> tuple[list[Segment], Limits]:
    """All segments of the cycle, from home back to home, and the joint limits they respect.

    The object is released ``motion.release_above_m`` above the height it was grasped at, plus
    ``place_rise_m`` (a bin's walls: the object is let go above them and drops in), the tool turned
    by ``place_turn_rad`` about the vertical from its grasp yaw (during the transport).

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
    T_pre = _raised(T_grasp, m.pregrasp_height_m)
    T_lift = _raised(T_grasp, m.lift_height_m)
    T_place = make_T(
        rot_z(place_turn_rad) @ T_grasp[:3, :3],
        [place_tcp_xy[0], place_tcp_xy[1], T_grasp[2, 3] + m.release_above_m + place_rise_m],
    )
    T_preplace = _raised(T_place, m.lift_height_m - m.release_above_m)
    T_retreat = _raised(T_place, m.retreat_height_m)
    q_pre = _endpoint(kinematics, T_pre, home, "the pre-grasp pose", settings)
    q_preplace = _endpoint(kinematics, T_preplace, q_pre, "the place target", settings)

    def line(name, T0, T1, q0, gripper):
        return planning.cartesian_line(
            name,
            T0,
            T1,
            q0,
            path,
            cart,
            allowed,
            dt,
            gripper,
            replan_scale=m.replan_speed_scale,
            max_replans=m.max_replans,
        )

    segs = [planning.joint_move("approach", home, q_pre, allowed, dt, open_m)]
    segs.append(line("descend", T_pre, T_grasp, q_pre, open_m))
    q_grasp = segs[-1].q[-1]
    segs.append(planning.hold("close", q_grasp, m.close_max_s, dt, None, until="gripped"))
    segs.append(line("lift", T_grasp, T_lift, q_grasp, None))
    q_lift = segs[-1].q[-1]
    segs.append(planning.hold("hold", q_lift, m.hold_s, dt, None))
    segs.append(planning.joint_move("transport", q_lift, q_preplace, allowed, dt, None))
    segs.append(line("place", T_preplace, T_place, q_preplace, None))
    q_place = segs[-1].q[-1]
    # Released wide open: an object that shifted in the hand must not stay on a pad during the retreat.
    release_m = robot.gripper.max_opening_m
    segs.append(planning.hold("release", q_place, m.release_max_s, dt, release_m, until="opened"))
    segs.append(line("retreat", T_place, T_retreat, q_place, release_m))
    segs.append(planning.joint_move("home", segs[-1].q[-1], home, allowed, dt, release_m))
    return segs, allowed


def place_tcp_target(
    grasp: GraspPose,
    grasp_px: GraspPx,
    frame: RGBDFrame,
    place_xy: tuple[float, float],
    flattened: bool = True,
    turn_rad: float = 0.0,
) -> np.ndarray:
    """TCP (x, y) that puts the *detected* centroid on ``place_xy``: the grasp keeps its in-hand
    offset, turned by ``turn_rad`` about the vertical when the tool turns that much before the place.

    ``flattened``: the centroid is a pixel of the flattened mask (at the table plane), else of the
    camera image (taken at the height of the surface under the grasp).
    """
    plane_z = float(grasp.surface_world[2] - grasp.object_height_m) if flattened else float(grasp.surface_world[2])
    centroid_world = frame.camera.pixel_to_plane(np.asarray(grasp_px.centroid_uv), plane_z)
    offset = centroid_world[:2] - grasp.T_world_tcp[:2, 3]
    c, s = math.cos(turn_rad), math.sin(turn_rad)
    return np.asarray(place_xy, dtype=float) - np.array([c * offset[0] - s * offset[1], s * offset[0] + c * offset[1]])


__all__ = ["cartesian_limits", "joint_limits", "place_tcp_target", "plan_cycle"]
