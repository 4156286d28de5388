"""Two baseline grasp detectors for the seam (:mod:`.seam`): ``pca`` and ``antipodal``.

Both look only at the mask's largest connected component (the object) and measure it in metres
with the pixel size at the object's top: :meth:`DetectorView.pixel_size_m` at the median finite
depth over the component, or at the table's depth when the component has no finite depth.

* :func:`pca` -- one grasp at the component's centroid. The principal axes come from the pixel
  covariance; the section held runs along the MAJOR axis, so the jaws close across the object,
  along the minor axis. The opening is the object's extent along the minor axis among the pixels
  the pads would cover (a band of +-finger_width/2 about the minor-axis line through the
  centroid), plus a clearance each side. Wider than the gripper: clipped, with a low score.
* :func:`antipodal` -- contour-pair sampling. Points evenly along the outer contour get outward
  normals from a smoothed tangent. A pair (i, j) closing along p_j - p_i is antipodal when both
  contacts' normals lie within a friction cone of the closing line (n_i against it, n_j along it)
  and the gripper can take its width. Candidates (midpoint on the object) are scored by a weighted
  sum of alignment, free table under both pads and nearness to the centroid, non-maximum
  suppressed, and the best few returned.

Angles follow the seam: ``angle_deg`` is the held section's direction, CCW from +u as displayed,
so a pixel direction (du, dv) (v down) has angle atan2(-dv, du).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from .seam import DetectorView, takes_view

Row = tuple[float, float, float, float, float]
"""One grasp: (u px, v px, angle_deg, opening_m, score)."""

CLEARANCE_M = 0.005
"""Gap left between each pad and the object on approach, m: a few pixels of mask/pose error at ~1 mm/px."""
EDGE_PX = 1.0
"""Added to an extent between pixel centres to reach the pixels' outer edges (half a pixel each side)."""
PCA_SCORE = 1.0
"""Score of a pca grasp the gripper can take."""
PCA_TOO_WIDE_SCORE = 0.1
"""Score of a pca grasp wider than the gripper (returned clipped): still a grasp, ranked last."""
MAX_CONTOUR_POINTS = 200
"""Contour samples for antipodal: ~20k pairs (a few ms of numpy), ~1 sample per 1-2 px of a 5000 px object's outline."""
TANGENT_HALF_SPAN = 5
"""Contour points each side used for a tangent: averages 8-connected stair steps (mean normal error ~2 deg
on a bar at any angle, against ~3 deg with 3), while rounding corners over only ~5 px."""
FRICTION_CONE_DEG = 15.0
"""Friction-cone half-angle, degrees: tan(15 deg) ~ 0.27, well below pad-on-plastic friction (a safety margin)."""
MIN_PAIR_M = 0.003
"""Narrowest pair width, m: thinner is pixel noise (a 1-3 px sliver) the pads cannot hold."""
W_ALIGN = 0.5
"""Weight of antipodal alignment: the grasp holds only if the contacts are antipodal."""
W_CLEAR = 0.3
"""Weight of pad clearance: a pad landing on another object collides on approach."""
W_CENTRE = 0.2
"""Weight of nearness to the centroid: less torque about the closing line, a tie-breaker."""
PAD_SAMPLES_ALONG = 3
"""Pad sample points along the closing line (across its thickness)."""
PAD_SAMPLES_ACROSS = 5
"""Pad sample points across the closing line (along its width): 3 x 5 per pad suffices for a fraction."""
TOP_K = 10
"""Most antipodal grasps returned: a few alternatives for the cell to fall back on, cheap to check."""
NMS_PX = 5.0
"""NMS: centres within this, pixels (a few px: the same contact pair shifted by a contour sample or two) ..."""
NMS_DEG = 15.0
"""... and angles within this, degrees (the friction cone), are one grasp: the worse is dropped."""


@dataclass(frozen=True)
class _Object:
    """The mask's largest component: ``crop`` (h, w) bool of its bounding box at pixel (x0, y0),
    ``centroid`` (u, v) px, ``px`` metres per pixel at its top."""

    crop: np.ndarray
    x0: int
    y0: int
    centroid: np.ndarray
    px: float


def _object(view: DetectorView) -> _Object | None:
    """The largest 8-connected component of ``view.mask``, or None for an empty mask."""
    mask = np.asarray(view.mask, dtype=bool)
    if not mask.any():
        return None
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    k = 1 + int(np.argmax(stats[1:n, cv2.CC_STAT_AREA]))
    x0, y0, w, h = (int(s) for s in stats[k, :4])
    crop = labels[y0 : y0 + h, x0 : x0 + w] == k
    depth = np.asarray(view.depth_m, dtype=float)[y0 : y0 + h, x0 : x0 + w][crop]
    depth = depth[np.isfinite(depth) & (depth > 0.0)]
    px = view.pixel_size_m(float(np.median(depth)) if depth.size else None)
    return _Object(crop, x0, y0, np.asarray(centroids[k], dtype=float), px)


def _displayed_deg(du: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """Displayed angle of pixel directions (du, dv), degrees in [0, 180) (v points down)."""
    return np.degrees(np.arctan2(-dv, du)) % 180.0


@takes_view
def pca(view: DetectorView) -> list[Row]:
    """One grasp across the largest component's major axis, at its centroid (module notes).

    Returns:
        [] for an empty mask, else [(u px, v px, angle_deg, opening_m, score)].
    """
    obj = _object(view)
    if obj is None:
        return []
    vs, us = np.nonzero(obj.crop)
    q = np.stack([us + obj.x0, vs + obj.y0], axis=1).astype(float) - obj.centroid  # (N, 2) px
    _, vecs = np.linalg.eigh(q.T @ q / len(q))  # eigenvalues ascending: columns minor, major
    minor, major = vecs[:, 0], vecs[:, 1]
    band = np.abs(q @ major) <= 0.5 * view.finger_width_m / obj.px
    across = (q @ minor)[band] if band.any() else q @ minor
    opening = (float(np.ptp(across)) + EDGE_PX) * obj.px + 2.0 * CLEARANCE_M
    score = PCA_SCORE
    if opening > view.max_opening_m:
        opening, score = float(view.max_opening_m), PCA_TOO_WIDE_SCORE
    angle = float(_displayed_deg(major[0], major[1]))
    return [(float(obj.centroid[0]), float(obj.centroid[1]), angle, float(opening), float(score))]


def _contour(obj: _Object) -> tuple[np.ndarray, np.ndarray]:
    """Outer-contour samples of ``obj``: points (M, 2) (u, v) px and unit outward normals (M, 2)."""
    padded = np.pad(obj.crop, 1).astype(np.uint8)
    contours, _ = cv2.findContours(padded, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return np.zeros((0, 2)), np.zeros((0, 2))
    c = max(contours, key=len)[:, 0, :].astype(float) + (obj.x0 - 1, obj.y0 - 1)
    x, y = c[:, 0], c[:, 1]
    # Shoelace sign: > 0 means (x, y) turn counter-clockwise algebraically, outward is right of travel.
    sign = 1.0 if float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) >= 0.0 else -1.0
    t = np.roll(c, -TANGENT_HALF_SPAN, axis=0) - np.roll(c, TANGENT_HALF_SPAN, axis=0)
    normals = sign * np.stack([t[:, 1], -t[:, 0]], axis=1)
    norm = np.hypot(normals[:, 0], normals[:, 1])
    idx = np.linspace(0, len(c), min(len(c), MAX_CONTOUR_POINTS), endpoint=False).astype(int)
    idx = idx[norm[idx] > 0.0]
    return c[idx], normals[idx] / norm[idx, None]


def _free_fraction(view: DetectorView, pts: np.ndarray) -> np.ndarray:
    """Fraction of sample points (M, S, 2) (u, v) px per row on free table (in the image, off the mask)."""
    h, w = view.mask.shape
    u, v = np.rint(pts[..., 0]).astype(int), np.rint(pts[..., 1]).astype(int)
    inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
    free = np.zeros(u.shape, dtype=bool)
    free[inside] = ~np.asarray(view.mask, dtype=bool)[v[inside], u[inside]]
    return free.mean(axis=1)


def _cells(count: int) -> np.ndarray:
    """Centres of ``count`` equal cells spanning [-0.5, 0.5]: (count,) unitless."""
    return (np.arange(count) + 0.5) / count - 0.5


def _nms(u: np.ndarray, v: np.ndarray, angle: np.ndarray, score: np.ndarray) -> list[int]:
    """Indices of the best-first grasps that survive suppression, at most :data:`TOP_K`."""
    alive = np.argsort(-score, kind="stable")
    keep: list[int] = []
    while alive.size and len(keep) < TOP_K:
        b, rest = int(alive[0]), alive[1:]
        keep.append(b)
        near = np.hypot(u[rest] - u[b], v[rest] - v[b]) <= NMS_PX
        turn = np.abs((angle[rest] - angle[b] + 90.0) % 180.0 - 90.0)
        alive = rest[~(near & (turn <= NMS_DEG))]
    return keep


@takes_view
def antipodal(view: DetectorView) -> list[Row]:
    """Antipodal contour pairs of the largest component, best first (module notes).

    Returns:
        At most :data:`TOP_K` rows (u px, v px, angle_deg, opening_m, score); [] when the mask is
        empty or no pair is antipodal within the gripper's reach.
    """
    obj = _object(view)
    if obj is None:
        return []
    p, n = _contour(obj)
    if len(p) < 2:
        return []
    px = obj.px
    i, j = np.triu_indices(len(p), 1)  # (i, j) and (j, i) are the same grasp
    d = p[j] - p[i]  # closing direction, px
    dist = np.hypot(d[:, 0], d[:, 1])
    width_m = (dist + EDGE_PX) * px
    ok = (width_m >= MIN_PAIR_M) & (width_m <= view.max_opening_m - 2.0 * CLEARANCE_M)
    i, j, d, dist, width_m = i[ok], j[ok], d[ok], dist[ok], width_m[ok]
    dh = d / dist[:, None]
    cos_i = -np.sum(n[i] * dh, axis=1)
    cos_j = np.sum(n[j] * dh, axis=1)
    cos_cone = math.cos(math.radians(FRICTION_CONE_DEG))
    ok = (cos_i >= cos_cone) & (cos_j >= cos_cone)
    mid = 0.5 * (p[i[ok]] + p[j[ok]])
    mu = np.rint(mid[:, 0]).astype(int) - obj.x0
    mv = np.rint(mid[:, 1]).astype(int) - obj.y0
    h, w = obj.crop.shape
    on = (mu >= 0) & (mu < w) & (mv >= 0) & (mv < h)
    on[on] = obj.crop[mv[on], mu[on]]
    keep = np.flatnonzero(ok)[on]
    if keep.size == 0:
        return []
    i, j, dh, width_m, mid = i[keep], j[keep], dh[keep], width_m[keep], mid[on]
    cos_i, cos_j = np.clip(cos_i[keep], -1.0, 1.0), np.clip(cos_j[keep], -1.0, 1.0)

    misalign = 0.5 * (np.arccos(cos_i) + np.arccos(cos_j))
    align = 1.0 - misalign / math.radians(FRICTION_CONE_DEG)
    # Pads: thickness along the closing line, width across it, inner face CLEARANCE_M beyond the edge.
    thick, wide = view.finger_thickness_m / px, view.finger_width_m / px
    ga, gb = np.meshgrid(_cells(PAD_SAMPLES_ALONG) * thick, _cells(PAD_SAMPLES_ACROSS) * wide)
    a, b = ga.ravel(), gb.ravel()  # (S,) px, S = PAD_SAMPLES_ALONG * PAD_SAMPLES_ACROSS
    e = np.stack([-dh[:, 1], dh[:, 0]], axis=1)  # across the closing line
    reach = 0.5 * EDGE_PX + CLEARANCE_M / px + 0.5 * thick
    grid = a[None, :, None] * dh[:, None, :] + b[None, :, None] * e[:, None, :]  # (M, S, 2)
    pads = np.concatenate([(p[i] - reach * dh)[:, None, :] + grid, (p[j] + reach * dh)[:, None, :] + grid], axis=1)
    clear = _free_fraction(view, pads)
    radius = max(float(np.max(np.hypot(*(p - obj.centroid).T))), 1.0)
    centre = np.clip(1.0 - np.hypot(*(mid - obj.centroid).T) / radius, 0.0, 1.0)
    score = W_ALIGN * align + W_CLEAR * clear + W_CENTRE * centre

    angle = (_displayed_deg(dh[:, 0], dh[:, 1]) + 90.0) % 180.0  # held section: perpendicular to closing
    opening = width_m + 2.0 * CLEARANCE_M
    best = _nms(mid[:, 0], mid[:, 1], angle, score)
    return [(float(mid[k, 0]), float(mid[k, 1]), float(angle[k]), float(opening[k]), float(score[k])) for k in best]


__all__ = ["CLEARANCE_M", "antipodal", "pca"]
