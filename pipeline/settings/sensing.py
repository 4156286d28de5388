"""Capture: the simulated cell (physics, table, light), the camera as mounted and its depth sensor, and
the camera model the pipeline trusts; :func:`camera_sees_table` checks a camera looks at the table.
"""

from __future__ import annotations

import math
from typing import Literal, get_args

from pydantic import ConfigDict, Field, model_validator

from ..devices import COLOUR_STREAMS
from .base import Section, Vec3

RENDER_BYTES_PER_PIXEL = 64
"""Memory one rendered pixel holds while PyBullet renders it and the frame is built, bytes: measured
41-52 B at 1-4 Mpx (PyBullet's colour, depth and segmentation buffers and their numpy copies), plus
the float64 colour a supersampled pixel is averaged in."""


def render_problem(width: int, height: int, max_pixels: int, max_mb: float) -> str | None:
    """Why a ``width`` x ``height`` px render is refused (``scene.render_max_pixels``,
    ``render_max_mb``; PyBullet segfaults on 32768 x 32768), or None when it is not."""
    pixels = int(width) * int(height)
    if pixels > max_pixels:
        return f"{width} x {height} px is {pixels:.3g} pixels to render, more than scene.render_max_pixels = {max_pixels:.3g}"
    mb = pixels * RENDER_BYTES_PER_PIXEL / 2**20
    if mb > max_mb:
        return f"{width} x {height} px needs about {mb:.0f} MB to render, more than scene.render_max_mb = {max_mb:g}"
    return None


def optical_axis(rpy_deg: tuple[float, float, float]) -> tuple[float, float, float]:
    """The camera's z axis (OpenCV: forward) in the world for roll, pitch, yaw about fixed x, y, z
    (``Rz @ Ry @ Rx``, as :func:`pipeline.perception.camera.rpy_matrix`): its rotation's third column."""
    r, p, y = (math.radians(a) for a in rpy_deg)
    vx, vy, vz = math.sin(p) * math.cos(r), -math.sin(r), math.cos(p) * math.cos(r)
    return (math.cos(y) * vx - math.sin(y) * vy, math.sin(y) * vx + math.cos(y) * vy, vz)


class StereoSettings(Section):
    """A stereo depth sensor (``scene.camera.sensor: stereo``; :mod:`pipeline.sim.stereo`)."""

    baseline_m: float = Field(..., gt=0.0, le=1.0, description="distance between the two imagers, m")
    focal_px: float = Field(..., gt=1.0, le=1.0e5, description="the depth imagers' focal length, native px")
    subpixel_sigma_px: float = Field(..., ge=0.0, le=10.0, description="RMS disparity noise, native px")
    subpixel_step_px: float = Field(..., ge=0.0, le=1.0, description="disparity quantisation step, native px (0: none)")
    min_range_m: float = Field(..., ge=0.0, description="nearer depth is invalid, m")
    max_range_m: float = Field(..., gt=0.0, description="farther depth is invalid, m")
    rgb_noise_sigma: float = Field(..., ge=0.0, le=100.0, description="colour noise, gray levels (0-255)")
    occlusion: bool = Field(..., description="no depth where the second imager cannot see")

    @model_validator(mode="after")
    def _check_range(self) -> StereoSettings:
        if self.max_range_m <= self.min_range_m:
            raise ValueError(f"max_range_m = {self.max_range_m:g}: must exceed min_range_m ({self.min_range_m:g})")
        return self


Sensor = Literal["ideal", "stereo", "d415", "d435"]
SENSORS: tuple[Sensor, ...] = get_args(Sensor)
"""Depth sensors of ``scene.camera.sensor``: exact, the ``stereo`` parameters, or a device preset."""


class CameraRigSettings(Section):
    """The simulated camera as mounted: the simulator's ground truth (metres, degrees).

    ``rpy_deg`` rotates the OpenCV camera frame (x right, y down, z forward) into the world:
    roll, pitch, yaw about fixed x, y, z (URDF order).
    """

    width: int = Field(..., ge=16, le=4096, description="image width, px (under d415/d435: only the aspect)")
    height: int = Field(..., ge=16, le=4096, description="image height, px (under d415/d435: only the aspect)")
    fov_deg: float = Field(..., gt=1.0, lt=170.0, description="vertical field of view, deg")
    near_m: float = Field(..., gt=0.0, description="near clipping plane, m")
    far_m: float = Field(..., gt=0.0, description="far clipping plane, m")
    supersample: int = Field(..., ge=1, le=8, description="rendered samples per pixel side; pixels average them")
    position_m: Vec3 = Field(..., description="optical centre, world frame, m")
    rpy_deg: Vec3 = Field(..., description="roll, pitch, yaw of the OpenCV camera frame in the world, deg")
    sensor: Sensor = Field(
        ...,
        description=f"depth sensor: {', '.join(SENSORS)} (stereo: the stereo keys)",
    )
    stereo: StereoSettings

    @model_validator(mode="after")
    def _check_planes(self) -> CameraRigSettings:
        if self.far_m <= self.near_m:
            raise ValueError(f"far_m = {self.far_m:g}: must be greater than near_m ({self.near_m:g})")
        stream = COLOUR_STREAMS.get(self.sensor)
        if stream is not None:  # the region of interest must fit in the preset's colour stream
            stream.region_px(self.fov_deg, self.width / self.height)
        return self


TableTexture = Literal["none", "wood", "checker", "noise"]
TABLE_TEXTURES: tuple[TableTexture, ...] = get_args(TableTexture)
"""Table-top prints (``scene.table_texture``), drawn by :mod:`pipeline.sim.table`."""


class SceneSettings(Section):
    """The simulated cell: physics, the table and its print, the light and the mounted camera.

    Every number is finite; colours are in [0, 1]; the light direction (world frame, towards the
    light) is any non-zero vector.
    """

    model_config = ConfigDict(allow_inf_nan=False)

    physics_hz: float = Field(..., ge=30.0, le=10000.0, description="fixed physics step rate, Hz")
    solver_iterations: int = Field(
        ..., ge=10, le=10000, description="PyBullet constraint solver iterations per step, at most"
    )
    solver_iterations_free: int = Field(
        ..., ge=1, le=10000, description="... while the fingers are open and no robot link touches anything"
    )
    solver_residual_threshold: float = Field(
        ..., gt=0.0, le=1.0, description="the solver stops early once its largest impulse change is below this, N s"
    )
    solver_residual_threshold_free: float = Field(..., gt=0.0, le=1.0, description="... and then, N s")
    solver_residual_threshold_holding: float = Field(
        ..., gt=0.0, le=1.0, description="while the closed fingers squeeze the object (lift to place), N s"
    )
    solver_iterations_holding: int = Field(
        ..., ge=1, le=1000, description="solver iterations while the closed fingers squeeze the object"
    )
    light_object_mass_kg: float = Field(
        ..., ge=0.0, le=10.0, description="an object lighter than this gets solver sub-steps near the robot, kg"
    )
    light_object_substeps: int = Field(..., ge=1, le=16, description="... this many per physics step")
    object_maximal_coordinates: bool = Field(
        ..., description="the picked object is a plain rigid body (not a one-link multibody)"
    )
    sleep_at_rest: bool = Field(..., description="an object at rest that the robot does not touch sleeps")
    sleep_speed_m_s: float = Field(..., gt=0.0, le=1.0, description="at rest: slower than this, m/s ...")
    sleep_spin_rad_s: float = Field(..., gt=0.0, le=10.0, description="... turning slower than this, rad/s ...")
    sleep_after_steps: int = Field(..., ge=1, le=10000, description="... for this many physics steps")
    solver_free_margin_m: float = Field(
        ...,
        ge=0.0,
        le=1.0,
        description="... and the hand and fingers farther than this from the table and the object, m",
    )
    gravity_mps2: float = Field(..., ge=0.0, le=100.0)
    table_size_m: Vec3 = Field(..., description="table box sides x, y and thickness, m")
    table_center_xy_m: tuple[float, float] = Field(..., description="table centre in the world, m")
    table_height_m: float = Field(..., ge=-2.0, le=2.0, description="z of the table top in the world, m")
    table_rgba: tuple[float, float, float, float] = Field(
        ..., description="table colour (or tint of its print), each 0-1"
    )
    table_texture: TableTexture = Field(
        ...,
        description="table-top print: none (uniform table_rgba), wood, checker or noise",
    )
    table_texture_scale_m: float = Field(
        ..., ge=0.005, le=1.0, description="one period of the print on the table (square, ring, speckle), m"
    )
    table_texture_seed: int = Field(..., ge=0, description="seed of the print (its own generator, not the run's)")
    table_lateral_friction: float = Field(..., ge=0.0)
    light_direction: Vec3 = Field(..., description="towards the light, world frame, any non-zero vector")
    light_ambient: float = Field(..., ge=0.0, le=1.0, description="TinyRenderer ambient coefficient")
    light_diffuse: float = Field(..., ge=0.0, le=1.0, description="TinyRenderer diffuse coefficient")
    light_specular: float = Field(..., ge=0.0, le=1.0, description="TinyRenderer specular coefficient")
    shadows: bool = Field(..., description="render shadows (dark pixels on the table)")
    render_max_pixels: int = Field(
        ..., ge=256, le=2**28, description="a render of more pixels (width x height x supersample^2) is refused"
    )
    render_max_mb: float = Field(..., gt=0.0, le=65536.0, description="... and one needing more memory than this, MB")
    camera: CameraRigSettings = Field(..., description="the camera as mounted")

    @model_validator(mode="after")
    def _check_table_and_light(self) -> SceneSettings:
        if min(self.table_size_m) <= 0.0:
            raise ValueError(f"table_size_m = {list(self.table_size_m)}: every side must be positive")
        if not all(0.0 <= c <= 1.0 for c in self.table_rgba):
            raise ValueError(f"table_rgba = {list(self.table_rgba)}: every value must be in [0, 1]")
        if math.hypot(*self.light_direction) < 1e-9:
            raise ValueError(f"light_direction = {list(self.light_direction)}: must not be the zero vector")
        self._check_camera_sees_table()
        problem = self.render_problem(self.camera.supersample)
        if problem is not None:
            raise ValueError(f"camera (width x height x supersample^2): {problem}")
        return self

    def rendered_size(self, supersample: int) -> tuple[int, int]:
        """(width, height) in pixels PyBullet renders for the mounted camera at ``supersample``
        samples per pixel side (under a device preset: its colour stream's region)."""
        cam = self.camera
        stream = COLOUR_STREAMS.get(cam.sensor)
        width, height = (
            (cam.width, cam.height) if stream is None else stream.region_px(cam.fov_deg, cam.width / cam.height)
        )
        return width * supersample, height * supersample

    def render_problem(self, supersample: int) -> str | None:
        """Why rendering the mounted camera at ``supersample`` is refused (:func:`render_problem`)."""
        return render_problem(*self.rendered_size(supersample), self.render_max_pixels, self.render_max_mb)

    def _check_camera_sees_table(self) -> None:
        cam = self.camera
        camera_sees_table(self, "camera", cam.position_m, cam.rpy_deg, cam.near_m, cam.far_m)


def camera_sees_table(
    scene: SceneSettings, key: str, position_m: Vec3, rpy_deg: Vec3, near_m: float, far_m: float
) -> None:
    """ValueError unless a camera at ``position_m`` turned by ``rpy_deg`` is above the table top,
    looks down, and its optical axis meets the table inside its sides between the clipping planes.
    ``key`` prefixes the keys named in the message (``camera`` within ``scene``)."""
    cx, cy, cz = position_m
    if cz <= scene.table_height_m:
        raise ValueError(
            f"{key}.position_m = {list(position_m)}: the camera must be above the table top "
            f"(z > table_height_m = {scene.table_height_m:g})"
        )
    dx, dy, dz = optical_axis(rpy_deg)
    if dz > -1e-6:
        raise ValueError(
            f"{key}.rpy_deg = {list(rpy_deg)}: the camera must look down at the table "
            f"(its optical axis is ({dx:.2f}, {dy:.2f}, {dz:.2f}) in the world)"
        )
    t = (scene.table_height_m - cz) / dz
    hx, hy = cx + t * dx, cy + t * dy
    (tx, ty), (sx, sy) = scene.table_center_xy_m, scene.table_size_m[:2]
    if abs(hx - tx) > sx / 2 or abs(hy - ty) > sy / 2:
        raise ValueError(
            f"{key}: its optical axis meets the table plane at ({hx:.3f}, {hy:.3f}) m, outside the table "
            f"({sx:g} x {sy:g} m around {list(scene.table_center_xy_m)})"
        )
    if not near_m < t < far_m:
        raise ValueError(
            f"{key}.far_m = {far_m:g}: the table is {t:.3f} m along the optical axis, "
            f"outside the clipping planes ({near_m:g} .. {far_m:g} m)"
        )


class TrustedIntrinsics(Section):
    """A calibration's intrinsics (RealSense names; pixels, (0, 0) the centre of the top-left pixel)."""

    width: int = Field(..., ge=1, le=65536)
    height: int = Field(..., ge=1, le=65536)
    fx: float = Field(..., gt=0.0, le=1.0e6, allow_inf_nan=False)
    fy: float = Field(..., gt=0.0, le=1.0e6, allow_inf_nan=False)
    ppx: float = Field(..., ge=-1.0e6, le=1.0e6, allow_inf_nan=False)
    ppy: float = Field(..., ge=-1.0e6, le=1.0e6, allow_inf_nan=False)


Vec4 = tuple[float, float, float, float]
Matrix4 = tuple[Vec4, Vec4, Vec4, Vec4]
"""A 4x4 homogeneous transform, row by row."""


class CameraSettings(Section):
    """The camera model the pipeline trusts (its ``K`` and ``T_world_cam``).

    Each key left null is taken from ``scene.camera`` (a perfectly calibrated camera); set one to
    rehearse a wrong calibration, which ``pickdemo calibrate`` must catch. ``intrinsics`` and
    ``T_base_cam`` are what ``--calibration FILE`` sets from a hand-eye calibration (the robot's
    base frame is the cell's world frame: the arm stands at the origin).
    """

    fov_deg: float | None = Field(..., gt=1.0, lt=170.0, description="vertical field of view, deg; null: as mounted")
    position_m: Vec3 | None = Field(..., description="optical centre, world frame, m; null: as mounted")
    rpy_deg: Vec3 | None = Field(..., description="camera frame orientation, deg; null: as mounted")
    intrinsics: TrustedIntrinsics | None = Field(..., description="a calibration's K; null: from fov_deg or the mount")
    T_base_cam: Matrix4 | None = Field(
        ..., description="a calibration's camera pose in the base frame; null: as mounted"
    )

    @model_validator(mode="after")
    def _one_source_each(self) -> CameraSettings:
        if self.intrinsics is not None and self.fov_deg is not None:
            raise ValueError("give camera.intrinsics or camera.fov_deg, not both")
        if self.T_base_cam is not None and (self.position_m is not None or self.rpy_deg is not None):
            raise ValueError("give camera.T_base_cam or camera.position_m / rpy_deg, not both")
        if self.T_base_cam is not None:
            problem = rigid_problem(self.T_base_cam)
            if problem is not None:
                raise ValueError(f"camera.T_base_cam: {problem}")
        return self


RIGID_TOLERANCE = 1e-6
"""How far a transform's rotation may be from orthonormal (R^T R - I, det - 1) and its last row from
0 0 0 1: a written file's rounding (calibration.yaml holds 17 significant digits)."""


def rigid_problem(T: Matrix4) -> str | None:
    """Why ``T`` is not a rigid transform (finite, a proper rotation, last row 0 0 0 1), or None."""
    values = [x for row in T for x in row]
    if not all(math.isfinite(x) and abs(x) <= 1.0e3 for x in values):
        return "every entry must be a finite number within 1000"
    if any(abs(a - b) > RIGID_TOLERANCE for a, b in zip(T[3], (0.0, 0.0, 0.0, 1.0), strict=True)):
        return "the last row must be [0, 0, 0, 1]"
    R = [row[:3] for row in T[:3]]
    orthonormal = all(
        abs(sum(R[k][i] * R[k][j] for k in range(3)) - (1.0 if i == j else 0.0)) <= RIGID_TOLERANCE
        for i in range(3)
        for j in range(3)
    )
    det = (
        R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1])
        - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
        + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0])
    )
    if not orthonormal or abs(det - 1.0) > RIGID_TOLERANCE:
        return "not a rigid transform (its rotation is not orthonormal with det 1)"
    return None
