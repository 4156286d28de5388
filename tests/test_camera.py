"""Camera model: pixel <-> world round trips, the OpenGL matrices, and rendered pixels where K says."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.camera import T_GL_CV, PinholeCamera, intrinsics_from_fov, model_camera, rig_camera, rpy_matrix
from pipeline.frames import WorkFrame, make_T, transform_points
from pipeline.settings import load_settings
from pipeline.sim.world import World


@pytest.fixture(scope="module")
def cam(settings):
    return rig_camera(settings.scene.camera)


def tilted_camera() -> PinholeCamera:
    K = np.array([[800.0, 0.0, 300.2], [0.0, 790.0, 250.7], [0.0, 0.0, 1.0]])
    R = rpy_matrix(np.radians([170.0, 8.0, -75.0]))
    return PinholeCamera(640, 480, K, make_T(R, [0.45, -0.05, 0.9]), 0.1, 3.0)


@pytest.mark.parametrize("make", [lambda s: rig_camera(s.scene.camera), lambda s: tilted_camera()])
def test_project_deproject_round_trip(settings, make):
    cam = make(settings)
    rng = np.random.default_rng(0)
    p = np.column_stack([rng.uniform(0.3, 0.7, 200), rng.uniform(-0.2, 0.2, 200), rng.uniform(0.0, 0.3, 200)])
    uv = cam.project(p)
    depth = transform_points(cam.T_cam_world, p)[:, 2]
    assert np.abs(cam.deproject(uv, depth) - p).max() < 1e-9
    uv2 = rng.uniform(0, 480, (100, 2))
    assert np.abs(cam.project(cam.deproject(uv2, rng.uniform(0.5, 1.0, 100))) - uv2).max() < 1e-9


def test_pixel_to_plane_lands_on_the_plane_and_projects_back(cam):
    cu, cv = (cam.width - 1) / 2.0, (cam.height - 1) / 2.0  # the image centre
    uv = np.array([[0.0, 0.0], [cam.width - 1.0, cam.height - 1.0], [cu, cv], [100.25, 300.75]])
    p = cam.pixel_to_plane(uv, 0.02)
    assert np.allclose(p[:, 2], 0.02, atol=1e-12)
    assert np.abs(cam.project(p) - uv).max() < 1e-9
    # The principal point looks straight down on (0.5, 0): the camera is top-down.
    assert np.allclose(p[2, :2], [0.5, 0.0], atol=1e-12)


def test_image_axes_follow_the_configured_mount(cam):
    """rpy (180, 0, -90): image up is world +x, image right is world -y (a top-down view)."""
    centre = cam.project(np.array([0.5, 0.0, 0.0]))
    ahead = cam.project(np.array([0.6, 0.0, 0.0]))
    left = cam.project(np.array([0.5, 0.1, 0.0]))
    assert ahead[1] < centre[1] and abs(ahead[0] - centre[0]) < 1e-9
    assert left[0] < centre[0] and abs(left[1] - centre[1]) < 1e-9


def test_intrinsics_from_fov():
    K = intrinsics_from_fov(640, 480, 60.0)
    assert K[0, 0] == pytest.approx(240.0 / np.tan(np.radians(30.0)))
    assert (K[0, 2], K[1, 2]) == (319.5, 239.5)


def test_gl_matrices_reproduce_the_opencv_projection():
    cam = tilted_camera()
    view = np.array(cam.view_matrix_gl()).reshape(4, 4).T
    proj = np.array(cam.projection_matrix_gl(shift_px=(0.0, 0.0))).reshape(4, 4).T
    assert np.allclose(view, T_GL_CV @ cam.T_cam_world)
    p = np.array([0.5, 0.02, 0.1, 1.0])
    clip = proj @ view @ p
    ndc = clip[:3] / clip[3]
    u = (ndc[0] + 1) * cam.width / 2 - 0.5
    v = (1 - ndc[1]) * cam.height / 2 - 0.5
    assert np.allclose([u, v], cam.project(p[:3]), atol=1e-9)
    # The depth buffer value of that point converts back to its metric depth.
    d = (ndc[2] + 1) / 2
    assert cam.depth_from_buffer(d) == pytest.approx(transform_points(cam.T_cam_world, p[:3])[2], rel=1e-9)


def test_model_camera_takes_overrides(settings):
    s = load_settings(overrides=["camera.position_m=[0.51, 0.0, 0.84]"])
    assert np.allclose(model_camera(s).position_m, [0.51, 0.0, 0.84])
    assert np.allclose(model_camera(settings).T_world_cam, rig_camera(settings.scene.camera).T_world_cam)


def test_work_frame_to_camera_pixels(cam):
    wf = WorkFrame(cam.width, cam.height, 220)
    centre = wf.to_input(np.array([109.5, 109.5]))
    assert np.allclose(centre, [(cam.width - 1) / 2.0, (cam.height - 1) / 2.0])
    assert np.allclose(wf.to_work(wf.to_input(np.array([12.0, 200.0]))), [12.0, 200.0])


@pytest.mark.parametrize("supersample, n_cubes", [(1, 16), (3, 5)])
def test_cube_centre_projects_to_the_expected_pixel(settings, supersample, n_cubes):
    """The rendered top face of cubes is centred on the projection of its centre (no half-pixel shift).

    A single face's centroid is quantised by whole pixels (up to ~0.4 px); over many cubes the mean
    offset shows any systematic shift (TinyRenderer's own is 0.48 px, see TINY_RENDERER_SHIFT_PX).
    """
    scene = settings.scene.model_copy(
        update={"camera": settings.scene.camera.model_copy(update={"supersample": supersample})}
    )
    with World(scene, np.random.default_rng(0)) as world:
        cam = world.camera
        rng = np.random.default_rng(3)
        errors = []
        half = 0.0123
        for _ in range(n_cubes):
            top = np.array([rng.uniform(0.38, 0.62), rng.uniform(-0.12, 0.12), 2 * half])
            cube = world.add_box([half] * 3, make_T(t=top - [0, 0, half]), rgba=(0.2, 0.2, 0.2, 1.0))
            rgb, depth, seg = world.render()
            top_depth = cam.position_m[2] - top[2]
            mask = (seg == cube) & (np.abs(depth - top_depth) < 1e-4)
            v, u = np.nonzero(mask)
            errors.append([u.mean(), v.mean()] - cam.project(top))
            assert abs(depth[int(round(v.mean())), int(round(u.mean()))] - top_depth) < 1e-4
            world.remove_body(cube)
        errors = np.array(errors)
        assert np.abs(errors).max() < 0.5, errors
        assert np.abs(errors.mean(axis=0)).max() < 0.15, errors.mean(axis=0)
