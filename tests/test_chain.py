"""The numpy kinematic chain agrees with yourdfpy and solves path IK to micrometres."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.chain import Chain
from pipeline.description import load_robot_description
from pipeline.settings import load_settings


@pytest.fixture(scope="module")
def panda():
    desc = load_robot_description(load_settings().robot.description)
    spec = desc.spec
    lim = np.array([desc.joint_limits(n) for n in spec.arm_joints])
    return desc, Chain(desc.urdf, spec.base_link, spec.tcp_link, tuple(spec.arm_joints), lim[:, 0], lim[:, 1])


def test_fk_matches_yourdfpy(panda):
    desc, chain = panda
    spec, urdf = desc.spec, desc.urdf
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(chain.lower, chain.upper)
        cfg = dict.fromkeys(urdf.actuated_joint_names, 0.0)
        cfg.update(zip(spec.arm_joints, q))
        urdf.update_cfg(cfg)
        np.testing.assert_allclose(chain.fk(q), urdf.get_transform(spec.tcp_link, spec.base_link), atol=1e-12)


def test_jacobian_matches_finite_differences(panda):
    _, chain = panda
    q = np.random.default_rng(3).uniform(chain.lower, chain.upper)
    T, J = chain.jacobian(q)
    eps = 1e-7
    for i in range(chain.n):
        dq = np.zeros(chain.n)
        dq[i] = eps
        T2 = chain.fk(q + dq)
        np.testing.assert_allclose((T2[:3, 3] - T[:3, 3]) / eps, J[:3, i], atol=1e-5)
        dR = T2[:3, :3] @ T[:3, :3].T
        w = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) / (2 * eps)
        np.testing.assert_allclose(w, J[3:, i], atol=1e-5)


def test_ik_tracks_a_straight_line_to_micrometres(panda):
    desc, chain = panda
    q = desc.spec.home_rad
    T0 = chain.fk(q)
    for k in range(1, 101):  # 10 cm down in 1 mm steps, each warm-started from the last
        T = T0.copy()
        T[2, 3] -= 0.001 * k
        q, dp, dr = chain.ik(T, q, tol_m=1e-7, tol_rad=1e-7)
        assert dp <= 1e-7 and dr <= 1e-7
    assert np.all(q >= chain.lower) and np.all(q <= chain.upper)


def test_unreachable_target_reports_its_error(panda):
    desc, chain = panda
    T = chain.fk(desc.spec.home_rad)
    T[0, 3] = 2.0  # 2 m away: the Panda reaches about 0.85 m
    _, dp, _ = chain.ik(T, desc.spec.home_rad)
    assert dp > 0.5
