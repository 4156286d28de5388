"""Validated, typed settings loaded from ``configs/*.yaml`` plus ``--set section.key=value`` overrides.

Every tunable number of the pipeline has its value in ``configs/default.yaml``, the one source of
defaults, and is described (type, unit, range) by one field here; the fields have no defaults of
their own, so a key missing from the YAML is an error, not a silent fallback. Code reads values from
the :class:`Settings` it is handed (get one with :func:`load_settings`), never from a literal of its
own. A user's ``--config FILE`` is merged over the defaults key by key, so it needs only the keys it
changes. Validation errors become :class:`~pipeline.errors.ConfigError` with a one-line message that
names the key and the allowed range.
"""

from __future__ import annotations

import copy
import math
import reprlib
from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import AliasChoices, BaseModel, ConfigDict, Field, ValidationError, model_validator

from . import resources
from .devices import COLOUR_STREAMS
from .errors import ConfigError

DEFAULT_CONFIG_PARTS = ("configs", "default.yaml")
"""The default config inside the shipped data (:mod:`pipeline.resources`)."""


def default_config() -> Path:
    """The shipped ``configs/default.yaml`` (``ConfigError`` if the install lacks its data)."""
    try:
        return resources.data_path(*DEFAULT_CONFIG_PARTS)
    except resources.DataNotFound as exc:
        raise ConfigError(str(exc)) from None


class Section(BaseModel):
    """Base of every config section: immutable, unknown keys refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, allow_inf_nan=False)


MIN_GRADE_DEG = 0.1
"""The finest rotation step (``detector.grade_deg``, ``sweep --grades``): 1800 rotations of the work image."""

BINARIZATIONS = ("fixed", "otsu", "border")
"""Step 3 rules (``detector.binarization``), documented in :mod:`pipeline.detector.binarize`."""


class DetectorSettings(Section):
    """The grasp detector's parameters (the paper's step 1 and Table 1).

    Percentages are given in percent, angles in degrees, sizes in *work-frame* pixels. The paper's
    own names (``grade``, ``inc_max``, ``pmax``, ``pmin``, ``pg``, ``wh``) are accepted as aliases.
    """

    work_size: int = Field(..., ge=16, le=2048, description="side of the square work image, px")
    threshold: float = Field(
        ..., gt=0.0, lt=1.0, description="binarization fixed: gray level (0-1) above which a pixel is background"
    )
    binarization: str = Field(
        ...,
        pattern=f"^({'|'.join(BINARIZATIONS)})$",
        description="step 3: fixed threshold (the paper), otsu, or a border background model",
    )
    border_px: int = Field(
        ..., ge=1, le=100, description="otsu/border: rows and columns of the image edge read as background, input px"
    )
    border_k: float = Field(
        ..., gt=0.0, le=100.0, description="border: object when |gray - median| > max(floor, k * spread)"
    )
    border_floor: float = Field(
        ..., gt=0.0, lt=1.0, description="border: smallest gray difference (0-1) from the background that is object"
    )
    A: int = Field(..., ge=3, description="box rows: gripper opening plus tip thickness, work px")
    B: int = Field(..., ge=1, description="box columns: finger width, work px")
    stride: int = Field(..., ge=1, le=1000, description="box displacement between cuts, work px")
    grade_deg: float = Field(..., ge=MIN_GRADE_DEG, lt=180.0, validation_alias=AliasChoices("grade_deg", "grade"))
    inc_max_deg: float = Field(..., ge=0.0, le=90.0, validation_alias=AliasChoices("inc_max_deg", "inc_max"))
    pmax_pct: float = Field(..., ge=0.0, le=100.0, validation_alias=AliasChoices("pmax_pct", "pmax"))
    pmin_pct: float = Field(..., ge=0.0, le=100.0, validation_alias=AliasChoices("pmin_pct", "pmin"))
    pg_pct: float = Field(..., gt=0.0, lt=50.0, validation_alias=AliasChoices("pg_pct", "pg"))
    wh_pct: float = Field(..., ge=0.0, le=100.0, validation_alias=AliasChoices("wh_pct", "wh"))
    top_k_area: int = Field(..., ge=1, description="step 15: how many largest-S2 cuts compete on |inc|")
    inclination: str = Field(
        ...,
        pattern="^(ellipse|edges)$",
        description="step 10: the paper's equal-moment ellipse, or the section's two edges",
    )

    @model_validator(mode="after")
    def _check_relations(self) -> DetectorSettings:
        if self.pmin_pct >= self.pmax_pct:
            raise ValueError(f"pmin_pct = {self.pmin_pct:g}: must be less than pmax_pct ({self.pmax_pct:g})")
        for name in ("A", "B"):
            value = getattr(self, name)
            if value > self.work_size:
                raise ValueError(f"{name} = {value}: must be at most work_size ({self.work_size})")
        if 2 * self.tip_rows >= self.A:
            raise ValueError(
                f"pg_pct = {self.pg_pct:g}: the tips (2 x {self.tip_rows} rows) leave no gap in A = {self.A}"
            )
        return self

    @property
    def tip_rows(self) -> int:
        """fp of Eq. 6: rows per tip, ``A * Pg`` rounded half up, at least 1."""
        return max(1, math.floor(self.A * self.pg_pct / 100.0 + 0.5))

    @property
    def angles_deg(self) -> tuple[float, ...]:
        """Steps 4-5: every multiple of Grade in [0, 180)."""
        count = math.ceil(180.0 / self.grade_deg - 1e-9)
        return tuple(k * self.grade_deg for k in range(count))


Vec3 = tuple[float, float, float]
Rgba = tuple[
    Annotated[float, Field(ge=0.0, le=1.0)],
    Annotated[float, Field(ge=0.0, le=1.0)],
    Annotated[float, Field(ge=0.0, le=1.0)],
    Annotated[float, Field(ge=0.0, le=1.0)],
]
"""A colour: red, green, blue, alpha, each in [0, 1]."""

GridCount = Annotated[int, Field(ge=1, le=50)]
"""Markers along one side of the calibration grid."""
BoardCount = Annotated[int, Field(ge=4, le=50)]
"""Checkerboard squares along one side: OpenCV's corner finder needs at least 3 inner corners."""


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


SENSORS = ("ideal", "stereo", "d415", "d435")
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
    sensor: str = Field(
        ...,
        pattern=f"^({'|'.join(SENSORS)})$",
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


TABLE_TEXTURES = ("none", "wood", "checker", "noise")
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
    table_texture: str = Field(
        ...,
        pattern=f"^({'|'.join(TABLE_TEXTURES)})$",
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
        return self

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


class CameraSettings(Section):
    """The camera model the pipeline trusts (its ``K`` and ``T_world_cam``).

    Each key left null is taken from ``scene.camera`` (a perfectly calibrated camera); set one to
    rehearse a wrong calibration, which ``pickdemo calibrate`` must catch.
    """

    fov_deg: float | None = Field(..., gt=1.0, lt=170.0, description="vertical field of view, deg; null: as mounted")
    position_m: Vec3 | None = Field(..., description="optical centre, world frame, m; null: as mounted")
    rpy_deg: Vec3 | None = Field(..., description="camera frame orientation, deg; null: as mounted")


class RobotSettings(Section):
    """Which robot, how its IK is solved, and where the detector's box size comes from."""

    description: str = Field(..., description="robot description YAML, relative to the repo")
    ik_tolerance_m: float = Field(..., gt=0.0, le=1e-3, description="IK position tolerance (path and endpoints), m")
    ik_tolerance_deg: float = Field(
        ..., gt=0.0, le=1.0, description="IK orientation tolerance (path and endpoints), deg"
    )
    ik_max_iterations: int = Field(..., ge=1, le=10000, description="IK damped-least-squares steps per start")
    ik_restarts: int = Field(
        ..., ge=0, le=64, description="isolated IK targets: cold restarts (home, seed, fixed offsets)"
    )
    ik_restart_spread: float = Field(
        ..., gt=0.0, le=1.0, description="cold restarts: offset by up to this share of each joint's half range"
    )
    ik_max_step: float = Field(
        ..., gt=0.0, le=10.0, description="largest task-space correction per IK step (norm of the 6-vector, m and rad)"
    )
    ik_damping_min: float = Field(..., gt=0.0, le=1.0, description="least damping lambda of an IK step")
    ik_damping_gain: float = Field(
        ..., ge=0.0, le=100.0, description="lambda^2 = ik_damping_min^2 + ik_damping_gain * |error|^2 (m, rad)"
    )
    settle_steps: int = Field(..., ge=1, description="max physics steps for a position-controlled move")
    settle_tolerance_rad: float = Field(
        ..., gt=0.0, le=0.1, description="a position-controlled move ends with every joint this close, rad"
    )
    settle_rest_speed_per_s: float = Field(
        ..., gt=0.0, le=1000.0, description="... and slower than this many tolerances per second"
    )
    settle_solver_residual: float = Field(
        ..., gt=0.0, le=1.0, description="... with the solver run to this residual (N s), not the scene's early stop"
    )
    detector_box: str = Field(
        ...,
        pattern="^(derived|config)$",
        description="detector A/B: derived from the gripper and camera, or detector.A/B",
    )
    min_section_m: float = Field(
        ..., gt=0.0, le=0.05, description="derived box: thinnest graspable section, m (sets Pmin)"
    )
    grasp_openings_m: tuple[float, ...] = Field(
        ..., min_length=1, max_length=6, description="jaw openings tried in turn (A follows); clipped to the maximum"
    )
    inclination: str = Field(
        ...,
        pattern="^(ellipse|edges)$",
        description="derived box: step 10 from the ellipse (paper) or the section's edges",
    )
    box_stride_m: float = Field(..., gt=0.0, le=0.1, description="derived box: displacement between cuts, m")
    finer_retries: int = Field(
        ..., ge=0, le=6, description="no grip zone: search again with half the stride, this often"
    )


class PerceptionSettings(Section):
    """RGB-D frame -> object mask (:mod:`pipeline.perception.segmentation`): depth first, colour where depth cannot tell."""

    source: str = Field(
        ...,
        pattern="^(depth|gray)$",
        description="cell mask: height above the table (+ colour), or the paper's gray threshold",
    )
    min_height_m: float = Field(..., gt=0.0, le=0.05, description="a surface this far above the table is object, m")
    noise_k: float = Field(
        ..., ge=0.0, le=100.0, description="... or this many times the table's measured height noise, if more"
    )
    noise_k_low: float = Field(
        ..., ge=0.0, le=100.0, description="pixels above this many noise sigmas that touch the object join it"
    )
    edge_passes: int = Field(
        ..., ge=0, le=10, description="noisy depth: object edge pixels re-judged by their own fused height, passes"
    )
    frames: int | None = Field(
        ..., ge=1, le=64, description="frames fused per capture (null: 1 with an exact depth, else noisy_frames)"
    )
    noisy_frames: int = Field(..., ge=1, le=64, description="frames fused per capture when the depth is noisy")
    table_plane: str = Field(
        ..., pattern="^(fit|known)$", description="heights above the plane fitted to the depth, or the model's"
    )
    fit_stride_px: int = Field(..., ge=1, le=64, description="plane fit: every n-th pixel along each axis")
    fit_iterations: int = Field(..., ge=1, le=50, description="plane fit: refits on the inliers of the last")
    fit_inlier_k: float = Field(..., gt=0.0, le=100.0, description="plane fit: inliers within k robust spreads ...")
    fit_inlier_min_m: float = Field(..., gt=0.0, le=0.05, description="... or within this, m")
    min_blob_px: int = Field(..., ge=0, le=100000, description="mask blobs smaller than this are noise, camera px")
    depth_median_px: int = Field(
        ...,
        ge=0,
        le=5,
        description="median window over the height map, camera px (0: none; at most 5, OpenCV's float limit)",
    )
    close_px: int = Field(..., ge=0, le=10, description="morphological closing radius of the flattened mask, camera px")
    colour: bool = Field(..., description="add flat parts whose colour differs from the table's")
    colour_min_distance: float = Field(
        ..., gt=0.0, le=2.0, description="least RGB distance (0-1 units) from the table colour"
    )
    colour_spread_k: float = Field(
        ..., ge=0.0, le=100.0, description="... or this many table colour spreads, if larger"
    )
    colour_max_table_spread: float = Field(
        ..., ge=0.0, le=3.0, description="colour is off on tables more varied than this"
    )
    shadow_min_scale: float = Field(
        ..., ge=0.0, le=1.0, description="the table colour darkened to at least this share is a shadow"
    )
    shadow_ratio_tolerance: float = Field(
        ..., ge=0.0, le=1.0, description="channel ratios of a shadow agree within this"
    )
    colour_open_px: int = Field(..., ge=0, le=10, description="opening radius that removes colour specks, camera px")
    table_sample_stride_px: int = Field(
        ..., ge=1, le=64, description="every n-th pixel along each axis estimates the table colour, camera px"
    )


class GraspChoiceSettings(Section):
    """Which candidate the cell grasps (:mod:`pipeline.task.grasp_choice`): the paper's steps 15-17 or a robot-side cost."""

    rule: str = Field(..., pattern="^(paper|robot)$", description="paper: steps 15-17; robot: the weighted cost")
    closing_weight: float = Field(
        ..., ge=0.0, le=10.0, description="cost per px of centroid offset along the closing axis"
    )
    contact_weight: float = Field(..., ge=0.0, le=10.0, description="cost per px of pad width not on the object")
    clearance_weight: float = Field(..., ge=0.0, le=10.0, description="credit per px of free gap beside the section")
    clearance_cap_m: float = Field(..., ge=0.0, le=0.05, description="free gap beyond this earns nothing, m")
    min_clearance_m: float = Field(
        ..., ge=0.0, le=0.05, description="least free gap per side; less: try the next approach opening first"
    )
    inc_weight_m_per_deg: float = Field(..., ge=0.0, le=0.01, description="cost of one degree of |inc|, m of lever")


class LocateSettings(Section):
    """Pixel grasp -> TCP pose: where the jaws close and how deep the pads go.

    The pads' centre goes to ``pad_centre_fraction`` of the object's height under the grasp (the
    highest point between the jaws), but the pad ends stay at least ``table_clearance_m`` above the
    table and the hand at least ``hand_clearance_m`` above the object's top.
    """

    pad_centre_fraction: float = Field(..., ge=0.0, le=1.0, description="pad centre height as a share of the object's")
    min_grip_depth_m: float = Field(..., ge=0.0, le=0.05, description="pad ends at least this far below the top, m")
    hand_clearance_m: float = Field(
        ..., ge=0.0, le=0.05, description="gap kept between the hand and the object's top, m"
    )
    table_clearance_m: float = Field(..., ge=0.0, le=0.05, description="lowest pad end above the table, m")
    depth_window_px: int = Field(
        ..., ge=0, le=50, description="half window (camera px) searched for the highest surface"
    )
    height_sample_m: float = Field(
        ..., gt=0.0, le=0.02, description="spacing of the height samples between the jaws, m"
    )
    preshape_clearance_m: float | None = Field(
        ...,
        ge=0.0,
        le=0.05,
        description="free gap each side of the object's width the jaws descend with, m (None: the approach opening)",
    )


class CalibrationSettings(Section):
    """``pickdemo calibrate``: the target, the markers, and the pass thresholds."""

    supersample: int = Field(
        ..., ge=1, le=8, description="samples per pixel side while calibrating (sub-pixel corners)"
    )
    board_squares: tuple[BoardCount, BoardCount] = Field(..., description="checkerboard squares (columns, rows), 4-50")
    board_square_m: float = Field(..., gt=0.001, le=0.2)
    board_thickness_m: float = Field(..., gt=0.0, le=0.05)
    board_texture_px_per_square: int = Field(..., ge=4, le=512)
    n_poses: int = Field(..., ge=3, le=100, description="board poses rendered for calibrateCamera")
    max_tilt_deg: float = Field(..., ge=0.0, le=70.0, description="largest tilt of a board pose, deg")
    min_tilt_fraction: float = Field(
        ..., ge=0.0, le=1.0, description="tilted poses tilt by at least this share of max_tilt_deg"
    )
    heading_jitter: float = Field(
        ..., ge=0.0, le=0.5, description="random shift of each tilt axis, as a share of the even spacing between axes"
    )
    max_offset_m: float = Field(..., ge=0.0, le=0.5, description="board centre offset from the view centre, m")
    lift_m: float = Field(
        ..., ge=0.0, le=1.0, description="clearance of a tilted board's lowest edge above the table, m"
    )
    pose_attempts: int = Field(..., ge=1, le=100000, description="random draws per tilted board pose before giving up")
    pose_retry_shrink: float = Field(
        ..., gt=0.0, lt=1.0, description="a draw that leaves the view scales tilt and offset by this for the next"
    )
    corner_window_px: int = Field(..., ge=2, le=50, description="cornerSubPix half window, px")
    markers_grid: tuple[GridCount, GridCount] = Field(..., description="markers (columns, rows), 1-50")
    marker_size_m: float = Field(..., gt=0.001, le=0.1)
    marker_height_m: float = Field(
        ..., gt=0.0, le=0.1, description="printed-marker thickness, m (thin: its sides stay out of the centroid)"
    )
    marker_fov_fraction: float = Field(..., gt=0.0, le=1.0, description="share of the view the marker grid spans")
    marker_gray_max: float = Field(
        ..., gt=0.0, lt=1.0, description="gray level (0-1) below which a pixel belongs to a marker"
    )
    min_marker_area_fraction: float = Field(
        ..., gt=0.0, le=1.0, description="a dark blob covering this share of a marker's area is a marker"
    )
    marker_blob_pad_px: int = Field(
        ..., ge=0, le=20, description="px added around a blob's box for its darkness-weighted centroid"
    )
    touch_clearance_m: float = Field(..., ge=0.0, le=0.05, description="gap between finger pads and marker top, m")
    touch_hover_m: float = Field(..., gt=0.0, le=0.5, description="the touch test approaches from this far above, m")
    seed: int = Field(..., ge=0)
    max_reprojection_rms_px: float = Field(..., gt=0.0)
    max_intrinsics_rel_error: float = Field(..., gt=0.0)
    max_extrinsic_translation_mm: float = Field(..., gt=0.0)
    max_extrinsic_rotation_deg: float = Field(..., gt=0.0)
    max_deprojection_mean_px: float = Field(..., gt=0.0, description="work-frame pixels")
    max_touch_mm: float = Field(..., gt=0.0)


class ObjectPose(Section):
    """A fixed object pose on the table: centroid x, y in the world (metres) and yaw (degrees)."""

    x_m: float
    y_m: float
    yaw_deg: float = 0.0  # part of a user-given pose, not a config default: a pose may leave it out


class ObjectsSettings(Section):
    """Which object, where it lies, how user meshes are made rigid bodies, and ``objects check``."""

    name: str = Field(..., min_length=1, description="registered name, or a .urdf/.obj/.stl path")
    mesh_scale: float = Field(..., gt=0.0, le=1000.0, description="metres per unit of a user OBJ/STL")
    mesh_density_kg_m3: float = Field(..., gt=0.0, le=25000.0, description="density given to a user mesh")
    mesh_lateral_friction: float = Field(..., ge=0.0, description="lateral friction given to a user mesh")
    round_rolling_friction: float = Field(
        ..., ge=0.0, le=0.1, description="a user's round URDF with no rolling friction of its own rolls against this, m"
    )
    round_spinning_friction: float = Field(..., ge=0.0, le=0.1, description="... and spins against this, m")
    mesh_rgba: Rgba = Field(..., description="colour given to a user mesh, each 0-1")
    mesh_vhacd_max_hulls: int = Field(
        ..., ge=1, le=1024, description="V-HACD: most convex hulls of a non-convex user mesh"
    )
    mesh_vhacd_resolution: int = Field(..., ge=10000, le=64000000, description="V-HACD voxel resolution")
    pose: ObjectPose | None = Field(..., description="fixed pose; null: random inside view and reach")
    reach_min_m: float = Field(..., ge=0.0, description="nearest object centre to the robot base, horizontal, m")
    reach_max_m: float = Field(..., gt=0.0, description="farthest object centre from the robot base, horizontal, m")
    primitive_scale: float = Field(
        ..., ge=0.2, le=3.0, description="generated primitives' lengths times this (mass: its cube); 1: as drawn"
    )
    primitive_height_max_m: float | None = Field(
        ...,
        gt=0.0,
        description="generated primitives taller than this (after primitive_scale) scaled down to it; null: no cap",
    )
    view_margin_m: float = Field(..., ge=0.0, description="gap kept between the object and the image border, m")
    placement_tries: int = Field(..., ge=1, description="rejection-sampling attempts before giving up")
    spawn_gap_m: float = Field(..., ge=0.0, le=0.05, description="gap left under an object put on the table, m")
    check_iou_min: float = Field(..., gt=0.0, le=1.0, description="rendered mask vs profile, intersection over union")
    check_collision_iou_min: float = Field(
        ..., gt=0.0, le=1.0, description="collision outline (core + margin) vs profile, intersection over union"
    )
    check_settle_s: float = Field(..., gt=0.0, le=10.0, description="time an object gets to come to rest, s")
    check_drop_m: float = Field(..., ge=0.0, le=0.1, description="height the object is dropped from in the check, m")
    check_drift_max_m: float = Field(..., gt=0.0, description="largest x-y travel while settling, m")
    check_bounce_max_m: float = Field(..., gt=0.0, description="largest rise above the resting height, m")
    check_rest_speed_max_m_s: float = Field(..., gt=0.0, description="speed that counts as at rest, m/s")
    check_max_tilt_deg: float = Field(..., gt=0.0, le=90.0, description="largest tilt of a settled plate's z axis, deg")
    check_mass_range_kg: tuple[float, float] = Field(..., description="plausible mass (low, high), kg")
    check_section_step_deg: float = Field(
        ..., gt=0.0, le=90.0, description="grip check: step between closing directions, deg"
    )
    check_section_stride_m: float = Field(
        ..., gt=0.0, le=0.05, description="grip check: spacing of finger-wide strips, m"
    )
    check_section_pad_fill: float = Field(
        ..., gt=0.0, le=1.0, description="grip check: share of the pad width the object must fill"
    )
    check_ray_clearance_m: float = Field(
        ..., gt=0.0, le=1.0, description="hole rays start this far above the object, end this far below the table, m"
    )
    check_finger_box_height_m: float = Field(
        ..., gt=0.0, le=1.0, description="height of the finger box pushed through a hole, m"
    )
    check_mask_view_fill: float = Field(
        ..., gt=0.0, le=1.0, description="mask check: the object spans this share of the half image"
    )
    sheet_yaw_deg: float = Field(..., ge=-180.0, le=180.0, description="objects sheet: yaw of every object, deg")
    sheet_settle_s: float = Field(
        ..., ge=0.0, le=10.0, description="objects sheet: settling time before the capture, s"
    )

    @model_validator(mode="after")
    def _check_ranges(self) -> ObjectsSettings:
        if self.reach_max_m <= self.reach_min_m:
            raise ValueError(
                f"reach_max_m = {self.reach_max_m:g}: must be greater than reach_min_m ({self.reach_min_m:g})"
            )
        lo, hi = self.check_mass_range_kg
        if not 0.0 < lo < hi:
            raise ValueError(f"check_mass_range_kg = {self.check_mass_range_kg}: need 0 < low < high")
        return self


class MotionSettings(Section):
    """Planning and execution of the pick-and-place cycle (ruckig limits, heights, durations).

    Joint limits come from the robot description, scaled by ``speed_factor`` (velocity x f,
    acceleration x f^2, jerk x f^3). Straight TCP lines use the Cartesian limits below.
    """

    speed_factor: float = Field(..., gt=0.0, le=1.0, description="share of the robot's joint limits used")
    cartesian_speed_m_s: float = Field(..., gt=0.0, le=2.0)
    cartesian_accel_m_s2: float = Field(..., gt=0.0, le=20.0)
    cartesian_jerk_m_s3: float = Field(..., gt=0.0, le=1000.0)
    yaw_speed_deg_s: float = Field(..., gt=0.0, le=720.0)
    yaw_accel_deg_s2: float = Field(..., gt=0.0, le=5000.0)
    yaw_jerk_deg_s3: float = Field(..., gt=0.0, le=100000.0)
    replan_speed_scale: float = Field(
        ..., gt=0.0, lt=1.0, description="a line over the joint limits is re-planned with its limits scaled by this"
    )
    max_replans: int = Field(..., ge=0, le=100, description="slower re-plans before a straight line is infeasible")
    pregrasp_height_m: float = Field(..., gt=0.0, le=0.5, description="TCP height above the grasp to descend from")
    lift_height_m: float = Field(..., gt=0.0, le=0.5, description="straight lift after closing")
    approach_drop_m: float = Field(
        ..., ge=0.0, le=0.5, description="among other objects the pre-grasp is reached straight down from this high, m"
    )
    obstacle_clearance_m: float = Field(
        ..., ge=0.0, le=0.5, description="pads and a lifted object pass this far above other objects, m"
    )
    retreat_height_m: float = Field(..., gt=0.0, le=0.5, description="straight retreat after releasing")
    settle_max_s: float = Field(
        ..., gt=0.0, le=5.0, description="longest wait for the dropped object to come to rest before the capture, s"
    )
    close_max_s: float = Field(
        ..., gt=0.0, le=5.0, description="longest wait for the fingers to stop on the object at full force, s"
    )
    grip_force_fraction: float = Field(
        ..., gt=0.0, le=1.0, description="gripped: both finger forces at least this share of robot grip_force_n ..."
    )
    grip_stall_m: float = Field(..., gt=0.0, le=0.01, description="... and the pad gap changing by less than this ...")
    grip_settle_steps: int = Field(..., ge=1, le=1000, description="... over this many physics steps")
    hold_s: float = Field(..., ge=0.0, le=10.0, description="hold after lifting, before the grasp check, s")
    release_max_s: float = Field(..., gt=0.0, le=5.0, description="longest wait for the fingers to open, s ...")
    open_tolerance_m: float = Field(
        ..., gt=0.0, le=0.01, description="... open: the pad gap this close to its target, m"
    )
    place_approach_m: float = Field(
        ..., gt=0.0, le=0.1, description="the place line stops this far above the expected touch-down, m ..."
    )
    place_overtravel_m: float = Field(
        ..., gt=0.0, le=0.1, description="... then a guarded line goes on at most this far below it, m ..."
    )
    set_down_speed_m_s: float = Field(..., gt=0.0, le=0.5, description="... at this speed, m/s ...")
    contact_load_fraction: float = Field(
        ...,
        gt=0.0,
        lt=1.0,
        description="... until the fingers' vertical load drops by this share of the held weight (touch-down)",
    )
    release_speed_m_s: float = Field(
        ..., gt=0.0, le=1.0, description="each finger opens at most this fast at the release, m/s"
    )
    release_clearance_m: float = Field(
        ..., gt=0.0, le=0.04, description="the release opens to the held gap plus this on each side, m"
    )
    path_ik_max_error_m: float = Field(
        ..., gt=0.0, le=0.01, description="a path sample farther than this is out of reach, m"
    )
    path_ik_max_error_deg: float = Field(
        ..., gt=0.0, le=5.0, description="... or turned more than this (1e-3 rad), deg"
    )
    path_knot_spacing_m: float = Field(
        ..., gt=0.0, le=0.5, description="straight lines: IK knots at most this far apart, m"
    )
    path_knot_spacing_deg: float = Field(..., gt=0.0, le=90.0, description="... and this far apart in yaw, deg")
    path_max_deviation_m: float = Field(
        ..., gt=0.0, le=0.01, description="every control sample's TCP within this of the line, m"
    )
    path_max_deviation_deg: float = Field(..., gt=0.0, le=5.0, description="... and turned at most this, deg")
    path_max_refinements: int = Field(
        ..., ge=0, le=10, description="a spline off the line is redone with half the knot spacing, at most this often"
    )


class PlacePose(Section):
    """Where a placed object should end up: its footprint's centroid at world x, y (metres), the
    grasped section's direction at ``yaw_deg`` (world, CCW from +x; None: as it was grasped)."""

    x_m: float
    y_m: float
    yaw_deg: float | None = Field(..., ge=-360.0, le=360.0)

    @property
    def xy_m(self) -> tuple[float, float]:
        return (self.x_m, self.y_m)


class DatasetSettings(Section):
    """The labelled grasp dataset (``pickdemo dataset``)."""

    grasps_per_scene: int = Field(..., ge=1, le=100, description="candidate grasps executed and labelled per scene")


class TaskSettings(Section):
    """Where the object goes and what counts as success (the cycle's score)."""

    place_pose: PlacePose = Field(..., description="target of the object's footprint centroid and section yaw")
    detector: str = Field(
        ...,
        min_length=1,
        description="the grasp detector: paper, pca, antipodal, module:callable or path/to/file.py:callable",
    )
    detector_timeout_s: float = Field(
        ..., gt=0.0, le=600.0, description="a seam detector taking longer than this fails its attempt, s"
    )
    place_marker_size_m: float = Field(..., gt=0.0, le=0.5, description="side of the marked spot drawn on the table")
    place_marker_rgba: Rgba = Field(..., description="colour of the marked spot, each 0-1")
    place_marker_thickness_m: float = Field(..., gt=0.0, le=0.01, description="thickness of the marked spot, m")
    lift_min_m: float = Field(..., gt=0.0, description="grasp success: lowest object point this far above the table")
    place_tolerance_m: float = Field(
        ..., gt=0.0, description="place success: footprint centroid this close to the target"
    )
    rest_speed_m_s: float = Field(..., gt=0.0, description="an object slower than this is at rest")
    rest_wait_s: float = Field(..., ge=0.0, le=10.0, description="longest wait for the object to come to rest, s")
    max_attempts: int = Field(..., ge=1, le=20, description="grasp attempts per cycle (a failed grasp is retried)")
    retry_wide_open: bool = Field(..., description="a retry descends with the approach opening, not pre-shaped")
    retry_exclusion_m: float = Field(
        ..., ge=0.0, le=0.2, description="a retry grasps at least this far from every failed grasp, m"
    )


class VideoSettings(Section):
    """``pickdemo run --video``: the side camera (world frame, metres) and the frame rate."""

    fps: float = Field(..., gt=0.0, le=120.0)
    width: int = Field(..., ge=16, le=1920)
    height: int = Field(..., ge=16, le=1080)
    fov_deg: float = Field(..., gt=1.0, lt=170.0)
    near_m: float = Field(..., gt=0.0, description="near clipping plane, m")
    far_m: float = Field(..., gt=0.0, description="far clipping plane, m")
    eye_m: Vec3 = Field(..., description="camera position, world frame, m")
    target_m: Vec3 = Field(..., description="point the camera looks at, world frame, m")

    @model_validator(mode="after")
    def _check_planes(self) -> VideoSettings:
        if self.far_m <= self.near_m:
            raise ValueError(f"far_m = {self.far_m:g}: must be greater than near_m ({self.near_m:g})")
        d = [t - e for t, e in zip(self.target_m, self.eye_m, strict=True)]
        if math.hypot(*d) < 1e-6:
            raise ValueError(f"eye_m = {list(self.eye_m)}: must differ from target_m")
        if math.hypot(d[0], d[1]) < 1e-6 * math.hypot(*d):
            raise ValueError(
                f"target_m = {list(self.target_m)}: the video camera cannot look straight up or down (world z is up in its image)"
            )
        return self


FAULT_NEUTRAL: dict[str, float] = {"mass_scale": 1.0, "friction_scale": 1.0, "grip_force_scale": 1.0}
"""Faults whose neutral value is a scale of 1; every other fault is off at 0."""


class FaultSettings(Section):
    """Faults injected into a cycle (:mod:`pipeline.task.faults`), all off by default.

    ``presets`` names conditions for ``pickdemo bench --faults NAME``: each sets one or more of the
    fault keys above it (issue 10's default strengths).
    """

    rgb_noise_sigma: float = Field(..., ge=0.0, le=128.0, description="Gaussian RGB noise, gray levels (0-255)")
    salt_pepper_fraction: float = Field(..., ge=0.0, le=0.5, description="share of pixels turned black or white")
    exposure_fraction: float = Field(..., ge=0.0, lt=1.0, description="brightness gain drawn from U(1 - e, 1 + e)")
    depth_noise_m: float = Field(..., ge=0.0, le=0.1, description="Gaussian depth noise, m")
    depth_missing_fraction: float = Field(..., ge=0.0, le=0.9, description="share of depth pixels lost (NaN)")
    camera_pose_mm: float = Field(
        ..., ge=0.0, le=100.0, description="camera model shifted this far, random direction, mm"
    )
    camera_pose_deg: float = Field(..., ge=0.0, le=20.0, description="camera model turned this much, random axis, deg")
    intrinsics_pct: float = Field(..., ge=0.0, le=50.0, description="focal lengths off by this percent")
    mass_scale: float = Field(..., gt=0.0, le=100.0, description="object mass (and inertia) times this")
    friction_scale: float = Field(..., gt=0.0, le=10.0, description="object lateral friction times this")
    grip_force_scale: float = Field(..., gt=0.0, le=2.0, description="gripper force times this")
    nudge_m: float = Field(..., ge=0.0, le=0.05, description="object pushed this far after the capture, m")
    presets: dict[str, dict[str, float]] = Field(..., description="named fault conditions for bench --faults")

    def active_names(self) -> tuple[str, ...]:
        """The faults that are on (away from their neutral value), in field order."""
        names = [k for k in type(self).model_fields if k != "presets"]
        return tuple(k for k in names if getattr(self, k) != FAULT_NEUTRAL.get(k, 0.0))

    @model_validator(mode="after")
    def _check_presets(self) -> FaultSettings:
        keys = set(type(self).model_fields) - {"presets"}
        for name, values in self.presets.items():
            unknown = sorted(set(values) - keys)
            if unknown:
                raise ValueError(
                    f"preset {name!r} sets unknown fault {unknown[0]!r} (faults: {', '.join(sorted(keys))})"
                )
            if not values:
                raise ValueError(f"preset {name!r} sets no fault")
        return self


LAYOUTS = ("scattered", "packed", "pile")
"""How several objects lie on the table (``clear.layout``), see :mod:`pipeline.objects.scene`."""

ASSET_SOURCES = ("catalog", "primitives", "household")
"""Where ``--count N`` objects are drawn from (``clear.source``), see :func:`pipeline.objects.scene.draw_assets`."""

MIN_SCENE_OBJECTS, MAX_SCENE_OBJECTS = 2, 10
"""The fewest and most objects one clearing scene holds (``clear.count``, ``--count``, ``--objects``)."""


def check_scene_count(n: int, what: str) -> None:
    """InputError unless a clearing scene of ``n`` objects fits (``what`` names the input)."""
    from .errors import InputError

    if not MIN_SCENE_OBJECTS <= n <= MAX_SCENE_OBJECTS:
        raise InputError(f"{what}: give {MIN_SCENE_OBJECTS} to {MAX_SCENE_OBJECTS}")


class ClearSettings(Section):
    """Several objects on the table and a bin beside it (clear the table, :mod:`pipeline.objects.scene`)."""

    count: int = Field(..., ge=MIN_SCENE_OBJECTS, le=MAX_SCENE_OBJECTS, description="objects on the table")
    layout: str = Field(..., pattern=f"^({'|'.join(LAYOUTS)})$", description=f"how they lie: {', '.join(LAYOUTS)}")
    source: str = Field(
        ..., pattern=f"^({'|'.join(ASSET_SOURCES)})$", description=f"drawn from: {', '.join(ASSET_SOURCES)}"
    )
    catalog_exclude: tuple[str, ...] = Field(..., description="registered objects never drawn")
    primitive_seed_range: tuple[int, int] = Field(
        ..., description="primitives, household: seeds k of primitive_<k> drawn from [low, high)"
    )
    tries_per_object: int = Field(..., ge=1, le=1000000, description="poses drawn per object before giving up")
    scene_restarts: int = Field(
        ...,
        ge=0,
        le=1000,
        description="scattered, packed: a stuck scene is drawn again from its first object this often",
    )
    scatter_gap_m: float = Field(..., ge=0.0, le=0.5, description="scattered: footprints at least this far apart, m")
    pack_gap_m: float = Field(..., gt=0.0, le=0.05, description="packed: each footprint within this of another, m")
    pile_radius_m: float = Field(..., ge=0.0, le=0.5, description="pile: centroids drawn within this of its centre, m")
    pile_drop_m: float = Field(
        ..., gt=0.0, le=0.5, description="pile: released this far above the highest object so far, m"
    )
    settle_max_s: float = Field(..., gt=0.0, le=60.0, description="longest wait for the objects to rest, s")
    bin_centre_xy_m: tuple[float, float] = Field(..., description="bin centre, world x, y, m")
    bin_inner_size_m: tuple[Annotated[float, Field(gt=0.0, le=2.0)], Annotated[float, Field(gt=0.0, le=2.0)]] = Field(
        ..., description="bin inner extent along world x, y, m"
    )
    bin_wall_height_m: float = Field(..., gt=0.0, le=1.0, description="top of the bin's walls above the table, m")
    bin_inside_depth_m: float = Field(
        ..., ge=0.0, le=1.0, description="in the bin: the lowest point at least this far below the wall top, m"
    )
    bin_wall_thickness_m: float = Field(..., gt=0.0, le=0.1, description="bin wall and floor thickness, m")
    bin_reach_max_m: float = Field(
        ..., gt=0.0, description="every inner corner of the bin at most this far from the robot base, m"
    )
    bin_rgba: Rgba = Field(..., description="bin colour, each 0-1")
    hand_clearance_m: float = Field(
        ...,
        ge=0.0,
        le=0.2,
        description="a grasp whose hand comes this close above anything beside the jaws is picked later, m",
    )
    pick_rule: str = Field(
        ..., pattern="^(cheapest|highest|largest)$", description="which object next: cheapest grasp, highest, largest"
    )
    min_object_px: int = Field(
        ..., ge=1, le=100000, description="a mask region smaller than this is no object, camera px"
    )
    split_min_radius_m: float = Field(
        ..., ge=0.0, le=0.1, description="touching objects are told apart where each is at least this wide (radius), m"
    )
    split_neck_ratio: float = Field(
        ..., ge=0.0, le=1.0, description="... and the footprint between them narrows below this share of the narrower"
    )
    max_attempts: int = Field(..., ge=1, le=100, description="picks per scene at most")
    max_consecutive_failures: int = Field(
        ..., ge=1, le=100, description="the loop ends after this many failed picks in a row"
    )

    @model_validator(mode="after")
    def _check_ranges(self) -> ClearSettings:
        lo, hi = self.primitive_seed_range
        if not 0 <= lo < hi:
            raise ValueError(f"primitive_seed_range = {list(self.primitive_seed_range)}: need 0 <= low < high")
        if hi - lo < self.count:
            raise ValueError(
                f"primitive_seed_range = {list(self.primitive_seed_range)}: holds fewer than count ({self.count}) seeds"
            )
        if self.bin_wall_height_m <= self.bin_wall_thickness_m:
            raise ValueError(
                f"bin_wall_height_m = {self.bin_wall_height_m:g}: must exceed bin_wall_thickness_m "
                f"({self.bin_wall_thickness_m:g}), the floor"
            )
        return self


class ReportSettings(Section):
    """``report.html`` of benches and runs (:mod:`pipeline.runs.pages.bench_page`): picture and gallery sizes."""

    thumbnail_px: int = Field(..., ge=32, le=660, description="side of a bench trial's grasp overlay, px")
    gallery_failures_max: int = Field(..., ge=0, le=10000, description="failures shown in the gallery at most")
    gallery_successes_max: int = Field(..., ge=0, le=10000, description="successes sampled into the gallery at most")
    video_embed_max_mb: float = Field(..., gt=0.0, le=512.0, description="largest video embedded in the page, MB")


class Settings(Section):
    """All settings of one run. Sections mirror the pipeline's modules."""

    detector: DetectorSettings
    scene: SceneSettings
    camera: CameraSettings
    robot: RobotSettings
    perception: PerceptionSettings
    grasp_choice: GraspChoiceSettings
    locate: LocateSettings
    calibration: CalibrationSettings
    objects: ObjectsSettings
    motion: MotionSettings
    task: TaskSettings
    video: VideoSettings
    faults: FaultSettings
    clear: ClearSettings
    dataset: DatasetSettings
    report: ReportSettings

    @model_validator(mode="after")
    def _check_camera_model(self) -> Settings:
        """The trusted camera model may be off (to rehearse a bad calibration) but must still be a
        camera above the table looking at it, or nothing can be deprojected onto it."""
        c, rig = self.camera, self.scene.camera
        if c.position_m is not None or c.rpy_deg is not None:
            position = c.position_m if c.position_m is not None else rig.position_m
            rpy = c.rpy_deg if c.rpy_deg is not None else rig.rpy_deg
            try:
                camera_sees_table(self.scene, "camera", position, rpy, rig.near_m, rig.far_m)
            except ValueError as exc:
                raise ValueError(f"(the trusted model) {exc}") from None
        if self.clear.hand_clearance_m >= self.locate.hand_clearance_m:
            raise ValueError(
                f"clear.hand_clearance_m = {self.clear.hand_clearance_m:g} must be below locate.hand_clearance_m "
                f"({self.locate.hand_clearance_m:g}): the hand passes that far above the grasped object's own top, "
                "so every grasp would count as too close"
            )
        return self


_SHOWN = reprlib.Repr()
_SHOWN.maxstring = _SHOWN.maxother = 60
_SHOWN.maxlist = _SHOWN.maxtuple = 6
_SHOWN.maxdict = 4
_SHOWN.maxlevel = 2
MAX_MESSAGE_CHARS = 300


def shown(value: Any) -> str:
    """A short repr of a user's value for a one-line message: long strings and big or deep
    containers are cut (``...``), never expanded."""
    return _SHOWN.repr(value)


def _did_you_mean(loc: tuple[Any, ...]) -> str:
    """``" (did you mean detector.grade_deg?)"``: the closest key of the section an unknown key was
    given in, if one is close; else ``""``."""
    import difflib

    model: Any = Settings
    for part in loc[:-1]:
        field = getattr(model, "model_fields", {}).get(part)
        if field is None or not isinstance(field.annotation, type) or not issubclass(field.annotation, BaseModel):
            return ""
        model = field.annotation
    close = difflib.get_close_matches(str(loc[-1]), list(getattr(model, "model_fields", {})), n=1, cutoff=0.6)
    return (
        f" (did you mean {'.'.join(str(p) for p in loc[:-1]) + '.' if len(loc) > 1 else ''}{close[0]}?)"
        if close
        else ""
    )


def _format_error(err: ValidationError) -> str:
    first = err.errors(include_url=False, include_context=False)[0]
    loc = ".".join(str(p)[:60] for p in first["loc"])
    text = _format_first(first, loc)
    return text if len(text) <= MAX_MESSAGE_CHARS else text[: MAX_MESSAGE_CHARS - 3] + "..."


def _format_first(first: Any, loc: str) -> str:
    if first["type"] == "extra_forbidden":
        return f"{loc}: unknown key" + _did_you_mean(first["loc"])
    if first["type"] == "missing":
        if first["loc"] and isinstance(first["loc"][-1], int):  # a tuple short of values
            parent = ".".join(str(p) for p in first["loc"][:-1])
            return f"{parent}: too few values (no item {first['loc'][-1]}; values count from 0)"
        return f"{loc}: missing key"
    msg = first["msg"].removeprefix("Value error, ")
    if first["type"] in ("value_error", "assertion_error"):
        # Cross-field checks name their own key first: "pmin_pct = 95: must be ...".
        return f"{loc}.{msg}" if loc else msg
    value = first.get("input")
    value_text = f" = {shown(value)}" if not isinstance(value, dict) else ""
    return f"{loc}{value_text}: {msg}"


_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's parser when built in: ~10x faster

MAX_YAML_BYTES = 1_000_000
"""The largest YAML file (config, object spec, robot description) or ``--set`` value read, bytes."""
MAX_YAML_VALUES = 100_000
"""The most values (mappings, lists, scalars) a YAML document may hold once its aliases are expanded."""
MAX_YAML_DEPTH = 64
"""The deepest nesting of mappings and lists in a YAML document."""


class YamlLimitError(yaml.YAMLError):
    """A YAML document over one of the limits above (size, alias expansion, nesting)."""


def _expanded_size(root: yaml.Node) -> int:
    """How many values ``root`` holds with every alias expanded, without expanding anything:
    each distinct node is counted once and its size reused where an alias repeats it."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(node: yaml.Node, depth: int) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise YamlLimitError("a recursive alias (an anchor used inside itself)")
        if depth > MAX_YAML_DEPTH:
            raise YamlLimitError(f"nested deeper than {MAX_YAML_DEPTH} levels")
        active.add(key)
        total = 1
        if isinstance(node, yaml.MappingNode):
            total += sum(size(k, depth + 1) + size(v, depth + 1) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            total += sum(size(c, depth + 1) for c in node.value)
        active.discard(key)
        if total > MAX_YAML_VALUES:
            raise YamlLimitError(f"aliases expand it to more than {MAX_YAML_VALUES} values")
        sizes[key] = total
        return total

    return size(root, 0)


def parse_yaml(text: str) -> Any:
    """``yaml.safe_load`` with libyaml's C parser where available, within limits: at most
    :data:`MAX_YAML_BYTES` characters, :data:`MAX_YAML_VALUES` values with aliases expanded (no
    "billion laughs"), :data:`MAX_YAML_DEPTH` levels, no recursive alias.

    Raises:
        YamlLimitError: over a limit (a ``yaml.YAMLError``).
        yaml.YAMLError: not valid YAML.
    """
    if len(text) > MAX_YAML_BYTES:
        raise YamlLimitError(f"larger than {MAX_YAML_BYTES // 1_000_000} MB")
    loader = _YAML_LOADER(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _expanded_size(node)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def read_text_file(path: Path, what: str, error: type[Exception] = ConfigError) -> str:
    """The UTF-8 text of a user's file of at most :data:`MAX_YAML_BYTES` bytes; ``error`` (exit 2)
    when it is missing, a folder, unreadable, too large or not UTF-8. ``what`` names it in the message."""
    if path.is_dir():
        raise error(f"{what} {path} is a folder, not a file")
    if not path.is_file():
        raise error(f"{what} not found: {path}")
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_YAML_BYTES + 1)
    except OSError as exc:
        raise error(f"cannot read {what} {path}: {exc.strerror}") from None
    if len(raw) > MAX_YAML_BYTES:
        raise error(f"{what} {path} is larger than {MAX_YAML_BYTES // 1_000_000} MB")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{what} {path} is not UTF-8 text (byte {exc.start})") from None


def yaml_problem(exc: yaml.YAMLError) -> str:
    """What is wrong with a YAML text, for a one-line message: the limit it breaks, or
    ``not valid YAML`` with the line of the problem."""
    if isinstance(exc, YamlLimitError):
        return f"refused: {exc}"
    mark = getattr(exc, "problem_mark", None)
    return "is not valid YAML" + (f" (line {mark.line + 1})" if mark is not None else "")


def _read_yaml(path: Path) -> dict[str, Any]:
    text = read_text_file(path, "config file")
    try:
        data = parse_yaml(text) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} {yaml_problem(exc)}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must hold a mapping of sections")
    return data


def _aliases(model: type[BaseModel]) -> dict[str, str]:
    """Alternative key -> field name for one section model (e.g. the paper's ``grade``)."""
    out: dict[str, str] = {}
    for name, info in model.model_fields.items():
        alias = info.validation_alias
        if isinstance(alias, AliasChoices):
            out.update({a: name for a in alias.choices if isinstance(a, str) and a != name})
    return out


def _section_model(parts: list[str]) -> type[BaseModel] | None:
    model: type[BaseModel] = Settings
    for part in parts:
        info = model.model_fields.get(part)
        ann = info.annotation if info is not None else None
        if not (isinstance(ann, type) and issubclass(ann, BaseModel)):
            return None
        model = ann
    return model


def _canonical_keys(data: dict[str, Any], parts: list[str] | None = None) -> None:
    """Rename alias keys to field names in place, section by section."""
    parts = parts or []
    model = _section_model(parts)
    if model is None:
        return
    aliases = _aliases(model)
    for key in list(data):
        if key in aliases:
            data[aliases[key]] = data.pop(key)
    for key, value in data.items():
        if isinstance(value, dict):
            _canonical_keys(value, parts + [key])


def _apply_override(data: dict[str, Any], item: str) -> None:
    key, sep, raw = item.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {shown(item)}: expected section.key=value")
    if len(item) > 10_000:
        raise ConfigError(f"--set {shown(key)}: value too long ({len(raw)} characters; at most 10000)")
    parts = [p.strip() for p in key.strip().split(".")]
    if not all(parts):
        raise ConfigError(f"--set {shown(key)}: empty key between dots")
    node = data
    for part in parts[:-1]:
        child = node.setdefault(part, {})
        if child is None:  # a null entry (e.g. objects.pose) set key by key
            child = node[part] = {}
        if not isinstance(child, dict):
            raise ConfigError(f"--set {key}: {part} is not a section")
        node = child
    model = _section_model(parts[:-1])
    leaf = _aliases(model).get(parts[-1], parts[-1]) if model is not None else parts[-1]
    try:
        node[leaf] = parse_yaml(raw) if raw.strip() else None
    except YamlLimitError as exc:
        raise ConfigError(f"--set {key}: value refused: {exc}") from None
    except yaml.YAMLError:
        raise ConfigError(f"--set {key}: cannot parse value {shown(raw)}") from None


def _merge(base: dict[str, Any], user: dict[str, Any]) -> None:
    """Merge ``user`` into ``base`` in place, key by key: mappings recursively, any other value replaces."""
    for key, value in user.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = value


def load_settings(
    path: str | Path | None = None, overrides: list[str] | tuple[str, ...] = (), defaults: str | Path | None = None
) -> Settings:
    """The defaults (``configs/default.yaml``), a user config ``path`` merged over them key by key,
    then the ``--set`` overrides; validated.

    A user config needs only the keys it changes (``detector: {grade_deg: 10}`` is a whole file);
    ``defaults`` (the shipped ``configs/default.yaml`` unless given) must set every key.

    Raises:
        ConfigError: missing or unreadable file, unknown or missing key, value out of range.
    """
    defaults = default_config() if defaults is None else Path(defaults)
    data = _read_yaml(defaults)
    _canonical_keys(data)
    user: dict[str, Any] = {}
    if path is not None:
        path = resources.user_or_shipped(path)  # a shipped config (configs/...) from anywhere
    if path is not None and Path(path).resolve() != defaults.resolve():
        user = _read_yaml(Path(path))
        _canonical_keys(user)
    merged = copy.deepcopy(data)
    _merge(merged, user)
    for item in overrides:
        _apply_override(merged, item)
    cell = _robot_cell(merged)
    if not cell:
        return validate_settings(merged)
    # The robot's own cell (its table, camera, place spot) sits between the defaults and the user's.
    _merge(data, cell)
    _merge(data, user)
    for item in overrides:
        _apply_override(data, item)
    return validate_settings(data)


def _robot_cell(data: dict[str, Any]) -> dict[str, Any]:
    """The ``cell`` overrides of the robot spec that ``data`` names (``robot.description``), as a
    nested mapping (dotted keys split); empty when there are none or the spec cannot be read (the
    robot's loader, :mod:`pipeline.robot.spec`, reports a bad spec when the robot is built)."""
    robot = data.get("robot")
    description = robot.get("description") if isinstance(robot, dict) else None
    if not isinstance(description, str):
        return {}
    path = resources.locate(description)
    try:
        spec = parse_yaml(read_text_file(path, "robot description")) if path.is_file() else None
    except (ConfigError, yaml.YAMLError):
        return {}
    cell = spec.get("cell") if isinstance(spec, dict) else None
    if not isinstance(cell, dict):
        return {}
    nested: dict[str, Any] = {}
    for key, value in cell.items():
        *parts, last = str(key).split(".")
        node = nested
        for part in parts:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"robot description {path.name}: cell.{key}: {part} is not a section")
            node = child
        node[last] = copy.deepcopy(value)
    return nested


def validate_settings(data: dict[str, Any]) -> Settings:
    """Validate a plain mapping into :class:`Settings` (``ConfigError`` on failure)."""
    try:
        return Settings.model_validate(data)
    except ValidationError as err:
        raise ConfigError(_format_error(err)) from None
