"""One pick-and-place cycle, end to end: capture -> detect -> locate -> plan -> execute -> score.

:func:`run_cycle` builds a fresh :class:`~pipeline.sim.world.World` (the only holder of simulator
state), seeds one ``numpy.random.Generator`` with ``seed`` and passes it down, and returns a
:class:`CycleResult`; :mod:`pipeline.runs.runlog` writes it out. Nothing here knows whether it runs
alone or in a batch (``pickdemo bench`` calls the same function in worker processes).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..detector.seam import Detect, load_detector
from ..frames import make_T
from ..motion.execution import Executor
from ..motion.planning import PlanningError
from ..objects.source import resolve
from ..objects.spawn import SpawnedObject, centroid_pose, footprint_centroid_world, spawn
from ..perception.fusion import fuse
from ..perception.locate import flipped, fold_yaw
from ..perception.segmentation import segment
from ..robot.arm import Robot
from ..settings import Settings
from ..sim.settling import settle, settle_all
from ..sim.world import World
from . import faults
from .cell import open_cell
from .clutter import object_footprint
from .cycle_plan import place_tcp_target, plan_cycle
from .cycle_result import NOTHING_IN_VIEW, Attempt, CycleResult
from .detection import chosen_box_xy
from .in_hand import BUMPED, DROPPED, EMPTY, TURNED, HandChecks, check_failure
from .paper_grasp import paper_grasp
from .scoring import placed_pose, score_cycle
from .seam_pick import seam_detect, seam_pick
from .sensing import capture_frames
from .timing import add_timings, timed


def run_cycle(
    settings: Settings,
    object_ref: str | None = None,
    seed: int = 0,
    gui: bool = False,
    on_step: Callable[[World, int], None] | None = None,
    on_open: Callable[[PickCell], None] | None = None,
    visuals: bool | str | None = None,
) -> CycleResult:
    """Run one cycle on ``object_ref`` (default ``objects.name``) with the generator seeded by ``seed``.
    ``on_step(world, i)`` is called after every executed physics step (a video, an episode's
    recorder), ``on_open(cell)`` once the cell is built (what such a hook reads the robot from).
    ``visuals``: load the robot's visual meshes (default: when ``on_step`` is given; False renders
    its collision hulls, about three times faster).

    A grasp that fails (the object not lifted, or not held between the pads) is retried up to
    ``task.max_attempts`` in all: the object is left to rest, captured and detected again, away
    from every failed grasp's place (``task.retry_exclusion_m``). Each attempt is in
    :attr:`CycleResult.attempts`; the result's own fields are the last attempt's. Faults
    (``settings.faults``) are applied where :mod:`pipeline.task.faults` says.

    Bad input (unknown object, broken URDF, bad config) raises :class:`~pipeline.errors.InputError`;
    a task that fails (no grip zone, out of reach, dropped object) is reported in the result.
    """
    seam = load_detector(settings.task.detector)  # None: the paper's
    visuals = on_step is not None if visuals is None else visuals
    with open_pick(settings, object_ref, seed, gui=gui, visuals=visuals) as pick:
        result, camera, world = pick.result, pick.camera, pick.world
        if on_open is not None:
            on_open(pick)
        failed_xy: list[np.ndarray] = []
        for k in range(1, settings.task.max_attempts + 1):
            avoid = np.array(failed_xy).reshape(-1, 2)
            attempt = _attempt(k, pick, avoid, on_step, seam)
            result.attempts.append(attempt)
            score, reason = attempt.score, attempt.failure_reason or ""
            if reason.startswith((TURNED, DROPPED, EMPTY)):
                continue  # set back down after turning in the pads, or dropped on the way: look and grasp again
            if not reason.startswith(BUMPED) and (
                attempt.success or score is None or score.grasp_success or attempt.grasp is None
            ):
                break  # done, or a failure a retry does not mend (no grip zone, unreachable, misplaced)
            if attempt.grasp_px is not None:
                failed_xy.append(chosen_box_xy(attempt.grasp_px, camera, world.table_top_z))
            elif attempt.grasp is not None:  # a seam detector's: where its grasp met the object
                failed_xy.append(attempt.grasp.surface_world[:2].copy())
        return result


@dataclass
class PickCell:
    """A pick cell ready for its attempts: the world, the robot, the object, the camera model the
    pipeline trusts (faults included) and the result the attempts fill in."""

    world: World
    robot: Robot
    obj: SpawnedObject
    camera: Any
    result: CycleResult
    turn_refused: bool = False  # the object turned in the pads at the lift: place it as grasped


@contextmanager
def open_pick(
    settings: Settings, object_ref: str | None, seed: int, gui: bool = False, visuals: bool | str = False
) -> Iterator[PickCell]:
    """The cell of one pick cycle, as :func:`run_cycle` builds it (one generator seeded by ``seed``:
    the same scene for the same seed), closed on leaving. Also what the gymnasium environment
    (:mod:`pipeline.envs`) resets to."""
    ref = object_ref or settings.objects.name
    result = CycleResult(object_name=ref, seed=seed, settings=settings)
    t = result.timings_s
    rng = np.random.default_rng(seed)
    with timed(t, "setup"):
        asset = resolve(ref, settings.objects)
        result.object_name = getattr(asset, "name", ref)
        if asset.source == "urdf":
            result.object_inertia, result.object_flags = asset.inertia, asset.physics_flags
        cell = open_cell(settings, rng, gui=gui, visuals=visuals)
    world, robot = cell.world, cell.robot
    try:
        with timed(t, "setup"):
            result.joint_names = list(robot.spec.arm_joints)
            obj: SpawnedObject = spawn(world, asset, settings.objects)
            camera = cell.apply_faults([obj.body_id])
            _mark_place(world, settings)
        yield PickCell(world, robot, obj, camera, result)
    finally:
        world.close()


def _attempt(
    index: int,
    pick: PickCell,
    avoid_xy: np.ndarray,
    on_step: Callable[[World, int], None] | None,
    seam: Detect | None = None,
) -> Attempt:
    """One grasp attempt from a resting object to the score, written into ``pick.result`` (its
    fields become this attempt's) and returned as an :class:`Attempt`."""
    result, robot = pick.result, pick.robot
    settings = result.settings
    t: dict[str, float] = {}
    nudged = np.zeros(2)
    try:
        flattened = settings.perception.source == "depth"
        if not perceive(pick, t):
            return _record(index, result, t, nudged)
        assert result.frame is not None and result.scene is not None
        locate_settings = settings.locate
        if index > 1 and settings.task.retry_wide_open:
            locate_settings = locate_settings.model_copy(update={"preshape_clearance_m": None})
        if seam is not None:  # a seam detector (pipeline.detector.seam): its grasps, best first
            with timed(t, "detect"):
                detection = seam_detect(
                    seam,
                    settings.task.detector,
                    result.frame,
                    result.scene,
                    robot.gripper,
                    settings.task.detector_timeout_s,
                    settings.task.detector_max_grasps,
                )
            with timed(t, "locate"):
                picked = seam_pick(
                    detection, result.frame, result.scene, robot.gripper, settings, locate_settings, avoid_xy
                )
            result.seam = picked.detection
            if picked.grasp is None:
                result.failure_reason = f"detector: {picked.detection.failure}"
                return _record(index, result, t, nudged)
            result.grasp = picked.grasp
        elif paper_grasp(result, robot, settings, avoid_xy, locate_settings, flattened, t) is None:
            return _record(index, result, t, nudged)
        nudged = execute_grasp(pick, t, on_step)
        return _record(index, result, t, nudged)
    finally:
        add_timings(result.timings_s, t)


def perceive(pick: PickCell, t: dict[str, float]) -> bool:
    """Let the object come to rest, capture and segment into ``pick.result`` (clearing the last
    attempt's grasp and score); False (the reason in the result) when nothing is in view."""
    world, result, settings = pick.world, pick.result, pick.result.settings
    for key in ("grasp_px", "seam", "grasp", "score", "failure_reason", "place_tcp_xy", "log"):
        setattr(result, key, None)
    result.segments = []
    with timed(t, "setup"):
        settle_all(world, [pick.obj.body_id], settings.scene, settings.motion.settle_max_s)
        result.true_centroid_world = centroid_pose(world, pick.obj.body_id)[:3, 3].copy()
    with timed(t, "capture"):
        frames = capture_frames(world, pick.camera, settings)
    with timed(t, "perceive"):
        result.capture = fuse(frames)
        result.frame = result.capture.frame
        result.scene = segment(result.frame, world.table_top_z, settings.perception)
    if not result.scene.mask.any():
        result.failure_reason = NOTHING_IN_VIEW
        return False
    return True


def execute_grasp(
    pick: PickCell, t: dict[str, float], on_step: Callable[[World, int], None] | None = None
) -> np.ndarray:
    """Plan ``pick.result.grasp`` (either way round), execute it and score it into the result (or
    its planning failure); returns the nudge fault's push, (2,) m."""
    world, robot, obj, result = pick.world, pick.robot, pick.obj, pick.result
    settings = result.settings
    assert result.grasp is not None and result.scene is not None and result.frame is not None
    assert result.true_centroid_world is not None
    chosen_grasp = result.grasp
    nudged = np.zeros(2)
    with timed(t, "locate"):
        place = settings.task.place_pose
        centroid_xy = result.scene.footprint_centroid_xy(
            result.frame.camera, object_footprint(result.scene, settings.clear.min_object_px)
        )
    planned, tried = None, []
    for grasp in (chosen_grasp, flipped(chosen_grasp, robot.gripper)):  # the hand either way round
        turn = (
            0.0 if place.yaw_deg is None or pick.turn_refused else fold_yaw(math.radians(place.yaw_deg) - grasp.yaw_rad)
        )
        place_xy = place_tcp_target(grasp, centroid_xy, place.xy_m, turn)
        try:
            with timed(t, "plan"):
                planned = plan_cycle(
                    robot,
                    robot.kinematics,
                    grasp,
                    place_xy,
                    settings,
                    place_turn_rad=turn,
                    steady_yaw=pick.turn_refused,
                )
        except PlanningError as exc:
            tried.append((grasp, place_xy, exc))
            continue
        result.grasp, result.place_tcp_xy = grasp, place_xy
        break
    if planned is None:  # reported as the grasp first tried
        result.grasp, result.place_tcp_xy, error = tried[0]
        result.failure_reason = f"planning: {error}"
        return nudged
    plan = planned
    result.segments, result.allowed = plan.segments, plan.allowed
    nudged = faults.nudge(world, obj.body_id, settings.faults, world.rng)
    T_world_obj_before = centroid_pose(world, obj.body_id)
    with timed(t, "execute"):
        hook = (lambda i: on_step(world, i)) if on_step is not None else None
        executor = Executor(world, robot, obj.body_id, world.table_id, settings.motion)
        try:
            result.log = executor.run(plan.segments, hook, tail=plan.tail)
        except PlanningError as exc:  # the tail (stop, release, retreat) is planned on the way
            result.failure_reason = f"planning: {exc}"
            return nudged
        result.segments = list(result.log.segments)
        speed = settle(world, obj.body_id, settings.task.rest_speed_m_s, settings.task.rest_wait_s)
    reason = check_failure(plan.descent, plan.turn, plan.carry)
    if plan.descent is not None and plan.descent.bumped:  # nothing was grasped: nothing to score
        result.failure_reason = reason
        return nudged
    pick.turn_refused = pick.turn_refused or (plan.turn is not None and plan.turn.slipped)
    with timed(t, "score"):
        result.score = score_cycle(
            result.log,
            allowed=result.allowed,
            joint_names=result.joint_names,
            task=settings.task,
            table_z=world.table_top_z,
            T_world_tcp_grasp=result.grasp.T_world_tcp,
            true_centroid_xy=result.true_centroid_world[:2],
            final_speed_m_s=speed,
            placed=placed_pose(
                T_world_obj_before,
                centroid_pose(world, obj.body_id),
                footprint_centroid_world(world, obj),
                turn,
            ),
            failure_reason=reason,
            checks=HandChecks.of(plan.turn, plan.carry, plan.release),
        )
    result.failure_reason = result.score.failure_reason
    return nudged


def _record(index: int, result: CycleResult, timings: dict[str, float], nudged: np.ndarray) -> Attempt:
    return Attempt(
        index=index,
        frame=result.frame,
        scene=result.scene,
        grasp_px=result.grasp_px,
        detector=result.detector,
        seam=result.seam,
        grasp=result.grasp,
        score=result.score,
        failure_reason=result.failure_reason,
        timings_s=timings,
        true_centroid_world=result.true_centroid_world,
        nudge_xy_m=nudged,
    )


def _mark_place(world: World, settings: Settings) -> int:
    """A thin, non-colliding coloured square on the table at the place target."""
    task = settings.task
    half, half_z = task.place_marker_size_m / 2.0, task.place_marker_thickness_m / 2.0
    x, y = task.place_pose.xy_m
    T = make_T(t=[x, y, world.table_top_z + half_z])
    return world.add_box([half, half, half_z], T, rgba=task.place_marker_rgba, collide=False)


__all__ = ["Attempt", "CycleResult", "NOTHING_IN_VIEW", "run_cycle"]
