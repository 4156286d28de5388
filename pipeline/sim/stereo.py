"""Active-stereo depth camera model (Intel RealSense D400 style) applied to an exact rendered frame.

The simulator renders an ideal colour image and metric depth from one view, the *reference* view.
:func:`stereo_frame` turns that pair into what a stereo depth camera delivers once its depth is
aligned to the colour view (a RealSense's depth-to-colour alignment):

- depth noise that grows with the square of the distance, because the camera measures disparity
  ``d = f b / z`` with a roughly constant sub-pixel error, so ``sigma_z = z**2 sigma_d / (f b)``;
- depth quantised in disparity (steps of :attr:`StereoModel.subpixel_step_px`), so the depth
  steps get coarser with distance;
- no depth outside the working range ``[min_range_m, max_range_m]``;
- no depth where the second imager cannot see the surface (occlusion shadow beside near objects);
- Gaussian noise on the colour image.

Frames and conventions: camera frame x right, y down, z forward (optical axis); pixels ``u`` right
and ``v`` down, arrays indexed ``img[v, u]``. The second (right) imager sits at ``+baseline_m``
along the camera's x axis from the reference view. Depth is metres along the optical axis.

Noise is defined at the depth imagers' native resolution (:attr:`StereoModel.focal_px`), not at the
rendered image's, so the depth error of a preset does not change with the render size. The
occlusion test, a geometric one, works in the rendered image's pixels (its ``K[0, 0]``).

Not modelled: the invalid band at the image's left edge where the right imager's field of view
ends, texture-dependent matching failures, flying pixels at depth edges, and the depth imagers'
own lens offset from the colour module.

Several frames of a still scene are fused by the pipeline (:mod:`pipeline.perception.fusion`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "OCCLUSION_TOLERANCE_PX",
    "PRESETS",
    "StereoModel",
    "StereoResult",
    "sensor_model",
    "stereo_frame",
]

OCCLUSION_TOLERANCE_PX = 0.5
"""Render pixels by which a point to the right must land left of a pixel's own position in the second
imager before that pixel counts as occluded (so rounding and surfaces seen at a grazing angle, whose
neighbours only crowd together in the second imager, stay valid)."""

GRAY_MAX = 255.0
"""Largest gray level of a uint8 colour channel."""

D400_SUBPIXEL_RMS_PX = 0.08
"""RMS disparity error, native pixels: Intel's depth-quality figure for a D400 on a well-textured
scene with the projector on (white paper "Tuning depth cameras for best performance")."""

D400_SUBPIXEL_STEP_PX = 1.0 / 32.0
"""Disparity resolution, native pixels: the D4 vision processor reports disparity in 1/32 pixel
steps (Intel white paper "Subpixel linearity improvement for D400 series")."""
D400_DEPTH_UNIT_M = 0.001
"""The unit of a D400's z16 depth stream, metres: librealsense's default DEPTH_UNITS (a 16-bit PNG in
millimetres holds such a frame exactly)."""

D400_MAX_RANGE_M = 10.0
"""Largest depth, metres: the datasheet's "about 10 m" (varies with calibration, scene and light)."""

RGB_NOISE_SIGMA = 2.0
"""Colour noise, gray levels (0-255) per channel per pixel. An assumption: the D400 datasheet gives
no noise figure for the RGB module."""

DEPTH_NATIVE_WIDTH_PX = 1280
"""Widest depth stream of the D415 and D435 (1280 x 720), pixels; their focal lengths refer to it."""


def _focal_px(width_px: int, hfov_deg: float) -> float:
    """Pinhole focal length, pixels, of an image ``width_px`` wide with horizontal field of view ``hfov_deg``."""
    return (width_px / 2.0) / math.tan(math.radians(hfov_deg) / 2.0)


@dataclass(frozen=True)
class StereoModel:
    """A stereo depth camera's noise, range and occlusion parameters.

    Attributes:
        baseline_m: distance between the two imagers, metres, along the camera's +x (image u) axis;
            the second (right) imager is at ``+baseline_m`` from the reference view.
        focal_px: focal length of the depth imagers, pixels, at their native depth resolution (the
            disparity noise and step are defined in these pixels).
        subpixel_sigma_px: RMS disparity noise, native pixels.
        subpixel_step_px: disparity quantisation step, native pixels (0: no quantisation).
        min_range_m: smallest valid depth, metres.
        max_range_m: largest valid depth, metres.
        rgb_noise_sigma: colour sensor noise, gray levels on the 0-255 scale, per channel per pixel.
        occlusion: whether pixels the second imager cannot see are invalid.
        depth_unit_m: the unit the device reports depth in, metres (a D400's z16 stream: 1 mm by
            default, librealsense's DEPTH_UNITS); 0: depth as computed.
    """

    baseline_m: float
    focal_px: float
    subpixel_sigma_px: float
    subpixel_step_px: float
    min_range_m: float
    max_range_m: float
    rgb_noise_sigma: float
    occlusion: bool = True
    depth_unit_m: float = 0.0

    def __post_init__(self) -> None:
        if not self.baseline_m > 0.0:
            raise ValueError(f"baseline_m must be > 0, got {self.baseline_m}")
        if not self.focal_px > 0.0:
            raise ValueError(f"focal_px must be > 0, got {self.focal_px}")
        if not self.subpixel_sigma_px >= 0.0:
            raise ValueError(f"subpixel_sigma_px must be >= 0, got {self.subpixel_sigma_px}")
        if not self.subpixel_step_px >= 0.0:
            raise ValueError(f"subpixel_step_px must be >= 0, got {self.subpixel_step_px}")
        if not 0.0 <= self.min_range_m < self.max_range_m:
            raise ValueError(f"need 0 <= min_range_m < max_range_m, got {self.min_range_m}, {self.max_range_m}")
        if not self.rgb_noise_sigma >= 0.0:
            raise ValueError(f"rgb_noise_sigma must be >= 0, got {self.rgb_noise_sigma}")
        if not self.depth_unit_m >= 0.0:
            raise ValueError(f"depth_unit_m must be >= 0, got {self.depth_unit_m}")

    @property
    def focal_baseline_px_m(self) -> float:
        """``focal_px * baseline_m``, pixel metres: disparity (native pixels) times depth (metres)."""
        return self.focal_px * self.baseline_m

    def sigma_z_m(self, z_m: np.ndarray | float) -> np.ndarray:
        """Depth noise of the stereo geometry, metres: ``z**2 sigma_d / (f b)``.

        Args:
            z_m: depth, metres, any shape.

        Returns:
            float64 array of ``z_m``'s shape: the standard deviation of the measured depth, metres
            (first order in the disparity noise; quantisation not included).
        """
        z = np.asarray(z_m, dtype=np.float64)
        return z * z * self.subpixel_sigma_px / self.focal_baseline_px_m


PRESETS: dict[str, StereoModel] = {
    # D415 (Intel RealSense D400 series datasheet): baseline 55 mm; depth FOV 65 x 40 deg at up to
    # 1280 x 720, so focal_px = 640 / tan(32.5 deg) = 1004.6; minimum depth at the maximum
    # resolution about 0.45 m; range up to about 10 m. Subpixel RMS, step and RGB noise: the
    # D400_* and RGB_NOISE_SIGMA constants (shared by the series).
    "d415": StereoModel(
        baseline_m=0.055,
        focal_px=_focal_px(DEPTH_NATIVE_WIDTH_PX, 65.0),
        subpixel_sigma_px=D400_SUBPIXEL_RMS_PX,
        subpixel_step_px=D400_SUBPIXEL_STEP_PX,
        min_range_m=0.45,
        max_range_m=D400_MAX_RANGE_M,
        rgb_noise_sigma=RGB_NOISE_SIGMA,
        depth_unit_m=D400_DEPTH_UNIT_M,
    ),
    # D435 (same datasheet): baseline 50 mm; depth FOV 87 x 58 deg at up to 1280 x 720, so
    # focal_px = 640 / tan(43.5 deg) = 674.5; minimum depth at the maximum resolution about 0.28 m;
    # range up to about 10 m. The wider view gives a shorter focal length, hence more depth noise.
    "d435": StereoModel(
        baseline_m=0.050,
        focal_px=_focal_px(DEPTH_NATIVE_WIDTH_PX, 87.0),
        subpixel_sigma_px=D400_SUBPIXEL_RMS_PX,
        subpixel_step_px=D400_SUBPIXEL_STEP_PX,
        min_range_m=0.28,
        max_range_m=D400_MAX_RANGE_M,
        rgb_noise_sigma=RGB_NOISE_SIGMA,
        depth_unit_m=D400_DEPTH_UNIT_M,
    ),
}
"""Stereo models of the Intel RealSense D415 and D435 at their native 1280 x 720 depth resolution."""


@dataclass(frozen=True)
class StereoResult:
    """One frame as the stereo camera delivers it, aligned to the rendered (reference) view.

    Attributes:
        rgb: (H, W, 3) uint8 colour image with sensor noise.
        depth_m: (H, W) float64 depth along the optical axis, metres; NaN where invalid.
        invalid: (H, W) bool, True where the camera gives no depth.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    invalid: np.ndarray


def _occluded(depth_m: np.ndarray, fx_px: float, baseline_m: float) -> np.ndarray:
    """Pixels of the reference view that the second (right) imager cannot see.

    The point at pixel (u, v) with depth z appears in the right imager at
    ``u_r = u - fx b / z`` (render pixels): near points shift further left. Walking a row, a pixel
    is hidden when some pixel to its right (larger u, in front of it along the right imager's ray)
    lands at or left of its own ``u_r`` less :data:`OCCLUSION_TOLERANCE_PX`. For a near box on a
    table this marks a band of table just left of the box (the side away from the right imager),
    about ``fx b (1/z_box - 1/z_table)`` pixels wide, as a real D400 shows; the box's right side
    stays valid.

    Args:
        depth_m: (H, W) exact depth, metres; non-finite or non-positive pixels never occlude.
        fx_px: the rendered image's focal length, pixels.
        baseline_m: imager separation along +x, metres.

    Returns:
        (H, W) bool, True where occluded.
    """
    width = depth_m.shape[1]
    u = np.arange(width, dtype=np.float64)[None, :]
    good = np.isfinite(depth_m) & (depth_m > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        u_r = np.where(good, u - fx_px * baseline_m / np.where(good, depth_m, 1.0), np.inf)
    # Minimum of u_r over pixels strictly to the right: a running minimum from the right, shifted by one.
    running_min = np.minimum.accumulate(u_r[:, ::-1], axis=1)[:, ::-1]
    right_min = np.full_like(u_r, np.inf)
    right_min[:, :-1] = running_min[:, 1:]
    return good & (right_min < u_r - OCCLUSION_TOLERANCE_PX)


def stereo_frame(
    rgb: np.ndarray, depth_m: np.ndarray, K: np.ndarray, model: StereoModel, rng: np.random.Generator
) -> StereoResult:
    """What a stereo depth camera delivers for an exact rendered frame.

    Steps: disparity ``d = focal_px baseline_m / z`` (native pixels); ``d += N(0, subpixel_sigma_px)``;
    ``d`` rounded to a multiple of ``subpixel_step_px``; ``z = focal_px baseline_m / d``; invalid where
    the input depth was not finite and positive, ``d <= 0``, the noisy ``z`` is outside
    ``[min_range_m, max_range_m]`` or (with ``model.occlusion``) the second imager cannot see the
    pixel (from the exact depth, see :func:`_occluded`); then colour noise.

    Draws from ``rng``, in this fixed order: H*W disparity draws (one per pixel, row-major, drawn
    for every pixel whether valid or not), then, only if ``rgb_noise_sigma > 0``, H*W*3 colour
    draws. The same generator state gives the same result.

    Args:
        rgb: (H, W, 3) uint8 ideal colour image.
        depth_m: (H, W) exact depth along the optical axis, metres, aligned to ``rgb``.
        K: (3, 3) intrinsics of the rendered view, pixels (``fx = K[0, 0]``).
        model: the camera's parameters.
        rng: source of all noise.

    Returns:
        The noisy colour image, depth (float64, NaN where invalid) and invalid mask.
    """
    rgb = np.asarray(rgb)
    depth = np.asarray(depth_m, dtype=np.float64)
    K = np.asarray(K, dtype=np.float64)
    if depth.ndim != 2:
        raise ValueError(f"depth_m must be (H, W), got shape {depth.shape}")
    if rgb.shape != (*depth.shape, 3) or rgb.dtype != np.uint8:
        raise ValueError(f"rgb must be uint8 of shape {(*depth.shape, 3)}, got {rgb.dtype} {rgb.shape}")
    if K.shape != (3, 3) or not K[0, 0] > 0.0:
        raise ValueError(f"K must be (3, 3) with K[0, 0] > 0, got {K.shape}")

    good_in = np.isfinite(depth) & (depth > 0.0)
    fb = model.focal_baseline_px_m
    disparity = np.where(good_in, fb / np.where(good_in, depth, 1.0), 0.0)
    disparity = disparity + rng.normal(0.0, model.subpixel_sigma_px, depth.shape)
    if model.subpixel_step_px > 0.0:
        disparity = np.round(disparity / model.subpixel_step_px) * model.subpixel_step_px
    positive = disparity > 0.0
    z = np.where(positive, fb / np.where(positive, disparity, 1.0), np.nan)
    if model.depth_unit_m > 0.0:  # what the device reports: whole depth units (a z16 stream)
        z = np.round(z / model.depth_unit_m) * model.depth_unit_m

    invalid = ~good_in | ~positive
    invalid |= ~((z >= model.min_range_m) & (z <= model.max_range_m))
    if model.occlusion:
        invalid |= _occluded(depth, float(K[0, 0]), model.baseline_m)
    out_depth = np.where(invalid, np.nan, z)

    if model.rgb_noise_sigma > 0.0:
        noisy = rgb.astype(np.float64) + rng.normal(0.0, model.rgb_noise_sigma, rgb.shape)
        out_rgb = np.rint(np.clip(noisy, 0.0, GRAY_MAX)).astype(np.uint8)
    else:
        out_rgb = rgb.copy()
    return StereoResult(rgb=out_rgb, depth_m=out_depth, invalid=invalid)


def sensor_model(sensor: str, stereo) -> StereoModel | None:
    """The model of ``scene.camera.sensor``: None for ``ideal`` (exact depth), the ``stereo``
    settings (:class:`~pipeline.settings.StereoSettings`) for ``stereo``, else the device preset."""
    if sensor == "ideal":
        return None
    if sensor == "stereo":
        return StereoModel(**stereo.model_dump())  # the settings' keys are the model's fields
    return PRESETS[sensor]
