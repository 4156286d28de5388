"""What a pick cycle produced: its attempts and its result (:func:`pipeline.task.cycle.run_cycle`
fills them in; :mod:`pipeline.runs.runlog` writes them out)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..camera import RGBDFrame
from ..detector import GraspPx
from ..motion.execution_log import ExecutionLog
from ..motion.planning import Limits, Segment
from ..perception.fusion import Fused
from ..perception.locate import GraspPose
from ..perception.segmentation import SceneMask
from ..settings import DetectorSettings, Settings
from .scoring import Score
from .seam_pick import SeamDetection

NOTHING_IN_VIEW = "perception: no object in view"
"""Failure reason of an attempt whose segmentation found nothing (e.g. the object slid away)."""


@dataclass(frozen=True)
class Attempt:
    """One grasp attempt of a cycle: what it saw, where it grasped, how it ended.

    Attributes:
        index: 1 for the first attempt.
        frame, scene: the frame it detected on (as the sensor returned it, faults included) and its
            segmentation; grasp_px, detector: the paper's detection and its settings; seam: a seam
            detector's (``task.detector`` other than ``paper``; then grasp_px is None).
        grasp: the world grasp (None when none was found).
        score: None when the attempt stopped before execution; failure_reason: None on success.
        timings_s: wall time per stage of this attempt, s.
        true_centroid_world: (3,) the object's true centroid before the capture, world, m.
        nudge_xy_m: (2,) the nudge fault's push after the capture, world, m (zero when off).
    """

    index: int
    frame: RGBDFrame | None
    scene: SceneMask | None
    grasp_px: GraspPx | None
    detector: DetectorSettings | None
    seam: SeamDetection | None
    grasp: GraspPose | None
    score: Score | None
    failure_reason: str | None
    timings_s: dict[str, float]
    true_centroid_world: np.ndarray | None
    nudge_xy_m: np.ndarray

    @property
    def success(self) -> bool:
        return self.score is not None and self.score.success


@dataclass
class CycleResult:
    """Everything a cycle produced (in-memory; :mod:`pipeline.runs.runlog` writes it out).

    ``score`` is None when the cycle stopped before execution (no grip zone, unreachable target);
    ``failure_reason`` then says why. With retries, the fields from ``frame`` to ``score`` are the
    last attempt's; ``attempts`` holds every attempt and ``timings_s`` sums their stages.
    """

    object_name: str
    seed: int
    settings: Settings
    detector: DetectorSettings | None = None
    frame: RGBDFrame | None = None
    capture: Fused | None = None
    scene: SceneMask | None = None
    grasp_px: GraspPx | None = None
    seam: SeamDetection | None = None
    grasp: GraspPose | None = None
    segments: list[Segment] = field(default_factory=list)
    allowed: Limits | None = None
    log: ExecutionLog | None = None
    score: Score | None = None
    failure_reason: str | None = None
    timings_s: dict[str, float] = field(default_factory=dict)
    true_centroid_world: np.ndarray | None = None
    place_tcp_xy: np.ndarray | None = None
    joint_names: list[str] = field(default_factory=list)
    attempts: list[Attempt] = field(default_factory=list)
    object_inertia: str | None = None  # a user URDF's: "as_given" or "from_mesh" (objects.inertia)
    object_flags: tuple[str, ...] = ()  # its implausible physics, one line each (objects/plausibility.py)

    @property
    def success(self) -> bool:
        return self.score is not None and self.score.success

    @property
    def first_attempt_success(self) -> bool:
        """Whether the first grasp attempt alone succeeded."""
        return bool(self.attempts) and self.attempts[0].success


__all__ = ["NOTHING_IN_VIEW", "Attempt", "CycleResult"]
