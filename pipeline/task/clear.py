"""Clear the table: several objects picked one by one into a bin (``pickdemo clear``).

:func:`run_clear` builds one world with N objects (``clear.layout``: scattered, packed or a pile)
and a walled bin beside the view, then loops:

1. let every object rest, capture, segment the whole scene (:mod:`pipeline.perception.segmentation`);
2. split the mask into objects and detect a grasp per object on the whole-scene mask, so the
   paper's step 8 sees the neighbours (:mod:`pipeline.task.clutter`);
3. choose which object to pick (``clear.pick_rule``, :func:`pick_order`): the first whose grasp
   leaves the hand clear of its neighbours (:func:`~pipeline.task.clutter.hand_clear`);
4. locate, plan (set down on the bin's floor, lengthwise) and execute;
5. score the pick: the object ended in the bin. The bin is then emptied: a cleared object leaves the
   simulation, so the next drops do not land on (and the steps do not pay for) a heap of pieces.

The loop ends when the view is clear, after ``clear.max_consecutive_failures`` failed picks in a
row (vgn uses 2), when no object has a grasp, or after ``clear.max_attempts`` picks. A failed pick's
place is left out of the next detections (``task.retry_exclusion_m``). Objects knocked off the
table, or left on it out of the camera's view, are counted apart from those left in view.

Faults (``settings.faults``) apply as in a single pick: the sensor's on every capture, the camera
model's once, mass and friction to every object, the nudge to the object about to be picked.

The simulator's truth is used only to score and to tell the executor which body to watch: the body
under the grasp (a vertical ray at the grasp point).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
from shapely.geometry import Point

from ..camera import RGBDFrame
from ..detector.seam import Detect, load_detector
from ..motion.execution import Executor
from ..motion.planning import PlanningError
from ..objects.bin import Bin, add_bin
from ..objects.placement import table_polygon, view_polygon
from ..objects.scene import spawn_scene
from ..objects.source import resolve
from ..perception.fusion import fuse
from ..perception.locate import GraspPose, fold_yaw
from ..perception.segmentation import SceneMask, segment
from ..robot.arm import Robot
from ..settings import Settings, check_scene_count
from ..sim.settling import settle_all
from ..sim.world import World
from . import faults
from .cell import open_cell
from .clear_result import MAX_ATTEMPTS, TOO_MANY_FAILURES, VIEW_CLEAR, ClearResult, Pick
from .clutter import split_objects, touching_split
from .cycle_plan import CyclePlan, place_tcp_target, plan_cycle
from .in_hand import BUMPED, HandChecks, check_failure
from .pick_candidates import NO_GRASP, Candidate, paper_candidates, pick_order, seam_candidates
from .sensing import capture_frames
from .timing import add_timings, timed

RAY_ABOVE_M = 0.05
"""The ray that finds the body under a grasp starts this far above the top the grasp was placed
on (a pile can stand taller than any fixed height) and ends at the table."""


def _body_under(world: World, pose: GraspPose, bodies: dict[int, str]) -> int | None:
    """The body a grasp is on: the first that a vertical ray down through the grasp meets, from
    just above the top it was placed on (in a stack, the top one)."""
    xy, z = pose.T_world_tcp[:2, 3], world.table_top_z
    top = float(pose.surface_world[2]) + RAY_ABOVE_M
    start, end = np.array([[xy[0], xy[1], top]]), np.array([[xy[0], xy[1], z - 0.001]])
    hit = world.ray_hits(start, end)[0]
    if hit in bodies:
        return hit
    # A grasp centred between a thin object's edges can miss it: the nearest body centre, then.
    best, best_d = None, np.inf
    for body in bodies:
        d = float(np.linalg.norm(world.body_pose(body)[:2, 3] - xy))
        if d < best_d:
            best, best_d = body, d
    return best


def run_clear(
    settings: Settings,
    object_refs: list[str],
    seed: int = 0,
    layout: str | None = None,
    on_step: Callable[[World, int], None] | None = None,
) -> ClearResult:
    """Clear ``object_refs`` (2-10 objects) off the table into the bin (module notes).

    Raises:
        InputError: an unknown object, a bad count, or objects that cannot be laid out.
    """
    c = settings.clear
    seam = load_detector(settings.task.detector)  # None: the paper's
    with open_clear(settings, object_refs, seed, layout, visuals=on_step is not None) as cell:
        result, bodies = cell.result, cell.bodies
        t = result.timings_s
        failed_xy: list[np.ndarray] = []
        in_a_row = 0
        for k in range(1, c.max_attempts + 1):
            avoid = np.array(failed_xy).reshape(-1, 2)
            pick = _pick(k, cell, list(bodies), settings, avoid, on_step, seam)
            if pick is None:
                result.end_reason = VIEW_CLEAR
                break
            result.picks.append(pick)
            add_timings(t, pick.timings_s)
            if pick.failure_reason == NO_GRASP:
                result.end_reason = NO_GRASP
                break
            if pick.success:
                result.cleared.append(str(pick.target))
                in_a_row = 0
            else:
                # A descent that stopped on the fingers moved nothing: the next look grasps elsewhere.
                in_a_row += 0 if (pick.failure_reason or "").startswith(BUMPED) else 1
                if pick.grasp_xy_m is not None:
                    failed_xy.append(pick.grasp_xy_m)
                if in_a_row >= c.max_consecutive_failures:
                    result.end_reason = TOO_MANY_FAILURES
                    break
        else:
            result.end_reason = MAX_ATTEMPTS
        where_they_are(cell)
        return result


@dataclass
class ClearCell:
    """A clearing scene ready for its picks: the world, the robot, the bin, the objects left (body
    id -> name), the camera model the pipeline trusts (faults included) and the result so far."""

    world: World
    robot: Robot
    the_bin: Bin
    bodies: dict[int, str]
    camera: Any
    result: ClearResult


@contextmanager
def open_clear(
    settings: Settings, object_refs: list[str], seed: int, layout: str | None = None, visuals: bool = False
) -> Iterator[ClearCell]:
    """The clearing scene :func:`run_clear` builds (one generator seeded by ``seed``), closed on
    leaving; also what the gymnasium environment resets to.

    Raises:
        InputError: an unknown object, a bad count, or objects that cannot be laid out.
    """
    c = settings.clear
    layout = layout or c.layout
    check_scene_count(len(object_refs), f"clear: {len(object_refs)} objects")
    result = ClearResult(settings=settings, seed=seed, layout=layout, objects=[])
    with timed(result.timings_s, "setup"):
        assets = [resolve(ref, settings.objects) for ref in object_refs]
        cell = open_cell(settings, np.random.default_rng(seed), visuals=visuals)
    world, robot = cell.world, cell.robot
    try:
        with timed(result.timings_s, "setup"):
            the_bin = add_bin(world, c)
            scene_objects = spawn_scene(world, assets, layout, settings.objects, c)
            bodies = {o.body_id: getattr(o.asset, "name", str(o.body_id)) for o in scene_objects.objects}
            result.objects = list(bodies.values())
            camera = cell.apply_faults(bodies)
        yield ClearCell(world, robot, the_bin, bodies, camera, result)
    finally:
        world.close()


@dataclass(frozen=True)
class ClearView:
    """What one look at a clearing scene found: the frame, its segmentation, the object regions."""

    frame: RGBDFrame
    scene: SceneMask
    labels: np.ndarray
    regions: list


def look(cell: ClearCell, left: list[int], settings: Settings, t: dict[str, float]) -> ClearView | None:
    """Let the objects ``left`` rest, capture, segment and split the view into objects; None when
    no object is in view."""
    with timed(t, "settle"):
        settle_all(cell.world, left, settings.scene, settings.clear.settle_max_s)
    with timed(t, "capture"):
        frames = capture_frames(cell.world, cell.camera, settings)
    with timed(t, "perceive"):
        frame: RGBDFrame = fuse(frames).frame
        scene = segment(frame, cell.world.table_top_z, settings.perception)
        labels, regions = split_objects(scene, settings.clear.min_object_px, touching_split(settings, frame.camera))
    return ClearView(frame, scene, labels, regions) if regions else None


def _pick(
    index: int,
    cell: ClearCell,
    left: list[int],
    settings: Settings,
    avoid_xy: np.ndarray,
    on_step: Callable[[World, int], None] | None,
    seam: Detect | None = None,
) -> Pick | None:
    """One pick (module notes); None when the view is clear. ``seam``: a seam detector's grasps
    instead of the paper's (:mod:`pipeline.detector.seam`)."""
    t: dict[str, float] = {}
    view = look(cell, left, settings, t)
    if view is None:
        return None
    robot, frame = cell.robot, view.frame
    if seam is None:
        candidates, no_grasp = paper_candidates(
            view.scene, view.labels, view.regions, robot, frame, settings, avoid_xy, t
        )
    else:
        candidates, no_grasp = seam_candidates(seam, view.scene, view.labels, robot, frame, settings, avoid_xy, t)
    if no_grasp is not None:
        return Pick(index, None, False, no_grasp, len(view.regions), None, None, t)
    return pick_candidate(index, cell, left, view, candidates, settings, t, on_step)


def pick_candidate(
    index: int,
    cell: ClearCell,
    left: list[int],
    view: ClearView,
    candidates: list[Candidate],
    settings: Settings,
    t: dict[str, float],
    on_step: Callable[[World, int], None] | None = None,
) -> Pick:
    """Of ``candidates`` (in their order), the first whose hand clears everything beside the jaws
    and that can be planned, else the first that can be planned at all: executed into the bin and
    scored."""
    world, robot, the_bin, bodies = cell.world, cell.robot, cell.the_bin, cell.bodies
    frame, scene, labels = view.frame, view.scene, view.labels
    tallest = max(r.top_m for r in view.regions)  # touching objects may still be one region: all in view
    seen = f"pick {index}: {len(view.regions)} objects seen"
    first_error: str | None = None
    chosen: tuple[Candidate, CyclePlan] | None = None

    def planned(c: Candidate) -> tuple[Candidate, CyclePlan] | None:
        nonlocal first_error
        assert c.pose is not None
        with timed(t, "plan"):
            plan, error = _planned(c.label, c.pose, robot, the_bin, scene, labels, frame.camera, settings, tallest)
        first_error = first_error or error
        return None if plan is None else (c, plan)

    for c in candidates:
        if c.error is not None:
            first_error = first_error or c.error
        elif c.clear and (chosen := planned(c)) is not None:
            break
    else:
        for c in candidates:
            if c.error is None and not c.clear and (chosen := planned(c)) is not None:
                break
    n_seen = len(view.regions)
    if chosen is None:
        shown = next((c for c in candidates if c.error is None), candidates[0] if candidates else None)
        picture = shown.draw((seen,)) if shown is not None else None
        box = shown.box_xy if shown is not None else None
        return Pick(index, None, False, str(first_error), n_seen, box, picture, t)
    best, plan = chosen
    assert best.pose is not None
    pose, box_xy = best.pose, best.box_xy
    picture = best.draw((seen,))
    target = _body_under(world, pose, {b: bodies[b] for b in left})
    name = bodies.get(target) if target is not None else None
    if target is None:
        return Pick(index, None, False, "no object under the grasp", n_seen, box_xy, picture, t)
    faults.nudge(world, target, settings.faults, world.rng)
    hook = (lambda i: on_step(world, i)) if on_step is not None else None
    with timed(t, "execute"):
        try:
            Executor(world, robot, target, world.table_id, settings.motion).run(plan.segments, hook, tail=plan.tail)
        except PlanningError as exc:  # the tail (stop, release, retreat) is planned on the way
            return Pick(index, name, False, f"planning: {exc}", n_seen, box_xy, picture, t)
        settle_all(world, list(bodies), settings.scene, settings.clear.settle_max_s)
    ok = the_bin.contains(world, target, settings.task.rest_speed_m_s)
    release = HandChecks.of(None, None, plan.release).release
    stuck = release is not None and release["held_after_release"] and not release["freed"]
    reason = None if ok else _why_not_in_the_bin(plan, stuck)
    if ok:  # the bin is emptied: a cleared object leaves the simulation (no pile of awake pieces in it)
        world.remove_body(target)
        del bodies[target]
    return Pick(index, name, ok, reason, n_seen, box_xy, picture, t, release)


def _why_not_in_the_bin(plan: CyclePlan, stuck: bool) -> str:
    """Why a pick's object is not in the bin, from the cycle's checks (:mod:`.in_hand`)."""
    checked = check_failure(plan.descent, plan.turn, plan.carry)
    if checked is not None:
        return checked
    return "object still in the hand after the release" if stuck else "object not in the bin"


def _planned(
    label: int,
    pose: GraspPose,
    robot: Robot,
    the_bin: Bin,
    scene,
    labels: np.ndarray,
    camera,
    settings: Settings,
    tallest_m: float,
) -> tuple[CyclePlan | None, str | None]:
    """The cycle of grasp ``pose`` of the object of mask region ``label`` into the bin, clear of
    everything up to ``tallest_m`` in view: (plan, None), or (None, why it cannot be planned)."""
    # Into the bin lengthwise: the section (TCP x, along the object at the grasp) turned onto the
    # bin's longer side, so a long object does not land across the walls.
    turn = fold_yaw(the_bin.long_axis_yaw_rad - pose.yaw_rad)
    centroid_xy = scene.footprint_centroid_xy(camera, labels == label)
    place_xy = place_tcp_target(pose, centroid_xy, the_bin.centre_xy_m, turn_rad=turn)
    try:
        plan = plan_cycle(
            robot,
            robot.kinematics,
            pose,
            place_xy,
            settings,
            place_surface_z=the_bin.floor_z_m,
            place_turn_rad=turn,
            obstacle_top_m=tallest_m,
            turn_at_lift=False,  # the bin takes any yaw within its walls: a refused turn is no reason to pick again
        )
    except PlanningError as exc:
        return None, f"planning: {exc}"
    return plan, None


def where_they_are(cell: ClearCell) -> None:
    """Sort the objects into the result's cleared, knocked off, out of view and left in view."""
    world, the_bin, bodies, camera, result = cell.world, cell.the_bin, cell.bodies, cell.camera, cell.result
    settings = result.settings
    table = table_polygon(settings.scene)
    view = view_polygon(camera, world.table_top_z)
    for body, name in bodies.items():
        xy = world.body_pose(body)[:2, 3]
        z = float(world.aabb(body)[1][2])
        if the_bin.contains(world, body, settings.task.rest_speed_m_s):  # fell in by itself (knocked in by a pick)
            result.cleared.append(name)
        elif z < world.table_top_z or not table.contains(Point(*xy)):
            result.knocked_off.append(name)
        elif not view.contains(Point(*xy)):
            result.out_of_view.append(name)
        else:
            result.left_in_view.append(name)


__all__ = [
    "ClearCell",
    "ClearResult",
    "ClearView",
    "Pick",
    "look",
    "open_clear",
    "pick_candidate",
    "pick_order",
    "run_clear",
]
