"""Steps 4-5 of the paper's Fig. 1: rotating the binarized work image.

Decisions the paper leaves open, made once here:

* **Canvas.** The ``N x N`` work image is placed at the centre of a square canvas of side
  ``D = N + 2 * pad`` with ``pad = ceil(N * (sqrt(2) - 1) / 2) + 1``, so that no rotation crops the
  image. The box scans this canvas (window tops ``0, s, 2s, ...`` while ``top + A <= D``, lefts
  likewise with B).
* **Centre and direction.** The image is rotated about the canvas centre ``((D-1)/2, (D-1)/2)``
  (pixel centres at integers, see :mod:`pipeline.frames`), which is also the work image's centre.
  To look for a cut at Ang = theta, the content is rotated *clockwise as displayed* by theta, so
  that a direction at theta counter-clockwise in the work image becomes the canvas horizontal.
* **Interpolation and padding.** Nearest neighbour, so the rotated image stays binary. Outside the
  work image imHB is 0 (background); imHN is always ``1 - imHB``, so the padding is *free space*
  (white) in imHN, as the white table around the image would be.
* **Empty canvas.** Only the part of the rotated canvas that can hold object pixels, and that some
  box can see, is computed (:class:`RotationPlan`); the rest is known to be 0. Both detector implementations take
  their rotated pixels from the same plan, so they see exactly the same canvas.
* **Quarter turns.** A rotation by ``theta + 90`` when ``theta`` is also in the list (every Grade
  that divides 90, e.g. the paper's 5) is not resampled: its canvas is theta's canvas turned a
  quarter clockwise, which is exact on the pixel grid (``cv2.rotate``). This halves the
  resampling, and it makes the two canvases of a pair agree pixel for pixel; a direct resampling
  at ``theta + 90`` differs from it only in the rare pixels where nearest-neighbour rounding ties.
  Each resampled rotation warps one patch, the bounding box of its own region and its partner's
  region turned back, with ``cv2.warpAffine`` (nearest neighbour, constant 0 border).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np


def _cos_sin(angles_deg: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of angles in degrees (any shape), each from scalar ``math`` so that a value never
    depends on the batch it is in; multiples of 90 degrees rotate exactly."""
    flat = np.asarray(angles_deg, dtype=float).reshape(-1)
    angles, inverse = (flat, None) if flat.size <= 64 else np.unique(flat, return_inverse=True)
    rad = [math.radians(a) for a in angles.tolist()]
    c = np.array([math.cos(a) for a in rad])
    s = np.array([math.sin(a) for a in rad])
    c[np.abs(c) < 1e-12], s[np.abs(s) < 1e-12] = 0.0, 0.0
    if inverse is not None:
        c, s = c[inverse], s[inverse]
    return c.reshape(np.shape(angles_deg)), s.reshape(np.shape(angles_deg))


@dataclass(frozen=True)
class Canvas:
    """Geometry of the rotation canvas for a work image of side ``work_size`` (pixels)."""

    work_size: int

    @property
    def pad(self) -> int:
        """Background pixels around the work image on each side of the canvas."""
        return math.ceil(self.work_size * (math.sqrt(2.0) - 1.0) / 2.0) + 1

    @property
    def side(self) -> int:
        """Canvas side D in pixels."""
        return self.work_size + 2 * self.pad

    @property
    def centre(self) -> float:
        """Canvas centre coordinate (same for u and v), pixel-centre convention."""
        return (self.side - 1) / 2.0

    def forward(self, angles_deg: tuple[float, ...] | list[float]) -> np.ndarray:
        """(K, 2, 3) affine maps work pixel -> rotated-canvas pixel, ``uv_rot = M @ [u, v, 1]``."""
        c, s = _cos_sin(np.asarray(angles_deg, dtype=float).reshape(-1))
        M = np.empty((c.size, 2, 3))
        M[:, 0, 0], M[:, 0, 1] = c, -s  # clockwise as displayed (v down)
        M[:, 1, 0], M[:, 1, 1] = s, c
        d = self.pad - self.centre  # rotate about the centre: t = R @ (pad - centre) + centre
        M[:, 0, 2] = (c - s) * d + self.centre
        M[:, 1, 2] = (s + c) * d + self.centre
        return M

    def to_work(self, uv_rot: np.ndarray, angle_deg: float | np.ndarray) -> np.ndarray:
        """Rotated-canvas pixel(s) ``(..., 2)`` at rotation(s) ``angle_deg`` -> work pixel(s).

        ``angle_deg`` is a scalar or an array broadcasting against ``uv_rot[..., 0]``.
        """
        c, s = _cos_sin(angle_deg)  # element-wise: one point and a batch get the same values
        p = np.asarray(uv_rot, dtype=float) - self.centre
        pu, pv = p[..., 0], p[..., 1]
        # R.T @ p, written out element-wise so that one point and a batch round identically.
        u = c * pu + s * pv
        v = c * pv - s * pu
        return np.stack([u, v], axis=-1) + (self.centre - self.pad)

    def window_starts(self, length: int, stride: int) -> np.ndarray:
        """Top (or left) coordinates of every box position of ``length`` pixels along one axis."""
        return np.arange(0, self.side - length + 1, stride)


@dataclass(frozen=True)
class RotationPlan:
    """Where each rotation of one object lands on the canvas, for one box grid, and how it is computed.

    For rotation k:

    * ``warp[k] = (row0, row1, col0, col1)`` is the canvas region that is actually computed: the
      rotated object's convex hull's bounding box plus a one-pixel margin, cut to the region boxes
      can reach. Every canvas pixel outside it is 0.
    * ``grid[k]`` is the region covered by the box positions that reach the object: rows from the
      first such box top to the bottom of the last such box, columns likewise. Empty
      (``row1 <= row0``) when no box reaches the object.
    * ``source[k]`` is the rotation whose resampling supplies the pixels: k itself, or the rotation
      90 degrees before it, whose canvas is then turned a quarter clockwise (module notes). A source
      j resamples one canvas region ``patch[j]`` (its own region and the turned-back regions of the
      rotations it supplies); ``matrices[j]`` maps work pixels to pixels of that patch
      (``uv_patch = M @ [u_work, v_work, 1]``).

    Attributes:
        canvas: canvas geometry.
        angles_deg: (K,) rotation angles, degrees.
        box: (A, B, stride) of the grid.
        warp, grid, patch: (K, 4) int64 canvas regions (row0, row1, col0, col1); ``patch`` only
            matters for sources.
        source: (K,) int64.
        matrices: (K, 2, 3) float64.
    """

    canvas: Canvas
    angles_deg: tuple[float, ...]
    box: tuple[int, int, int]
    warp: np.ndarray
    grid: np.ndarray
    source: np.ndarray
    patch: np.ndarray
    matrices: np.ndarray

    def patch_pixels(self, im_hb: np.ndarray, j: int) -> np.ndarray:
        """Source j's resampled patch ``patch[j]`` of its canvas, (row1 - row0, col1 - col0) uint8."""
        row0, row1, col0, col1 = self.patch[j].tolist()
        return cv2.warpAffine(
            im_hb,
            self.matrices[j],
            (col1 - col0, row1 - row0),
            flags=cv2.INTER_NEAREST,
            borderMode=cv2.BORDER_CONSTANT,
            borderValue=0,
        )

    @functools.cached_property
    def pieces(self) -> list[tuple[int, int, int, int, int, bool]]:
        """Per rotation k: ``(j, row0, row1, col0, col1, turned)``, where rotation k's region is
        ``patch_pixels(j)[row0:row1, col0:col1]``, turned a quarter clockwise if ``turned``."""
        side = self.canvas.side
        out = []
        for k, (j, (r0, r1, c0, c1), (p_r0, _, p_c0, _)) in enumerate(
            zip(self.source.tolist(), self.warp.tolist(), self.patch[self.source].tolist(), strict=False)
        ):
            if j == k:
                out.append((j, r0 - p_r0, r1 - p_r0, c0 - p_c0, c1 - p_c0, False))
            else:  # canvas_k[r, c] = canvas_j[D - 1 - c, r]
                out.append((j, side - c1 - p_r0, side - c0 - p_r0, r0 - p_c0, r1 - p_c0, True))
        return out

    def region_pixels(self, im_hb: np.ndarray, k: int) -> np.ndarray:
        """Rotation k's computed region ``warp[k]`` of the canvas, (row1 - row0, col1 - col0) uint8."""
        j, r0, r1, c0, c1, turned = self.pieces[k]
        if r1 <= r0 or c1 <= c0:
            row0, row1, col0, col1 = self.warp[k].tolist()
            return np.zeros((row1 - row0, col1 - col0), dtype=np.uint8)
        piece = self.patch_pixels(im_hb, j)[r0:r1, c0:c1]
        return cv2.rotate(piece, cv2.ROTATE_90_CLOCKWISE) if turned else piece

    def rotate_canvas(self, im_hb: np.ndarray, k: int) -> np.ndarray:
        """Step 5: the whole rotated canvas of rotation k, (D, D) uint8 0/1 (nearest neighbour)."""
        side = self.canvas.side
        out = np.zeros((side, side), dtype=np.uint8)
        row0, row1, col0, col1 = self.warp[k].tolist()
        if row1 > row0 and col1 > col0:
            out[row0:row1, col0:col1] = self.region_pixels(im_hb, k)
        return out


def _quarter_sources(angles_deg: tuple[float, ...]) -> np.ndarray:
    """(K,) source of each rotation: the first rotation exactly 90 degrees before it, if that one has
    no such rotation itself, else the rotation itself."""
    a = np.asarray(angles_deg, dtype=float)
    if a.size < 2:
        return np.arange(a.size)
    match = np.abs(a[None, :] + 90.0 - a[:, None]) < 1e-9  # match[k, j]: angle k = angle j + 90
    has = match.any(axis=1)
    first = np.argmax(match, axis=1)
    return np.where(has & ~has[first], first, np.arange(a.size))


def _patches(warp: np.ndarray, source: np.ndarray, side: int) -> np.ndarray:
    """(K, 4) bounding box of each source's own region and of its rotations' regions turned back."""
    turned = np.flatnonzero((source != np.arange(source.size)) & (warp[:, 1] > warp[:, 0]))
    if turned.size == 0:
        return warp.copy()
    row0, row1, col0, col1 = (warp[:, i].copy() for i in range(4))
    back = np.stack([side - warp[turned, 3], side - warp[turned, 2], warp[turned, 0], warp[turned, 1]], axis=1)
    j = source[turned]
    own_empty = warp[:, 1] <= warp[:, 0]
    for i, (lo, hi) in enumerate(((row0, row1), (col0, col1))):
        lo[own_empty], hi[own_empty] = side, 0
        np.minimum.at(lo, j, back[:, 2 * i])
        np.maximum.at(hi, j, back[:, 2 * i + 1])
    empty = (row1 <= row0) | (col1 <= col0)
    return np.stack([row0, np.where(empty, row0, row1), col0, np.where(empty, col0, col1)], axis=1)


def _grid_span(lo: np.ndarray, hi: np.ndarray, length, stride: int, side: int) -> tuple[np.ndarray, np.ndarray]:
    """Canvas span [start, end) of the boxes of ``length`` on the grid that overlap [lo, hi) (arrays
    broadcasting against ``length``)."""
    last_start = (side - length) // stride * stride
    first = np.maximum(0, -((length - 1 - lo) // stride)) * stride  # ceil((lo - length + 1) / s) * s
    last = np.minimum(last_start, (hi - 1) // stride * stride)
    return first, np.where(last >= first, last + length, first)


_PIXEL_CORNERS = np.array([[-0.5, -0.5], [-0.5, 0.5], [0.5, -0.5], [0.5, 0.5]], dtype=np.float32)


def _outline(im_hb: np.ndarray) -> np.ndarray | None:
    """Convex hull of the object's pixel squares, (n, 2) vertices in (u, v); None if there are none.

    The hull of the outer contours' pixel centres (which is that of all object pixels), grown by
    each vertex's pixel square.
    """
    contours, _ = cv2.findContours(im_hb.astype(np.uint8, copy=False), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return None
    centres = cv2.convexHull(np.concatenate(contours)).reshape(-1, 1, 2).astype(np.float32)
    return cv2.convexHull((centres + _PIXEL_CORNERS).reshape(-1, 2)).reshape(-1, 2).astype(float)


def plan_rotations(
    im_hb: np.ndarray, canvas: Canvas, angles_deg: tuple[float, ...], box: tuple[int, int, int]
) -> RotationPlan | None:
    """Plan steps 4-5 for imHB (work frame, uint8 0/1) and a box (A, B, stride); None if no object."""
    hull = _outline(im_hb)
    if hull is None:
        return None
    A, B, stride = box
    side = canvas.side
    fwd = canvas.forward(angles_deg)  # (K, 2, 3)
    rot = hull @ fwd[:, :, :2].transpose(0, 2, 1) + fwd[:, None, :, 2]  # (K, n, 2) in (u, v)
    lo = np.maximum(np.floor(rot.min(axis=1)).astype(np.int64) - 1, 0)[:, ::-1]  # (K, 2) in (row, col)
    hi = np.minimum(np.ceil(rot.max(axis=1)).astype(np.int64) + 2, side)[:, ::-1]
    g_lo, g_hi = _grid_span(lo, hi, np.array([A, B]), stride, side)
    grid = np.stack([g_lo, g_hi], axis=2).reshape(-1, 4)  # row0, row1, col0, col1
    w_lo, w_hi = np.maximum(lo, g_lo), np.minimum(hi, g_hi)
    w_hi = np.where((w_hi <= w_lo).any(axis=1, keepdims=True), w_lo, w_hi)  # empty: both spans empty
    warp = np.stack([w_lo, w_hi], axis=2).reshape(-1, 4)
    source = _quarter_sources(tuple(angles_deg))
    patch = _patches(warp, source, side)
    matrices = fwd.copy()
    matrices[:, 0, 2] -= patch[:, 2]
    matrices[:, 1, 2] -= patch[:, 0]
    return RotationPlan(canvas, tuple(angles_deg), box, warp, grid, source, patch, matrices)
