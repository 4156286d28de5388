"""``pickdemo calibrate handeye``: the ChArUco board on the flange, its poses, the noise, the limits.

The keys live flat in the ``calibration`` section (``calibration.handeye_*``):
:class:`~pipeline.settings.calibration.CalibrationSettings` inherits them from
:class:`HandEyeFields`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from .base import BoardCount, Section

ARUCO_DICTIONARIES = ("DICT_4X4_50", "DICT_4X4_100", "DICT_5X5_50", "DICT_5X5_100", "DICT_6X6_50", "DICT_6X6_250")
"""The OpenCV predefined ArUco dictionaries a board may use (``cv2.aruco.<name>``)."""
ArucoDictionary = Literal["DICT_4X4_50", "DICT_4X4_100", "DICT_5X5_50", "DICT_5X5_100", "DICT_6X6_50", "DICT_6X6_250"]
HandEyeIntrinsics = Literal["factory", "focal", "full"]
"""What the views re-estimate: nothing (the trusted model's K), one focal length (fx = fy, the
principal point kept), or fx, fy, cx, cy."""
HandEyeMethod = Literal["shah", "li"]
"""OpenCV's robot-world/hand-eye methods (``CALIB_ROBOT_WORLD_HAND_EYE_SHAH``, ``..._LI``)."""


class HandEyeFields(Section):
    """The hand-eye calibration's keys (module notes)."""

    handeye_board_squares: tuple[BoardCount, BoardCount] = Field(
        ..., description="ChArUco squares (columns, rows), 4-50"
    )
    handeye_square_m: float = Field(..., gt=0.002, le=0.2, description="side of one square, m")
    handeye_marker_m: float = Field(..., gt=0.001, le=0.2, description="side of one ArUco marker, m (< square)")
    handeye_dictionary: ArucoDictionary = Field(..., description="OpenCV predefined ArUco dictionary")
    handeye_board_thickness_m: float = Field(..., gt=0.0, le=0.05)
    handeye_texture_px_per_square: int = Field(..., ge=16, le=512)
    handeye_mount_standoff_m: float = Field(
        ..., ge=0.0, le=0.5, description="the board's face this far beyond the TCP along the tool axis, m"
    )
    handeye_poses: int = Field(..., ge=3, le=200, description="board poses captured")
    handeye_height_m: tuple[float, float] = Field(..., description="board centre above the table, m (low, high)")
    handeye_max_offset_m: float = Field(..., ge=0.0, le=0.5, description="board centre from the view's axis, m")
    handeye_tilt_deg: tuple[float, float] = Field(
        ..., description="tilt of the board from facing the camera, deg (least, most)"
    )
    handeye_max_roll_deg: float = Field(..., ge=0.0, le=180.0, description="turn about the board's normal, deg")
    handeye_pose_attempts: int = Field(..., ge=1, le=100000, description="draws per pose before giving up")
    handeye_view_margin_px: float = Field(..., ge=0.0, le=100.0, description="board corners this far inside, px")
    handeye_min_corners: int = Field(..., ge=6, le=10000, description="a view with fewer ChArUco corners is dropped")
    handeye_joint_noise_deg: float = Field(..., ge=0.0, le=5.0, description="joint encoder noise (sigma), deg")
    handeye_image_noise_sigma: float = Field(
        ..., ge=0.0, le=64.0, description="Gaussian noise on each board image, gray levels (0-255), over the sensor's"
    )
    handeye_mount_error_mm: float = Field(..., ge=0.0, le=100.0, description="true mount off the nominal, mm")
    handeye_mount_error_deg: float = Field(..., ge=0.0, le=45.0, description="... and turned, deg")
    handeye_method: HandEyeMethod = Field(..., description="OpenCV robot-world/hand-eye method")
    handeye_intrinsics: HandEyeIntrinsics = Field(..., description="what the views re-estimate of K")
    handeye_supersample: int = Field(..., ge=1, le=8, description="samples per pixel side of the board renders")
    handeye_depth_scale: float = Field(..., gt=0.0, le=1.0, description="metres per depth unit (calibration.yaml)")
    max_handeye_translation_mm: float = Field(..., gt=0.0, description="T_base_cam translation error limit")
    max_handeye_rotation_deg: float = Field(..., gt=0.0, description="T_base_cam rotation error limit")
    max_handeye_mount_mm: float = Field(..., gt=0.0, description="T_flange_board translation error limit")
    max_handeye_reprojection_px: float = Field(..., gt=0.0, description="reprojection RMS limit, px")

    @model_validator(mode="after")
    def _ranges(self) -> HandEyeFields:
        low, high = self.handeye_height_m
        if not 0.0 < low <= high <= 2.0:
            raise ValueError(f"calibration.handeye_height_m: need 0 < low <= high <= 2 m, got {low}, {high}")
        least, most = self.handeye_tilt_deg
        if not 0.0 <= least <= most <= 70.0:
            raise ValueError(f"calibration.handeye_tilt_deg: need 0 <= least <= most <= 70, got {least}, {most}")
        if not self.handeye_marker_m < self.handeye_square_m:
            raise ValueError("calibration.handeye_marker_m must be smaller than calibration.handeye_square_m")
        return self


__all__ = ["ARUCO_DICTIONARIES", "ArucoDictionary", "HandEyeFields", "HandEyeIntrinsics", "HandEyeMethod"]
