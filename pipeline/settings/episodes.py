"""``pickdemo record``: the recording rate, the cameras' image size and the wrist camera's mount."""

from __future__ import annotations

from pydantic import Field

from .base import Section, Vec3


class RecordSettings(Section):
    """What an episode records (:mod:`pipeline.episodes`). Frames are sampled every
    ``round(scene.physics_hz / fps)`` physics steps of the executed motion."""

    fps: float = Field(..., gt=0.0, le=120.0, description="frames per simulated second")
    image_size_px: int = Field(..., ge=16, le=1024, description="each camera's frame, square, px")
    wrist_offset_m: Vec3 = Field(..., description="the wrist camera's position in the TCP frame, m")
    wrist_pitch_deg: float = Field(..., ge=-60.0, le=60.0, description="its tilt about TCP y towards the fingers, deg")
    wrist_fov_deg: float = Field(..., gt=10.0, lt=150.0, description="its vertical field of view, deg")
    near_m: float = Field(..., gt=0.0, le=1.0, description="near clipping plane of the wrist camera, m")
    video_crf: int = Field(..., ge=0, le=51, description="H.264 constant rate factor of the videos (lower: better)")
    video_gop: int = Field(..., ge=1, le=300, description="frames between key frames (a reader seeks to one)")
    max_frames_per_video: int = Field(
        ..., ge=100, le=10_000_000, description="frames of one camera per video file before the next file"
    )
