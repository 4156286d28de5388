"""The executor in a real World with the Panda, a few physics steps at a time: the log's shape and
phases, the gripper command of each segment, and the contact classification (finger pad on the
object, any other robot link on the object or the table, everything else ignored)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.frames import make_T
from pipeline.motion.execution import Executor
from pipeline.motion.execution_log import UnwantedContact
from pipeline.motion.planning import Segment
from pipeline.perception.locate import R_WORLD_TCP_DOWN
from pipeline.settings import load_settings

HALF = 0.005  # half side of the small boxes put against the robot
MOTION = load_settings().motion


def at_tcp(robot, offset_tcp) -> np.ndarray:
    """World point at ``offset_tcp`` in the TCP frame (z along the tool, y the closing axis)."""
    T = robot.tcp_pose()
    return T[:3, :3] @ np.asarray(offset_tcp, float) + T[:3, 3]


def static_box(world, centre, half=(HALF, HALF, HALF)) -> int:
    return world.add_box(list(half), make_T(t=centre), rgba=(1, 0, 0, 1), mass=0.0)


def far_box(world) -> int:
    """A static box nowhere near the robot (an 'object' nothing touches)."""
    return static_box(world, [0.8, 0.35, world.table_top_z + HALF])


def still(robot, name, steps, opening=None, grip=False, until=None) -> Segment:
    """Hold the current arm configuration for ``steps`` samples (open to ``opening``, or grip)."""
    q = np.repeat(robot.q()[None], steps, axis=0)
    opening = None if grip else (opening or robot.gripper.max_opening_m)
    t = np.arange(steps) * robot.world.time_step_s
    return Segment(name, "joint", t, q, np.zeros_like(q), np.zeros_like(q), opening, until)


def hand_box(world, robot) -> int:
    """A box inside the hand's palm, between the fingers' roots: touches panda_hand only."""
    return static_box(world, at_tcp(robot, [0.0, 0.0, -0.043]))


def pad_box(world, robot, side: int) -> int:
    """A box pressed 1 mm into the inner face of one finger pad (``side`` +1 or -1 along TCP y)."""
    y = side * (robot.gripper.max_opening_m / 2 - HALF + 0.001)
    return static_box(world, at_tcp(robot, [0.0, y, 0.003]), half=(0.01, HALF, 0.008))


def links_touching(world, robot, body) -> set[int]:
    """Robot link indices touching ``body`` after the last step (PyBullet contact points: linkIndexA)."""
    return {c.link if hasattr(c, "link") else c[3] for c in world.contact_points(robot.body, body)}


# --- the log ---------------------------------------------------------------------------------------


def test_log_has_one_row_per_step_and_the_phases_partition_them(cell):
    world, robot = cell
    box = far_box(world)
    dt = world.time_step_s
    home = robot.q()
    n1 = 4
    qd = np.linspace(0.01, 0.07, robot.n_arm)
    t = np.arange(n1) * dt
    moving = Segment(
        "approach",
        "joint",
        t,
        home + np.outer(t, qd),
        np.tile(qd, (n1, 1)),
        np.zeros((n1, robot.n_arm)),
        robot.gripper.max_opening_m,
    )
    segs = [moving, still(robot, "close", 1), still(robot, "lift", 3)]
    calls: list[int] = []
    step0 = world.step_count
    log = Executor(world, robot, box, world.table_id, MOTION).run(segs, on_step=calls.append)
    n = sum(len(s.t_s) for s in segs)
    assert n == 8
    assert world.step_count - step0 == n and calls == list(range(n))
    np.testing.assert_allclose(log.t_s, np.arange(1, n + 1) * dt)
    for name in ("q_cmd", "qd_cmd", "qdd_cmd", "q_meas"):
        assert getattr(log, name).shape == (n, robot.n_arm), name
    for name, shape in (
        ("obj_pos", (n, 3)),
        ("obj_quat", (n, 4)),
        ("opening_m", (n,)),
        ("finger_force_n", (n, 2)),
        ("pads_on_object", (n, 2)),
    ):
        assert getattr(log, name).shape == shape, name
    np.testing.assert_array_equal(log.q_cmd, np.concatenate([s.q for s in segs]))
    np.testing.assert_array_equal(log.qd_cmd, np.concatenate([s.qd for s in segs]))
    np.testing.assert_array_equal(log.qdd_cmd, np.concatenate([s.qdd for s in segs]))
    assert np.abs(log.q_meas - log.q_cmd).max() < 0.01  # measured after each step, close to the command
    np.testing.assert_array_equal(log.q_meas[-1], robot.q())  # ... and measured, not copied
    assert np.abs(log.q_meas - log.q_cmd).max() > 0
    # Phases: in order, contiguous, covering every row exactly once.
    assert [(p.name, p.kind) for p in log.phases] == [(s.name, s.kind) for s in segs]
    assert [(p.start, p.end) for p in log.phases] == [(0, 4), (4, 5), (5, 8)]
    assert log.last_index("lift") == n - 1 and log.last_index("close") == 4
    with pytest.raises(KeyError):
        log.phase("hold")
    # One end state per phase; the last is the state after the last step.
    assert log.tcp_pos_end.shape == (3, 3) and log.obj_min_z_end.shape == (3,)
    np.testing.assert_allclose(log.tcp_pos_end[-1], robot.tcp_pose()[:3, 3])
    assert log.obj_min_z_end[-1] == pytest.approx(world.table_top_z, abs=1e-3)  # the box lies on the table
    np.testing.assert_allclose(log.obj_pos, np.tile(world.body_pose(box)[:3, 3], (n, 1)))
    assert log.opening_m[-1] == pytest.approx(robot.opening_m())
    assert log.unwanted == () and not log.pads_on_object.any() and log.wall_s > 0


def test_each_segment_commands_the_gripper(cell):
    world, robot = cell
    box = far_box(world)
    segs = [still(robot, "close", 6, grip=True), still(robot, "release", 6, opening=robot.gripper.max_opening_m)]
    log = Executor(world, robot, box, world.table_id, MOTION).run(segs)
    close, release = log.phase("close"), log.phase("release")
    grip = log.opening_m[close.start : close.end]
    assert np.all(np.diff(grip) < 0) and grip[-1] < robot.gripper.max_opening_m - 0.003  # closing
    assert log.opening_m[release.end - 1] > grip[-1]  # opening again


# --- contacts ----------------------------------------------------------------------------------------


def test_the_hand_on_the_object_is_an_unwanted_contact_once_per_phase(cell):
    world, robot = cell
    box = hand_box(world, robot)
    dt = world.time_step_s
    log = Executor(world, robot, box, world.table_id, MOTION).run([still(robot, "descend", 4), still(robot, "lift", 3)])
    assert links_touching(world, robot, box) == {robot.index.links["panda_hand"]}
    assert log.unwanted == (
        UnwantedContact("descend", pytest.approx(1 * dt), "panda_hand", "object"),
        UnwantedContact("lift", pytest.approx(5 * dt), "panda_hand", "object"),
    )
    assert not log.pads_on_object.any()


@pytest.mark.parametrize("side", [1, -1])
def test_one_pad_on_the_object_is_a_pad_contact_not_an_unwanted_one(cell, side):
    world, robot = cell
    box = pad_box(world, robot, side)
    log = Executor(world, robot, box, world.table_id, MOTION).run([still(robot, "close", 3)])
    touching = links_touching(world, robot, box)
    assert len(touching) == 1 and touching <= set(robot.fingers)
    k = robot.fingers.index(touching.pop())  # columns of pads_on_object follow robot.fingers
    assert log.pads_on_object[:, k].all() and not log.pads_on_object[:, 1 - k].any()
    assert log.unwanted == ()


def test_both_pads_on_the_object(cell):
    world, robot = cell
    y = robot.gripper.max_opening_m / 2 + 0.0015
    box = static_box(world, at_tcp(robot, [0.0, 0.0, 0.003]), half=(0.01, y, 0.008))
    log = Executor(world, robot, box, world.table_id, MOTION).run([still(robot, "close", 3)])
    assert links_touching(world, robot, box) == set(robot.fingers)
    assert log.pads_on_object.all() and log.unwanted == ()


def test_a_pad_on_the_table_is_neither_unwanted_nor_on_the_object(cell):
    world, robot = cell
    box = far_box(world)
    # TCP down over the table, the pads' ends 1 mm into the table top.
    T = make_T(R_WORLD_TCP_DOWN, [0.5, 0.0, world.table_top_z + robot.gripper.pad_below_tcp_m - 0.001])
    q = robot.kinematics.reach(T, robot.q(), robot.settings)
    assert q is not None
    robot.reset(q, opening_m=robot.gripper.max_opening_m)
    log = Executor(world, robot, box, world.table_id, MOTION).run([still(robot, "descend", 3)])
    touching = links_touching(world, robot, world.table_id)
    assert touching and touching <= set(robot.fingers)
    assert log.unwanted == () and not log.pads_on_object.any()


def test_another_link_on_the_table_is_an_unwanted_contact(cell):
    # The executor tells the table by its body id: here the box in the palm is that body.
    world, robot = cell
    table = hand_box(world, robot)
    log = Executor(world, robot, far_box(world), table, MOTION).run([still(robot, "place", 3)])
    assert log.unwanted == (UnwantedContact("place", pytest.approx(world.time_step_s), "panda_hand", "table"),)
    assert not log.pads_on_object.any()


def test_a_pad_on_the_body_given_as_table_is_not_a_pad_contact(cell):
    world, robot = cell
    table = pad_box(world, robot, 1)
    log = Executor(world, robot, far_box(world), table, MOTION).run([still(robot, "place", 3)])
    assert links_touching(world, robot, table) and log.unwanted == () and not log.pads_on_object.any()


def test_contacts_with_other_bodies_are_ignored(cell):
    world, robot = cell
    hand_other, pad_other = hand_box(world, robot), pad_box(world, robot, -1)
    log = Executor(world, robot, far_box(world), world.table_id, MOTION).run([still(robot, "transport", 3)])
    assert links_touching(world, robot, hand_other) and links_touching(world, robot, pad_other)
    assert log.unwanted == () and not log.pads_on_object.any()


# --- a close that waits for the grip ---------------------------------------------------------------


def test_a_close_that_waits_for_the_grip_ends_once_the_fingers_squeeze(cell):
    world, robot = cell
    box = static_box(world, at_tcp(robot, [0.0, 0.0, 0.003]), half=(0.01, 0.01, 0.008))  # 20 mm between the pads
    segs = [still(robot, "close", 240, grip=True, until="gripped"), still(robot, "lift", 5, grip=True)]
    log = Executor(world, robot, box, world.table_id, MOTION).run(segs)
    close = log.phase("close")
    assert close.end - close.start < 240  # ended early ...
    assert log.finger_force_n[close.end - 1].min() >= MOTION.grip_force_fraction * robot.spec.grip_force_n
    assert abs(log.opening_m[close.end - 1] - 0.02) < 0.002  # ... on the box
    assert log.phase("lift").end == len(log.t_s) == close.end + 5  # the rest follows at once
    assert log.q_cmd.shape == (len(log.t_s), robot.n_arm) and log.pads_on_object[close.end - 1].all()


def test_a_plain_close_runs_its_whole_duration(cell):
    world, robot = cell
    box = static_box(world, at_tcp(robot, [0.0, 0.0, 0.003]), half=(0.01, 0.01, 0.008))
    log = Executor(world, robot, box, world.table_id, MOTION).run([still(robot, "close", 120, grip=True)])
    assert len(log.t_s) == 120


def test_a_release_that_waits_for_the_pads_ends_once_they_are_open(cell):
    world, robot = cell
    box = far_box(world)
    Executor(world, robot, box, world.table_id, MOTION).run([still(robot, "close", 60, opening=0.02)])
    wide = robot.gripper.max_opening_m
    log = Executor(world, robot, box, world.table_id, MOTION).run([still(robot, "release", 240, wide, until="opened")])
    assert len(log.t_s) < 240
    assert abs(log.opening_m[-1] - wide) <= MOTION.open_tolerance_m
    assert abs(log.opening_m[-2] - wide) > MOTION.open_tolerance_m  # it ended on the first step there


# --- solver effort and sleep -----------------------------------------------------------------------


def _resting_box(world) -> int:
    """A dynamic 2 cm cube resting on the table, far from the robot, settled."""
    body = world.add_box([0.01, 0.01, 0.01], make_T(t=[0.6, 0.3, world.table_top_z + 0.01]), mass=0.05)
    world.step(60)
    return body


def test_a_resting_untouched_object_sleeps_and_a_touch_wakes_it(cell, settings):
    world, robot = cell
    box = _resting_box(world)
    n = settings.scene.sleep_after_steps
    Executor(world, robot, box, world.table_id, MOTION).run([still(robot, "approach", n + 2)])
    # Asleep: the simulator no longer moves it, not even when gravity points up.
    world.bullet.setGravity(0.0, 0.0, 9.81)
    z0 = world.position_quat(box)[0][2]
    world.step(30)
    assert world.position_quat(box)[0][2] == pytest.approx(z0, abs=1e-9)
    # A knock wakes it: a second box slid into it at 0.6 m/s pushes it along the table.
    world.bullet.setGravity(0.0, 0.0, -9.81)
    x0 = world.position_quat(box)[0][0]
    other = world.add_box([0.01, 0.01, 0.01], make_T(t=[0.575, 0.3, world.table_top_z + 0.01]), mass=0.05)
    world.bullet.resetBaseVelocity(other, [0.6, 0.0, 0.0])
    world.step(30)
    assert world.position_quat(box)[0][0] > x0 + 0.002


def test_with_sleep_off_the_resting_object_stays_awake(cell, settings):
    world, robot = cell
    box = _resting_box(world)
    awake = MOTION.model_copy()
    scene = settings.scene.model_copy(update={"sleep_at_rest": False})
    world.scene = scene
    Executor(world, robot, box, world.table_id, awake).run([still(robot, "approach", scene.sleep_after_steps + 2)])
    world.bullet.setGravity(0.0, 0.0, 9.81)
    z0 = world.position_quat(box)[0][2]
    world.step(30)
    assert world.position_quat(box)[0][2] > z0 + 0.001


def test_solver_effort_follows_what_the_gripper_does(cell):
    world, robot = cell
    box = far_box(world)
    ex = Executor(world, robot, box, world.table_id, MOTION)
    open_seg, close_seg = still(robot, "approach", 1), still(robot, "close", 1, grip=True, until="gripped")
    assert ex._mode_for(open_seg, set()) == "full"  # the box is not known to rest yet
    ex._still_steps = ex.sleep_after_steps  # ... now it sleeps
    assert ex._mode_for(open_seg, set()) == "free"  # home: the gripper far above the table and the box
    assert ex._mode_for(open_seg, {(robot.fingers[0], world.table_id)}) == "full"  # touching something
    assert ex._mode_for(close_seg, set()) == "full"  # closing
    assert ex._mode_for(still(robot, "hold", 1, grip=True), set()) == "holding"  # closed and squeezing
    assert ex._clear()
    near = static_box(world, at_tcp(robot, [0.0, 0.0, 0.02]))  # 2 cm beyond the TCP, below the pads
    assert not Executor(world, robot, near, world.table_id, MOTION)._clear()
