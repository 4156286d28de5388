"""What a clearing run gives (:func:`pipeline.task.clear.run_clear`): every pick, how the run
ended and where each object is at the end; the run folder and the bench read it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..settings import Settings
from .pick_candidates import NO_GRASP

VIEW_CLEAR = "view clear"
"""End reason: no object is left in the camera's view."""
TOO_MANY_FAILURES = "consecutive failed picks"
"""End reason: ``clear.max_consecutive_failures`` failed picks in a row."""
MAX_ATTEMPTS = "attempt limit"
"""End reason: ``clear.max_attempts`` picks tried."""


@dataclass(frozen=True)
class Pick:
    """One pick attempt of a clearing run.

    Attributes:
        index: 1 for the first. target: the name of the object under the grasp (None: none found).
        success: the target ended in the bin. failure_reason: None on success.
        n_objects_seen: regions the segmentation found before this pick.
        grasp_xy_m: (2,) the grasp's TCP x, y, world (None: no grasp). picture: the detection's
            overlay (BGR), for the run folder. timings_s: wall time per stage, s.
        release: the release check (:class:`~pipeline.task.in_hand.ReleaseCheck`; None: not reached).
    """

    index: int
    target: str | None
    success: bool
    failure_reason: str | None
    n_objects_seen: int
    grasp_xy_m: np.ndarray | None
    picture: np.ndarray | None
    timings_s: dict[str, float]
    release: dict | None = None


@dataclass
class ClearResult:
    """A clearing run: the objects, every pick, how it ended and where each object is at the end."""

    settings: Settings
    seed: int
    layout: str
    objects: list[str]
    picks: list[Pick] = field(default_factory=list)
    end_reason: str | None = None
    cleared: list[str] = field(default_factory=list)
    knocked_off: list[str] = field(default_factory=list)

    @property
    def left_in_hand(self) -> int:
        """Picks whose object was still in the hand after the release (freed later or not)."""
        return sum(1 for p in self.picks if (p.release or {}).get("held_after_release"))

    out_of_view: list[str] = field(default_factory=list)
    left_in_view: list[str] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def percent_cleared(self) -> float:
        return 100.0 * len(self.cleared) / len(self.objects) if self.objects else 0.0

    @property
    def grasp_attempts(self) -> list[Pick]:
        """The picks that tried a grasp: all but a last look that found no object with a grip
        zone (as vgn counts them: a round without detections ends it, it is no failed grasp)."""
        return [p for p in self.picks if p.failure_reason != NO_GRASP]

    @property
    def grasp_success_rate(self) -> float | None:
        """Successful picks / grasp attempts (None before any attempt)."""
        tried = self.grasp_attempts
        return sum(p.success for p in tried) / len(tried) if tried else None


__all__ = ["MAX_ATTEMPTS", "TOO_MANY_FAILURES", "VIEW_CLEAR", "ClearResult", "Pick"]
