"""The World: its own client, fixed steps, bodies by URDF, a white table, the arm out of view."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import InputError
from pipeline.frames import make_T
from pipeline.robot.arm import Robot
from pipeline.robot.description import load_robot_description
from pipeline.sim.world import World

CUBE_URDF = """<?xml version="1.0"?>
<robot name="cube">
  <link name="base">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.04 0.04 0.04"/></geometry></visual>
    <collision><geometry><box size="0.04 0.04 0.04"/></geometry></collision>
  </link>
</robot>
"""


@pytest.fixture()
def cube_urdf(tmp_path):
    path = tmp_path / "cube.urdf"
    path.write_text(CUBE_URDF)
    return path


def test_empty_table_is_white_everywhere_and_the_arm_at_home_is_out_of_view(settings):
    with World(settings.scene, np.random.default_rng(0)) as world:
        frame = world.capture()
        assert frame.gray.min() > settings.detector.threshold
        assert set(np.unique(frame.seg)) == {world.table_id}
        robot = Robot(world, load_robot_description(settings.robot.description), settings.robot)
        world.step(60)
        frame = world.capture()
        assert robot.body not in set(np.unique(frame.seg))
        assert frame.gray.min() > settings.detector.threshold
        assert np.allclose(frame.depth_m, world.camera.position_m[2] - world.table_top_z, atol=1e-4)


def test_simulated_time_comes_from_steps(settings):
    with World(settings.scene, np.random.default_rng(0)) as world:
        assert world.time_s == 0.0
        world.step(120)
        assert world.step_count == 120
        assert world.time_s == pytest.approx(120 / settings.scene.physics_hz)
        assert world.steps_for(1.0) == int(settings.scene.physics_hz)


def test_load_urdf_step_read_pose_remove(settings, cube_urdf):
    with World(settings.scene, np.random.default_rng(0)) as world:
        body = world.load_urdf(cube_urdf, make_T(t=[0.5, 0.0, 0.10]))
        world.step(world.steps_for(1.0))
        T = world.body_pose(body)
        assert T[2, 3] == pytest.approx(world.table_top_z + 0.02, abs=1e-3)  # fell onto the table
        assert np.allclose(T[:2, 3], [0.5, 0.0], atol=1e-3)
        assert body in set(np.unique(world.capture().seg))
        world.remove_body(body)
        assert body not in set(np.unique(world.capture().seg))


def test_missing_urdf_is_an_input_error(settings, tmp_path):
    with World(settings.scene, np.random.default_rng(0)) as world:
        with pytest.raises(InputError):
            world.load_urdf(tmp_path / "nope.urdf")


def test_two_worlds_in_one_process_do_not_touch_each_other(settings, cube_urdf):
    a = World(settings.scene, np.random.default_rng(0))
    b = World(settings.scene, np.random.default_rng(1))
    try:
        assert a.bullet._client != b.bullet._client
        cube = a.load_urdf(cube_urdf, make_T(t=[0.5, 0.0, 0.3]))
        a.step(240)
        assert b.step_count == 0
        assert b.bullet.getNumBodies() == 1  # only its table
        assert a.bullet.getNumBodies() == 2
        assert a.body_pose(cube)[2, 3] < 0.1
        assert cube in set(np.unique(a.capture().seg))
        assert set(np.unique(b.capture().seg)) == {b.table_id}
        b.close()
        a.step(1)  # closing one leaves the other running
        assert a.body_pose(cube)[2, 3] < 0.1
    finally:
        a.close()
        b.close()


def test_randomness_comes_from_the_generator_handed_in(settings):
    with World(settings.scene, np.random.default_rng(7)) as w1, World(settings.scene, np.random.default_rng(7)) as w2:
        assert w1.rng.uniform() == w2.rng.uniform()


def test_quaternions_round_trip_including_half_turns():
    import pybullet

    from pipeline.frames import matrix_from_quat, quat_from_matrix, rot_z

    rng = np.random.default_rng(0)
    rotations = [rot_z(a) @ np.diag([1.0, -1.0, -1.0]) for a in np.radians([-170, -80, -45, 0, 30, 90, 179])]
    for _ in range(50):
        q = rng.normal(size=4)
        rotations.append(matrix_from_quat(q / np.linalg.norm(q)))
    for R in rotations:
        q = quat_from_matrix(R)
        assert np.allclose(matrix_from_quat(q), R, atol=1e-12)
        assert np.allclose(np.array(pybullet.getMatrixFromQuaternion(q)).reshape(3, 3), R, atol=1e-9)


def test_typed_reads_agree_with_the_client(settings, cube_urdf):
    """The World's doors (velocity, AABB, dynamics, closest points, rays) say what PyBullet says."""
    with World(settings.scene, np.random.default_rng(0)) as world:
        b = world.bullet
        body = world.load_urdf(cube_urdf, make_T(t=[0.5, 0.0, 0.10]), inertia_from_file=True)
        world.step(5)
        lin, ang = world.base_velocity(body)
        assert lin.shape == ang.shape == (3,) and lin[2] < 0  # falling
        assert np.array_equal(np.concatenate([lin, ang]), np.concatenate(b.getBaseVelocity(body)))
        assert world.position_quat(body) == b.getBasePositionAndOrientation(body)
        lo, hi = world.aabb(body)
        assert np.all(hi - lo >= 0.04) and np.all(lo <= world.body_pose(body)[:3, 3])
        info = world.dynamics_info(body)
        assert info.mass_kg == pytest.approx(0.1) and np.allclose(info.inertia_diagonal_kg_m2, 1e-4)
        assert np.allclose(info.T_link_inertial, np.eye(4))
        gap = world.closest_distances(body, world.table_id, 1.0)
        assert gap.size and gap.min() == pytest.approx(world.body_pose(body)[2, 3] - 0.02 - world.table_top_z, abs=1e-3)
        assert world.closest_distances(body, world.table_id, 0.001).size == 0
        hits = world.ray_hits([[0.5, 0.0, 0.5], [0.5, 0.3, 0.5]], [[0.5, 0.0, -0.1], [0.5, 0.3, -0.1]])
        assert hits == [body, world.table_id]


def test_render_view_and_visual_mesh(settings):
    from pipeline.sim.video import side_camera

    with World(settings.scene, np.random.default_rng(0)) as world:
        v = settings.video
        b = world.bullet  # the video's camera is the look-at PyBullet would build
        view = b.computeViewMatrix(
            cameraEyePosition=list(v.eye_m), cameraTargetPosition=list(v.target_m), cameraUpVector=[0.0, 0.0, 1.0]
        )
        proj = b.computeProjectionMatrixFOV(fov=v.fov_deg, aspect=v.width / v.height, nearVal=v.near_m, farVal=v.far_m)
        cam = side_camera(v)
        assert np.allclose(cam.view_matrix_gl(), view, atol=1e-6)
        assert np.allclose(cam.projection_matrix_gl(shift_px=(0.0, 0.0)), proj, atol=1e-6)
        before = world.render_view(view, proj, 64, 48)
        assert before.shape == (48, 64, 3) and before.dtype == np.uint8
        verts = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
        body = world.add_visual_mesh(
            verts,
            [0, 1, 2, 0, 2, 3],
            [[0, 0], [1, 0], [1, 1], [0, 1]],
            [[0, 0, 1]] * 4,
            make_T(t=[0.4, -0.1, 0.3]),
            rgba=(1, 0, 0, 1),
        )
        assert world.closest_distances(body, world.table_id, 1.0).size == 0  # visual only: no collision shape
        after = world.render_view(view, proj, 64, 48)
        redness = [(img[..., 0].astype(int) - img[..., 1]).max() for img in (before, after)]
        assert redness[0] < 100 < redness[1]  # the red square shows up


LOPSIDED_URDF = """<robot name='lopsided'><link name='plate'>
<inertial><origin xyz='0.01 -0.004 0.002' rpy='0 0 0'/><mass value='0.08'/>
<inertia ixx='2e-5' iyy='9e-5' izz='1.05e-4' ixy='1.5e-5' ixz='0' iyz='0'/></inertial>
<collision><geometry><box size='0.1 0.04 0.004'/></geometry></collision></link></robot>"""


def test_a_rigid_body_and_a_multibody_report_the_same_link_frame(settings, tmp_path):
    # The inertial frame (centre of mass, principal axes: the tensor has a product of inertia) is
    # measured at load for both kinds; PyBullet's getDynamicsInfo gives none for a rigid body.
    from pipeline.frames import invert_T, rot_z

    path = tmp_path / "lopsided.urdf"
    path.write_text(LOPSIDED_URDF)
    T_world_link = make_T(rot_z(0.7), [0.4, -0.1, 0.2])
    with World(settings.scene, np.random.default_rng(0)) as world:
        frames = {}
        for maximal in (False, True):
            body = world.load_urdf(path, T_world_link, inertia_from_file=True, maximal=maximal)
            T_link_inertial = world.dynamics_info(body).T_link_inertial
            frames[maximal] = T_link_inertial
            assert np.allclose(world.body_pose(body) @ invert_T(T_link_inertial), T_world_link, atol=1e-9)
            world.remove_body(body)
    assert np.allclose(frames[False], frames[True], atol=1e-9)
    assert np.allclose(frames[True][:3, 3], [0.01, -0.004, 0.002], atol=1e-9)
    assert abs(frames[True][0, 1]) > 0.1  # rotated to the principal axes


def test_cached_contacts_are_forgotten_and_found_again(settings, cube_urdf):
    # A cube at rest on the table: its contacts push along one line (the table's normal); forgotten,
    # the cache is empty until the next step finds them afresh, and the cube stays where it was.
    with World(settings.scene, np.random.default_rng(0)) as world:
        body = world.load_urdf(cube_urdf, make_T(t=[0.5, 0.0, 0.10]))
        world.step(world.steps_for(1.0))
        assert len(world.contact_points(body, world.table_id)) >= 3
        assert world.contact_spread_deg(body, world.table_id, [-1]) == pytest.approx(0.0, abs=0.5)
        before = world.body_pose(body)
        world.forget_contacts(body, world.table_id, [-1])
        assert world.contact_points(body, world.table_id) == []
        world.step()
        assert len(world.contact_points(body, world.table_id)) >= 1
        assert np.allclose(world.body_pose(body)[:3, 3], before[:3, 3], atol=1e-4)
