"""One pick-and-place cycle, end to end: capture -> detect -> locate -> plan -> execute -> score.

:func:`run_cycle` builds a fresh :class:`~pipeline.sim.world.World` (the only holder of simulator
state), seeds one ``numpy.random.Generator`` with ``seed`` and passes it down, and returns a
:class:`CycleResult`; :mod:`pipeline.runs.runlog` writes it out. Nothing here knows whether it runs
alone or in a batch (``pickdemo bench`` calls the same function in worker processes).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..detector import GraspPx
from ..frames import make_T
from ..motion import planning
from ..motion.execution import ExecutionLog, Executor
from ..motion.planning import Limits, PlanningError, Segment
from ..objects.source import resolve
from ..objects.spawn import SpawnedObject, centroid_pose, spawn
from ..perception.camera import RGBDFrame, model_camera
from ..perception.locate import GraspPose, locate
from ..perception.segmentation import SceneMask, segment
from ..robot.arm import Robot
from ..robot.description import load_robot_description
from ..robot.kinematics import Kinematics
from ..settings import DetectorSettings, Settings
from ..sim.world import World
from .detection import detect_grasp
from .scoring import Score, score_cycle


@dataclass
class CycleResult:
    """Everything a cycle produced (in-memory; :mod:`pipeline.runs.runlog` writes it out).

    ``score`` is None when the cycle stopped before execution (no grip zone, unreachable target);
    ``failure_reason`` then says why.
    """

    object_name: str
    seed: int
    settings: Settings
    detector: DetectorSettings | None = None
    frame: RGBDFrame | None = None
    scene: SceneMask | None = None
    grasp_px: GraspPx | None = None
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

    @property
    def success(self) -> bool:
        return self.score is not None and self.score.success


@contextmanager
def _timed(timings: dict[str, float], stage: str):
    t0 = time.perf_counter()
    try:
        yield
    finally:
        timings[stage] = timings.get(stage, 0.0) + time.perf_counter() - t0


def joint_limits(robot: Robot, speed_factor: float) -> Limits:
    """The robot's joint limits scaled by ``speed_factor`` (velocity f, acceleration f^2, jerk f^3)."""
    s = robot.spec
    base = Limits(
        np.asarray(s.max_velocity_rad_s), np.asarray(s.max_acceleration_rad_s2), np.asarray(s.max_jerk_rad_s3)
    )
    return base.scaled(speed_factor)


def cartesian_limits(settings: Settings) -> Limits:
    """Limits on (x, y, z, yaw) of straight TCP lines: m/s, m/s^2, m/s^3 and rad/s, rad/s^2, rad/s^3."""
    m = settings.motion
    lin = lambda v: [v, v, v]  # noqa: E731
    return Limits(
        np.array(lin(m.cartesian_speed_m_s) + [math.radians(m.yaw_speed_deg_s)]),
        np.array(lin(m.cartesian_accel_m_s2) + [math.radians(m.yaw_accel_deg_s2)]),
        np.array(lin(m.cartesian_jerk_m_s3) + [math.radians(m.yaw_jerk_deg_s3)]),
    )


def _path_solver(kinematics: Kinematics, settings: Settings) -> planning.PathSolver:
    """Straight lines on ``kinematics``: IK of one knot, warm-started from the previous one (no
    restarts: a restart could jump to another branch mid-line); a knot farther than
    ``motion.path_ik_max_error_m`` / ``path_ik_max_error_deg`` from its target is out of reach
    (:class:`PlanningError`). Knot spacing and the spline's allowed deviation from ``motion``."""
    r, m = settings.robot, settings.motion
    tol_m, tol_rad = r.ik_tolerance_m, math.radians(r.ik_tolerance_deg)
    max_m, max_rad = m.path_ik_max_error_m, math.radians(m.path_ik_max_error_deg)

    def ik(T: np.ndarray, seed: np.ndarray) -> np.ndarray:
        q, dp, dr = kinematics.ik(T, seed, tol_m, tol_rad, r.ik_max_iterations)
        if dp > max_m or dr > max_rad:
            raise PlanningError(f"TCP pose at ({T[0, 3]:.3f}, {T[1, 3]:.3f}, {T[2, 3]:.3f}) m is out of reach")
        return q

    return planning.PathSolver(
        ik=ik,
        fk=kinematics.fk,
        knot_spacing_m=m.path_knot_spacing_m,
        knot_spacing_rad=math.radians(m.path_knot_spacing_deg),
        max_deviation_m=m.path_max_deviation_m,
        max_deviation_rad=math.radians(m.path_max_deviation_deg),
        max_refinements=m.path_max_refinements,
    )


def _endpoint(kinematics: Kinematics, T: np.ndarray, seed: np.ndarray, what: str, settings: Settings) -> np.ndarray:
    """(7,) joints of an isolated target ``T_world_tcp`` (pre-grasp, place): warm start from ``seed``,
    then ``robot.ik_restarts`` cold restarts; :class:`PlanningError` when none reaches it."""
    q = kinematics.reach(T, seed, settings.robot)
    if q is None:
        raise PlanningError(f"{what} at ({T[0, 3]:.3f}, {T[1, 3]:.3f}, {T[2, 3]:.3f}) m is out of reach")
    return q


def _raised(T: np.ndarray, dz: float) -> np.ndarray:
    out = T.copy()
    out[2, 3] += dz
    return out


def plan_cycle(
    robot: Robot, kinematics: Kinematics, grasp: GraspPose, place_tcp_xy: np.ndarray, settings: Settings
) -> tuple[list[Segment], Limits]:
    """All segments of the cycle, from home back to home, and the joint limits they respect.

    ``kinematics`` (usually ``robot.kinematics``) solves the endpoints and every straight-line sample.
    """
    m = settings.motion
    dt = robot.world.time_step_s
    allowed = joint_limits(robot, m.speed_factor)
    cart = cartesian_limits(settings)
    path = _path_solver(kinematics, settings)
    home = robot.spec.home_rad
    open_m = grasp.opening_m
    T_grasp = grasp.T_world_tcp
    T_pre = _raised(T_grasp, m.pregrasp_height_m)
    T_lift = _raised(T_grasp, m.lift_height_m)
    T_place = make_T(T_grasp[:3, :3], [place_tcp_xy[0], place_tcp_xy[1], T_grasp[2, 3] + m.release_above_m])
    T_preplace = _raised(T_place, m.lift_height_m - m.release_above_m)
    T_retreat = _raised(T_place, m.retreat_height_m)
    q_pre = _endpoint(kinematics, T_pre, home, "the pre-grasp pose", settings)
    q_preplace = _endpoint(kinematics, T_preplace, q_pre, "the place target", settings)

    def line(name, T0, T1, q0, gripper):
        return planning.cartesian_line(
            name,
            T0,
            T1,
            q0,
            path,
            cart,
            allowed,
            dt,
            gripper,
            replan_scale=m.replan_speed_scale,
            max_replans=m.max_replans,
        )

    segs = [planning.joint_move("approach", home, q_pre, allowed, dt, open_m)]
    segs.append(line("descend", T_pre, T_grasp, q_pre, open_m))
    q_grasp = segs[-1].q[-1]
    segs.append(planning.hold("close", q_grasp, m.close_max_s, dt, None, until="gripped"))
    segs.append(line("lift", T_grasp, T_lift, q_grasp, None))
    q_lift = segs[-1].q[-1]
    segs.append(planning.hold("hold", q_lift, m.hold_s, dt, None))
    segs.append(planning.joint_move("transport", q_lift, q_preplace, allowed, dt, None))
    segs.append(line("place", T_preplace, T_place, q_preplace, None))
    q_place = segs[-1].q[-1]
    # Released wide open: an object that shifted in the hand must not stay on a pad during the retreat.
    release_m = robot.gripper.max_opening_m
    segs.append(planning.hold("release", q_place, m.release_max_s, dt, release_m, until="opened"))
    segs.append(line("retreat", T_place, T_retreat, q_place, release_m))
    segs.append(planning.joint_move("home", segs[-1].q[-1], home, allowed, dt, release_m))
    return segs, allowed


def place_tcp_target(
    grasp: GraspPose, grasp_px: GraspPx, frame: RGBDFrame, place_xy: tuple[float, float], flattened: bool = True
) -> np.ndarray:
    """TCP (x, y) that puts the *detected* centroid on ``place_xy``: the grasp keeps its in-hand offset.

    ``flattened``: the centroid is a pixel of the flattened mask (at the table plane), else of the
    camera image (taken at the height of the surface under the grasp).
    """
    plane_z = float(grasp.surface_world[2] - grasp.object_height_m) if flattened else float(grasp.surface_world[2])
    centroid_world = frame.camera.pixel_to_plane(np.asarray(grasp_px.centroid_uv), plane_z)
    offset = centroid_world[:2] - grasp.T_world_tcp[:2, 3]
    return np.asarray(place_xy, dtype=float) - offset


def _object_speed(world: World, body: int) -> float:
    lin, _ = world.base_velocity(body)
    return float(np.linalg.norm(lin))


def run_cycle(
    settings: Settings,
    object_ref: str | None = None,
    seed: int = 0,
    gui: bool = False,
    on_step: Callable[[World, int], None] | None = None,
) -> CycleResult:
    """Run one cycle on ``object_ref`` (default ``objects.name``) with the generator seeded by ``seed``.

    Bad input (unknown object, broken URDF, bad config) raises :class:`~pipeline.errors.InputError`;
    a task that fails (no grip zone, out of reach, dropped object) is reported in the result.
    """
    ref = object_ref or settings.objects.name
    result = CycleResult(object_name=ref, seed=seed, settings=settings)
    t = result.timings_s
    rng = np.random.default_rng(seed)
    with _timed(t, "setup"):
        asset = resolve(ref, settings.objects)
        result.object_name = getattr(asset, "name", ref)
        description = load_robot_description(settings.robot.description)
    world = World(settings.scene, rng, gui=gui)
    try:
        with _timed(t, "setup"):
            robot = Robot(world, description, settings.robot, visuals=gui or on_step is not None)
            chain = robot.kinematics  # the arm's Pinocchio kinematics (pipeline/robot/kinematics.py)
            result.joint_names = list(robot.spec.arm_joints)
            obj: SpawnedObject = spawn(world, asset, settings.objects)
            _mark_place(world, settings)
            _settle_before_capture(world, obj.body_id, settings)
            result.true_centroid_world = centroid_pose(world, obj.body_id)[:3, 3].copy()
        with _timed(t, "capture"):
            result.frame = world.capture(model_camera(settings))
        flattened = settings.perception.source == "depth"
        with _timed(t, "perceive"):
            result.scene = segment(result.frame, world.table_top_z, settings.perception)
        with _timed(t, "detect"):
            image = result.scene.gray if flattened else result.frame.gray
            result.grasp_px, result.detector, opening = detect_grasp(
                image, robot.gripper, result.frame.camera, settings
            )
        if not result.grasp_px.found:
            result.failure_reason = f"detector: {result.grasp_px.reason}"
            return result
        with _timed(t, "locate"):
            result.grasp = locate(
                result.grasp_px,
                result.frame,
                result.scene,
                robot.gripper,
                settings.locate,
                result.detector.work_size,
                opening,
                flattened,
            )
            result.place_tcp_xy = place_tcp_target(
                result.grasp, result.grasp_px, result.frame, settings.task.place_xy_m, flattened
            )
        try:
            with _timed(t, "plan"):
                result.segments, result.allowed = plan_cycle(robot, chain, result.grasp, result.place_tcp_xy, settings)
        except PlanningError as exc:
            result.failure_reason = f"planning: {exc}"
            return result
        with _timed(t, "execute"):
            hook = (lambda i: on_step(world, i)) if on_step is not None else None
            executor = Executor(world, robot, obj.body_id, world.table_id, settings.motion)
            result.log = executor.run(result.segments, hook)
            speed = _settle(world, obj.body_id, settings)
        with _timed(t, "score"):
            result.score = score_cycle(
                result.log,
                result.segments,
                result.allowed,
                result.joint_names,
                settings.task,
                world.table_top_z,
                result.grasp.T_world_tcp,
                result.true_centroid_world[:2],
                speed,
            )
        result.failure_reason = result.score.failure_reason
        return result
    finally:
        world.close()


def _settle(world: World, body: int, settings: Settings) -> float:
    """Step until the object is at rest (or ``task.rest_wait_s`` passes); its final speed, m/s."""
    for _ in range(world.steps_for(settings.task.rest_wait_s)):
        speed = _object_speed(world, body)
        if speed <= settings.task.rest_speed_m_s:
            return speed
        world.step()
    return _object_speed(world, body)


def _settle_before_capture(world: World, body: int, settings: Settings) -> int:
    """Step until the dropped object has been at rest (``scene.sleep_speed_m_s`` /
    ``sleep_spin_rad_s``) for ``scene.sleep_after_steps`` steps, at most ``motion.settle_max_s``;
    it then sleeps until the fingers come near (``scene.sleep_at_rest``). The steps taken."""
    scene = settings.scene
    still = 0
    n_max = world.steps_for(settings.motion.settle_max_s)
    for n in range(1, n_max + 1):
        world.step()
        still = still + 1 if world.slower_than(body, scene.sleep_speed_m_s, scene.sleep_spin_rad_s) else 0
        if still >= scene.sleep_after_steps:
            if scene.sleep_at_rest:
                world.put_to_sleep(body)
            return n
    return n_max


def _mark_place(world: World, settings: Settings) -> int:
    """A thin, non-colliding coloured square on the table at the place target."""
    task = settings.task
    half, half_z = task.place_marker_size_m / 2.0, task.place_marker_thickness_m / 2.0
    x, y = task.place_xy_m
    T = make_T(t=[x, y, world.table_top_z + half_z])
    return world.add_box([half, half, half_z], T, rgba=task.place_marker_rgba, collide=False)


__all__ = ["CycleResult", "run_cycle", "plan_cycle"]
