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
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np


def _cos_sin(angle_deg: float) -> tuple[float, float]:
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    # Multiples of 90 degrees rotate exactly.
    return (0.0 if abs(c) < 1e-12 else c), (0.0 if abs(s) < 1e-12 else s)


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
        cs = np.array([_cos_sin(a) for a in angles_deg]).reshape(-1, 2)
        c, s = cs[:, 0], cs[:, 1]
        M = np.empty((len(cs), 2, 3))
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
        angles, inverse = np.unique(np.asarray(angle_deg, dtype=float), return_inverse=True)
        cs = np.array([_cos_sin(a) for a in angles.tolist()]).reshape(-1, 2)
        c, s = cs[inverse, 0], cs[inverse, 1]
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
    """Where each rotation of one object lands on the canvas, for one box grid.

    For rotation k:

    * ``warp[k] = (row0, row1, col0, col1)`` is the canvas region that is actually computed: the
      rotated object's convex hull's bounding box plus a one-pixel margin, cut to the region boxes
      can reach. Every canvas pixel outside it is 0. ``matrices[k]`` maps work pixels to pixels of
      that region (``uv_region = M @ [u_work, v_work, 1]``).
    * ``grid[k]`` is the region covered by the box positions that reach the object: rows from the
      first such box top to the bottom of the last such box, columns likewise. Empty
      (``row1 <= row0``) when no box reaches the object.

    Attributes:
        canvas: canvas geometry.
        angles_deg: (K,) rotation angles, degrees.
        box: (A, B, stride) of the grid.
        warp, grid: (K, 4) int64 canvas regions (row0, row1, col0, col1).
        matrices: (K, 2, 3) float64.
    """

    canvas: Canvas
    angles_deg: tuple[float, ...]
    box: tuple[int, int, int]
    warp: np.ndarray
    grid: np.ndarray
    matrices: np.ndarray

    def region_pixels(self, im_hb: np.ndarray, k: int) -> np.ndarray:
        """Rotation k's computed region ``warp[k]`` of the canvas, (row1 - row0, col1 - col0) uint8."""
        row0, row1, col0, col1 = self._regions[k][:4]
        return cv2.warpAffine(
            im_hb, self.matrices[k], (col1 - col0, row1 - row0),
            flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=0,
        )

    @functools.cached_property
    def _regions(self) -> list[tuple[int, ...]]:
        """Per rotation, as Python ints: warp region, then its offset inside the grid region."""
        offsets = self.warp[:, [0, 2]] - self.grid[:, [0, 2]]
        return [tuple(w) + tuple(o) for w, o in zip(self.warp.tolist(), offsets.tolist())]

    def rotate_canvas(self, im_hb: np.ndarray, k: int) -> np.ndarray:
        """Step 5: the whole rotated canvas of rotation k, (D, D) uint8 0/1 (nearest neighbour)."""
        side = self.canvas.side
        out = np.zeros((side, side), dtype=np.uint8)
        row0, row1, col0, col1 = self.warp[k].tolist()
        if row1 > row0 and col1 > col0:
            out[row0:row1, col0:col1] = self.region_pixels(im_hb, k)
        return out

    def rotate_into_grid(self, im_hb: np.ndarray, k: int, out: np.ndarray) -> None:
        """Write rotation k into ``out`` (h, w) uint8, whose pixel (0, 0) is ``grid[k]``'s top-left
        canvas pixel. ``out`` must be zero beforehand; only the computed region is written."""
        row0, row1, col0, col1, top, left = self._regions[k]
        if row1 > row0 and col1 > col0:
            out[top : top + row1 - row0, left : left + col1 - col0] = self.region_pixels(im_hb, k)


def _grid_span(lo: np.ndarray, hi: np.ndarray, length: int, stride: int, side: int) -> tuple[np.ndarray, np.ndarray]:
    """Canvas span [start, end) of the boxes of ``length`` on the grid that overlap [lo, hi)."""
    last_start = (side - length) // stride * stride
    first = np.maximum(0, -((length - 1 - lo) // stride)) * stride  # ceil((lo - length + 1) / s) * s
    last = np.minimum(last_start, (hi - 1) // stride * stride)
    return first, np.where(last >= first, last + length, first)


def _outline(im_hb: np.ndarray) -> np.ndarray | None:
    """Corners of the leftmost and rightmost object pixel squares of every row, (n, 2) in (u, v)."""
    rows = np.flatnonzero(im_hb.any(axis=1))
    if rows.size == 0:
        return None
    sub = im_hb[rows].astype(bool)
    left = np.argmax(sub, axis=1)
    right = sub.shape[1] - 1 - np.argmax(sub[:, ::-1], axis=1)
    v = rows.astype(float)
    pts = np.concatenate([
        np.stack([left - 0.5, v - 0.5], 1), np.stack([left - 0.5, v + 0.5], 1),
        np.stack([right + 0.5, v - 0.5], 1), np.stack([right + 0.5, v + 0.5], 1),
    ])
    return cv2.convexHull(pts.astype(np.float32)).reshape(-1, 2).astype(float)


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
    rot = np.einsum("kij,nj->kni", fwd[:, :, :2], hull) + fwd[:, None, :, 2]  # (K, n, 2)
    u_lo = np.maximum(np.floor(rot[..., 0].min(axis=1)).astype(np.int64) - 1, 0)
    u_hi = np.minimum(np.ceil(rot[..., 0].max(axis=1)).astype(np.int64) + 2, side)
    v_lo = np.maximum(np.floor(rot[..., 1].min(axis=1)).astype(np.int64) - 1, 0)
    v_hi = np.minimum(np.ceil(rot[..., 1].max(axis=1)).astype(np.int64) + 2, side)
    g_row0, g_row1 = _grid_span(v_lo, v_hi, A, stride, side)
    g_col0, g_col1 = _grid_span(u_lo, u_hi, B, stride, side)
    grid = np.stack([g_row0, g_row1, g_col0, g_col1], axis=1)
    row0, row1 = np.maximum(v_lo, g_row0), np.minimum(v_hi, g_row1)
    col0, col1 = np.maximum(u_lo, g_col0), np.minimum(u_hi, g_col1)
    empty = (row1 <= row0) | (col1 <= col0)
    row1, col1 = np.where(empty, row0, row1), np.where(empty, col0, col1)
    warp = np.stack([row0, row1, col0, col1], axis=1)
    matrices = fwd.copy()
    matrices[:, 0, 2] -= col0
    matrices[:, 1, 2] -= row0
    return RotationPlan(canvas, tuple(angles_deg), box, warp, grid, matrices)
