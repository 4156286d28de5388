"""The calibration check's touch test: the TCP driven (IK, position control, physics steps) to a
point, the pads a small clearance above it, and where it arrives."""

from __future__ import annotations

import math

import numpy as np

from ..frames import make_T
from ..perception.locate import R_WORLD_TCP_DOWN
from ..robot.arm import Robot

TOUCH_MAX_JOINT_TURN_RAD = 1.0
"""Largest turn of any joint a touch makes straight from the last marker's hover pose (more: by home)."""


TOUCH_WAYPOINT_RAD = 0.05
"""Largest joint turn between the waypoints of a touch move (each settled in turn)."""


def _move(robot: Robot, q: np.ndarray) -> None:
    """Settle at ``q`` through waypoints on the straight joint-space line, at most
    :data:`TOUCH_WAYPOINT_RAD` apart: one settle across a large turn overshoots on a lighter arm
    (the xArm7's wrist swung 30-90 deg off and its fingers into the table)."""
    q0 = robot.q()
    n = max(1, math.ceil(float(np.abs(q - q0).max()) / TOUCH_WAYPOINT_RAD))
    for k in range(1, n + 1):
        robot.move_to(q0 + (q - q0) * (k / n))


def touch(robot: Robot, target_world: np.ndarray, clearance_m: float, hover_m: float) -> np.ndarray | None:
    """Drive the pads to ``clearance_m`` above ``target_world`` via a hover pose ``hover_m`` higher;
    where they arrive, or None."""
    offset = np.array([0.0, 0.0, robot.gripper.pad_below_tcp_m + clearance_m])
    T_touch = make_T(R_WORLD_TCP_DOWN, np.asarray(target_world) + offset)
    T_hover = make_T(R_WORLD_TCP_DOWN, np.asarray(target_world) + offset + [0.0, 0.0, hover_m])
    kin, s = robot.kinematics, robot.settings
    # Every hover pose is solved from home, on the branch nearest home: neighbouring markers then
    # get neighbouring joint positions (solved from the last one, a redundant arm drifts along its
    # null space, and the settle between two far-apart solutions swept a hand through the table;
    # the first branch found, a UR10's wrist turned half round for its far markers, folded the
    # wrist into the forearm on the way).
    hover = kin.reach_nearest(T_hover, robot.spec.home_rad, s)
    if hover is None:
        return None
    if np.abs(hover - robot.q()).max() > TOUCH_MAX_JOINT_TURN_RAD:
        _move(robot, robot.spec.home_rad)  # another branch: by home, above the table
    _move(robot, hover)
    down = kin.reach(T_touch, hover, s)
    if down is None:
        return None
    _move(robot, down)
    arrived = robot.tcp_pose()[:3, 3] - offset
    _move(robot, hover)
    return arrived


__all__ = ["TOUCH_MAX_JOINT_TURN_RAD", "TOUCH_WAYPOINT_RAD", "touch"]
