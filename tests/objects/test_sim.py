"""Objects in the simulated cell: check, holes, fingers, placement, spawning, user files."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from pipeline.errors import InputError
from pipeline.objects import catalog, centroid_pose, resolve, spawn
from pipeline.objects.checks import verify
from pipeline.objects.checks.physics import finger_holes, hole_rays, physics_checks
from pipeline.objects.placement import Placer, TablePose, footprint_world, view_polygon
from pipeline.settings import ObjectPose


@pytest.mark.parametrize("name", catalog.names())
def test_each_registered_object_passes_check(name, assets, settings, world, hand):
    report = verify(assets[name], catalog.spec(name), settings, world, hand)
    assert report.passed, report.failures
    names = {i.name for i in report.items}
    assert {"settle", "bounce", "drift", "mask_iou", "grip_section", "watertight", "inertia", "loaded_inertia"} <= names
    assert report.item("drift").value <= settings.objects.check_drift_max_m
    assert report.item("settle").value < settings.objects.check_settle_s
    assert report.item("mask_iou").value >= settings.objects.check_iou_min
    if assets[name].n_holes:
        assert report.item("hole_rays").value == assets[name].n_holes


def test_a_finger_passes_through_each_scissors_ring_and_the_test_can_fail(assets, settings, world, hand):
    pad = (hand.pad_width_m, hand.pad_thickness_m)
    for name in ("scissors_open", "scissors_closed", "scissors_curved"):
        xy = world.camera.position_m[:2]
        obj = spawn(world, assets[name], settings.objects, TablePose(float(xy[0]), float(xy[1]), 0.7))
        try:
            world.step(10)
            ok = finger_holes(world, obj, pad, settings.objects)
            assert ok.passed and ok.value == 2, (name, ok.detail)
            assert hole_rays(world, obj, settings.objects).passed
            # Negative control: a finger twice as thick does not fit, and a ray through solid metal is blocked.
            fat = finger_holes(world, obj, (hand.pad_width_m, 2.2 * hand.pad_thickness_m), settings.objects)
            assert fat.value == 0
            T = centroid_pose(world, obj.body_id)
            solid = np.asarray(assets[name].profile.representative_point().coords[0])
            p = T[:3, :3] @ np.array([*solid, 0.0]) + T[:3, 3]
            hit = world.bullet.rayTest([p[0], p[1], 0.2], [p[0], p[1], -0.05])[0]
            assert hit[0] == obj.body_id
        finally:
            world.remove_body(obj.body_id)


def test_spawned_object_rests_at_its_centroid_pose(assets, settings, world):
    a = assets["wrench"]
    pose = TablePose(0.52, -0.05, math.radians(33.0))
    obj = spawn(world, a, settings.objects, pose)
    try:
        world.step(world.steps_for(0.5))
        T = centroid_pose(world, obj.body_id)
        assert np.allclose(T[:2, 3], [0.52, -0.05], atol=1e-4)
        assert abs(T[2, 3] - (world.table_top_z + a.thickness_m / 2)) < 1e-4  # margin compensated
        assert abs(math.atan2(T[1, 0], T[0, 0]) - pose.yaw_rad) < 1e-3
    finally:
        world.remove_body(obj.body_id)


def test_random_placement_is_seeded_inside_view_reach_and_table(assets, settings, world):
    a = assets["spatula"]
    o = settings.objects
    top = world.table_top_z + a.thickness_m
    placer = Placer(a.profile, top, world.camera, world.scene, o)
    poses = [placer.sample(np.random.default_rng(s)) for s in range(40)]
    assert poses[0] == placer.sample(np.random.default_rng(0))  # seeded: same seed, same pose
    assert len({(p.x_m, p.y_m) for p in poses}) == 40
    view = view_polygon(world.camera, top)
    for p in poses:
        assert o.reach_min_m <= math.hypot(p.x_m, p.y_m) <= o.reach_max_m
        assert view.contains(footprint_world(a.profile, p))
    # The whole spatula, projected, lies inside the image.
    u, v = world.camera.project(np.array([[*xy, top] for xy in footprint_world(a.profile, poses[0]).exterior.coords])).T
    assert (
        u.min() >= -0.5
        and v.min() >= -0.5
        and u.max() <= world.camera.width - 0.5
        and v.max() <= world.camera.height - 0.5
    )


def test_pose_from_config_is_used_and_checked(assets, settings, world):
    a = assets["key"]
    o = settings.objects.model_copy(update={"pose": ObjectPose(x_m=0.45, y_m=0.05, yaw_deg=90.0)})
    obj = spawn(world, a, o)
    try:
        assert obj.pose == TablePose(0.45, 0.05, math.pi / 2)
    finally:
        world.remove_body(obj.body_id)
    far = settings.objects.model_copy(update={"pose": ObjectPose(x_m=0.9, y_m=0.0)})
    with pytest.raises(InputError, match="outside the reach"):
        spawn(world, a, far)
    assert world.bullet.getNumBodies() == 1  # only the table: the failed object was removed


def test_user_stl_in_millimetres_with_a_scale(tmp_path, settings, world, build_root):
    path = tmp_path / "brick.stl"
    trimesh.creation.box((40.0, 20.0, 10.0)).export(path)
    o = settings.objects.model_copy(update={"mesh_scale": 0.001, "mesh_density_kg_m3": 2000.0})
    a = resolve(str(path), o, build_root=build_root)
    assert a.source == "mesh" and math.isclose(a.mass_kg, 2000.0 * 0.04 * 0.02 * 0.01, rel_tol=1e-9)
    assert math.isclose(a.rest_height_m, 0.005, rel_tol=1e-9)
    items = physics_checks(world, a, o, (0.0175, 0.0152))
    assert all(i.passed for i in items), [i.detail for i in items]


def test_user_obj_with_a_hole_keeps_it_open(tmp_path, settings, world, build_root):
    path = tmp_path / "washer.obj"
    trimesh.creation.annulus(r_min=12.0, r_max=20.0, height=8.0).export(path)
    o = settings.objects.model_copy(update={"mesh_scale": 0.001})
    a = resolve(str(path), o, build_root=build_root)
    assert a.n_collision_pieces > 1  # V-HACD split the non-convex ring
    obj = spawn(world, a, o, TablePose(0.5, 0.0, 0.0))
    try:
        world.step(world.steps_for(0.3))
        centre = world.bullet.rayTest([0.5, 0.0, 0.2], [0.5, 0.0, -0.05])[0][0]
        rim = world.bullet.rayTest([0.516, 0.0, 0.2], [0.516, 0.0, -0.05])[0][0]
        assert centre == world.table_id and rim == obj.body_id
    finally:
        world.remove_body(obj.body_id)


def test_user_urdf_loads_and_settles(tmp_path, settings, world, assets):
    # A copy of a built URDF elsewhere, meshes referenced by absolute path.
    src = assets["spoon"].urdf_path
    text = src.read_text().replace('filename="visual.obj"', f'filename="{src.parent / "visual.obj"}"')
    text = text.replace('filename="collision.obj"', f'filename="{src.parent / "collision.obj"}"')
    path = tmp_path / "my_spoon.urdf"
    path.write_text(text)
    a = resolve(str(path), settings.objects)
    assert a.source == "urdf" and a.profile is None
    obj = spawn(world, a, settings.objects, TablePose(0.5, 0.0, 0.0))
    try:
        assert abs(obj.rest_height_m - 0.00125) < 1e-4  # measured by collision distance
        world.step(world.steps_for(0.5))
        T = centroid_pose(world, obj.body_id)
        assert abs(T[2, 3] - (world.table_top_z + 0.00125)) < 2e-4
    finally:
        world.remove_body(obj.body_id)


@pytest.mark.parametrize(
    "content, message",
    [
        (None, "object file not found"),
        ("<robot name='x'><link name='a'>", "not valid XML"),
        ("<robot name='x'></robot>", "no <link>"),
        (
            "<robot name='x'><link name='a'><visual><geometry><mesh filename='gone.obj'/></geometry></visual></link></robot>",
            "mesh file not found",
        ),
        ("<sdf/>", "expected <robot>"),
    ],
)
def test_missing_or_broken_urdf_is_bad_input(tmp_path, settings, content, message):
    path = tmp_path / "broken.urdf"
    if content is not None:
        path.write_text(content)
    with pytest.raises(InputError, match=message) as exc:
        resolve(str(path), settings.objects)
    assert "\n" not in str(exc.value)


def test_unknown_name_lists_the_registered_ones(settings):
    with pytest.raises(InputError, match="unknown object 'hammer'.*scissors_open"):
        resolve("hammer", settings.objects)


def test_a_broken_mesh_is_bad_input(tmp_path, settings, build_root):
    path = tmp_path / "junk.stl"
    path.write_bytes(b"not an stl at all")
    with pytest.raises(InputError):
        resolve(str(path), settings.objects, build_root=build_root)


def test_asymmetric_object_keeps_its_file_inertia_and_its_frame(assets, settings, world):
    # scissors_curved has products of inertia: PyBullet must use the file's tensor (not a box estimate)
    # and rotates its inertial frame to the principal axes; centroid_pose must undo that rotation.
    a = assets["scissors_curved"]
    assert abs(a.inertia_kg_m2[0, 1]) > 1e-3 * a.inertia_kg_m2[2, 2]
    pose = TablePose(0.48, 0.03, math.radians(-50.0))
    obj = spawn(world, a, settings.objects, pose)
    try:
        info = world.bullet.getDynamicsInfo(obj.body_id, -1)
        assert np.allclose(sorted(info[2]), np.linalg.eigvalsh(a.inertia_kg_m2), rtol=1e-5)
        R_link_inertial = world.dynamics_info(obj.body_id).T_link_inertial[:3, :3]
        assert abs(R_link_inertial[0, 1]) > 1e-3  # PyBullet's inertial frame is rotated
        T = centroid_pose(world, obj.body_id)
        assert np.allclose(T[:3, :3], pose.T_world_obj(0.0)[:3, :3], atol=1e-9)
        world.step(world.steps_for(0.5))
        T = centroid_pose(world, obj.body_id)
        assert abs(math.atan2(T[1, 0], T[0, 0]) - pose.yaw_rad) < 1e-4
        assert np.allclose(T[:2, 3], [0.48, 0.03], atol=1e-4)
    finally:
        world.remove_body(obj.body_id)


def test_settle_check_fails_for_an_object_that_tips_over(tmp_path, settings, world):
    # A bar whose centre of mass lies far outside its footprint cannot rest flat: the check must say so.
    path = tmp_path / "lopsided.urdf"
    path.write_text(
        "<robot name='lopsided'><link name='bar'>"
        "<inertial><origin xyz='0.12 0 0'/><mass value='0.1'/>"
        "<inertia ixx='1e-5' iyy='1e-4' izz='1e-4' ixy='0' ixz='0' iyz='0'/></inertial>"
        "<collision><geometry><box size='0.1 0.02 0.01'/></geometry></collision></link></robot>"
    )
    a = resolve(str(path), settings.objects)
    items = {i.name: i for i in physics_checks(world, a, settings.objects, (0.0175, 0.0152))}
    assert not (items["settle"].passed and items["drift"].passed)


@pytest.mark.parametrize("gap_m, touching", [(0.0005, False), (-0.0005, True)])
def test_collision_surface_is_the_profile_sideways_too(assets, settings, world, gap_m, touching):
    # The collision pieces are shrunk by PyBullet's 1 mm margin: contacts must start at the profile's edge.
    from pipeline.frames import make_T

    a = assets["l_bracket"]  # its outer edges are straight: x = x_max along the lower arm
    obj = spawn(world, a, settings.objects, TablePose(0.5, 0.0, 0.0))
    try:
        world.step(10)
        T = centroid_pose(world, obj.body_id)
        x0, y0, x1, y1 = a.profile.bounds
        half = (0.002, 0.004, 0.01)
        probe_xy = T[:2, 3] + [x1 + gap_m + half[0], y0 + 0.010]
        probe = world.add_box(half, make_T(t=[*probe_xy, world.table_top_z + 0.0015 + half[2]]))
        d = min(c[8] for c in world.bullet.getClosestPoints(obj.body_id, probe, 0.01))
        world.remove_body(probe)
        assert abs(d - gap_m) < 1e-4
        assert (d <= 0) == touching
    finally:
        world.remove_body(obj.body_id)


@pytest.mark.parametrize("name", ["scissors_open", "scissors_curved", "pliers"])
def test_a_resting_object_costs_the_solver_few_iterations(name, assets, settings, world):
    # A resting plate must not keep PGS busy for all scene.solver_iterations (150) every step: the
    # object's own rolling friction against the table did that (see spec.DEFAULT_ROLLING_FRICTION).
    xy = world.camera.position_m[:2]
    obj = spawn(world, assets[name], settings.objects, TablePose(float(xy[0]), float(xy[1]), 0.4))
    b = world.bullet
    try:
        world.step(100)
        b.setPhysicsEngineParameter(reportSolverAnalytics=1)
        used = []
        for _ in range(24):
            islands = b.stepSimulation()
            used.append(max((i["numIterationsUsed"] for i in islands), default=0))
        assert np.mean(used) <= 20, used
    finally:
        b.setPhysicsEngineParameter(reportSolverAnalytics=0)
        world.remove_body(obj.body_id)
