"""Several frames of a still scene fused into one (``perception.frames``).

Before a pick nothing moves, so the N frames a camera delivers differ only by its noise. Each
pixel's depth is the median of the frames whose depth is valid there (a pixel no frame saw stays
invalid), and its colour the mean. The median of N Gaussian draws has about ``1.25 sigma /
sqrt(N)`` spread (the mean ``sigma / sqrt(N)``), but it ignores a frame's outlier and needs no
weights; and a pixel one frame lost (a stereo occlusion flickering at an edge) is still seen.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..camera import RGBDFrame


@dataclass(frozen=True)
class Fused:
    """The fused frame and what the fusion saw.

    Attributes:
        frame: the fused :class:`RGBDFrame` (depth NaN where no frame was valid).
        n_frames: frames fused.
        invalid_fraction: share of pixels no frame gave a depth for (0-1).
        single_invalid_fraction: mean share of invalid pixels of one frame (0-1).
    """

    frame: RGBDFrame
    n_frames: int
    invalid_fraction: float
    single_invalid_fraction: float


def fused_depth(depths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-pixel median of (N, H, W) depths over the finite ones: ((H, W) float64 depth, NaN where
    none is finite; (H, W) int count of finite frames). Sorting puts NaN last, so the median of
    the first ``count`` values is read off by index (no NaN-aware median, which is slow)."""
    # float32 along the last axis: a quarter of the sort's time of float64 across frames.
    stack = np.ascontiguousarray(np.moveaxis(np.asarray(depths, dtype=np.float32), 0, -1))
    finite = np.isfinite(stack)
    count = finite.sum(axis=-1)
    ordered = np.sort(np.where(finite, stack, np.float32(np.nan)), axis=-1)
    lo = np.clip((count - 1) // 2, 0, None)
    hi = np.clip(count // 2, 0, None)
    pick_lo = np.take_along_axis(ordered, lo[..., None], axis=-1)[..., 0].astype(np.float64)
    pick_hi = np.take_along_axis(ordered, hi[..., None], axis=-1)[..., 0].astype(np.float64)
    return np.where(count > 0, 0.5 * (pick_lo + pick_hi), np.nan), count


def fuse(frames: list[RGBDFrame]) -> Fused:
    """One frame from ``frames`` (N >= 1, the same camera and scene): median depth over the valid
    frames, mean colour, the first frame's segmentation and camera (module notes)."""
    if not frames:
        raise ValueError("fuse needs at least one frame")
    first = frames[0]
    single = float(np.mean([np.mean(~np.isfinite(f.depth_m)) for f in frames]))
    if len(frames) == 1 or all(f is first for f in frames):
        return Fused(first, len(frames), single, single)
    depth, count = fused_depth(np.stack([f.depth_m for f in frames]))
    rgb = np.rint(np.mean([f.rgb.astype(np.float32) for f in frames], axis=0)).astype(np.uint8)
    frame = dataclasses.replace(first, rgb=rgb, depth_m=depth)
    return Fused(frame, len(frames), float(np.mean(count == 0)), single)


__all__ = ["Fused", "fuse", "fused_depth"]
