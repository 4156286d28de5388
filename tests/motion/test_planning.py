"""ruckig segments: limits respected, rest-to-rest, synchronised, straight Cartesian lines."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.frames import make_T, rot_z
from pipeline.motion.planning import (
    Limits,
    PathSolver,
    PlanningError,
    Segment,
    cartesian_line,
    hold,
    joint_move,
    joint_move_from,
    peak_values,
    pose_xyzyaw,
    within_limits,
)
from pipeline.settings import load_settings

DT = 1.0 / 240.0
PANDA = Limits(
    velocity=np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]),
    acceleration=np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]),
    jerk=np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]),
)
DOWN = np.diag([1.0, -1.0, -1.0])  # tool z pointing down
_MOTION = load_settings().motion
REPLAN = {"replan_scale": _MOTION.replan_speed_scale, "max_replans": _MOTION.max_replans}  # as configured


def test_joint_move_is_rest_to_rest_and_within_limits():
    q0 = np.zeros(7)
    q1 = np.array([0.5, -0.3, 0.2, -1.0, 0.4, 1.2, -0.6])
    lim = PANDA.scaled(0.5)
    seg = joint_move("approach", q0, q1, lim, DT, 0.08)
    np.testing.assert_allclose(seg.q[0], q0, atol=1e-12)
    np.testing.assert_allclose(seg.q[-1], q1, atol=1e-9)
    assert np.abs(seg.qd[[0, -1]]).max() < 1e-9
    assert within_limits(seg, lim, DT)
    assert not within_limits(seg, lim.scaled(0.5), DT)  # the check can fail
    # Time synchronisation: every joint is still moving until the end.
    moving = np.abs(seg.qd[len(seg.t_s) // 2]) > 0
    assert moving.all()


def test_a_move_from_a_moving_state_stops_and_comes_back_within_the_limits():
    """A guarded move that touched down at speed: the stop starts from that state (one control
    period on), goes on a little the way it was moving, comes back to where it touched and rests
    there, within the limits across its first sample too."""
    q0 = np.array([0.1, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])
    qd0 = np.array([0.02, -0.04, 0.01, 0.05, 0.0, -0.03, 0.01])
    lim = PANDA.scaled(0.5)
    seg = joint_move_from("stop", q0, qd0, np.zeros(7), q0, lim, DT, None)
    assert seg.t_s[0] == pytest.approx(DT)
    np.testing.assert_allclose(seg.q[-1], q0, atol=1e-9)
    np.testing.assert_allclose(seg.qd[-1], 0.0, atol=1e-9)
    np.testing.assert_allclose(seg.qdd[-1], 0.0, atol=1e-9)
    beyond = (seg.q - q0) @ qd0
    assert beyond.max() > 0.0  # it cannot stop on the spot: it overshoots ...
    assert np.abs(seg.q - q0).max() < 0.005  # ... by a little
    with_start = Segment(
        "stop",
        "joint",
        np.r_[0.0, seg.t_s],
        np.vstack([q0, seg.q]),
        np.vstack([qd0, seg.qd]),
        np.vstack([np.zeros(7), seg.qdd]),
        None,
    )
    assert within_limits(with_start, lim, DT)  # no jump from the state it started in
    assert seg.duration_s < 0.2


def test_hold_stands_still():
    seg = hold("close", np.ones(7), 0.5, DT, 0.0)
    assert seg.duration_s == pytest.approx(0.5)
    assert np.all(seg.qd == 0) and np.all(seg.q == 1)


def _identity_ik(T, seed):
    """A 4-joint Cartesian robot: q = (x, y, z, yaw)."""
    return pose_xyzyaw(T)


def _cartesian_fk(q):
    return make_T(rot_z(float(q[3])) @ DOWN, q[:3])


def _path(ik=_identity_ik, fk=_cartesian_fk, spacing_m=0.01, deviation_m=1e-9, refinements=4):
    return PathSolver(ik, fk, spacing_m, math.radians(5.0), deviation_m, math.radians(1e-6), refinements)


CART = Limits(np.array([0.2, 0.2, 0.2, 1.0]), np.array([1.0, 1.0, 1.0, 3.0]), np.array([8.0, 8.0, 8.0, 20.0]))


def test_cartesian_line_is_straight_and_reaches_the_goal():
    T0 = make_T(rot_z(0.3) @ DOWN, [0.5, 0.1, 0.3])
    T1 = make_T(rot_z(0.3) @ DOWN, [0.45, 0.05, 0.12])
    lim = Limits(np.full(4, 10.0), np.full(4, 100.0), np.full(4, 1e4))
    seg = cartesian_line("descend", T0, T1, pose_xyzyaw(T0), _path(), CART, lim, DT, 0.08, **REPLAN)
    p = seg.q[:, :3]
    d = (T1[:3, 3] - T0[:3, 3]) / np.linalg.norm(T1[:3, 3] - T0[:3, 3])
    off_line = np.linalg.norm(np.cross(p - T0[:3, 3], d), axis=1)
    assert off_line.max() < 1e-9
    np.testing.assert_allclose(p[-1], T1[:3, 3], atol=1e-9)
    # Monotone progress along the line (no overshoot), speed within the Cartesian limit.
    s = (p - T0[:3, 3]) @ d
    assert np.all(np.diff(s) >= -1e-12)
    assert np.linalg.norm(np.diff(p, axis=0), axis=1).max() / DT <= 0.2 * math.sqrt(3) + 1e-6


def test_cartesian_line_slows_down_to_respect_joint_limits():
    T0 = make_T(DOWN, [0.5, 0.0, 0.3])
    T1 = make_T(DOWN, [0.5, 0.0, 0.1])

    def geared_ik(T, seed):  # joints move 5x faster than the TCP
        return 5.0 * pose_xyzyaw(T)

    tight = Limits(np.full(4, 0.5), np.full(4, 5.0), np.full(4, 200.0))
    geared = _path(geared_ik, lambda q: _cartesian_fk(q / 5.0))
    seg = cartesian_line("descend", T0, T1, 5 * pose_xyzyaw(T0), geared, CART, tight, DT, 0.08, **REPLAN)
    assert within_limits(seg, tight, DT)
    assert peak_values(seg, DT)["velocity"][2] <= 0.5 + 1e-9
    fast = cartesian_line("descend", T0, T1, pose_xyzyaw(T0), _path(), CART, tight, DT, 0.08, **REPLAN)
    assert seg.duration_s > fast.duration_s


def test_impossible_limits_raise():
    T0 = make_T(DOWN, [0.5, 0.0, 0.3])
    T1 = make_T(DOWN, [0.5, 0.0, 0.1])
    hopeless = Limits(np.full(4, 1e-6), np.full(4, 1e-6), np.full(4, 1e-6))
    with pytest.raises(PlanningError):
        cartesian_line(
            "descend",
            T0,
            T1,
            pose_xyzyaw(T0),
            _path(lambda T, s: 1e6 * pose_xyzyaw(T), lambda q: _cartesian_fk(q / 1e6)),
            CART,
            hopeless,
            DT,
            0.0,
            **REPLAN,
        )


class _WarpedRobot:
    """A Cartesian robot whose z joint is exp(10 z): joints curved in the path parameter, so a spline
    through few knots leaves the line. Counts IK calls."""

    def __init__(self):
        self.calls = 0

    def ik(self, T, seed):
        self.calls += 1
        q = pose_xyzyaw(T)
        q[2] = math.exp(10.0 * q[2])
        return q

    @staticmethod
    def fk(q):
        return _cartesian_fk(np.array([q[0], q[1], math.log(q[2]) / 10.0, q[3]]))


def test_cartesian_line_refines_its_knots_until_the_spline_is_on_the_line():
    T0 = make_T(DOWN, [0.5, 0.0, 0.3])
    T1 = make_T(DOWN, [0.5, 0.0, 0.0])
    lim = Limits(np.full(4, 100.0), np.full(4, 1e4), np.full(4, 1e7))
    robot = _WarpedRobot()
    coarse = _path(robot.ik, robot.fk, spacing_m=0.15, deviation_m=1e-6, refinements=6)
    seg = cartesian_line("descend", T0, T1, robot.ik(T0, None), coarse, CART, lim, DT, 0.08, **REPLAN)
    z = np.array([robot.fk(q)[2, 3] for q in seg.q])
    exact = cartesian_line("descend", T0, T1, pose_xyzyaw(T0), _path(), CART, lim, DT, 0.08, **REPLAN)
    np.testing.assert_allclose(z, exact.q[:, 2], atol=1e-6)  # the same profile, on the line
    # The first try (2 spans) was off the line, so knots were added; still far fewer than samples.
    assert 3 < robot.calls - 1 < len(seg.t_s) / 2
    with pytest.raises(PlanningError, match="leaves the straight line"):
        cartesian_line(
            "descend",
            T0,
            T1,
            robot.ik(T0, None),
            _path(robot.ik, robot.fk, 0.15, 1e-6, 0),
            CART,
            lim,
            DT,
            0.08,
            **REPLAN,
        )


def test_cartesian_line_solves_far_fewer_knots_than_samples():
    T0 = make_T(DOWN, [0.5, 0.0, 0.3])
    T1 = make_T(DOWN, [0.5, 0.0, 0.24])
    lim = Limits(np.full(4, 10.0), np.full(4, 100.0), np.full(4, 1e4))
    calls = []
    path = _path(lambda T, s: calls.append(1) or pose_xyzyaw(T))
    seg = cartesian_line("descend", T0, T1, pose_xyzyaw(T0), path, CART, lim, DT, 0.08, **REPLAN)
    assert len(calls) == 6  # 6 cm at 1 cm knots: 7 knots, the first is the given start
    assert len(seg.t_s) > 50
