"""What a trial file holds: ``<out>/trials/<key>.json``, typed.

A report is a pick trial's (:class:`PickTrialReport`, a run's report.json less its config and
versions) or a clearing scene's (:class:`ClearTrialReport`, a clear run's report less the same),
told apart by ``kind`` (always there); ``if report["kind"] == "clear":`` narrows a :data:`TrialReport` to one of
them. Both carry what every bench figure reads (:class:`RequiredFields`). A trial that raised, or whose
worker died, has the same fields (:func:`pipeline.runs.trial.failure_report`) and its
``traceback``. Seconds and millimetres as the names say; JSON types only, so a report read back
is the report written.

This module holds types only (no pipeline imports): workers, backends, the summary and the pages
all name them without loading anything.
"""

from __future__ import annotations

from typing import Any, Literal, TypedDict

TrialKind = Literal["pick", "clear"]
"""What a trial runs: ``pick``, one object picked and placed (:func:`~pipeline.task.cycle.run_cycle`);
``clear``, a scene of several objects cleared into the bin (:func:`~pipeline.task.clear.run_clear`)."""


class RequiredFields(TypedDict):
    """The fields every trial file has (:data:`pipeline.runs.trial.REPORT_KEYS`, checked on load)."""

    success: bool
    grasp_success: bool
    place_success: bool
    failure_reason: str | None
    object: str
    object_ref: str
    seed: int
    condition: str
    timings_s: dict[str, float]
    limits: dict[str, Any] | None
    score: dict[str, Any] | None


class _Common(RequiredFields, total=False):
    """Fields either kind may carry."""

    log_dir: str | None
    lost: bool  # its worker (or node) died under it: --resume runs it again
    robot: dict[str, Any]
    traceback: str
    worker: dict[str, Any]
    _overlay_png_base64: str  # the worker's picture on its way to the driver (pages.thumbnails.OVERLAY_KEY)


class _Pick(TypedDict):
    kind: Literal["pick"]


class _Clear(TypedDict):
    kind: Literal["clear"]


class PickTrialReport(_Pick, _Common, total=False):
    """A pick trial: one object, its attempts, the grasp and the place (``pickdemo run``'s report)."""

    first_attempt_success: bool
    attempts: list[dict[str, Any]]
    object_physics: dict[str, Any] | None
    faults: list[str]
    grasp: dict[str, Any] | None
    perception: dict[str, Any] | None
    place_target_xy_m: list[float]
    place_target_yaw_deg: float
    place_error_mm: float | None
    yaw_error_deg: float | None
    place_tcp_xy_m: list[float] | None
    planning_time_s: float | None


class ClearTrialReport(_Clear, _Common, total=False):
    """A clearing scene: its objects, every pick, how it ended (``pickdemo clear``'s report)."""

    task: Literal["clear"]
    layout: str
    objects: list[str]
    end_reason: str | None
    n_objects: int
    n_cleared: int
    percent_cleared: float
    attempts: int
    grasp_success_rate: float | None
    cleared: list[str]
    knocked_off: list[str]
    left_in_hand_after_release: int
    out_of_view: list[str]
    left_in_view: list[str]
    median_pick_wall_s: float | None
    picks: list[dict[str, Any]]


TrialReport = PickTrialReport | ClearTrialReport
"""A trial file's report, either kind."""


__all__ = ["ClearTrialReport", "PickTrialReport", "RequiredFields", "TrialKind", "TrialReport"]
