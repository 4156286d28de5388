"""``pickdemo calibrate``: the checkerboard, the markers, the touch test and the pass thresholds."""

from __future__ import annotations

from pydantic import Field

from .base import BoardCount, GridCount
from .handeye import HandEyeFields


class CalibrationSettings(HandEyeFields):
    """``pickdemo calibrate``: the target, the markers, and the pass thresholds (and, inherited, the
    hand-eye calibration's ``handeye_*`` keys: :mod:`.handeye`)."""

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
