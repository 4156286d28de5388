"""The task and what is scored: the place target, injected faults, clearing the table, the dataset."""

from __future__ import annotations

from typing import Annotated, Literal, get_args

from pydantic import Field, model_validator

from .base import Rgba, Section


class PlacePose(Section):
    """Where a placed object should end up: its footprint's centroid at world x, y (metres), the
    grasped section's direction at ``yaw_deg`` (world, CCW from +x; None: as it was grasped)."""

    x_m: float
    y_m: float
    yaw_deg: float | None = Field(..., ge=-360.0, le=360.0)

    @property
    def xy_m(self) -> tuple[float, float]:
        return (self.x_m, self.y_m)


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
    detector_max_grasps: int = Field(
        ..., ge=1, le=100000, description="a seam detector's grasps kept (best score first) before locating"
    )
    trial_timeout_s: float = Field(
        ..., gt=0.0, le=86400.0, description="a bench trial running longer is stopped from outside and failed, s"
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


Layout = Literal["scattered", "packed", "pile"]
LAYOUTS: tuple[Layout, ...] = get_args(Layout)
"""How several objects lie on the table (``clear.layout``), see :mod:`pipeline.objects.scene`."""

AssetSource = Literal["catalog", "primitives", "household"]
ASSET_SOURCES: tuple[AssetSource, ...] = get_args(AssetSource)
"""Where ``--count N`` objects are drawn from (``clear.source``), see :func:`pipeline.objects.scene.draw_assets`."""

MIN_SCENE_OBJECTS, MAX_SCENE_OBJECTS = 2, 10
"""The fewest and most objects one clearing scene holds (``clear.count``, ``--count``, ``--objects``)."""


def check_scene_count(n: int, what: str) -> None:
    """InputError unless a clearing scene of ``n`` objects fits (``what`` names the input)."""
    from ..errors import InputError

    if not MIN_SCENE_OBJECTS <= n <= MAX_SCENE_OBJECTS:
        raise InputError(f"{what}: give {MIN_SCENE_OBJECTS} to {MAX_SCENE_OBJECTS}")


PickRule = Literal["cheapest", "highest", "largest"]
"""Which object a clearing loop picks next (``clear.pick_rule``)."""


class ClearSettings(Section):
    """Several objects on the table and a bin beside it (clear the table, :mod:`pipeline.objects.scene`)."""

    count: int = Field(..., ge=MIN_SCENE_OBJECTS, le=MAX_SCENE_OBJECTS, description="objects on the table")
    layout: Layout = Field(..., description=f"how they lie: {', '.join(LAYOUTS)}")
    source: AssetSource = Field(..., description=f"drawn from: {', '.join(ASSET_SOURCES)}")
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
    pick_rule: PickRule = Field(..., description="which object next: cheapest grasp, highest, largest")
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


class DatasetSettings(Section):
    """The labelled grasp dataset (``pickdemo dataset``)."""

    grasps_per_scene: int = Field(..., ge=1, le=100, description="candidate grasps executed and labelled per scene")
