"""Jerk-limited motion with ruckig (Community version, offline state-to-state only).

Two kinds of segment, both sampled at the control period ``dt_s`` (the physics step):

* :func:`joint_move` — joint space, all joints time-synchronised: ruckig gives position, velocity
  and acceleration at every sample, exactly within the limits.
* :func:`cartesian_line` — a straight TCP line: ruckig plans (x, y, z, yaw) with *phase*
  synchronisation, which keeps every axis on the same normalised profile and so makes the path a
  straight segment. Inverse kinematics solves evenly spaced knots along it (warm-started from the
  previous one); a cubic spline through them in the path parameter gives every control sample,
  whose TCP is checked by forward kinematics against the line (:class:`PathSolver`); joint velocity,
  acceleration and jerk come from finite differences. If a joint would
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
from ..frames import make_T, rot_z, yaw_of
from .spline import not_a_knot

IKSolver = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""``ik(T_world_tcp, q_seed) -> q`` (rad); raises :class:`PlanningError` when unreachable."""


class PlanningError(PipelineError):
    """No motion satisfies the limits (or the target is out of reach). Not a user input error."""

    exit_code = 1


LIMIT_KINDS = ("velocity", "acceleration", "jerk")
"""What :class:`Limits` bound, in this order (the keys of :func:`peak_values`)."""

UNTIL = (None, "gripped", "opened", "contact", "bumped")
"""How a segment may end early (:attr:`Segment.until`)."""
HOLD_UNTIL = UNTIL[:3]
"""How a hold (:func:`hold`) may end early; "contact" ends a guarded line."""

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
        until: a segment that ends early (:class:`~pipeline.motion.execution.Executor`), its
            duration then the longest wait: "gripped" once the fingers have stopped on the object
            with their full force, "opened" once the pads are at ``gripper_opening_m`` (holds),
            "contact" once what the fingers hold touches down (a guarded move, which then ends
            moving: :func:`joint_move_from` stops it), "bumped" once the open fingers are pushed off
            their opening (a descent onto an object); None runs the whole segment.
        gripper_speed_m_s: fastest each finger moves to ``gripper_opening_m``, m/s (None: as fast
            as the finger motors go).
        sense_load: read the fingers' vertical load on its last step (the release check: has the
            object left the fingers), :attr:`~pipeline.motion.execution.StopState.load_n`.
        weighs: a hold while gripping whose last step weighs what the fingers carry (the hold
            after the lift: at rest and clear of everything), the guarded set-down's reference.
    """

    name: str
    kind: str
    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    gripper_opening_m: float | None
    until: str | None = None
    gripper_speed_m_s: float | None = None
    sense_load: bool = False
    weighs: bool = False

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1])

    def jerk(self, dt_s: float) -> np.ndarray:
        """(N, dof) joint jerk by finite differences of ``qdd``, rad/s^3 (first sample 0)."""
        j = np.zeros_like(self.qdd)
        j[1:] = np.diff(self.qdd, axis=0) / dt_s
        return j


def _ruckig(
    start: np.ndarray,
    goal: np.ndarray,
    limits: Limits,
    sync: Synchronization,
    velocity: np.ndarray | None = None,
    acceleration: np.ndarray | None = None,
) -> Trajectory:
    dof = len(start)
    inp = InputParameter(dof)
    inp.current_position = list(map(float, start))
    inp.target_position = list(map(float, goal))
    inp.current_velocity = [0.0] * dof if velocity is None else list(map(float, velocity))
    inp.current_acceleration = [0.0] * dof if acceleration is None else list(map(float, acceleration))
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


def joint_move_from(
    name: str,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    q_goal: np.ndarray,
    limits: Limits,
    dt_s: float,
    gripper_opening_m: float | None,
) -> Segment:
    """Time-synchronised, jerk-limited joint motion from a *moving* state (q, qd, qdd: (dof,) rad,
    rad/s, rad/s^2) to rest at ``q_goal``: a guarded move that touched down at speed stops and comes
    back to where it touched, in one profile. The samples start one control period after the given
    state (that one was commanded already)."""
    traj = _ruckig(np.asarray(q), np.asarray(q_goal), limits, Synchronization.Time, np.asarray(qd), np.asarray(qdd))
    t = dt_s * np.arange(1, max(1, math.ceil(traj.duration / dt_s - 1e-9)) + 1)
    pos, vel, acc = _sample(traj, np.minimum(t, traj.duration))
    return Segment(name, "joint", t, pos, vel, acc, gripper_opening_m)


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


def hold(
    name: str,
    q: np.ndarray,
    duration_s: float,
    dt_s: float,
    gripper_opening_m: float | None,
    until: str | None = None,
    gripper_speed_m_s: float | None = None,
) -> Segment:
    """Stand still at ``q`` for ``duration_s`` (with ``until``: at most that long, see :class:`Segment`)."""
    if until not in HOLD_UNTIL:
        raise ValueError(f"until={until!r}: expected one of {HOLD_UNTIL}")
    t = _sample_times(duration_s, dt_s)
    qs = np.repeat(np.asarray(q, dtype=float)[None], len(t), axis=0)
    return Segment(
        name, "joint", t, qs, np.zeros_like(qs), np.zeros_like(qs), gripper_opening_m, until, gripper_speed_m_s
    )


def pose_xyzyaw(T_world_tcp: np.ndarray) -> np.ndarray:
    """(x, y, z, yaw) of a TCP pose whose tool axis points straight down (yaw about world z)."""
    return np.array([*T_world_tcp[:3, 3], yaw_of(T_world_tcp)])


def _pose(xyzyaw: np.ndarray, R_down: np.ndarray) -> np.ndarray:
    return make_T(rot_z(float(xyzyaw[3])) @ R_down, xyzyaw[:3])


@dataclass(frozen=True)
class PathSolver:
    """How a straight TCP line becomes joint positions: IK at knots, a cubic spline between them.

    Attributes:
        ik: inverse kinematics of one knot, warm-started from the previous one (:data:`IKSolver`).
        fk: ``fk(q) -> T_world_tcp`` (4 x 4), to check the spline at every control sample.
        knot_spacing_m, knot_spacing_rad: knots at most this far apart along the line (m) and in
            yaw (rad) (``motion.path_knot_spacing_m`` / ``path_knot_spacing_deg``).
        max_deviation_m, max_deviation_rad: every control sample's TCP within this of the straight
            line (``motion.path_max_deviation_m`` / ``path_max_deviation_deg``); else the knots are
            halved in spacing, at most ``max_refinements`` times.
    """

    ik: IKSolver
    fk: Callable[[np.ndarray], np.ndarray]
    knot_spacing_m: float
    knot_spacing_rad: float
    max_deviation_m: float
    max_deviation_rad: float
    max_refinements: int = 4


def _rotation_angles(R: np.ndarray) -> np.ndarray:
    """(N,) angles of rotation matrices ``R`` (N, 3, 3), rad: atan2 of the skew and symmetric
    parts (accurate near 0, unlike acos of the trace)."""
    skew = np.stack((R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]), axis=1)
    trace = R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2]
    return np.arctan2(np.linalg.norm(skew, axis=1) / 2.0, (trace - 1.0) / 2.0)


def _line_joints(
    xs: np.ndarray, start: np.ndarray, goal: np.ndarray, q_start: np.ndarray, R_down: np.ndarray, path: PathSolver
) -> np.ndarray:
    """(N, dof) joints along the sampled line ``xs`` (N, 4): IK at evenly spaced knots (the first is
    ``q_start``), a not-a-knot cubic spline through them in the path parameter, checked by FK."""
    delta = goal - start
    spans = np.abs(delta) / np.array([path.knot_spacing_m] * 3 + [path.knot_spacing_rad])
    axis = int(np.argmax(spans))
    if spans[axis] == 0.0:  # no motion: stand still
        return np.repeat(np.asarray(q_start, dtype=float)[None], len(xs), axis=0)
    s = np.clip((xs[:, axis] - start[axis]) / delta[axis], 0.0, 1.0)  # phase sync: one profile for all axes
    n_knots = max(2, math.ceil(float(spans[axis]) - 1e-9)) + 1
    for _ in range(path.max_refinements + 1):
        s_knots = np.linspace(0.0, 1.0, n_knots)
        q_knots = np.empty((n_knots, len(q_start)))
        q_knots[0] = seed = np.asarray(q_start, dtype=float)
        for k in range(1, n_knots):
            # Warm start from the previous knot, not an extrapolation: that could overshoot a joint
            # limit and jump branches near the reach limit.
            seed = q_knots[k] = path.ik(_pose(start + s_knots[k] * delta, R_down), seed)
        q = not_a_knot(s_knots, q_knots, s) if n_knots > 2 else q_knots[0] + np.outer(s, q_knots[1] - q_knots[0])
        dev_m, dev_rad = _deviation(q, xs, R_down, path.fk)
        if dev_m <= path.max_deviation_m and dev_rad <= path.max_deviation_rad:
            return q
        n_knots = 2 * n_knots - 1
    raise PlanningError(
        f"the joint path leaves the straight line by {dev_m * 1e3:.3f} mm / {math.degrees(dev_rad):.3f} deg "
        f"even with knots every {1e3 * path.knot_spacing_m / 2**path.max_refinements:.2f} mm"
    )


def _deviation(
    q: np.ndarray, xs: np.ndarray, R_down: np.ndarray, fk: Callable[[np.ndarray], np.ndarray]
) -> tuple[float, float]:
    """Largest TCP position (m) and rotation (rad) error of joints ``q`` (N, dof) from the sampled
    line ``xs`` (N, 4: x, y, z, yaw; the tool at ``rot_z(yaw) @ R_down``)."""
    T = np.array([fk(qi) for qi in q])  # (N, 4, 4)
    dev_m = float(np.linalg.norm(T[:, :3, 3] - xs[:, :3], axis=1).max())
    c, s = np.cos(xs[:, 3]), np.sin(xs[:, 3])
    Rz = np.zeros((len(xs), 3, 3))
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -s, s, c, 1.0
    R_target = Rz @ R_down
    R_err = np.swapaxes(T[:, :3, :3], 1, 2) @ R_target
    return dev_m, float(_rotation_angles(R_err).max())


def cartesian_line(
    name: str,
    T_start: np.ndarray,
    T_goal: np.ndarray,
    q_start: np.ndarray,
    path: PathSolver,
    cart_limits: Limits,
    joint_limits: Limits,
    dt_s: float,
    gripper_opening_m: float | None,
    *,
    replan_scale: float,
    max_replans: int,
    until: str | None = None,
) -> Segment:
    """A straight TCP line from ``T_start`` to ``T_goal`` (tool pointing down, yaw may change).

    Args:
        T_start, T_goal: 4 x 4 world poses of the TCP; their rotations differ only by a yaw about z.
        q_start: joint positions at ``T_start``, rad (the first knot, and the IK seed).
        path: how the line becomes joints (:class:`PathSolver`).
        cart_limits: limits on (x, y, z, yaw): m/s, m/s^2, m/s^3 and rad/s, rad/s^2, rad/s^3.
        joint_limits: the joint limits the result must respect.
        replan_scale: when a joint would exceed ``joint_limits``, the line is planned again with
            ``cart_limits.scaled(replan_scale)`` (``motion.replan_speed_scale``) ...
        max_replans: ... at most this often (``motion.max_replans``), then PlanningError.
        until: "contact" for a guarded line, "bumped" for a descent that stops on the fingers
            being pushed (:class:`Segment`), else None.
    """
    start, goal = pose_xyzyaw(T_start), pose_xyzyaw(T_goal)
    goal[3] = start[3] + math.remainder(goal[3] - start[3], 2 * math.pi)
    R_down = rot_z(-start[3]) @ T_start[:3, :3]  # the tool's orientation with the yaw taken out
    limits = cart_limits
    for _ in range(max_replans + 1):
        traj = _ruckig(start, goal, limits, Synchronization.Phase)
        t = _sample_times(traj.duration, dt_s)
        xs, _, _ = _sample(traj, t)
        q = _line_joints(xs, start, goal, q_start, R_down, path)
        qd = np.asarray(np.gradient(q, dt_s, axis=0))  # one axis: one array (the stubs say a tuple)
        qdd = np.asarray(np.gradient(qd, dt_s, axis=0))
        qd[0] = qd[-1] = 0.0
        qdd[0] = qdd[-1] = 0.0
        seg = Segment(name, "cartesian", t, q, qd, qdd, gripper_opening_m, until)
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
