"""The pinhole camera model: intrinsics ``K``, extrinsics ``T_world_cam``, projection both ways.

Frames and pixels follow :mod:`pipeline.frames`: the camera frame is OpenCV's (x right, y down,
z forward); integer pixel coordinates name pixel centres. PyBullet (OpenGL) wants a view matrix in
a camera frame with y up and z backward, and a projection matrix in normalised device coordinates;
both are built here, in :meth:`PinholeCamera.view_matrix_gl` and
:meth:`PinholeCamera.projection_matrix_gl`, and nowhere else. The only axis correction is
``T_GL_CV = diag(1, -1, -1, 1)`` (flip y and z).

Depth from PyBullet's buffer is non-linear; :meth:`PinholeCamera.depth_from_buffer` turns it into
metric depth along the optical axis (the camera-frame z of the surface point).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .devices import COLOUR_STREAMS
from .frames import WorkFrame, invert_T, make_T, rpy_matrix, transform_points
from .settings import CameraRigSettings, Settings

T_GL_CV = np.diag([1.0, -1.0, -1.0, 1.0])
"""Maps OpenCV camera-frame points to OpenGL camera-frame points (its own inverse)."""

TINY_RENDERER_SHIFT_PX = (-0.5, 0.5)
"""Principal-point shift ``(du, dv)`` handed to TinyRenderer so that its image matches ``K``.

TinyRenderer samples pixel ``(u, v)`` at the OpenGL pixel's corner, not its centre, so with the
exact matrix the image lies about half a pixel off its projection (+u, -v); rendering with the
principal point moved by this shift cancels it (``tests/perception/test_camera.py`` pins the
residual below 0.05 px).
"""


def intrinsics_from_fov(width: int, height: int, fov_deg: float) -> np.ndarray:
    """3 x 3 ``K`` of a square-pixel camera with vertical field of view ``fov_deg``.

    The principal point is the image centre in the pixel-centre convention,
    ``((width - 1) / 2, (height - 1) / 2)``.
    """
    f = (height / 2.0) / math.tan(math.radians(fov_deg) / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class PinholeCamera:
    """An ideal pinhole camera (no distortion).

    Attributes:
        width, height: image size, pixels.
        K: (3, 3) intrinsics, pixels (pixel-centre convention).
        T_world_cam: (4, 4) pose of the OpenCV camera frame in the world, metres.
        near_m, far_m: clipping planes of the renderer, metres along the optical axis.
    """

    width: int
    height: int
    K: np.ndarray
    T_world_cam: np.ndarray
    near_m: float
    far_m: float

    @property
    def T_cam_world(self) -> np.ndarray:
        """(4, 4) world -> camera."""
        return invert_T(self.T_world_cam)

    @property
    def position_m(self) -> np.ndarray:
        """(3,) optical centre in the world, metres."""
        return self.T_world_cam[:3, 3].copy()

    # --- projection -------------------------------------------------------------------------------

    def project(self, p_world: np.ndarray) -> np.ndarray:
        """World points (3,) or (N, 3), metres -> camera pixels (2,) or (N, 2) ``(u, v)``."""
        p_cam = transform_points(self.T_cam_world, p_world)
        return self.project_cam(p_cam)

    def project_cam(self, p_cam: np.ndarray) -> np.ndarray:
        """Camera-frame points (3,) or (N, 3) -> pixels (2,) or (N, 2)."""
        p = np.asarray(p_cam, dtype=float)
        z = p[..., 2:3]
        if np.any(z <= 0):
            raise ValueError("cannot project a point behind the camera (z <= 0)")
        uv1 = (p / z) @ self.K.T
        return uv1[..., :2]

    def ray_cam(self, uv: np.ndarray) -> np.ndarray:
        """Pixels (2,) or (N, 2) -> camera-frame rays (3,) or (N, 3) with z = 1."""
        uv = np.asarray(uv, dtype=float)
        ones = np.ones(uv.shape[:-1] + (1,))
        return np.concatenate([uv, ones], axis=-1) @ np.linalg.inv(self.K).T

    def deproject(self, uv: np.ndarray, depth_m: np.ndarray | float) -> np.ndarray:
        """Pixels (2,) or (N, 2) and depth along the optical axis (scalar or (N,)), metres -> world points."""
        ray = self.ray_cam(uv)
        depth = np.asarray(depth_m, dtype=float)[..., None]
        return transform_points(self.T_world_cam, ray * depth)

    def pixel_to_plane(self, uv: np.ndarray, z_world: float) -> np.ndarray:
        """Pixels (2,) or (N, 2) -> intersection of their rays with the plane ``z = z_world`` (world).

        Raises:
            ValueError: a ray parallel to the plane or hitting it behind the camera.
        """
        ray_world = self.ray_cam(uv) @ self.T_world_cam[:3, :3].T
        origin = self.T_world_cam[:3, 3]
        dz = ray_world[..., 2]
        if np.any(np.abs(dz) < 1e-12):
            raise ValueError("ray parallel to the plane")
        s = (z_world - origin[2]) / dz
        if np.any(s <= 0):
            raise ValueError("plane is behind the camera")
        return origin + ray_world * s[..., None]

    def depth_from_buffer(self, buffer: np.ndarray) -> np.ndarray:
        """PyBullet depth buffer values in [0, 1] -> metric depth along the optical axis, metres."""
        d = np.asarray(buffer, dtype=float)
        n, f = self.near_m, self.far_m
        return f * n / (f - (f - n) * d)

    def metres_per_pixel(self, distance_m: float) -> float:
        """Size of one camera pixel, metres, on a fronto-parallel plane at ``distance_m``."""
        return distance_m / float(self.K[0, 0])

    # --- OpenGL (PyBullet) ------------------------------------------------------------------------

    def view_matrix_gl(self) -> list[float]:
        """PyBullet ``viewMatrix``: world -> OpenGL camera, 16 floats column-major."""
        T_gl_world = T_GL_CV @ self.T_cam_world
        return [float(x) for x in T_gl_world.T.reshape(-1)]

    def projection_matrix_gl(self, shift_px: tuple[float, float] = TINY_RENDERER_SHIFT_PX) -> list[float]:
        """PyBullet ``projectionMatrix`` for ``K``, 16 floats column-major.

        With ``shift_px = (0, 0)`` pixel ``u`` (centre convention) covers normalised x in
        ``[2u/W - 1, 2(u + 1)/W - 1]`` and image row 0 is the top (normalised y = +1); the default
        shift makes TinyRenderer's output agree with :meth:`project` (see
        :data:`TINY_RENDERER_SHIFT_PX`).
        """
        W, H = self.width, self.height
        fx, fy = self.K[0, 0], self.K[1, 1]
        cx, cy = self.K[0, 2] + shift_px[0], self.K[1, 2] + shift_px[1]
        skew = self.K[0, 1]
        n, f = self.near_m, self.far_m
        P = np.array(
            [
                [2 * fx / W, -2 * skew / W, 1 - 2 * (cx + 0.5) / W, 0.0],
                [0.0, 2 * fy / H, 2 * (cy + 0.5) / H - 1, 0.0],
                [0.0, 0.0, -(f + n) / (f - n), -2 * f * n / (f - n)],
                [0.0, 0.0, -1.0, 0.0],
            ]
        )
        return [float(x) for x in P.T.reshape(-1)]

    def supersampled(self, factor: int) -> PinholeCamera:
        """The camera whose ``factor`` x ``factor`` pixel blocks average to this camera's pixels.

        Coarse pixel ``u`` is the mean of fine pixels ``factor * u ... factor * u + factor - 1``,
        whose centre is ``factor * u + (factor - 1) / 2`` in fine pixels.
        """
        S = np.array([[factor, 0.0, (factor - 1) / 2.0], [0.0, factor, (factor - 1) / 2.0], [0.0, 0.0, 1.0]])
        return PinholeCamera(
            self.width * factor, self.height * factor, S @ self.K, self.T_world_cam, self.near_m, self.far_m
        )

    def with_pose(self, T_world_cam: np.ndarray) -> PinholeCamera:
        """The same camera at another pose."""
        return PinholeCamera(self.width, self.height, self.K, np.asarray(T_world_cam, float), self.near_m, self.far_m)


def work_pixel_size_m(camera: PinholeCamera, work_size: int, table_z: float) -> float:
    """Size of one detector work-frame pixel on the table plane at the image centre, metres."""
    centre = np.array([(camera.width - 1) / 2.0, (camera.height - 1) / 2.0])
    p_table = camera.pixel_to_plane(centre, table_z)
    distance = float(transform_points(camera.T_cam_world, p_table)[2])
    return camera.metres_per_pixel(distance) * WorkFrame(camera.width, camera.height, work_size).scale


def rig_camera(rig: CameraRigSettings) -> PinholeCamera:
    """The mounted camera (``scene.camera``): the simulator's ground truth.

    Under a device preset with a colour stream (:data:`pipeline.devices.COLOUR_STREAMS`) the image
    is the stream's centred region of interest spanning ``fov_deg``, at the stream's focal length,
    so ``width`` x ``height`` give only its aspect; otherwise a ``width`` x ``height`` image with
    vertical field of view ``fov_deg``.
    """
    R = rpy_matrix(np.radians(np.asarray(rig.rpy_deg, dtype=float)))
    stream = COLOUR_STREAMS.get(rig.sensor)
    if stream is None:
        width, height = rig.width, rig.height
        K = intrinsics_from_fov(width, height, rig.fov_deg)
    else:
        width, height = stream.region_px(rig.fov_deg, rig.width / rig.height)
        f = stream.focal_px
        K = np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])
    return PinholeCamera(
        width=width,
        height=height,
        K=K,
        T_world_cam=make_T(R, np.asarray(rig.position_m, dtype=float)),
        near_m=rig.near_m,
        far_m=rig.far_m,
    )


def model_camera(settings: Settings) -> PinholeCamera:
    """The camera model the pipeline trusts: ``scene.camera`` with the ``camera`` section's overrides
    (a calibration's ``intrinsics`` and ``T_base_cam``, the base frame being the world's)."""
    rig, c = settings.scene.camera, settings.camera
    overrides = {
        k: v for k, v in (("fov_deg", c.fov_deg), ("position_m", c.position_m), ("rpy_deg", c.rpy_deg)) if v is not None
    }
    model = rig_camera(rig.model_copy(update=overrides))
    if c.intrinsics is None and c.T_base_cam is None:
        return model
    K, T = model.K, model.T_world_cam
    if c.intrinsics is not None:
        i = c.intrinsics
        K = np.array([[i.fx, 0.0, i.ppx], [0.0, i.fy, i.ppy], [0.0, 0.0, 1.0]])
    if c.T_base_cam is not None:
        T = np.array(c.T_base_cam, dtype=float)
    return PinholeCamera(model.width, model.height, K, T, model.near_m, model.far_m)


@dataclass(frozen=True)
class RGBDFrame:
    """One rendered view: what ``capture`` hands to ``detect`` and ``locate``.

    Attributes:
        rgb: (H, W, 3) uint8, RGB order.
        depth_m: (H, W) float, metric depth along the optical axis, metres.
        seg: (H, W) int, PyBullet body id per pixel (-1: nothing).
        camera: the camera model the frame is *interpreted* with (``K``, ``T_world_cam``).
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    seg: np.ndarray
    camera: PinholeCamera

    @property
    def K(self) -> np.ndarray:
        """(3, 3) intrinsics, pixels."""
        return self.camera.K

    @property
    def T_world_cam(self) -> np.ndarray:
        """(4, 4) camera pose in the world."""
        return self.camera.T_world_cam

    @property
    def gray(self) -> np.ndarray:
        """(H, W) float gray level in [0, 1] (what the detector reads)."""
        return (self.rgb.astype(float) @ np.array([0.299, 0.587, 0.114])) / 255.0

    @property
    def bgr(self) -> np.ndarray:
        """(H, W, 3) uint8 BGR (OpenCV order)."""
        return np.ascontiguousarray(self.rgb[..., ::-1])
