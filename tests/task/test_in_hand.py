"""The checks on the held object, from what the fingers sense: the turn at the lift, the transport
and the release (pipeline/task/in_hand.py, the tails of task/cycle_tails.py)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.settings import load_settings
from pipeline.settings.objects import ObjectPose
from pipeline.task.cycle import run_cycle
from pipeline.task.in_hand import CarryCheck, HandChecks, ReleaseCheck, TurnCheck


def test_the_turn_check_says_slipped_only_past_its_gap():
    check = TurnCheck(turn_rad=0.5, slip_gap_m=0.001)
    assert not check.judge(0.0009) and check.judge(-0.0011) and check.slipped
    assert not TurnCheck(0.5, 0.001).judge(None)  # the hold never ran: nothing to judge
    assert check.to_json() == pytest.approx({"turn_deg": np.degrees(0.5), "gap_change_mm": -1.1, "slipped": True})


def test_the_carry_check_says_dropped_when_the_pads_close_on_no_weight_or_meet():
    assert not CarryCheck(0.003, 0.001, 0.3, 0.2).judge(-0.002, 0.030, 0.0, 1.0)
    assert CarryCheck(0.003, 0.001, 0.3, 0.2).judge(-0.004, 0.026, 0.01, 1.0)  # closed 4 mm, no weight: pulled out
    assert not CarryCheck(0.003, 0.001, 0.3, 0.2).judge(
        -0.004, 0.026, 0.9, 1.0
    )  # closed, still carried: turned in the pads
    assert CarryCheck(0.003, 0.001, 0.3, 0.2).judge(0.0, 0.0005, 0.9, 1.0)  # met: nothing between the faces


def test_the_release_check_compares_the_load_with_the_weight_held():
    check = ReleaseCheck(load_fraction=0.3, load_min_n=0.2, retries=2)
    assert not check.still_held(None, 1.0) and check.loads_n == []  # no reading: nothing recorded
    assert check.still_held(0.5, 1.0) and not check.still_held(0.25, 1.0)
    assert check.held_after_release and check.freed and check.to_json()["shakes"] == 1
    # A held weight read as none (an object hanging off a pad): the least load still tells.
    assert ReleaseCheck(0.3, 0.2, 2).still_held(0.5, -1.6) and not ReleaseCheck(0.3, 0.2, 2).still_held(0.1, -1.6)
    assert HandChecks.of(None, None, ReleaseCheck(0.3, 0.2, 2)).release is None  # not reached


def write_box(folder, name, *, inertia, friction=0.8, size=(0.1, 0.03, 0.02), mass=0.06, rgba="0.2 0.3 0.8 1"):
    path = folder / f"{name}.urdf"
    ixx, iyy, izz = inertia
    path.write_text(f"""<robot name="{name}"><link name="box">
  <contact><lateral_friction value="{friction}"/></contact>
  <inertial><mass value="{mass}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>
  <visual><geometry><box size="{size[0]} {size[1]} {size[2]}"/></geometry>
    <material name="c"><color rgba="{rgba}"/></material></visual>
  <collision><geometry><box size="{size[0]} {size[1]} {size[2]}"/></geometry></collision>
</link></robot>""")
    return str(path)


def at_yaw(settings, yaw_deg: float, **objects):
    """``settings`` with the object laid at the centre of the view at ``yaw_deg`` (and objects keys)."""
    pose = ObjectPose(x_m=0.45, y_m=0.0, yaw_deg=yaw_deg)
    return settings.model_copy(update={"objects": settings.objects.model_copy(update={"pose": pose, **objects})})


@pytest.mark.slow
def test_an_object_made_to_slip_is_sensed_set_back_and_placed_without_the_turn(tmp_path):
    # Low friction and a large moment about the vertical, kept as given: the pads rub round the box
    # when the tool turns 60 deg at the lift. Only the pad gap tells (a 100 x 30 mm section widens
    # as they turn); the cell sets it back down, grasps it again and places it as grasped.
    settings = at_yaw(load_settings(), 60.0, inertia="as_given")
    box = write_box(tmp_path, "slippery", inertia=(0.5, 0.5, 0.5), friction=0.3)
    r = run_cycle(settings, box, seed=25001)
    first = r.attempts[0].score
    assert first is not None and first.place_turn["slipped"], first
    assert abs(first.place_turn["gap_change_mm"]) > 1000 * settings.motion.turn_slip_gap_m
    assert "turned in the pads at the lift" in r.attempts[0].failure_reason
    assert r.success, r.failure_reason
    assert r.score.place_turn is None  # the second attempt made no turn
    assert r.score.place_error_mm < 10.0


@pytest.mark.slow
def test_a_box_that_turns_with_the_pads_passes_the_turn_check(tmp_path):
    settings = at_yaw(load_settings(), 60.0)
    box = write_box(tmp_path, "plain", inertia=(1e-5, 5e-5, 5e-5))
    r = run_cycle(settings, box, seed=25001)
    assert r.success and len(r.attempts) == 1, r.failure_reason
    turn = r.score.place_turn
    assert turn is not None and not turn["slipped"] and abs(turn["turn_deg"]) > 1.0
    assert abs(turn["gap_change_mm"]) < 1000 * settings.motion.turn_slip_gap_m


@pytest.mark.slow
def test_an_object_wedged_between_the_fingers_is_noticed_after_the_release(tmp_path):
    # Glued to a finger once it is lifted (a fixed constraint, the test's stand-in for a wedge):
    # the release check feels its weight after the release, goes back down, opens wide and shakes,
    # twice, and the score says it is still in the hand instead of calling the place done.
    settings = load_settings()
    box = write_box(tmp_path, "wedged", inertia=(1e-5, 5e-5, 5e-5))
    glued = {}

    def glue(world, i):
        if glued:
            return
        b = world.bullet
        bodies = [b.getBodyUniqueId(k) for k in range(b.getNumBodies())]
        robot = max(bodies, key=b.getNumJoints)
        obj = next(x for x in bodies if b"box" in b.getBodyInfo(x) or b"wedged" in b.getBodyInfo(x))
        pos = b.getBasePositionAndOrientation(obj)[0]
        if pos[2] < world.table_top_z + 0.05:
            return
        finger = next(
            j for j in range(b.getNumJoints(robot)) if b.getJointInfo(robot, j)[12].decode() == "panda_leftfinger"
        )
        state = b.getLinkState(robot, finger)
        inv_pos, inv_orn = b.invertTransform(state[0], state[1])
        rel_pos, rel_orn = b.multiplyTransforms(inv_pos, inv_orn, *b.getBasePositionAndOrientation(obj))
        glued["id"] = b.createConstraint(robot, finger, obj, -1, b.JOINT_FIXED, [0, 0, 0], rel_pos, [0, 0, 0], rel_orn)

    r = run_cycle(
        settings.model_copy(update={"task": settings.task.model_copy(update={"max_attempts": 1})}),
        box,
        25002,
        on_step=glue,
    )
    assert glued, "the box was never lifted"
    release = r.score.release
    assert release["held_after_release"] and not release["freed"]
    assert release["shakes"] == settings.motion.release_retries
    assert r.failure_reason == "object still in the hand after the release" and not r.success
    names = [s.name for s in r.log.segments]
    assert names.count("leave") == settings.motion.release_retries + 1 and "shake_0" in names
