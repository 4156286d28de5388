"""The object on the table: which one, where it lies, how a user's mesh becomes a body, ``objects check``."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from .base import Rgba, Section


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
    inertia: Literal["as_given", "from_mesh"] = Field(
        ..., description="a user URDF's inertia: as its file gives it, or its collision shape's at the file's mass"
    )
    check_gyration_ratio_max: float = Field(
        ..., gt=1.0, le=1000.0, description="radius of gyration at most this many times off its shape's, either way"
    )
    check_density_range_kg_m3: tuple[float, float] = Field(..., description="plausible mass / volume (low, high)")
    check_friction_range: tuple[float, float] = Field(..., description="plausible lateral friction (low, high)")
    check_rolling_friction_max_m: float = Field(
        ..., gt=0.0, le=1.0, description="largest plausible rolling friction, m"
    )
    mesh_rgba: Rgba = Field(..., description="colour given to a user mesh, each 0-1")
    mesh_vhacd_max_hulls: int = Field(
        ..., ge=1, le=1024, description="V-HACD: most convex hulls of a non-convex user mesh"
    )
    mesh_vhacd_resolution: int = Field(..., ge=10000, le=64000000, description="V-HACD voxel resolution")
    max_urdf_mb: float = Field(
        ..., gt=0.0, le=1000.0, description="a user's URDF larger than this is refused before it is read, MB"
    )
    max_mesh_mb: float = Field(
        ..., gt=0.0, le=10000.0, description="a mesh (OBJ/STL, or named by a URDF) larger than this is refused, MB"
    )
    max_length_m: float = Field(
        ..., gt=0.0, le=1.0e6, description="largest length in a user's URDF or mesh (after its scale), m"
    )
    max_value: float = Field(
        ...,
        gt=0.0,
        le=1.0e12,
        description="largest magnitude of any other number in a user's URDF (mass, inertia, ...)",
    )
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
    view_margin_m: float = Field(..., ge=0.0, le=1.0, description="gap kept between the object and the image border, m")
    placement_tries: int = Field(
        ..., ge=1, le=100000, description="rejection-sampling attempts before giving up (bounded: no endless search)"
    )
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
        for key in ("check_mass_range_kg", "check_density_range_kg_m3", "check_friction_range"):
            lo, hi = getattr(self, key)
            if not 0.0 < lo < hi:
                raise ValueError(f"{key} = {getattr(self, key)}: need 0 < low < high")
        return self
