"""Perceive and detect: the object mask, the paper's grasp detector, and which of its candidates is grasped."""

from __future__ import annotations

import math
from typing import Literal, get_args

from pydantic import AliasChoices, Field, model_validator

from .base import Section

MaskSource = Literal["depth", "gray"]
"""What the cell's mask comes from (``perception.source``)."""

TablePlane = Literal["fit", "known"]
"""Which table plane heights are measured from (``perception.table_plane``)."""


class PerceptionSettings(Section):
    """RGB-D frame -> object mask (:mod:`pipeline.perception.segmentation`): depth first, colour where depth cannot tell."""

    source: MaskSource = Field(
        ...,
        description="cell mask: height above the table (+ colour), or the paper's gray threshold",
    )
    min_height_m: float = Field(..., gt=0.0, le=0.05, description="a surface this far above the table is object, m")
    noise_k: float = Field(
        ..., ge=0.0, le=100.0, description="... or this many times the table's measured height noise, if more"
    )
    exact_depth_noise_m: float = Field(
        ..., ge=0.0, le=0.01, description="table noise before the median below which a depth is exact, m"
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
    table_plane: TablePlane = Field(..., description="heights above the plane fitted to the depth, or the model's")
    fit_stride_px: int = Field(..., ge=1, le=64, description="plane fit: every n-th pixel along each axis")
    fit_iterations: int = Field(..., ge=1, le=50, description="plane fit: refits on the inliers of the last")
    fit_inlier_k: float = Field(..., gt=0.0, le=100.0, description="plane fit: inliers within k robust spreads ...")
    fit_inlier_min_m: float = Field(..., gt=0.0, le=0.05, description="... or within this, m")
    min_blob_px: int = Field(..., ge=0, le=100000, description="mask blobs smaller than this are noise, camera px")
    min_solid_blob_px: int = Field(
        ..., ge=0, le=100000, description="under an exact depth, blobs it sees stand up are noise below this, camera px"
    )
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


MIN_GRADE_DEG = 0.1
"""The finest rotation step (``detector.grade_deg``, ``sweep --grades``): 1800 rotations of the work image."""

Binarization = Literal["fixed", "otsu", "border"]
BINARIZATIONS: tuple[Binarization, ...] = get_args(Binarization)
"""Step 3 rules (``detector.binarization``), documented in :mod:`pipeline.detector.binarize`."""


Inclination = Literal["ellipse", "edges"]
"""Step 10's inclination (``detector.inclination``, ``robot.inclination``): the paper's ellipse or the section's edges."""


class DetectorSettings(Section):
    """The grasp detector's parameters (the paper's step 1 and Table 1).

    Percentages are given in percent, angles in degrees, sizes in *work-frame* pixels. The paper's
    own names (``grade``, ``inc_max``, ``pmax``, ``pmin``, ``pg``, ``wh``) are accepted as aliases.
    """

    work_size: int = Field(..., ge=16, le=2048, description="side of the square work image, px")
    threshold: float = Field(
        ..., gt=0.0, lt=1.0, description="binarization fixed: gray level (0-1) above which a pixel is background"
    )
    binarization: Binarization = Field(
        ...,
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
    image_max_pixels: int = Field(
        ..., ge=1, le=2**31 - 1, description="an input image declaring more pixels is refused before decoding"
    )
    image_max_mb: float = Field(
        ..., gt=0.0, le=10000.0, description="an input image file larger than this is refused, MB"
    )
    inclination: Inclination = Field(
        ...,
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


GraspRule = Literal["paper", "robot"]
"""How the cell chooses among the detector's candidates (``grasp_choice.rule``)."""


class GraspChoiceSettings(Section):
    """Which candidate the cell grasps (:mod:`pipeline.task.grasp_choice`): the paper's steps 15-17 or a robot-side cost."""

    rule: GraspRule = Field(..., description="paper: steps 15-17; robot: the weighted cost")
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
