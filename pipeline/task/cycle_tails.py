"""The parts of the cycle planned as the executor reaches them, from where the arm then is.

:func:`pipeline.task.cycle_plan.plan_cycle` plans the head of the cycle (home to the hold after the
lift) and hands the executor a :data:`~pipeline.motion.execution.Tail` for the rest. Each tail reads
what the fingers sensed (:class:`~pipeline.motion.execution.StopState`), records the verdict in its
check (:mod:`.in_hand`) and plans on:

0. after the descent: on to the close and the lift, or, the open fingers having come down on the
   object, back up and home (:meth:`Tails.judge_descent`);
1. after the turn at the lift and the hold: on to the transport, or, the object having turned in
   the pads, back down where it was lifted and let go (:meth:`Tails.judge_turn`);
2. after the transport: on to the place and the guarded set-down, or, the pads having closed on
   nothing or dropped it, home (:meth:`Tails.judge_carry`);
3. after the set-down: back to where it touched, the release, a short rise and the release check
   (:meth:`Tails.release`); still held, back down, open wide, shake and check again; then the
   retreat and home (:meth:`Tails._judge_release`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..frames import make_T, rot_z
from ..motion import planning
from ..motion.execution import Continuation, StopState, Tail
from ..motion.planning import Limits, Segment
from ..robot.arm import Robot
from ..robot.kinematics import Kinematics
from ..settings import MotionSettings
from .in_hand import CarryCheck, DescentCheck, ReleaseCheck, TurnCheck


def raised(T: np.ndarray, dz: float) -> np.ndarray:
    """``T`` moved ``dz`` metres up the world z axis."""
    out = T.copy()
    out[2, 3] += dz
    return out


@dataclass(frozen=True)
class Mover:
    """The moves of one plan, bound to its robot, kinematics and limits.

    Attributes:
        robot, kinematics: the arm and its FK/IK (lines are solved knot by knot on it).
        motion: the motion settings (speeds, heights, the release).
        allowed: joint limits every move respects; cart: (x, y, z, yaw) limits of straight lines.
        path: the straight lines' IK path solver.
    """

    robot: Robot
    kinematics: Kinematics
    motion: MotionSettings
    allowed: Limits
    cart: Limits
    path: planning.PathSolver

    @property
    def dt(self) -> float:
        return self.robot.world.time_step_s

    @property
    def slow(self) -> Limits:
        """The guarded set-down's limits: ``motion.set_down_speed_m_s``, the line's yaw speed."""
        c = self.cart
        return Limits(np.array([self.motion.set_down_speed_m_s] * 3 + [float(c.velocity[3])]), c.acceleration, c.jerk)

    def line(
        self,
        name: str,
        T0: np.ndarray,
        T1: np.ndarray,
        q0: np.ndarray,
        gripper: float | None,
        limits: Limits | None = None,
        until: str | None = None,
    ) -> Segment:
        """A straight TCP line from ``T0`` (joints ``q0``) to ``T1``, the gripper held at ``gripper``."""
        m = self.motion
        return planning.cartesian_line(
            name,
            T0,
            T1,
            q0,
            self.path,
            self.cart if limits is None else limits,
            self.allowed,
            self.dt,
            gripper,
            replan_scale=m.replan_speed_scale,
            max_replans=m.max_replans,
            until=until,
        )

    def joint(self, name: str, q0: np.ndarray, q1: np.ndarray, gripper: float | None) -> Segment:
        """A ruckig joint move from rest at ``q0`` to rest at ``q1``."""
        return planning.joint_move(name, q0, q1, self.allowed, self.dt, gripper)

    def guarded_down(self, name: str, T_from: np.ndarray, T_touch: np.ndarray, q_from: np.ndarray) -> list[Segment]:
        """Down to ``motion.place_approach_m`` above ``T_touch``, then the guarded line at the
        set-down speed, at most ``place_overtravel_m`` lower, ending on the sensed touch-down."""
        m = self.motion
        T_approach = raised(T_touch, m.place_approach_m)
        down = [self.line(name, T_from, T_approach, q_from, None)]
        low = raised(T_touch, -m.place_overtravel_m)
        down.append(self.line("set_down", T_approach, low, down[-1].q[-1], None, self.slow, until="contact"))
        return down


class Tails:
    """The tails of one cycle (module notes) and the checks they fill in.

    Args:
        mover: the plan's moves.
        T_grasp: (4, 4) the grasp's TCP pose (the set-back returns there, the tool as turned).
        turn_rad: the place turn made at the lift (0: none).
        to_grip: the close, the lift, the turn and the hold (and without a turn, the transport);
            to_carry: the transport's segments; to_place: the place and the guarded set-down.
        descent, turn, carry, release: the checks, filled in as the executor reaches them.
        approach: the pre-grasp the descent started from ((4, 4) TCP pose) and the opening it came
            down with, m: a bumped descent rises back there at that opening.
    """

    def __init__(
        self,
        mover: Mover,
        T_grasp: np.ndarray,
        turn_rad: float,
        to_grip: list[Segment],
        to_carry: list[Segment],
        to_place: list[Segment],
        checks: tuple[DescentCheck, TurnCheck | None, CarryCheck, ReleaseCheck],
        approach: tuple[np.ndarray, float],
    ):
        self.mover, self.T_grasp, self.turn_rad = mover, T_grasp, turn_rad
        self.to_grip, self.to_carry, self.to_place = to_grip, to_carry, to_place
        self.descent, self.turn, self.carry, self.release_check = checks
        self.T_pre, self.open_m = approach
        self.home = mover.robot.spec.home_rad
        self.wide = mover.robot.gripper.max_opening_m

    def judge_descent(self, stop: StopState) -> Continuation:
        """After the descent: on to the close, or (the open fingers came down on it) up and home."""
        if self.descent.judge(stop.opening_change_m("descend", "descend"), stop.bumped):
            mv = self.mover
            up = mv.line("back_up", mv.kinematics.fk(stop.q), self.T_pre, stop.q, self.open_m)
            return Continuation([up, mv.joint("home", up.q[-1], self.home, self.wide)])
        return Continuation(self.to_grip, self.judge_turn if self.turn is not None else self.judge_carry)

    def judge_turn(self, stop: StopState) -> Continuation:
        """After the turn at the lift and the hold: on, or back down where it was lifted."""
        assert self.turn is not None
        if self.turn.judge(stop.opening_change_m("turn", "hold")):
            R = rot_z(self.turn_rad) @ self.T_grasp[:3, :3]
            T_back = make_T(R, self.T_grasp[:3, 3])
            back = self.mover.guarded_down("set_back", self.mover.kinematics.fk(stop.q), T_back, stop.q)
            return Continuation(back, self.release)
        return Continuation(self.to_carry, self.judge_carry)

    def judge_carry(self, stop: StopState) -> Continuation:
        """After the transport: on to the place, or (dropped on the way) home."""
        gap_change = stop.opening_change_m("transport", self.to_carry[-1].name)
        if self.carry.judge(gap_change, stop.opening_m, stop.load_n, stop.held_load_n):
            return Continuation([self.mover.joint("home", stop.q, self.home, self.wide)])
        return Continuation(self.to_place, self.release)

    def release(self, stop: StopState) -> Continuation:
        """After a set-down: back to where it touched, open by ``motion.release_clearance_m`` a
        side, rise ``release_check_m`` at that gap and check (:class:`~.in_hand.ReleaseCheck`)."""
        mv, m = self.mover, self.mover.motion
        out = []
        q_stop = stop.q
        if stop.touched_down:  # stop and come back to where it touched: resting, not pressed down
            out.append(planning.joint_move_from("stop", stop.q, stop.qd, stop.qdd, stop.q, mv.allowed, mv.dt, None))
            q_stop = out[-1].q[-1]
        release_m = min(stop.opening_m + 2.0 * m.release_clearance_m, self.wide)
        out.append(
            planning.hold(
                "release",
                q_stop,
                m.release_max_s,
                mv.dt,
                release_m,
                until="opened",
                gripper_speed_m_s=m.release_speed_m_s,
            )
        )
        T_stop = mv.kinematics.fk(q_stop)
        out.append(self._leave(T_stop, q_stop, release_m))
        return Continuation(out, self._judge_release(T_stop, release_m))

    def _leave(self, T_from: np.ndarray, q_from: np.ndarray, opening_m: float) -> Segment:
        """The retreat's first ``motion.release_check_m`` at ``opening_m``, the load read at its end."""
        m = self.mover.motion
        up = self.mover.line("leave", T_from, raised(T_from, m.release_check_m), q_from, opening_m)
        return dataclasses.replace(up, gripper_speed_m_s=m.release_speed_m_s, sense_load=True)

    def _judge_release(self, T_stop: np.ndarray, opening_m: float) -> Tail:
        mv, m, check = self.mover, self.mover.motion, self.release_check

        def judged(stop: StopState) -> Continuation:
            if check.still_held(stop.load_n, stop.held_load_n) and len(check.loads_n) <= check.retries:
                # Back down, open wide, shake about the tool axis, then rise and read the load again.
                free = [mv.line("free", mv.kinematics.fk(stop.q), T_stop, stop.q, self.wide)]
                free.append(planning.hold("open", free[-1].q[-1], m.release_max_s, mv.dt, self.wide, until="opened"))
                shake = math.radians(m.release_shake_deg)
                for k, angle in enumerate((shake, -shake, 0.0)):
                    T_to = make_T(rot_z(angle) @ T_stop[:3, :3], T_stop[:3, 3])
                    free.append(
                        mv.line(f"shake_{k}", mv.kinematics.fk(free[-1].q[-1]), T_to, free[-1].q[-1], self.wide)
                    )
                free.append(self._leave(T_stop, free[-1].q[-1], self.wide))
                return Continuation(free, self._judge_release(T_stop, self.wide))
            # Up the way the pads came down (the release's gap is within the approach's), and only
            # then wide: fingers opening among the object's parts push it (a blob's arm over a pad).
            T_at = mv.kinematics.fk(stop.q)
            out = [mv.line("retreat", T_at, raised(T_at, m.retreat_height_m - m.release_check_m), stop.q, opening_m)]
            out.append(mv.joint("home", out[-1].q[-1], self.home, self.wide))
            return Continuation(out)

        return judged


__all__ = ["Mover", "Tails", "raised"]
