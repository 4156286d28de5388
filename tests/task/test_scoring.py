"""score_cycle on synthetic execution logs: every outcome, every failure reason, each threshold on
both sides, the limit report, slip, grasp offsets and contacts (no physics)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pipeline.frames import make_T
from pipeline.motion.execution_log import UnwantedContact
from pipeline.motion.planning import LIMIT_SLACK
from pipeline.task.scoring import PlacedPose, joint_limit_report, score_cycle
from tests.conftest import (
    DOF,
    DT_S,
    GRASP_TCP,
    OBJ_BELOW_TCP,
    OBJ_POS,
    PHASES,
    PLACE_TCP,
    PLACE_XY,
    TABLE_Z,
    TCP_END,
    cycle_segments,
    execution_log,
    limits,
    segment,
    synthetic_task,
)

JOINTS = [f"j{k}" for k in range(DOF)]
TRUE_XY = GRASP_TCP[:2] + [0.003, -0.004]  # the planned grasp is 5 mm from the true centroid


@pytest.fixture(scope="module")
def task(settings):
    return synthetic_task(settings.task)


def score(
    task, log=None, segments=None, allowed=None, speed=0.0, table_z=TABLE_Z, true_xy=TRUE_XY, failure_reason=None
):
    log = log if log is not None else execution_log()
    if segments is not None:
        log = dataclasses.replace(log, segments=tuple(segments))
    return score_cycle(
        log,
        allowed=allowed if allowed is not None else limits(),
        joint_names=JOINTS,
        task=task,
        table_z=table_z,
        T_world_tcp_grasp=make_T(t=GRASP_TCP),
        true_centroid_xy=np.asarray(true_xy),
        final_speed_m_s=speed,
        placed=PlacedPose(log.obj_pos[-1, :2], 0.0),  # the footprint centroid: the centroid's vertical projection
        failure_reason=failure_reason,
    )


def held_at_hold(lowest_z):
    """A log whose object's lowest point is ``lowest_z`` at the end of the hold."""
    return execution_log(min_z_end={"hold": lowest_z})


def placed_at(offset_xy):
    """A log whose object ends ``offset_xy`` from the place target."""
    return execution_log(final_obj_pos=[PLACE_XY[0] + offset_xy[0], PLACE_XY[1] + offset_xy[1], OBJ_POS["home"][2]])


def test_clean_cycle_succeeds(task):
    s = score(task)
    assert s.success and s.grasp_success and s.place_success
    assert s.failure_reason is None
    assert s.pads_on_object_after_hold and s.at_rest
    assert s.lift_height_mm == pytest.approx((TCP_END["hold"][2] - 2 * OBJ_BELOW_TCP - TABLE_Z) * 1000)
    assert s.place_error_mm == pytest.approx(0.0, abs=1e-9)
    assert s.slip_mm == pytest.approx(0.0, abs=1e-9)
    assert s.unwanted_contacts == [] and s.limits_respected
    assert s.to_json()["success"] is True


# --- grasp: lifted high enough -------------------------------------------------------------------


def test_lift_exactly_at_the_minimum_passes(task):
    s = score(task, held_at_hold(TABLE_Z + task.lift_min_m))
    assert s.grasp_success and s.success
    assert s.lift_height_mm == pytest.approx(task.lift_min_m * 1000)


def test_lift_a_millimetre_short_is_not_lifted(task):
    s = score(task, held_at_hold(TABLE_Z + task.lift_min_m - 0.001))
    assert not s.grasp_success and not s.place_success and not s.success
    assert s.failure_reason == "object not lifted"
    assert s.lift_height_mm == pytest.approx(task.lift_min_m * 1000 - 1)
    assert s.slip_mm is None  # no slip without a grasp


def test_lift_is_measured_from_the_table_top(task):
    lowest = TABLE_Z + task.lift_min_m + 0.01
    assert score(task, held_at_hold(lowest), table_z=TABLE_Z).grasp_success
    raised = score(task, held_at_hold(lowest), table_z=TABLE_Z + 0.02)
    assert raised.failure_reason == "object not lifted"
    assert raised.lift_height_mm == pytest.approx((task.lift_min_m - 0.01) * 1000)


def test_only_the_end_of_the_hold_counts_for_the_lift(task):
    # Low at the end of the lift and of the transport, high at the end of the hold: a grasp.
    log = execution_log(min_z_end={"lift": TABLE_Z, "transport": TABLE_Z})
    assert score(task, log).grasp_success


# --- grasp: both pads on the object --------------------------------------------------------------


@pytest.mark.parametrize("pad", [0, 1])
def test_a_pad_off_at_the_end_of_the_hold_is_not_held(task, pad):
    log = execution_log()
    log.pads_on_object[log.last_index("hold"), pad] = False
    s = score(task, log)
    assert not s.grasp_success and not s.success and not s.pads_on_object_after_hold
    assert s.failure_reason == "object not held between the pads"


def test_pads_off_before_the_last_hold_step_do_not_matter(task):
    log = execution_log()
    hold = log.phase("hold")
    log.pads_on_object[hold.start : hold.end - 1] = False
    log.pads_on_object[log.phase("transport").start :] = False
    assert score(task, log).success


def test_lifted_exactly_to_the_minimum_with_a_pad_off_is_not_held(task):
    log = held_at_hold(TABLE_Z + task.lift_min_m)
    log.pads_on_object[log.last_index("hold"), 0] = False
    assert score(task, log).failure_reason == "object not held between the pads"


def test_not_lifted_takes_precedence_over_the_pads(task):
    log = held_at_hold(TABLE_Z)
    log.pads_on_object[log.last_index("hold")] = False
    assert score(task, log).failure_reason == "object not lifted"


# --- place: at rest, near the target -------------------------------------------------------------


def test_speed_exactly_at_rest_speed_is_at_rest(task):
    s = score(task, speed=task.rest_speed_m_s)
    assert s.at_rest and s.success


def test_moving_object_is_not_at_rest(task):
    s = score(task, speed=task.rest_speed_m_s * 1.01)
    assert not s.at_rest and not s.place_success and not s.success
    assert s.grasp_success
    assert s.failure_reason == "object not at rest"


def test_not_at_rest_takes_precedence_over_the_distance(task):
    s = score(task, placed_at((task.place_tolerance_m + 0.05, 0.0)), speed=1.0)
    assert s.failure_reason == "object not at rest"


def test_placed_exactly_at_the_tolerance_succeeds(task):
    s = score(task, placed_at((task.place_tolerance_m, 0.0)))
    assert s.place_success and s.success
    assert s.place_error_mm == pytest.approx(task.place_tolerance_m * 1000)


def test_placed_a_millimetre_beyond_the_tolerance_fails_with_the_distance(task):
    err = task.place_tolerance_m + 0.001
    s = score(task, placed_at((err, 0.0)))
    assert s.grasp_success and not s.place_success and not s.success
    assert s.place_error_mm == pytest.approx(err * 1000)
    assert s.failure_reason == f"placed {err * 1000:.0f} mm from the target"


def test_place_error_is_horizontal_and_euclidean(task):
    s = score(task, execution_log(final_obj_pos=[PLACE_XY[0] + 0.012, PLACE_XY[1] - 0.016, 0.5]))
    assert s.place_error_mm == pytest.approx(20.0)  # 3-4-5; the height does not count
    far = score(task, execution_log(final_obj_pos=[PLACE_XY[0] + 0.12, PLACE_XY[1] - 0.16, OBJ_POS["home"][2]]))
    assert far.failure_reason == "placed 200 mm from the target"


def test_the_last_row_is_where_the_object_ended(task):
    # On the target during the place phase, pushed away on the last row: the last row counts.
    far = task.place_tolerance_m + 0.01
    assert not score(task, placed_at((far, 0.0))).place_success
    log = execution_log(
        obj_pos={"home": [PLACE_XY[0] + far, PLACE_XY[1], OBJ_POS["home"][2]]}, final_obj_pos=OBJ_POS["home"]
    )
    assert score(task, log).place_success


def test_no_place_success_without_a_grasp(task):
    # The object ends on the target, at rest, but was never held: neither grasp nor place succeed.
    log = held_at_hold(TABLE_Z)
    s = score(task, log)
    assert s.place_error_mm == pytest.approx(0.0, abs=1e-9) and s.at_rest
    assert not s.place_success and s.failure_reason == "object not lifted"


def test_a_given_failure_reason_wins_but_not_over_success(task):
    s = score(task, held_at_hold(TABLE_Z), failure_reason="dropped: test")
    assert s.failure_reason == "dropped: test"
    assert score(task, failure_reason="dropped: test").failure_reason is None


# --- what is measured besides success ------------------------------------------------------------


def test_slip_is_the_change_of_the_object_tcp_offset_from_lift_to_place(task):
    # From the end of the lift, before any turn at the lift: a slip in the turn counts.
    slip = np.array([0.003, 0.0, -0.004])  # 5 mm
    log = execution_log(obj_pos={"set_down": PLACE_TCP - [0, 0, OBJ_BELOW_TCP] + slip})
    assert score(task, log).slip_mm == pytest.approx(5.0)
    # The TCP moving with the object is no slip; the TCP moving alone is.
    both = execution_log(
        obj_pos={"set_down": PLACE_TCP - [0, 0, OBJ_BELOW_TCP] + slip}, tcp_end={"set_down": PLACE_TCP + slip}
    )
    assert score(task, both).slip_mm == pytest.approx(0.0, abs=1e-9)
    tcp_only = execution_log(tcp_end={"lift": TCP_END["lift"] + [0.0, 0.006, 0.008]})
    assert score(task, tcp_only).slip_mm == pytest.approx(10.0)


def test_slip_uses_the_last_rows_of_lift_and_place(task):
    log = execution_log()
    hold, place = log.phase("lift"), log.phase("set_down")
    log.obj_pos[hold.start : hold.end - 1] += [0.05, 0, 0]  # earlier rows do not count
    log.obj_pos[place.start : place.end - 1] += [0.05, 0, 0]
    assert score(task, log).slip_mm == pytest.approx(0.0, abs=1e-9)
    log.obj_pos[log.last_index("set_down")] += [0.0, 0.002, 0]
    assert score(task, log).slip_mm == pytest.approx(2.0)


def test_grasp_offset_from_the_true_centroid(task):
    assert score(task).grasp_offset_true_mm == pytest.approx(5.0)
    assert score(task, true_xy=GRASP_TCP[:2]).grasp_offset_true_mm == pytest.approx(0.0, abs=1e-9)
    assert score(task, true_xy=GRASP_TCP[:2] + [0.0, 0.03]).grasp_offset_true_mm == pytest.approx(30.0)


def test_grasp_arrival_error_is_the_tcp_at_the_end_of_the_descent(task):
    assert score(task).grasp_arrival_error_mm == pytest.approx(0.0, abs=1e-9)
    log = execution_log(tcp_end={"descend": GRASP_TCP + [0.0, 0.0, 0.002], "close": GRASP_TCP + [0.1, 0, 0]})
    assert score(task, log).grasp_arrival_error_mm == pytest.approx(2.0)


def test_tracking_error_is_the_largest_commanded_minus_measured(task):
    assert score(task).tracking_error_max_rad == 0.0
    for error in (0.003, -0.003):
        assert score(task, execution_log(q_error_rad=error)).tracking_error_max_rad == pytest.approx(0.003)


def test_unwanted_contacts_are_passed_through_and_do_not_fail_the_cycle(task):
    contacts = (
        UnwantedContact("descend", 0.25, "panda_hand", "object"),
        UnwantedContact("place", 1.5, "panda_link7", "table"),
    )
    s = score(task, execution_log(unwanted=contacts))
    assert s.unwanted_contacts == [
        {"phase": "descend", "t_s": 0.25, "robot_link": "panda_hand", "other": "object"},
        {"phase": "place", "t_s": 1.5, "robot_link": "panda_link7", "other": "table"},
    ]
    assert s.success


def test_trajectory_duration_is_the_sum_of_the_segments(task):
    segs = [segment("approach", 11), segment("hold", 241), segment("home", 1)]
    assert score(task, segments=segs).trajectory_duration_s == pytest.approx((10 + 240) * DT_S)


# --- commanded joint limits -----------------------------------------------------------------------


def test_velocity_exactly_at_the_limit_is_respected(task):
    allowed = limits(velocity=2.0)
    s = score(task, segments=cycle_segments(qd=2.0), allowed=allowed)
    assert s.limits_respected and s.limits["respected"]
    assert s.limits["velocity_max_ratio"] == pytest.approx(1.0)
    assert s.limits["velocity"]["j0"] == {"max": 2.0, "allowed": 2.0}


def test_a_segment_over_the_velocity_limit_is_reported_with_its_ratio(task):
    allowed = limits(velocity=2.0)
    qd = np.full(DOF, 1.0)
    qd[3] = -3.0  # |velocity| counts: 1.5 x the limit on j3, backwards
    segs = cycle_segments(qd=1.0)
    segs[5] = segment("transport", 5, qd=qd, gripper_opening_m=None)
    s = score(task, segments=segs, allowed=allowed)
    assert not s.limits_respected and not s.limits["respected"]
    assert s.limits["velocity_max_ratio"] == pytest.approx(1.5)
    assert s.limits["velocity"]["j3"] == {"max": 3.0, "allowed": 2.0}
    assert s.limits["velocity"]["j2"]["max"] == 1.0
    assert s.success  # limits are reported beside success, they do not decide it


def test_the_limit_check_allows_one_part_per_million():
    allowed = limits(velocity=2.0)
    assert joint_limit_report([segment(qd=2.0 * (1 + 5e-7))], allowed, DT_S, JOINTS)["respected"]
    assert not joint_limit_report([segment(qd=2.0 * (1 + 5e-6))], allowed, DT_S, JOINTS)["respected"]


def test_acceleration_and_jerk_limits(task):
    allowed = limits(velocity=2.0, acceleration=10.0, jerk=1000.0)
    rep = joint_limit_report([segment(qdd=12.0)], allowed, DT_S, JOINTS)
    assert not rep["respected"] and rep["acceleration_max_ratio"] == pytest.approx(1.2)
    assert rep["jerk_max_ratio"] == 0.0
    # A step of 5 rad/s^2 in one sample is a jerk of 5 / dt = 1200 rad/s^3.
    step = segment(qdd=0.0)
    step.qdd[2:, 1] = 5.0
    rep = joint_limit_report([step], allowed, DT_S, JOINTS)
    assert not rep["respected"] and rep["acceleration_max_ratio"] == pytest.approx(0.5)
    assert rep["jerk"]["j1"]["max"] == pytest.approx(5.0 / DT_S)
    assert rep["jerk_max_ratio"] == pytest.approx(5.0 / DT_S / 1000.0)
    assert joint_limit_report([step], limits(jerk=5.0 / DT_S), DT_S, JOINTS)["respected"]


def test_limits_take_the_peak_over_all_segments():
    allowed = limits(velocity=2.0)
    rep = joint_limit_report([segment(qd=0.5), segment(qd=-1.8), segment(qd=1.0)], allowed, DT_S, JOINTS)
    assert rep["respected"] and rep["velocity_max_ratio"] == pytest.approx(0.9)
    assert set(rep) == {
        "velocity",
        "acceleration",
        "jerk",
        "velocity_max_ratio",
        "acceleration_max_ratio",
        "jerk_max_ratio",
        "respected",
        "tolerance",
    }
    assert rep["tolerance"] == LIMIT_SLACK  # the report says how far over a bound is float noise
    assert list(rep["velocity"]) == JOINTS


def test_the_synthetic_log_has_every_phase(task):
    log = execution_log(steps=4)
    assert [p.name for p in log.phases] == list(PHASES)
    assert len(log.t_s) == 4 * len(PHASES) and log.last_index("home") == len(log.t_s) - 1
