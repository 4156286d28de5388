"""What a run shows: the side-camera video and the ``report.html`` pages."""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from .base import Section, Vec3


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


class ReportSettings(Section):
    """``report.html`` of benches and runs (:mod:`pipeline.runs.pages.bench_page`): picture and gallery sizes,
    and the largest files read back from a folder (:mod:`pipeline.input_files`)."""

    thumbnail_px: int = Field(..., ge=32, le=660, description="side of a bench trial's grasp overlay, px")
    gallery_failures_max: int = Field(..., ge=0, le=10000, description="failures shown in the gallery at most")
    gallery_successes_max: int = Field(..., ge=0, le=10000, description="successes sampled into the gallery at most")
    video_embed_max_mb: float = Field(..., gt=0.0, le=512.0, description="largest video embedded in the page, MB")
    picture_embed_max_mb: float = Field(..., gt=0.0, le=512.0, description="largest picture embedded in the page, MB")
    max_json_mb: float = Field(
        ..., gt=0.0, le=4096.0, description="largest JSON file read back (report, summary, config, trial files), MB"
    )
