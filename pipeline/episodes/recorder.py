"""One recorded episode: the expert cycle (:func:`~pipeline.task.cycle.run_cycle`) with a hook that
samples, every ``round(scene.physics_hz / record.fps)`` executed physics steps, a frame of each
camera (:mod:`.cameras`), the state and the action.

Units follow LeRobot's SO-101 (its recordings' ``<motor>.pos`` features): joint positions in
degrees, the gripper as 0-100 (% of the robot's widest pad gap). For every arm:

* ``observation.state`` (n + 1,): the measured arm joint positions and the measured pad gap;
* ``action`` (n + 1,): the arm joint targets the position controllers held at that step and the pad
  gap last asked for (0 while gripping: the fingers close on whatever is there).

Only executed motion is recorded (the settles before a capture and after the place are not): the
frames of a cycle with a retry run on, at the recording rate, from one attempt's motion into the
next. ``timestamp`` is the frame index over ``fps``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..settings import Settings
from ..sim.world import World
from ..task.cycle import PickCell, run_cycle
from .cameras import renderers


@dataclass(frozen=True)
class Episode:
    """A recorded cycle.

    Attributes:
        frames: per camera name, (T, size, size, 3) uint8 RGB.
        state: (T, n + 1) float32, degrees and 0-100 (module notes).
        action: (T, n + 1) float32, the same units.
        task: the episode's task sentence.
        names: the n + 1 dimension names (``<joint>.pos``, ``gripper.pos``).
        seed, object_ref: what the episode was run on.
        success, failure_reason, place_error_mm: the cell's own score of the cycle.
        render_cpu_s: CPU seconds its frames took to render (of the whole episode's).
    """

    frames: dict[str, np.ndarray]
    state: np.ndarray
    action: np.ndarray
    task: str
    names: tuple[str, ...]
    seed: int
    object_ref: str
    success: bool
    failure_reason: str | None
    place_error_mm: float | None
    render_cpu_s: float = 0.0

    @property
    def length(self) -> int:
        """Frames T."""
        return int(self.state.shape[0])


def task_sentence(object_name: str) -> str:
    """The episode's task: "pick the pliers and place it on the marker"."""
    return f"pick the {object_name.replace('_', ' ')} and place it on the marker"


@dataclass
class _Hook:
    """``run_cycle``'s hooks: ``open`` takes the robot, ``__call__`` samples every ``every`` steps."""

    settings: Settings
    cameras: tuple[str, ...]
    every: int
    steps: int = 0
    cell: PickCell | None = None
    render: list = field(default_factory=list)
    frames: list[list[np.ndarray]] = field(default_factory=list)
    state: list[np.ndarray] = field(default_factory=list)
    action: list[np.ndarray] = field(default_factory=list)
    render_cpu_s: float = 0.0

    def open(self, cell: PickCell) -> None:
        self.cell = cell
        self.render = renderers(self.settings, self.cameras, cell.robot.tcp_pose)
        self.frames = [[] for _ in self.cameras]
        self.gap_to_pct = 100.0 / cell.robot.gripper.max_opening_m

    def __call__(self, world: World, step: int) -> None:
        self.steps += 1
        if (self.steps - 1) % self.every:
            return
        assert self.cell is not None
        robot = self.cell.robot
        t0 = time.process_time()
        for frames, render in zip(self.frames, self.render, strict=True):
            frames.append(render(world))
        self.render_cpu_s += time.process_time() - t0
        q = np.degrees(robot.q())
        self.state.append(np.append(q, robot.opening_m() * self.gap_to_pct).astype(np.float32))
        q_cmd = np.degrees(np.asarray(robot.commanded_q, dtype=float))
        self.action.append(np.append(q_cmd, robot.commanded_opening_m * self.gap_to_pct).astype(np.float32))


def record_episode(settings: Settings, object_ref: str, seed: int, cameras: tuple[str, ...]) -> Episode:
    """Run the expert cycle on ``object_ref`` with ``seed`` and record it (module notes)."""
    every = max(1, round(settings.scene.physics_hz / settings.record.fps))
    hook = _Hook(settings, cameras, every)
    # The robot drawn by its collision shapes' convex hulls (pipeline/robot/render_hulls.py).
    result = run_cycle(settings, object_ref, seed, on_step=hook, on_open=hook.open, visuals="hulls")
    size = settings.record.image_size_px
    n = len(hook.state)
    frames = {
        name: np.stack(f) if f else np.zeros((0, size, size, 3), np.uint8)
        for name, f in zip(cameras, hook.frames or [[] for _ in cameras], strict=True)
    }
    joints = tuple(f"{j}.pos" for j in result.joint_names) + ("gripper.pos",)
    empty = np.zeros((0, len(joints)), np.float32)
    place = None if result.score is None else result.score.place_error_mm
    return Episode(
        frames=frames,
        state=np.stack(hook.state) if n else empty,
        action=np.stack(hook.action) if n else empty,
        task=task_sentence(result.object_name),
        names=joints,
        seed=seed,
        object_ref=object_ref,
        success=bool(result.success),
        failure_reason=result.failure_reason,
        place_error_mm=None if place is None or not math.isfinite(place) else float(place),
        render_cpu_s=hook.render_cpu_s,
    )


__all__ = ["Episode", "record_episode", "task_sentence"]
