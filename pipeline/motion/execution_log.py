"""What an execution recorded (:class:`ExecutionLog`, one row per physics step) and the growing
per-step arrays the executor fills (:class:`LogRows`); scoring and the run folder read the log."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .planning import Segment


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
        obj_pos: (N, 3) object centroid, world, m. obj_quat: (N, 4) its orientation, xyzw.
        opening_m: (N,) measured pad gap, m. finger_force_n: (N, 2) finger motor forces, N.
        pads_on_object: (N, 2) whether each finger pad touches the object.
        phases: the executed segments, in order.
        tcp_pos_end: (P, 3) measured TCP position at the end of each phase, world, m.
        tcp_yaw_end: (P,) the TCP's yaw then (its x axis from world x, CCW about z), rad (None: not logged).
        obj_min_z_end: (P,) the object's lowest point at the end of each phase (its gap to the table), world z, m.
        unwanted: the first unwanted contact of each (phase, link, other) triple.
        segments: the segments as executed (one that ended early cut there, the tail's included).
        touchdown_index: log row where a guarded line sensed contact (None: none sensed).
        held_load_n: the object's weight as the fingers carried it at the end of the last hold
            while gripping, N (None: no such hold).
        wall_s: wall time spent executing, s.
    """

    dt_s: float
    t_s: np.ndarray
    q_cmd: np.ndarray
    qd_cmd: np.ndarray
    qdd_cmd: np.ndarray
    q_meas: np.ndarray
    obj_pos: np.ndarray
    obj_quat: np.ndarray
    opening_m: np.ndarray
    finger_force_n: np.ndarray
    pads_on_object: np.ndarray
    phases: tuple[Phase, ...]
    tcp_pos_end: np.ndarray
    obj_min_z_end: np.ndarray
    unwanted: tuple[UnwantedContact, ...] = field(default=())
    tcp_yaw_end: np.ndarray | None = None
    segments: tuple[Segment, ...] = field(default=())
    touchdown_index: int | None = None
    held_load_n: float | None = None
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

    def in_tcp_frame(self, name: str) -> np.ndarray:
        """(3,) the object's centroid relative to the TCP at the end of phase ``name``, in the TCP's
        yaw frame (world axes turned by the TCP's yaw, when logged), m."""
        k = [p.name for p in self.phases].index(name)
        rel = self.obj_pos[self.phases[k].end - 1] - self.tcp_pos_end[k]
        if self.tcp_yaw_end is None:
            return rel
        c, s = math.cos(self.tcp_yaw_end[k]), math.sin(self.tcp_yaw_end[k])
        return np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1], rel[2]])

    def at_end(self, name: str) -> tuple[np.ndarray, float]:
        """(TCP position (3,) m, lowest object point z m) at the end of phase ``name``."""
        k = [p.name for p in self.phases].index(name)
        return self.tcp_pos_end[k], float(self.obj_min_z_end[k])


class LogRows:
    """The log's per-step arrays (see :class:`ExecutionLog`), allocated for ``n`` steps and grown
    when a tail needs more."""

    q_cmd: np.ndarray
    qd_cmd: np.ndarray
    qdd_cmd: np.ndarray
    q_meas: np.ndarray
    obj: np.ndarray
    quat: np.ndarray
    finger_q: np.ndarray
    effort: np.ndarray
    pads: np.ndarray
    _WIDTHS = {"q_cmd": 0, "qd_cmd": 0, "qdd_cmd": 0, "q_meas": 0, "obj": 3, "quat": 4, "finger_q": -1, "effort": -1}
    """Columns of each array: 0 the arm's joints, -1 the gripper's (2 fingers or 1 jaw)."""

    def __init__(self, n: int, dof: int, fingers: int = 2):
        self.dof, self.fingers = dof, fingers
        for name, width in self._WIDTHS.items():
            setattr(self, name, np.empty((n, self._width(width))))
        self.pads = np.zeros((n, 2), dtype=bool)

    def _width(self, width: int) -> int:
        return self.dof if width == 0 else self.fingers if width < 0 else width

    def ensure(self, n: int) -> None:
        """At least ``n`` rows (grown by doubling)."""
        have = len(self.pads)
        if n <= have:
            return
        grow = max(n, 2 * have) - have
        for name, width in self._WIDTHS.items():
            setattr(self, name, np.concatenate([getattr(self, name), np.empty((grow, self._width(width)))]))
        self.pads = np.concatenate([self.pads, np.zeros((grow, 2), dtype=bool)])

    def first(self, n: int) -> LogRows:
        """Views of the first ``n`` rows."""
        out = LogRows(0, self.dof, self.fingers)
        for name in (*self._WIDTHS, "pads"):
            setattr(out, name, getattr(self, name)[:n])
        return out


__all__ = ["ExecutionLog", "LogRows", "Phase", "UnwantedContact"]
