"""What a trial file holds: ``<out>/trials/<key>.json``, typed.

A report is a pick trial's (:class:`PickTrialReport`, a run's report.json less its config and
versions) or a clearing scene's (:class:`ClearTrialReport`, a clear run's report less the same),
told apart by ``kind`` (always there); ``if report["kind"] == "clear":`` narrows a :data:`TrialReport` to one of
them. Both carry what every bench figure reads (:class:`RequiredFields`). A trial that raised, or whose
worker died, has the same fields (:func:`pipeline.runs.trial.failure_report`) and its
``traceback``. Seconds and millimetres as the names say; JSON types only, so a report read back
is the report written.

The nested parts the summary, ``trials.csv`` and the pages read (the score, the limits, the grasp,
the attempts, a clearing scene's picks, ...) are typed as far as those readers rely on a type; the
rest stays ``Any``. :func:`trial_report_problem` and :func:`run_report_problem` check a report read
back from disk against these types (pydantic, strict: no value is converted), so a hand-edited file
with ``robot: "x"`` or ``timings_s.setup: "x"`` is one line, not a traceback further on.

This module holds types only (no pipeline imports; pydantic is imported when a check runs):
workers, backends, the summary and the pages all name them without loading anything.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any, Literal, get_type_hints

from typing_extensions import TypedDict  # (pydantic validates typing_extensions' TypedDict on Python < 3.12)

if TYPE_CHECKING:
    from pydantic import TypeAdapter

TrialKind = Literal["pick", "clear"]
"""What a trial runs: ``pick``, one object picked and placed (:func:`~pipeline.task.cycle.run_cycle`);
``clear``, a scene of several objects cleared into the bin (:func:`~pipeline.task.clear.run_clear`)."""


class RobotReport(TypedDict, total=False):
    """The robot a report was run with (:func:`pipeline.runs.report.robot_json`)."""

    name: str
    spec: str
    gripper: str
    arm_joints: list[str]


class GraspReport(TypedDict, total=False):
    """The grasp in camera pixels (the detector's fields) and in the world frame (metres, degrees)."""

    pixel: dict[str, Any] | None
    world: WorldGrasp | None


class WorldGrasp(TypedDict, total=False):
    """The located grasp: TCP position (m), yaw (deg), the jaws' opening (m)."""

    x_m: float
    y_m: float
    z_m: float
    yaw_deg: float
    opening_m: float


class AttemptReport(TypedDict, total=False):
    """One attempt of a pick cycle."""

    index: int
    success: bool
    grasp_success: bool
    failure_reason: str | None
    pixel: dict[str, Any] | None
    world: dict[str, Any] | None
    timings_s: dict[str, float]


class ReleaseReport(TypedDict, total=False):
    """The release check: did the object leave the fingers, after how many shakes."""

    held_after_release: bool
    freed: bool
    shakes: int


class ScoreReport(TypedDict, total=False):
    """The score of a cycle (:class:`~pipeline.task.scoring.Score`), millimetres and degrees."""

    place_error_mm: float | None
    yaw_error_deg: float | None
    slip_mm: float | None
    lift_height_mm: float | None
    grasp_offset_true_mm: float | None
    unwanted_contacts: list[Any]
    place_turn: dict[str, Any] | None
    release: ReleaseReport | None


class LimitsReport(TypedDict, total=False):
    """The joint limits reached against those allowed: ratios of peak to bound, and the verdict."""

    respected: bool
    velocity_max_ratio: float
    acceleration_max_ratio: float
    jerk_max_ratio: float


class ObjectPhysicsReport(TypedDict, total=False):
    """How the object's inertia was taken and its implausible properties."""

    inertia: str
    flags: list[str]


class PickEntry(TypedDict, total=False):
    """One pick of a clearing scene."""

    index: int
    object: str | None
    success: bool
    reason: str | None
    n_objects_seen: int | None
    timings_s: dict[str, float]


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
    limits: LimitsReport | None
    score: ScoreReport | None


class _Common(RequiredFields, total=False):
    """Fields either kind may carry."""

    log_dir: str | None
    lost: bool  # its worker (or node) died under it: --resume runs it again
    robot: RobotReport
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
    attempts: list[AttemptReport]
    object_physics: ObjectPhysicsReport | None
    faults: list[str]
    grasp: GraspReport | None
    perception: dict[str, Any] | None
    place_target_xy_m: list[float]
    place_target_yaw_deg: float | None  # null: placed as grasped (task.place_pose.yaw_deg)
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
    picks: list[PickEntry]


TrialReport = PickTrialReport | ClearTrialReport
"""A trial file's report, either kind."""


@functools.cache
def _adapter(typed: Any) -> TypeAdapter[Any]:
    """A pydantic adapter of the TypedDict (or any type) ``typed``."""
    from pydantic import TypeAdapter

    return TypeAdapter(typed)


@functools.cache
def _none_required(typed: Any) -> Any:
    """The TypedDict ``typed`` with the same fields and none of them required."""
    return TypedDict(f"{typed.__name__}Fields", get_type_hints(typed), total=False)  # type: ignore[operator]


def typed_problem(data: Any, typed: Any) -> str | None:
    """The first way ``data`` (JSON read back) does not have the types of ``typed`` (a TypedDict
    of this module or another), strictly (no value converted), in one line
    (``robot: input should be a valid dictionary, got 'x'``), or None when it has them."""
    from pydantic import ValidationError

    if not isinstance(data, dict):
        return f"not a JSON object (a {type(data).__name__})"
    try:
        _adapter(typed).validate_python(data, strict=True)
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
        first = errors[0]
        where = ".".join(str(p) for p in first["loc"]) or "(the report)"
        value = "" if first["type"] == "missing" else f", got {_short(first.get('input'))}"
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        return f"{where}: {first['msg'].lower()}{value}{more}"
    return None


def _short(value: Any, n: int = 40) -> str:
    """``repr(value)``, cut to ``n`` characters."""
    try:
        text = repr(value)
    except ValueError:  # an integer of more digits than Python prints
        text = f"<a {type(value).__name__}>"
    return text if len(text) <= n else text[: n - 3] + "..."


def trial_report_problem(data: Any, kind: TrialKind | None = None) -> str | None:
    """What keeps ``data`` (a trial file read back) from being a :data:`TrialReport` of ``kind``
    (by default the one it names), in one line (``timings_s.setup: input should be a valid
    number, got 'x'``), or None when it is one. A file written before reports carried ``kind`` and
    ``condition`` is read as having ``kind`` and no condition."""
    if not isinstance(data, dict):
        return f"not a JSON object (a {type(data).__name__})"
    kind = kind or data.get("kind")
    if kind not in ("pick", "clear"):
        return f"kind: not a trial kind, got {_short(kind)}"
    typed = ClearTrialReport if kind == "clear" else PickTrialReport
    problem = typed_problem({"condition": ""} | data | {"kind": kind}, typed)
    if problem is None and kind == "clear":  # counts that a rate is made of: k of n, 0 <= k <= n
        n, k = data.get("n_objects"), data.get("n_cleared")
        if isinstance(n, int) and isinstance(k, int) and not 0 <= k <= n:
            return f"n_cleared: {k} of {n} objects (n_objects), not within 0..n_objects"
    return problem


def run_report_problem(data: Any) -> str | None:
    """What keeps ``data`` (a run folder's report.json: ``pickdemo run`` or, with ``task:
    clear``, ``pickdemo clear``) from having the types of a report of its kind, in one line, or
    None. No field is required: a page shows what there is."""
    clear = isinstance(data, dict) and data.get("task") == "clear"
    return typed_problem(data, _none_required(ClearTrialReport if clear else PickTrialReport))


__all__ = [
    "AttemptReport",
    "ClearTrialReport",
    "GraspReport",
    "LimitsReport",
    "ObjectPhysicsReport",
    "PickEntry",
    "PickTrialReport",
    "ReleaseReport",
    "RequiredFields",
    "RobotReport",
    "ScoreReport",
    "TrialKind",
    "TrialReport",
    "WorldGrasp",
    "run_report_problem",
    "trial_report_problem",
    "typed_problem",
]
