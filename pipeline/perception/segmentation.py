"""Perception: an RGB-D frame -> the object mask the detector's steps 4-19 run on.

The paper's step 3 separates object from background by one gray threshold, which needs a white
table under a bright light. The cell knows more: metric depth and the table plane. Here a pixel
is *object* when the surface it sees stands more than ``perception.min_height_m`` above the table
(the height comes from the depth through the camera model), or, where the depth cannot tell (flat,
printed parts), when its colour differs clearly from the table's colour model.

**The flattened mask.** A tall object seen from above shows its side walls off the optical axis,
and its top appears larger than its footprint; neither is what the jaws close on. Every object
pixel is therefore deprojected to the world point it sees and dropped vertically onto the table
plane, then projected back into the same camera: the mask is the object's vertical projection,
drawn in the camera's own pixel frame at the table plane. So ``camera.pixel_to_plane(uv,
table_z)`` maps a mask pixel to the world point of the footprint exactly, at every height, and
one scale (the table's) holds for the whole mask. ``height_m`` keeps, for each mask pixel, the
highest object point above it (metres above the table): the grasp height comes from there. Where
the depth is exact (its table noise before the median within ``exact_depth_noise_m``: a render)
the unfiltered height decides both what is object and the height map, so a part thinner than the
median's window is kept: a flake standing on its 1.5 mm edge (one or two pixels from above) is
object (the speck filter spares what an exact depth sees stand up down to ``min_solid_blob_px``,
not ``min_blob_px``: only a renderer's edge pixels, one to three at a time, are noise there), and a carton's sealed fin on top (1.5 mm thick, 10 mm tall) still raises the hand over
it. A noisy depth gives the filtered heights.

**A noisy sensor.** The height threshold is ``perception.min_height_m`` or ``noise_k`` times the
table's height noise measured after the median (:func:`table_noise_m`), whichever is more: an exact
depth keeps 1.5 mm, a stereo camera's few millimetres raise it above what it would take for object.
Pixels above a lower threshold (``noise_k_low`` x the noise) join the object when they touch it
(hysteresis): a scissors' thin blade under the high threshold stays part of it. Colour cannot
stand in there: a grey tool on a white table has the colour of the table's shadow.
A pixel without depth (occluded from the second imager, out of range) is filled as table before the
median and then left to colour.

**Sharp edges.** Next to a depth step the 5 x 5 median's window holds both sides, and under noise
its order statistic leans to the higher one, so the mask grows by a pixel or two (and hysteresis
adds to it). Under a noisy depth the object's edge is therefore re-judged, ``edge_passes`` rings
deep: an edge pixel leaves the object when its own (fused, unfiltered) height is nearer the table
than the object's height just inside it (:func:`sharpened`). An exact depth skips this.

**Colour where depth cannot tell.** The table's colour model is the median colour of the pixels
that depth calls table, with a robust spread (the median absolute deviation). A table pixel joins
the mask when its colour is farther from the model than ``max(colour_min_distance,
colour_spread_k x spread)`` and it is not a shadow (a pixel whose colour is the table's scaled by
a factor in ``[shadow_min_scale, 1)``). A textured table has a large spread, so colour then adds
little; depth still sees every solid object. Colour is off when the table's spread exceeds
``colour_max_table_spread``.

Pixels: ``(u, v)`` = (column, row), integer coordinates at pixel centres, arrays ``img[v, u]``
(see :mod:`pipeline.frames`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from ..camera import RGBDFrame
from ..settings import PerceptionSettings
from .table_plane import MAD_TO_SIGMA, TablePlane, camera_points, heights, known_plane, table_plane


@dataclass(frozen=True)
class SceneMask:
    """The segmented scene, in the camera's pixel frame, flattened onto the table plane.

    Attributes:
        mask: (H, W) uint8, 1 = object footprint (vertical projection onto the table), 0 = free.
        height_m: (H, W) float32, highest object point above each mask pixel, metres above the
            table top (0 off the mask).
        table_z: world z of the table top, metres.
        table_rgb: (3,) median colour of the table pixels, 0-1 (None if no table pixel was seen).
        table_spread: robust colour spread of the table pixels, 0-1 units (L1 of the per-channel MAD).
        n_depth_px: camera pixels that depth called object.
        n_colour_px: camera pixels added by colour alone.
        colour_used: whether the colour fallback was applied.
        table_noise_m: the table's height noise after the median (robust standard deviation of
            the sampled heights about the plane), metres: what the sensor leaves.
        height_threshold_m: the height above which a pixel was object: ``perception.min_height_m``
            or ``noise_k`` x ``table_noise_m``, whichever is more, metres.
        invalid_px: camera pixels without a depth (colour decides them).
        seen: (H, W) bool, the camera pixels called object (before flattening; what a seam
            detector is given as its mask), or None.
    """

    mask: np.ndarray
    height_m: np.ndarray
    table_z: float
    table_rgb: np.ndarray | None
    table_spread: float
    n_depth_px: int
    n_colour_px: int
    colour_used: bool
    table_noise_m: float = 0.0
    height_threshold_m: float = 0.0
    invalid_px: int = 0
    seen: np.ndarray | None = None

    @property
    def gray(self) -> np.ndarray:
        """(H, W) float32 image for the detector: object 0 (black), free 1 (white), as the paper's input."""
        return (1.0 - self.mask).astype(np.float32)

    def mask_at(self, uv: np.ndarray) -> np.ndarray:
        """Mask values (N,) uint8 at mask pixels ``uv`` (N, 2) (nearest pixel; 0 off the image)."""
        return self._sample(self.mask, uv)

    def height_at(self, uv: np.ndarray) -> np.ndarray:
        """Heights (N,) metres at mask pixels ``uv`` (N, 2) (nearest pixel; 0 off the image)."""
        return self._sample(self.height_m, uv).astype(float)

    def footprint_centroid_xy(self, camera, region: np.ndarray | None = None) -> np.ndarray:
        """(2,) world x, y of the centroid of the footprint ``region`` ((H, W) bool, default the
        whole mask): its pixels taken to the table plane and averaged, metres. The mask is the
        vertical projection onto the table, so this is the object's footprint centroid whatever
        its height. ValueError when the region is empty."""
        v, u = np.nonzero(self.mask > 0 if region is None else region)
        if len(u) == 0:
            raise ValueError("empty footprint")
        xy = camera.pixel_to_plane(np.column_stack([u, v]).astype(float), self.table_z)[:, :2]
        return xy.mean(axis=0)

    @staticmethod
    def _sample(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
        uv = np.atleast_2d(np.asarray(uv, dtype=float))
        h, w = image.shape
        u = np.rint(uv[:, 0]).astype(np.intp)
        v = np.rint(uv[:, 1]).astype(np.intp)
        inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
        out = np.zeros(len(uv), dtype=image.dtype)
        out[inside] = image[v[inside], u[inside]]
        return out


def height_above_table(frame: RGBDFrame, table_z: float) -> np.ndarray:
    """(H, W) float32 height above the world plane ``z = table_z`` as the camera model sees it,
    metres (NaN where the depth is not finite): :func:`segment` with ``perception.table_plane:
    known`` (:mod:`pipeline.perception.table_plane`)."""
    return heights(camera_points(frame), known_plane(frame.camera, table_z))


def denoised(height: np.ndarray, median_px: int) -> np.ndarray:
    """``height`` (H, W) float32 through a ``median_px`` x ``median_px`` median (0 or 1: unchanged).

    A depth sensor's noise and holes: a 5 x 5 median cuts Gaussian noise to about a quarter (2 mm
    becomes 0.5 mm, well under ``min_height_m``) and fills holes (NaN, taken as the table first)
    narrower than half the window, while an edge moves by less than a pixel. Parts narrower than
    half the window are lost with the noise (about 2.5 mm at 5 px on the cell's camera).
    """
    if median_px <= 1:
        return height
    filled = np.where(np.isfinite(height), height, np.float32(0.0)).astype(np.float32)
    return cv2.medianBlur(filled, median_px)


def _flatten(
    frame: RGBDFrame,
    points: np.ndarray,
    plane: TablePlane,
    height: np.ndarray,
    obj: np.ndarray,
    close_px: int,
    top: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Drop the object pixels' points onto the table plane (along its normal) and draw them in
    camera pixels; (H, W, 3) ``points`` in the camera frame, ``height`` above ``plane`` (what the
    drop uses); ``top`` (default ``height``): the height each pixel gives the height map."""
    shape = obj.shape
    mask: np.ndarray = np.zeros(shape, dtype=np.uint8)
    height_map = np.zeros(shape, dtype=np.float32)
    if not obj.any():
        return mask, height_map
    v, u = np.nonzero(obj)
    hgt = np.nan_to_num(height[v, u], nan=0.0)
    P = np.where(np.isfinite(points[v, u]), points[v, u], 0.0).astype(np.float64)
    foot = P + hgt[:, None].astype(np.float64) * plane.n[None, :]
    if top is not None:
        hgt = np.nan_to_num(top[v, u], nan=0.0)
    proj = foot @ frame.camera.K.T
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = np.rint(proj[:, :2] / proj[:, 2:3])
    ok = np.isfinite(uv).all(axis=1) & (proj[:, 2] > 0)
    uv, hgt = uv[ok].astype(np.intp), hgt[ok]
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < shape[1]) & (uv[:, 1] >= 0) & (uv[:, 1] < shape[0])
    u, v, hgt = uv[inside, 0], uv[inside, 1], hgt[inside]
    mask[v, u] = 1
    np.maximum.at(height_map, (v, u), hgt)
    if close_px > 0:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * close_px + 1, 2 * close_px + 1))
        closed = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel)
        filled = (closed == 1) & (mask == 0)
        if filled.any():  # pixels the closing added take the highest neighbour's height
            grown = cv2.dilate(height_map, kernel)
            height_map[filled] = grown[filled]
        mask = closed
    return mask, height_map


def _hysteresis(height: np.ndarray, high_m: float, low_m: float) -> np.ndarray:
    """(H, W) bool: pixels above ``low_m`` that are 8-connected to one above ``high_m`` (a thin part
    of an object lost in the noise under the high threshold, but joined to the object, stays; a
    noise speck above the low one alone does not). ``low_m >= high_m``: a plain threshold."""
    high = np.isfinite(height) & (height > high_m)
    if low_m >= high_m or not high.any():
        return high
    low = (np.isfinite(height) & (height > low_m)).astype(np.uint8)
    n, labels = cv2.connectedComponents(low, connectivity=8)
    keep = np.zeros(n, dtype=bool)
    keep[np.unique(labels[high])] = True
    keep[0] = False
    return keep[labels]


def sharpened(obj: np.ndarray, raw_m: np.ndarray, height_m: np.ndarray, passes: int) -> np.ndarray:
    """``obj`` (H, W) bool with edge pixels handed back to the table, ``passes`` rings deep.

    An edge pixel (an object pixel with a non-object 8-neighbour) leaves when its own height
    ``raw_m`` (H, W, metres, unfiltered; NaN: no depth, kept) is below half the object's height just
    inside it: the largest filtered height ``height_m`` among its interior 8-neighbours. Edge pixels
    with no interior neighbour (parts one or two pixels wide) stay.
    """
    out = obj.copy()
    ring = np.ones((3, 3), np.uint8)
    for _ in range(passes):
        inner = cv2.erode(out.astype(np.uint8), ring, borderType=cv2.BORDER_REPLICATE).astype(bool)
        edge = out & ~inner
        inside_m = cv2.dilate(np.where(inner, height_m, np.float32(0.0)).astype(np.float32), ring)
        with np.errstate(invalid="ignore"):
            drop = edge & (inside_m > 0.0) & (raw_m < 0.5 * inside_m)
        if not drop.any():
            break
        out &= ~drop
    return out


def _on_plane_where(points: np.ndarray, where: np.ndarray, K: np.ndarray, plane: TablePlane) -> np.ndarray:
    """``points`` (H, W, 3) with the pixels ``where`` replaced by where their rays meet ``plane``."""
    v, u = np.nonzero(where)
    rays = np.column_stack([u, v, np.ones(len(u))]) @ np.linalg.inv(K).T
    t = plane.d / (rays @ plane.n)
    out = points.copy()
    out[v, u] = (rays * t[:, None]).astype(points.dtype)
    return out


def without_specks(
    mask: np.ndarray,
    min_px: int,
    keep: np.ndarray | Callable[[], np.ndarray] | None = None,
    keep_min_px: int = 0,
) -> np.ndarray:
    """``mask`` (H, W) uint8 without its 8-connected blobs of fewer than ``min_px`` pixels (sensor
    noise that passed the height or colour test; an object is far larger), except blobs of at least
    ``keep_min_px`` that touch ``keep`` ((H, W) bool: what an exact depth saw stand above the table;
    only a renderer's edge pixels, a few at a time, are noise there; a callable giving it is called
    only when some blob is that small)."""
    if min_px <= 1 or not mask.any():
        return mask
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    small = np.nonzero(stats[1:, cv2.CC_STAT_AREA] < min_px)[0] + 1
    if keep is not None and small.size:
        solid = np.unique(labels[(keep() if callable(keep) else keep) & (mask > 0)])
        spare = solid[stats[solid, cv2.CC_STAT_AREA] >= keep_min_px]
        small = np.setdiff1d(small, spare)
    if small.size == 0:
        return mask
    out = mask.copy()
    out[np.isin(labels, small)] = 0
    return out


def table_noise_m(height: np.ndarray, stride_px: int) -> float:
    """Robust standard deviation (1.4826 x the median absolute height) of every ``stride_px``-th
    pixel's height above the table plane, metres: the table fills most of the view, so objects do
    not move the median."""
    sample = height[::stride_px, ::stride_px]
    sample = sample[np.isfinite(sample)]
    return MAD_TO_SIGMA * float(np.median(np.abs(sample))) if sample.size else 0.0


def _colour_pixels(
    rgb: np.ndarray, table: np.ndarray, p: PerceptionSettings, unknown: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray | None, float]:
    """Table pixels (``table`` mask), and pixels depth could not tell (``unknown``), whose colour
    says object; the table's median colour and spread (0-1), from the ``table`` pixels.

    The colour model reads every ``table_sample_stride_px``-th pixel along each axis (a median needs no more).
    """
    k = p.table_sample_stride_px
    seen = rgb[::k, ::k][table[::k, ::k]].astype(np.float32) / 255.0
    none = np.zeros(table.shape, dtype=bool)
    if seen.shape[0] == 0:
        return none, None, 0.0
    median = np.median(seen, axis=0)
    spread = float(np.median(np.abs(seen - median), axis=0).sum())
    if not p.colour or spread > p.colour_max_table_spread:
        return none, median, spread
    limit = max(p.colour_min_distance, p.colour_spread_k * spread)
    levels = limit * 255.0  # the L1 colour distance, in gray levels
    scalar = tuple(float(c) for c in np.rint(median * 255.0)) + (0.0,)
    diff = cv2.absdiff(np.ascontiguousarray(rgb), scalar)  # type: ignore[call-overload]  # stubs lack Scalar
    if levels < 255.0:  # a saturating uint8 channel sum decides exactly below 255
        far = cv2.transform(diff, np.ones((1, 3), np.float32)) > levels
    else:
        far = diff.astype(np.int32).sum(axis=-1) > levels
    far &= table if unknown is None else (table | unknown)
    if not far.any():
        return none, median, spread
    # A shadow is the table's colour scaled down: the per-channel ratios agree.
    v, u = np.nonzero(far)
    ratio = (rgb[v, u].astype(np.float32) / 255.0) / np.maximum(median, 1e-3)
    scale = ratio.mean(axis=1)
    shadow = (
        (np.abs(ratio - scale[:, None]).max(axis=1) <= p.shadow_ratio_tolerance)
        & (scale >= p.shadow_min_scale)
        & (scale < 1.0)
    )
    picked = none.copy()
    picked[v[~shadow], u[~shadow]] = True
    if p.colour_open_px > 0 and picked.any():
        kernel = np.ones((2 * p.colour_open_px + 1,) * 2, np.uint8)
        picked = cv2.morphologyEx(picked.astype(np.uint8), cv2.MORPH_OPEN, kernel).astype(bool)
    return picked, median, spread


def segment(frame: RGBDFrame, table_z: float, p: PerceptionSettings) -> SceneMask:
    """The object mask of a frame (see the module docstring).

    Args:
        frame: the RGB-D capture (its ``camera`` is the model the pipeline trusts).
        table_z: world z of the table top, metres.
        p: perception settings.
    """
    points = camera_points(frame)
    plane = table_plane(frame, points, table_z, p)
    unknown = ~np.isfinite(frame.depth_m)  # no depth (a stereo camera's occlusions, out of range)
    raw = heights(points, plane)
    height = denoised(raw, p.depth_median_px)
    noise = table_noise_m(height, p.fit_stride_px)
    threshold = max(p.min_height_m, p.noise_k * noise)
    finite = np.isfinite(height)
    exact = table_noise_m(raw, p.fit_stride_px) <= p.exact_depth_noise_m  # a render's depth, no sensor's
    # An exact depth (before the median too) keeps the parts the median erased (a flake on its
    # edge, a fin): its unfiltered heights say object and give the height map.
    top = np.where(np.isfinite(raw), np.maximum(raw, height), height) if exact else height
    obj = _hysteresis(top, threshold, max(p.min_height_m, p.noise_k_low * noise))
    if not exact and threshold > p.min_height_m:  # a noisy depth (an exact one keeps its edges)
        obj = sharpened(obj, raw, height, p.edge_passes)
    table = finite & ~obj & ~unknown
    colour, table_rgb, spread = _colour_pixels(frame.rgb, table, p, unknown & ~obj)
    if colour.any():  # a flat part lies on the table: its points are already at the table plane
        height = np.where(colour, np.float32(0.0), height)
        top = np.where(colour, np.float32(0.0), top)
    if (colour & unknown).any():  # no depth there: the colour pixel is seen where its ray meets the table
        points = _on_plane_where(points, colour & unknown, frame.camera.K, plane)
    mask, height_map = _flatten(frame, points, plane, height, obj | colour, p.close_px, top)
    # Under an exact depth a thin part standing up is no speck, however few pixels it covers.
    solid = (lambda: _flatten(frame, points, plane, height, obj, 0)[0] > 0) if exact and obj.any() else None
    mask = without_specks(mask, p.min_blob_px, solid, p.min_solid_blob_px)
    height_map = np.where(mask > 0, height_map, np.float32(0.0))
    return SceneMask(
        mask=mask,
        height_m=height_map,
        table_z=float(table_z),
        table_rgb=table_rgb,
        table_spread=spread,
        n_depth_px=int(obj.sum()),
        n_colour_px=int(colour.sum()),
        colour_used=bool(p.colour and spread <= p.colour_max_table_spread),
        table_noise_m=noise,
        height_threshold_m=threshold,
        invalid_px=int(unknown.sum()),
        seen=without_specks((obj | colour).astype(np.uint8), p.min_blob_px, obj if exact else None, p.min_solid_blob_px)
        > 0,
    )


__all__ = ["SceneMask", "denoised", "segment", "sharpened", "height_above_table", "table_noise_m", "without_specks"]
