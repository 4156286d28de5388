"""Execute planned segments in the simulator: the only stage that steps physics in the cycle.

Every physics step the arm gets the sampled position *and* velocity targets of the plan (tracking a
sampled trajectory needs both); the gripper gets one command per segment (open to a width, or grip
with the configured force; a jaw gripper's one jaw likewise). Each step records what was commanded
and what happened: measured joint positions, the object's pose, the fingers' positions and forces,
which pads touch the object, and any unwanted contact (a robot link other than the pads touching
the table or the object); the TCP pose at the end of each segment. Time is the step count times the
physics step; wall-clock time is only measured, never used.

A guarded line (``until="contact"``) ends when what the fingers hold touches down: the vertical
load on the fingers (:meth:`~pipeline.robot.arm.Robot.finger_support_n`) falls below the load they
carried at the end of the last hold by ``motion.contact_load_fraction`` of the held object's weight
(the load less the fingers' own weight). The rest of the motion is then
planned from where the arm is (:data:`Tail`): a stop, the release and the retreat start there.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from ..frames import yaw_of
from ..robot.arm import Robot
from ..settings import MotionSettings
from ..sim.world import World
from .execution_log import ExecutionLog, LogRows, Phase, UnwantedContact
from .planning import Segment

LOWEST_POINT_RANGE_M = 1.0
"""Farthest the object's lowest point is measured from the table top; beyond, its box says."""


@dataclass(frozen=True)
class StopState:
    """Where the head of a run ended (the last commanded sample, and what was measured then).

    Attributes:
        q, qd, qdd: (dof,) commanded joint positions rad, velocities rad/s, accelerations rad/s^2.
        opening_m: measured pad gap, m.
        touched_down: a guarded line ended on sensing contact (its last commanded sample, ``q``, is
            where it touched), rather than running to its end.
        bumped: a descent ended on its open fingers being pushed off their opening (by more than
            ``motion.bump_gap_m``: they came down on the object).
        openings_m: (name, pad gap at its first step, at its last step) of each segment run so
            far, m: what the finger encoders saw (an object turning in the pads pushes them apart
            or lets them close).
        held_load_n: the weight the fingers carried (their vertical load less their own weight) at
            the end of the last segment that weighs it (:attr:`Segment.weighs`: the hold after the
            lift), N; None if nothing was held.
        load_n: their vertical load less their own weight at the end of the last segment that
            read it (:attr:`Segment.sense_load`), N; None if none has.
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    opening_m: float
    touched_down: bool
    openings_m: tuple[tuple[str, float, float], ...] = ()
    held_load_n: float | None = None
    load_n: float | None = None
    bumped: bool = False

    def opening_change_m(self, first: str, last: str) -> float | None:
        """The pad gap at the end of segment ``last`` less at the start of ``first``, m (None if
        either did not run)."""
        start = next((a for name, a, _ in self.openings_m if name == first), None)
        end = next((b for name, _, b in reversed(self.openings_m) if name == last), None)
        return None if start is None or end is None else end - start


@dataclass(frozen=True)
class Continuation:
    """What a :data:`Tail` plans: ``segments`` to run, then (from where they stop) ``then``."""

    segments: list[Segment]
    then: Tail | None = None


Tail = Callable[[StopState], "list[Segment] | Continuation"]
"""The segments to run after the head of a run, planned from where it stopped (a
:class:`Continuation` when more is planned from where those stop)."""


class Executor:
    """Steps ``world`` through segments with ``robot``, watching ``object_body`` and ``table_body``.

    The solver works hard only where it matters (:meth:`_solver`): while the fingers grip, touch,
    or come near the table or the object; an arm moving through free space needs few iterations.
    An object at rest that the robot does not touch sleeps (:meth:`_watch_rest`).

    ``motion`` says when a hold that ends early (:attr:`Segment.until`) is over: "gripped", both
    finger forces at least ``grip_force_fraction`` of the robot's grip force and the pad gap
    changed by less than ``grip_stall_m`` over the last ``grip_settle_steps`` steps; "opened", the
    pad gap within ``open_tolerance_m`` of the commanded opening.
    """

    def __init__(self, world: World, robot: Robot, object_body: int, table_body: int, motion: MotionSettings):
        self.world = world
        self.robot = robot
        self.object_body = object_body
        self.table_body = table_body
        self.gripped_force_n = motion.grip_force_fraction * robot.grip_force_n
        self.grip_stall_m = motion.grip_stall_m
        self.grip_settle_steps = motion.grip_settle_steps
        self.open_tolerance_m = motion.open_tolerance_m
        self.contact_load_fraction = motion.contact_load_fraction
        self.bump_gap_m = motion.bump_gap_m
        self.refresh_steps = motion.contact_refresh_steps
        self.refresh_deg = motion.contact_refresh_deg
        self._held = False  # between a grip and the next opening: the pads' contacts are looked at
        self._tare_n = robot.finger_weight_n  # the empty fingers' vertical load
        self._support_n: float | None = None  # the fingers' load at the end of the last segment that weighs
        self._mode: str | None = None  # the solver mode last set (None: not yet)
        light = world.dynamics_info(object_body).mass_kg < world.scene.light_object_mass_kg
        self._substeps = world.scene.light_object_substeps if light else 1
        self._free_margin, self._table_z = world.scene.solver_free_margin_m, world.table_top_z
        scene = world.scene
        self.sleep_speed_m_s, self.sleep_spin_rad_s = scene.sleep_speed_m_s, scene.sleep_spin_rad_s
        self.sleep_after_steps = scene.sleep_after_steps if scene.sleep_at_rest else 0
        self._still_steps = 0  # steps the object has been at rest and untouched
        self.pads = robot.pad_links  # the links whose contact with the object is a grip
        self._link_names = {i: name for name, i in robot.index.links.items()}

    def _lowest_z(self) -> float:
        """World z of the object's lowest point, m: the table top plus their closest distance (exact,
        as the collision detection sees it; a turned body's bounding box hangs centimetres lower
        than its lowest point), else its box's bottom (farther than :data:`LOWEST_POINT_RANGE_M`)."""
        gaps = self.world.closest_distances(self.object_body, self.table_body, LOWEST_POINT_RANGE_M)
        return self._table_z + float(gaps.min()) if gaps.size else float(self.world.aabb(self.object_body)[0][2])

    def _refresh_contacts(self) -> None:
        """The pads' contacts with the held object found afresh when two push along lines more than
        ``motion.contact_refresh_deg`` apart (:meth:`World.forget_contacts`: cached normals go stale
        once the hand turns with the object). Only then: fresh contacts lose those the grip gathered."""
        w, args = self.world, (self.object_body, self.robot.body, self.pads)
        if w.contact_spread_deg(*args) > self.refresh_deg:
            w.forget_contacts(*args)

    def _gripper(self, seg: Segment) -> None:
        if seg.gripper_opening_m is None:
            self.robot.grip()
        else:
            self.robot.set_opening(seg.gripper_opening_m, seg.gripper_speed_m_s)

    def _clear(self) -> bool:
        """Whether the hand and fingers are more than ``scene.solver_free_margin_m`` from the table
        top and from the object's box (after the last step; boxes, so conservative)."""
        margin = self._free_margin
        lo, hi = self.robot.gripper_aabb()
        if lo[2] < self._table_z + margin:
            return False
        olo, ohi = self.world.aabb(self.object_body)
        return (
            lo[0] > ohi[0] + margin
            or hi[0] < olo[0] - margin
            or lo[1] > ohi[1] + margin
            or hi[1] < olo[1] - margin
            or lo[2] > ohi[2] + margin
            or hi[2] < olo[2] - margin
        )

    def _solver(self, mode: str) -> None:
        """Solver effort for the next step, set only when ``mode`` changes:

        * ``"free"``: fingers position-controlled, no robot link touching anything, the object
          asleep (:meth:`_asleep`) and the gripper clear of table and object (:meth:`_clear`):
          ``scene.solver_iterations_free`` and ``solver_residual_threshold_free``;
        * ``"holding"``: the fingers squeeze after the close: ``scene.solver_iterations`` and
          ``solver_residual_threshold_holding``;
        * ``"full"``: anything else (closing, touching, near): ``scene.solver_iterations`` and
          ``solver_residual_threshold``.

        An object lighter than ``scene.light_object_mass_kg`` gets ``scene.light_object_substeps``
        solver sub-steps per step outside free space: at 240 Hz two 20 N pads on a few grams kick it
        out of the grip (the weight's impulse per step is 1e-4 N s, the solver's holding residual).
        """
        if mode != self._mode:
            scene = self.world.scene
            iterations, residual = {
                "free": (scene.solver_iterations_free, scene.solver_residual_threshold_free),
                "holding": (scene.solver_iterations_holding, scene.solver_residual_threshold_holding),
                "full": (scene.solver_iterations, scene.solver_residual_threshold),
            }[mode]
            self.world.set_solver(iterations, residual, 1 if mode == "free" else self._substeps)
            self._mode = mode

    def _mode_for(self, seg: Segment, touching: set[tuple[int, int]]) -> str:
        """The solver mode (:meth:`_solver`) of the next step of ``seg``."""
        if seg.gripper_opening_m is None:
            return "full" if seg.until == "gripped" else "holding"
        return "free" if not touching and self._asleep() and self._clear() else "full"

    def _asleep(self) -> bool:
        """Whether the object sleeps (put to sleep by :meth:`_watch_rest` and untouched since). The
        cheap solver of free space is only for then: it leaves resting contacts rocking."""
        return 0 < self.sleep_after_steps <= self._still_steps

    def _watch_rest(self, touched: bool) -> None:
        """Put the object to sleep (:meth:`World.put_to_sleep`) once it has been untouched by the
        robot and slower than ``scene.sleep_speed_m_s`` / ``sleep_spin_rad_s`` for
        ``scene.sleep_after_steps`` steps; the robot's next touch wakes it."""
        if not self.sleep_after_steps:
            return
        if touched:
            self._still_steps = 0
            return
        if self._still_steps >= self.sleep_after_steps:
            return  # asleep since, and untouched: nothing can have moved it
        if not self.world.slower_than(self.object_body, self.sleep_speed_m_s, self.sleep_spin_rad_s):
            self._still_steps = 0
            return
        self._still_steps += 1
        if self._still_steps == self.sleep_after_steps:
            self.world.put_to_sleep(self.object_body)

    def _ended(self, seg: Segment, finger_q: np.ndarray, effort: np.ndarray) -> bool:
        """Whether a hold with ``seg.until`` is over, from its (steps, 2) finger positions and efforts."""
        if seg.until == "gripped":
            return self._gripped(finger_q, effort)
        if seg.until == "contact":
            return self._touched_down()
        assert seg.gripper_opening_m is not None  # "opened" or "bumped": against the commanded gap
        gap = float(self.robot.gripper.opening_from(finger_q[-1]))
        target = min(seg.gripper_opening_m, self.robot.gripper.max_opening_m)
        if seg.until == "bumped":
            return abs(gap - target) > self.bump_gap_m
        return abs(gap - target) <= self.open_tolerance_m

    def _touched_down(self) -> bool:
        """Whether the fingers' vertical load has dropped by ``motion.contact_load_fraction`` of the
        held object's weight (module notes; without a held load, of the fingers' own weight)."""
        support = self.robot.finger_support_n()
        held = self._support_n if self._support_n is not None else self._tare_n
        return support < held - self.contact_load_fraction * max(held - self._tare_n, self._tare_n)

    def _gripped(self, finger_q: np.ndarray, effort: np.ndarray) -> bool:
        """Whether the fingers, logged over this segment so far as (steps, 2) positions and motor
        efforts, have stopped with their full force (see the class docstring)."""
        k = self.grip_settle_steps
        if len(finger_q) <= k or (-effort[-1]).min() < self.gripped_force_n:
            return False
        gap = self.robot.gripper.opening_from(finger_q[-k - 1 :])
        return bool(np.ptp(gap) < self.grip_stall_m)

    def run(
        self, segments: list[Segment], on_step: Callable[[int], None] | None = None, tail: Tail | None = None
    ) -> ExecutionLog:
        """Execute ``segments`` back to back, then the segments ``tail`` plans from where they
        stopped (:class:`StopState`); ``on_step(i)`` is called after step i (e.g. video)."""
        t0 = time.perf_counter()
        world, robot, obj_body = self.world, self.robot, self.object_body
        self._support_n = None
        robot.set_coupled(False)  # each finger stops where it meets the object; coupled once it is held
        rows = LogRows(sum(len(s.t_s) for s in segments), robot.n_arm, len(robot.fingers))
        executed: list[Segment] = []
        phases: list[Phase] = []
        unwanted: list[UnwantedContact] = []
        seen: set[tuple[str, int, str]] = set()
        tcp_end, tcp_yaw, min_z_end = [], [], []
        i = 0
        touchdown: int | None = None
        load_n: float | None = None
        bumped = False

        def stopped() -> StopState:
            last = max(i - 1, 0)
            gaps = robot.gripper.opening_from(rows.finger_q[: max(i, 1)])
            return StopState(
                rows.q_cmd[last].copy(),
                rows.qd_cmd[last].copy(),
                rows.qdd_cmd[last].copy(),
                robot.opening_m(),
                touchdown is not None,
                tuple((ph.name, float(gaps[ph.start]), float(gaps[ph.end - 1])) for ph in phases if ph.end > ph.start),
                None if self._support_n is None else self._support_n - self._tare_n,
                load_n,
                bumped,
            )

        for seg in _then(segments, tail, stopped):
            self._gripper(seg)
            start, m = i, len(seg.t_s)
            rows.ensure(start + m)
            rows.q_cmd[start : start + m], rows.qd_cmd[start : start + m] = seg.q, seg.qd
            rows.qdd_cmd[start : start + m] = seg.qdd  # the commands, logged as given
            touching: set[tuple[int, int]] = robot.touching()
            q_meas, finger_q, effort, obj, quat, pads = (
                rows.q_meas,
                rows.finger_q,
                rows.effort,
                rows.obj,
                rows.quat,
                rows.pads,
            )  # the arrays of this segment's rows, bound once for the per-step loop
            carries = seg.weighs and seg.gripper_opening_m is None
            # The load sensors only for the steps whose load is read: all of a guarded set-down,
            # the last step of the hold that follows the lift (at rest, clear of everything: the end
            # of the transport may lean on a bin's wall).
            sense_from = 0 if seg.until == "contact" else m - 1 if carries or seg.sense_load else m
            for k in range(m):
                if self._held and self.refresh_steps and k % self.refresh_steps == 0:
                    self._refresh_contacts()
                robot.hold_arm(seg.q[k], seg.qd[k])
                robot.set_load_sensing(k >= sense_from)
                self._solver(self._mode_for(seg, touching))
                world.step()
                q_meas[i], finger_q[i], effort[i] = robot.step_states()
                obj[i], quat[i] = world.position_quat(obj_body)
                touching = robot.touching()
                self._watch_rest(any(other == obj_body for _, other in touching))
                for link, other in touching:
                    if other == obj_body and link in self.pads:
                        pads[i, self.pads.index(link)] = True
                    elif other in (obj_body, self.table_body) and link not in self.pads:
                        what = "object" if other == obj_body else "table"
                        key = (seg.name, link, what)
                        if key not in seen:
                            seen.add(key)
                            unwanted.append(
                                UnwantedContact(
                                    seg.name,
                                    (i + 1) * self.world.time_step_s,
                                    self._link_names.get(link, str(link)),
                                    what,
                                )
                            )
                if on_step is not None:
                    on_step(i)
                i += 1
                if seg.until is not None and self._ended(seg, finger_q[start:i], effort[start:i]):
                    if seg.until == "contact":
                        touchdown = i - 1
                    bumped = bumped or seg.until == "bumped"
                    break
            if carries:
                self._support_n = robot.finger_support_n()  # a hold while gripping ends at rest: the held load
            if seg.sense_load:
                load_n = robot.finger_support_n() - self._tare_n
            robot.set_load_sensing(False)
            if seg.until == "gripped":
                robot.set_coupled(True)  # held: the pair moves as one (no slide under side loads)
                self._held = True
            if seg.until == "opened":
                robot.set_coupled(False)  # let go: the retreat and the way home need no coupling
                self._held = False
            executed.append(seg if i - start == m else _cut(seg, i - start))
            phases.append(Phase(seg.name, seg.kind, start, i))
            T_tcp = robot.tcp_pose()
            tcp_end.append(T_tcp[:3, 3])
            tcp_yaw.append(yaw_of(T_tcp))
            min_z_end.append(self._lowest_z())
        dt = world.time_step_s
        r = rows.first(i)  # a segment that ended early leaves rows unused
        return ExecutionLog(
            dt_s=dt,
            t_s=np.arange(1, i + 1) * dt,
            q_cmd=r.q_cmd,
            qd_cmd=r.qd_cmd,
            qdd_cmd=r.qdd_cmd,
            q_meas=r.q_meas,
            obj_pos=r.obj,
            obj_quat=r.quat,
            opening_m=robot.gripper.opening_from(r.finger_q),
            finger_force_n=-r.effort,
            pads_on_object=r.pads,
            phases=tuple(phases),
            tcp_pos_end=np.array(tcp_end),
            tcp_yaw_end=np.array(tcp_yaw),
            obj_min_z_end=np.array(min_z_end),
            unwanted=tuple(unwanted),
            segments=tuple(executed),
            touchdown_index=touchdown,
            held_load_n=None if self._support_n is None else self._support_n - self._tare_n,
            wall_s=time.perf_counter() - t0,
        )


def _then(segments: list[Segment], tail: Tail | None, stopped: Callable[[], StopState]) -> Iterator[Segment]:
    """``segments``, then (once they are done) what ``tail`` plans from ``stopped()``, and so on
    while a tail plans a :class:`Continuation`."""
    yield from segments
    while tail is not None:
        planned = tail(stopped())
        if isinstance(planned, Continuation):
            yield from planned.segments
            tail = planned.then
        else:
            yield from planned
            tail = None


def _cut(seg: Segment, n: int) -> Segment:
    """The first ``n`` samples of ``seg`` (a segment that ended early)."""
    return dataclasses.replace(seg, t_s=seg.t_s[:n], q=seg.q[:n], qd=seg.qd[:n], qdd=seg.qdd[:n])
