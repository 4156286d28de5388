"""Pinocchio kinematics: FK agrees with yourdfpy, the Jacobian with finite differences, IK converges."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from pipeline.frames import pose_error
from pipeline.robot.description import load_robot_description, urdf_model
from pipeline.robot.kinematics import Kinematics
from pipeline.settings import load_settings

N_FK = 1000
ROBOT = load_settings().robot
TOL_M = ROBOT.ik_tolerance_m  # 1e-6 m
TOL_RAD = math.radians(ROBOT.ik_tolerance_deg)  # 1e-4 deg
ITERS, RESTARTS = ROBOT.ik_max_iterations, ROBOT.ik_restarts


@pytest.fixture(scope="module")
def panda():
    desc = load_robot_description(load_settings().robot.description)
    return desc, Kinematics(desc, ROBOT)


@pytest.fixture(scope="module")
def random_q(panda):
    _, kin = panda
    return np.random.default_rng(11).uniform(kin.lower, kin.upper, size=(N_FK, kin.n))


_MODELS: dict[str, object] = {}


def _model(desc):
    if desc.urdf_xml not in _MODELS:
        _MODELS[desc.urdf_xml] = urdf_model(desc)
    return _MODELS[desc.urdf_xml]


def _yourdfpy_fk(desc, q: np.ndarray) -> np.ndarray:
    spec, urdf = desc.spec, _model(desc)
    cfg = dict.fromkeys(urdf.actuated_joint_names, 0.0)
    cfg.update(zip(spec.arm_joints, map(float, q), strict=False))
    urdf.update_cfg(cfg)
    return np.asarray(urdf.get_transform(spec.tcp_link, spec.base_link), dtype=float)


def test_model_is_the_arm_by_name(panda):
    desc, kin = panda
    assert tuple(kin.model.names[1:]) == desc.spec.arm_joints
    lim = np.array([desc.joint_limits(n) for n in desc.spec.arm_joints])
    np.testing.assert_array_equal(kin.lower, lim[:, 0])
    np.testing.assert_array_equal(kin.upper, lim[:, 1])
    assert kin.model.frames[kin.tcp].name == desc.spec.tcp_link


def test_fk_matches_yourdfpy(panda, random_q):
    desc, kin = panda
    worst_m = worst_rad = 0.0
    for q in random_q:
        dp, dr = pose_error(kin.fk(q), _yourdfpy_fk(desc, q))
        worst_m, worst_rad = max(worst_m, dp), max(worst_rad, dr)
    print(f"FK vs yourdfpy over {N_FK} configurations: {worst_m:.3g} m, {worst_rad:.3g} rad")
    assert worst_m <= 1e-9 and worst_rad <= 1e-9


def test_jacobian_matches_finite_differences(panda):
    _, kin = panda
    rng = np.random.default_rng(3)
    eps = 1e-7
    for q in rng.uniform(kin.lower, kin.upper, size=(20, kin.n)):
        J = kin.jacobian(q)
        assert J.shape == (6, kin.n)
        T = kin.fk(q)
        for i in range(kin.n):
            dq = np.zeros(kin.n)
            dq[i] = eps
            T2 = kin.fk(q + dq)
            np.testing.assert_allclose((T2[:3, 3] - T[:3, 3]) / eps, J[:3, i], atol=1e-6)
            np.testing.assert_allclose(pin.log3(T2[:3, :3] @ T[:3, :3].T) / eps, J[3:, i], atol=1e-6)


def test_ik_reaches_random_targets_warm_and_from_home(panda):
    _, kin = panda
    rng = np.random.default_rng(5)
    for q_true in rng.uniform(kin.lower, kin.upper, size=(50, kin.n)):
        T = kin.fk(q_true)
        near = np.clip(q_true + rng.uniform(-0.05, 0.05, kin.n), kin.lower, kin.upper)
        for seed, restarts in ((near, 0), (kin.home, RESTARTS)):
            q, dp, dr = kin.ik(T, seed, TOL_M, TOL_RAD, ITERS, restarts)
            assert dp <= TOL_M and dr <= TOL_RAD, (q_true, seed, dp, dr)
            assert np.all(q >= kin.lower) and np.all(q <= kin.upper)
            dp_fk, dr_fk = pose_error(kin.fk(q), T)  # the reported errors are those of the returned q
            assert dp_fk == pytest.approx(dp, abs=1e-12) and dr_fk == pytest.approx(dr, abs=1e-12)


def test_ik_tracks_a_straight_line_to_micrometres(panda):
    desc, kin = panda
    q = desc.spec.home_rad
    T0 = kin.fk(q)
    for k in range(1, 101):  # 10 cm down in 1 mm steps, each warm-started from the last
        T = T0.copy()
        T[2, 3] -= 0.001 * k
        q, dp, dr = kin.ik(T, q, TOL_M, TOL_RAD, ITERS)
        assert dp <= TOL_M and dr <= TOL_RAD


def test_ik_is_deterministic(panda):
    _, kin = panda
    T = kin.fk(np.random.default_rng(9).uniform(kin.lower, kin.upper))
    a = kin.ik(T, kin.home, TOL_M, TOL_RAD, ITERS, RESTARTS)
    b = kin.ik(T, kin.home, TOL_M, TOL_RAD, ITERS, RESTARTS)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1:] == b[1:]


def test_unreachable_target_reports_its_error(panda):
    desc, kin = panda
    T = kin.fk(desc.spec.home_rad)
    T[0, 3] = 2.0  # 2 m away: the Panda reaches about 0.85 m
    q, dp, _ = kin.ik(T, desc.spec.home_rad, TOL_M, TOL_RAD, ITERS, RESTARTS)
    assert dp > 0.5
    assert np.all(q >= kin.lower) and np.all(q <= kin.upper)
    assert kin.reach(T, desc.spec.home_rad, ROBOT) is None


@pytest.fixture(scope="module", params=["panda", "ur5", "xarm7"])
def arm(request):
    desc = load_robot_description(f"robots/{request.param}.yaml")
    return desc, Kinematics(desc, ROBOT)


def test_every_arm_fk_matches_yourdfpy(arm):
    desc, kin = arm
    for q in np.random.default_rng(12).uniform(kin.lower, kin.upper, size=(200, kin.n)):
        dp, dr = pose_error(kin.fk(q), _yourdfpy_fk(desc, q))
        assert dp <= 1e-9 and dr <= 1e-9


def test_every_arm_ik_round_trips_over_its_workspace(arm):
    # Random configurations -> their TCP pose -> IK, warm-started near them and cold from home.
    desc, kin = arm
    assert tuple(kin.model.names[1:]) == desc.spec.arm_joints
    rng = np.random.default_rng(6)
    cold_misses = 0
    for q_true in rng.uniform(kin.lower, kin.upper, size=(30, kin.n)):
        T = kin.fk(q_true)
        near = np.clip(q_true + rng.uniform(-0.05, 0.05, kin.n), kin.lower, kin.upper)
        q, dp, dr = kin.ik(T, near, TOL_M, TOL_RAD, ITERS)
        assert dp <= TOL_M and dr <= TOL_RAD
        q, dp, dr = kin.ik(T, kin.home, TOL_M, TOL_RAD, ITERS, RESTARTS)
        cold_misses += not (dp <= TOL_M and dr <= TOL_RAD)
        assert np.all(q >= kin.lower) and np.all(q <= kin.upper)
    assert cold_misses <= 1


def test_every_arm_reaches_the_view_top_down_from_home(arm):
    # The cell's work: top-down TCP poses over the camera's view at grasp heights, IK from home.
    from pipeline.frames import make_T, rot_z
    from pipeline.perception.locate import R_WORLD_TCP_DOWN

    desc, kin = arm
    for x in (0.32, 0.5, 0.68):
        for y in (-0.18, 0.0, 0.18):
            for yaw in (-1.2, 0.0, 1.2):
                T = make_T(rot_z(yaw) @ R_WORLD_TCP_DOWN, [x, y, 0.02])
                assert kin.reach(T, desc.spec.home_rad, ROBOT) is not None, (x, y, yaw)


def test_the_so101_ik_round_trips_and_reaches_its_view_top_down():
    # Five joints: every FK pose is reachable; top-down only where its joints allow, over the
    # annulus its cell puts objects in (either way round: its jaws differ, the cycle turns a grasp).
    from pipeline.frames import make_T, rot_z
    from pipeline.perception.locate import R_WORLD_TCP_DOWN

    settings = load_settings(overrides=["robot.description=robots/so101.yaml"])
    robot = settings.robot
    desc = load_robot_description(robot.description)
    kin = Kinematics(desc, robot)
    assert kin.n == 5
    tol_rad = math.radians(robot.ik_tolerance_deg)
    rng = np.random.default_rng(6)
    for q_true in rng.uniform(kin.lower, kin.upper, size=(30, kin.n)):
        near = np.clip(q_true + rng.uniform(-0.05, 0.05, kin.n), kin.lower, kin.upper)
        q, dp, dr = kin.ik(kin.fk(q_true), near, robot.ik_tolerance_m, tol_rad, robot.ik_max_iterations)
        assert dp <= robot.ik_tolerance_m and dr <= tol_rad
    objects = settings.objects
    for r in (objects.reach_min_m, (objects.reach_min_m + objects.reach_max_m) / 2, objects.reach_max_m):
        for azimuth in (-0.4, 0.0, 0.4):
            for yaw in (-1.2, 0.0, 1.2):
                xyz = [r * math.cos(azimuth), r * math.sin(azimuth), 0.02]
                turns = [make_T(rot_z(yaw + turn) @ R_WORLD_TCP_DOWN, xyz) for turn in (0.0, math.pi)]
                assert any(kin.reach(T, desc.spec.home_rad, robot) is not None for T in turns), (r, azimuth, yaw)


def test_reach_nearest_takes_the_branch_nearest_the_reference(arm):
    # For every top-down pose over the view: the same pose as reach's, and a branch no farther from
    # home; and where some start finds a branch within a quarter turn of home on every joint, one
    # within a quarter turn (the UR10's far markers: reach's first branch turned its wrist half round).
    from pipeline.frames import make_T
    from pipeline.perception.locate import R_WORLD_TCP_DOWN

    desc, kin = arm
    home = desc.spec.home_rad
    for x in (0.32, 0.5, 0.68):
        for y in (-0.18, 0.18):
            T = make_T(R_WORLD_TCP_DOWN, [x, y, 0.1])
            first = kin.reach(T, home, ROBOT)
            near = kin.reach_nearest(T, home, ROBOT)
            assert first is not None and near is not None
            dp, dr = pose_error(kin.fk(near), T)
            assert dp <= TOL_M and dr <= TOL_RAD
            assert np.linalg.norm(near - home) <= np.linalg.norm(kin.nearest_turn(first, home) - home) + 1e-9
            starts = kin.starts(home, ROBOT.ik_restarts + ROBOT.ik_branch_starts)
            found = [kin.ik(T, q0, TOL_M, TOL_RAD, ITERS)[0] for q0 in starts[ROBOT.ik_restarts + 1 :]]
            if any(np.abs(kin.nearest_turn(q, home) - home).max() < math.pi / 2 for q in found):
                assert np.abs(near - home).max() < math.pi / 2
