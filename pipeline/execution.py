"""Execute planned segments in the simulator: the only stage that steps physics in the cycle.

Every physics step the arm gets the sampled position *and* velocity targets of the plan (tracking a
sampled trajectory needs both); the gripper gets one command per segment (open to a width, or grip
with the configured force). Each step records what was commanded and what happened: measured joint
positions, TCP, object pose, finger forces and contacts, and any unwanted contact — a robot link
other than the finger pads touching the table or the object. Time is the step count times the
physics step; wall-clock time is only measured, never used.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .planning import Segment
from .robot import Robot
from .world import World


@dataclass(frozen=True)
class Phase:
    """A segment as executed: log samples ``start`` (inclusive) to ``end`` (exclusive)."""

    name: str
    kind: str
    start: int
    end: int


@dataclass(frozen=True)
class UnwantedContact:
    """A robot link other than a finger pad touching the table or the object."""

    phase: str
    t_s: float
    robot_link: str
    other: str  # "table" | "object"


@dataclass(frozen=True)
class ExecutionLog:
    """What happened, one row per physics step (arrays of shape (N, ...)).

    Attributes:
        dt_s: physics step, s. t_s: (N,) simulated time from the start of execution, s.
        q_cmd, qd_cmd, qdd_cmd: (N, n_arm) commanded joint positions, velocities, accelerations.
        q_meas: (N, n_arm) measured joint positions after the step, rad.
        tcp_pos: (N, 3) measured TCP position, world, m.
        obj_pos: (N, 3) object centroid, world, m. obj_quat: (N, 4) its orientation, xyzw.
        obj_min_z: (N,) lowest point of the object's bounding box, world z, m.
        opening_m: (N,) measured pad gap, m. finger_force_n: (N, 2) finger motor forces, N.
        pads_on_object: (N, 2) whether each finger pad touches the object.
        phases: the executed segments, in order.
        unwanted: the first unwanted contact of each (phase, link, other) triple.
        wall_s: wall time spent executing, s.
    """

    dt_s: float
    t_s: np.ndarray
    q_cmd: np.ndarray
    qd_cmd: np.ndarray
    qdd_cmd: np.ndarray
    q_meas: np.ndarray
    tcp_pos: np.ndarray
    obj_pos: np.ndarray
    obj_quat: np.ndarray
    obj_min_z: np.ndarray
    opening_m: np.ndarray
    finger_force_n: np.ndarray
    pads_on_object: np.ndarray
    phases: tuple[Phase, ...]
    unwanted: tuple[UnwantedContact, ...] = field(default=())
    wall_s: float = 0.0

    def phase(self, name: str) -> Phase:
        """The executed phase called ``name`` (KeyError if absent)."""
        for p in self.phases:
            if p.name == name:
                return p
        raise KeyError(name)

    def last_index(self, name: str) -> int:
        """Log row of the last step of phase ``name``."""
        return self.phase(name).end - 1


class Executor:
    """Steps ``world`` through segments with ``robot``, watching ``object_body`` and ``table_body``."""

    def __init__(self, world: World, robot: Robot, object_body: int, table_body: int):
        self.world = world
        self.robot = robot
        self.object_body = object_body
        self.table_body = table_body
        self.pads = tuple(robot.fingers)  # a PyBullet joint index is its child link's index
        self._link_names = {i: name for name, i in robot.index.links.items()}

    def _gripper(self, seg: Segment) -> None:
        if seg.gripper_opening_m is None:
            self.robot.grip()
        else:
            self.robot.set_opening(seg.gripper_opening_m)

    def run(self, segments: list[Segment], on_step: Callable[[int], None] | None = None) -> ExecutionLog:
        """Execute ``segments`` back to back; ``on_step(i)`` is called after step i (e.g. video)."""
        t0 = time.perf_counter()
        b = self.world.bullet
        n = sum(len(s.t_s) for s in segments)
        dof = self.robot.n_arm
        rows = {k: np.empty((n, dof)) for k in ("q_cmd", "qd_cmd", "qdd_cmd", "q_meas")}
        tcp, obj, quat = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 4))
        min_z, opening = np.empty(n), np.empty(n)
        force, pads = np.empty((n, 2)), np.zeros((n, 2), dtype=bool)
        phases, unwanted, seen = [], [], set()
        i = 0
        for seg in segments:
            self._gripper(seg)
            start = i
            for k in range(len(seg.t_s)):
                self.robot.hold_arm(seg.q[k], seg.qd[k])
                self.world.step()
                rows["q_cmd"][i], rows["qd_cmd"][i], rows["qdd_cmd"][i] = seg.q[k], seg.qd[k], seg.qdd[k]
                rows["q_meas"][i] = self.robot.q()
                tcp[i] = self.robot.tcp_pose()[:3, 3]
                pos, q_xyzw = b.getBasePositionAndOrientation(self.object_body)
                obj[i], quat[i] = pos, q_xyzw
                min_z[i] = b.getAABB(self.object_body)[0][2]
                opening[i] = self.robot.opening_m()
                force[i] = self.robot.finger_forces_n()
                for c in b.getContactPoints(bodyA=self.robot.body):
                    other, link = c[2], c[3]
                    if other == self.object_body and link in self.pads:
                        pads[i, self.pads.index(link)] = True
                    elif other in (self.object_body, self.table_body) and link not in self.pads:
                        what = "object" if other == self.object_body else "table"
                        key = (seg.name, link, what)
                        if key not in seen:
                            seen.add(key)
                            unwanted.append(UnwantedContact(seg.name, i * self.world.time_step_s,
                                                            self._link_names.get(link, str(link)), what))
                if on_step is not None:
                    on_step(i)
                i += 1
            phases.append(Phase(seg.name, seg.kind, start, i))
        dt = self.world.time_step_s
        return ExecutionLog(
            dt_s=dt, t_s=np.arange(n) * dt + dt, tcp_pos=tcp, obj_pos=obj, obj_quat=quat, obj_min_z=min_z,
            opening_m=opening, finger_force_n=force, pads_on_object=pads, phases=tuple(phases),
            unwanted=tuple(unwanted), wall_s=time.perf_counter() - t0, **rows,
        )
