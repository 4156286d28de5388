"""Jerk-limited motion with ruckig (Community version, offline state-to-state only).

Two kinds of segment, both sampled at the control period ``dt_s`` (the physics step):

* :func:`joint_move` — joint space, all joints time-synchronised: ruckig gives position, velocity
  and acceleration at every sample, exactly within the limits.
* :func:`cartesian_line` — a straight TCP line: ruckig plans (x, y, z, yaw) with *phase*
  synchronisation, which keeps every axis on the same normalised profile and so makes the path a
  straight segment; each sample is solved by inverse kinematics (warm-started from the previous
  one) and joint velocity, acceleration and jerk come from finite differences. If a joint would
  exceed its limits the Cartesian limits are scaled down and the line re-planned
  (``motion.replan_speed_scale``, at most ``motion.max_replans`` times).

No intermediate waypoints: they need ruckig's cloud service, which is not used here.
Arrays: ``q`` (N, dof) rad, ``qd`` rad/s, ``qdd`` rad/s^2, ``t_s`` (N,) seconds from the segment's
start; Cartesian poses are ``T_world_tcp`` 4 x 4 in the world frame (see :mod:`pipeline.frames`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory

from ..errors import PipelineError
from ..frames import make_T, rot_z

IKSolver = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""``ik(T_world_tcp, q_seed) -> q`` (rad); raises :class:`PlanningError` when unreachable."""


class PlanningError(PipelineError):
    """No motion satisfies the limits (or the target is out of reach). Not a user input error."""

    exit_code = 1


LIMIT_KINDS = ("velocity", "acceleration", "jerk")
"""What :class:`Limits` bound, in this order (the keys of :func:`peak_values`)."""

LIMIT_SLACK = 1e-6
"""Relative slack of a limit check: ruckig's profiles touch their limits up to rounding."""


@dataclass(frozen=True)
class Limits:
    """Per-axis bounds (same units as the positions they bound), arrays of shape (dof,)."""

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    def scaled(self, factor: float) -> Limits:
        """Velocity x factor, acceleration x factor^2, jerk x factor^3: the same profile, slower."""
        return Limits(self.velocity * factor, self.acceleration * factor**2, self.jerk * factor**3)

    def respected(self, peaks: dict[str, np.ndarray], slack: float = LIMIT_SLACK) -> dict[str, np.ndarray]:
        """For each of :data:`LIMIT_KINDS`, (dof,) bool: the peak |value| (:func:`peak_values`) is
        within its bound, up to the relative ``slack``. The one joint-limit check: planning re-plans
        on it, scoring reports it."""
        return {k: np.asarray(peaks[k]) <= getattr(self, k) * (1 + slack) for k in LIMIT_KINDS}


@dataclass(frozen=True)
class Segment:
    """One sampled piece of motion.

    Attributes:
        name: what it does ("approach", "descend", ...).
        kind: "joint" or "cartesian" (a straight TCP line).
        t_s: (N,) sample times from the segment start, s; ``t_s[-1]`` is its duration.
        q, qd, qdd: (N, dof) joint positions rad, velocities rad/s, accelerations rad/s^2.
        gripper_opening_m: finger opening to hold during the segment, m; None: grip (close with
            the configured force and keep squeezing).
    """

    name: str
    kind: str
    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    gripper_opening_m: float | None

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1])

    def jerk(self, dt_s: float) -> np.ndarray:
        """(N, dof) joint jerk by finite differences of ``qdd``, rad/s^3 (first sample 0)."""
        j = np.zeros_like(self.qdd)
        j[1:] = np.diff(self.qdd, axis=0) / dt_s
        return j


def _ruckig(start: np.ndarray, goal: np.ndarray, limits: Limits, sync: Synchronization) -> Trajectory:
    dof = len(start)
    inp = InputParameter(dof)
    inp.current_position = list(map(float, start))
    inp.target_position = list(map(float, goal))
    inp.current_velocity = inp.current_acceleration = [0.0] * dof
    inp.target_velocity = inp.target_acceleration = [0.0] * dof
    inp.max_velocity = list(map(float, limits.velocity))
    inp.max_acceleration = list(map(float, limits.acceleration))
    inp.max_jerk = list(map(float, limits.jerk))
    inp.synchronization = sync
    traj = Trajectory(dof)
    result = Ruckig(dof).calculate(inp, traj)
    if result not in (Result.Working, Result.Finished):
        raise PlanningError(f"ruckig could not plan the motion ({result.name})")
    return traj


def _sample_times(duration_s: float, dt_s: float) -> np.ndarray:
    n = max(1, math.ceil(duration_s / dt_s - 1e-9))
    return np.minimum(np.arange(n + 1) * dt_s, duration_s)


def _sample(traj: Trajectory, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    samples = [traj.at_time(float(t)) for t in t_s]
    pos, vel, acc = (np.array([s[i] for s in samples]) for i in range(3))
    return pos, vel, acc


def joint_move(
    name: str, q_start: np.ndarray, q_goal: np.ndarray, limits: Limits, dt_s: float, gripper_opening_m: float | None
) -> Segment:
    """Time-synchronised, jerk-limited joint motion between two rest states."""
    traj = _ruckig(np.asarray(q_start), np.asarray(q_goal), limits, Synchronization.Time)
    t = _sample_times(traj.duration, dt_s)
    q, qd, qdd = _sample(traj, t)
    return Segment(name, "joint", t, q, qd, qdd, gripper_opening_m)


def hold(name: str, q: np.ndarray, duration_s: float, dt_s: float, gripper_opening_m: float | None) -> Segment:
    """Stand still at ``q`` for ``duration_s`` (e.g. while the fingers close)."""
    t = _sample_times(duration_s, dt_s)
    qs = np.repeat(np.asarray(q, dtype=float)[None], len(t), axis=0)
    return Segment(name, "joint", t, qs, np.zeros_like(qs), np.zeros_like(qs), gripper_opening_m)


def pose_xyzyaw(T_world_tcp: np.ndarray) -> np.ndarray:
    """(x, y, z, yaw) of a TCP pose whose tool axis points straight down (yaw about world z)."""
    R = T_world_tcp[:3, :3]
    return np.array([*T_world_tcp[:3, 3], math.atan2(R[1, 0], R[0, 0])])


def _pose(xyzyaw: np.ndarray, R_down: np.ndarray) -> np.ndarray:
    return make_T(rot_z(float(xyzyaw[3])) @ R_down, xyzyaw[:3])


def cartesian_line(
    name: str,
    T_start: np.ndarray,
    T_goal: np.ndarray,
    q_start: np.ndarray,
    ik: IKSolver,
    cart_limits: Limits,
    joint_limits: Limits,
    dt_s: float,
    gripper_opening_m: float | None,
    *,
    replan_scale: float,
    max_replans: int,
) -> Segment:
    """A straight TCP line from ``T_start`` to ``T_goal`` (tool pointing down, yaw may change).

    Args:
        T_start, T_goal: 4 x 4 world poses of the TCP; their rotations differ only by a yaw about z.
        q_start: joint positions at ``T_start`` (the IK seed), rad.
        ik: inverse kinematics, see :data:`IKSolver`.
        cart_limits: limits on (x, y, z, yaw): m/s, m/s^2, m/s^3 and rad/s, rad/s^2, rad/s^3.
        joint_limits: the joint limits the result must respect.
        replan_scale: when a joint would exceed ``joint_limits``, the line is planned again with
            ``cart_limits.scaled(replan_scale)`` (``motion.replan_speed_scale``) ...
        max_replans: ... at most this often (``motion.max_replans``), then PlanningError.
    """
    start, goal = pose_xyzyaw(T_start), pose_xyzyaw(T_goal)
    goal[3] = start[3] + math.remainder(goal[3] - start[3], 2 * math.pi)
    R_down = rot_z(-start[3]) @ T_start[:3, :3]  # the tool's orientation with the yaw taken out
    limits = cart_limits
    for _ in range(max_replans + 1):
        traj = _ruckig(start, goal, limits, Synchronization.Phase)
        t = _sample_times(traj.duration, dt_s)
        xs, _, _ = _sample(traj, t)
        q = np.empty((len(t), len(q_start)))
        seed = np.asarray(q_start, dtype=float)
        for i, x in enumerate(xs):
            # Warm start from the previous sample, not an extrapolation of the last two: that could
            # overshoot a joint limit and jump branches near the reach limit.
            seed = q[i] = ik(_pose(x, R_down), seed)
        qd = np.asarray(np.gradient(q, dt_s, axis=0))  # one axis: one array (the stubs say a tuple)
        qdd = np.asarray(np.gradient(qd, dt_s, axis=0))
        qd[0] = qd[-1] = 0.0
        qdd[0] = qdd[-1] = 0.0
        seg = Segment(name, "cartesian", t, q, qd, qdd, gripper_opening_m)
        if within_limits(seg, joint_limits, dt_s):
            return seg
        limits = limits.scaled(replan_scale)
    raise PlanningError(f"{name}: no straight line within the joint limits after {max_replans} slower re-plans")


def peak_values(seg: Segment, dt_s: float) -> dict[str, np.ndarray]:
    """Largest |velocity|, |acceleration| and |jerk| per joint over a segment."""
    return {
        "velocity": np.abs(seg.qd).max(axis=0),
        "acceleration": np.abs(seg.qdd).max(axis=0),
        "jerk": np.abs(seg.jerk(dt_s)).max(axis=0),
    }


def within_limits(seg: Segment, limits: Limits, dt_s: float, slack: float = LIMIT_SLACK) -> bool:
    """True when the segment's peak velocity, acceleration and jerk respect ``limits`` (:meth:`Limits.respected`)."""
    return all(bool(ok.all()) for ok in limits.respected(peak_values(seg, dt_s), slack).values())
