"""The calibration check's flat markers: where they are on the table, finding them in the image
(darkness-weighted blob centroids) and reading their depth."""

from __future__ import annotations

import math

import cv2
import numpy as np

from ..camera import PinholeCamera
from ..settings import CalibrationSettings


def marker_points(c: CalibrationSettings, cam: PinholeCamera, table_z: float) -> np.ndarray:
    """(M, 3) marker top centres on a grid spanning ``marker_fov_fraction`` of the view, metres."""
    nu, nv = c.markers_grid
    f = c.marker_fov_fraction
    us = (cam.width - 1) / 2 + np.linspace(-0.5, 0.5, nu) * f * (cam.width - 1)
    vs = (cam.height - 1) / 2 + np.linspace(-0.5, 0.5, nv) * f * (cam.height - 1)
    uv = np.array([[u, v] for v in vs for u in us])
    return cam.pixel_to_plane(uv, table_z + c.marker_height_m)


def find_markers(
    gray: np.ndarray, expected_uv: np.ndarray, min_area_px: float, gray_max: float, pad_px: int
) -> list[np.ndarray | None]:
    """Centre (2,) of the dark blob nearest each expected pixel (within half the grid spacing), or None.

    Blobs are the pixels darker than ``gray_max`` (``calibration.marker_gray_max``) with at least
    ``min_area_px`` pixels; each centre is the darkness-weighted (``1 - gray``) centroid over the
    blob's bounding box grown by ``pad_px`` (``calibration.marker_blob_pad_px``), which uses the
    anti-aliased edge pixels and is sub-pixel accurate.
    """
    mask = (gray < gray_max).astype(np.uint8)
    n, _, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    h, w = gray.shape
    blobs = []
    for i in range(1, n):
        if stats[i, cv2.CC_STAT_AREA] < min_area_px:
            continue
        x0, y0 = stats[i, cv2.CC_STAT_LEFT] - pad_px, stats[i, cv2.CC_STAT_TOP] - pad_px
        x1 = stats[i, cv2.CC_STAT_LEFT] + stats[i, cv2.CC_STAT_WIDTH] + pad_px
        y1 = stats[i, cv2.CC_STAT_TOP] + stats[i, cv2.CC_STAT_HEIGHT] + pad_px
        x0, y0, x1, y1 = max(0, x0), max(0, y0), min(w, x1), min(h, y1)
        weight = 1.0 - gray[y0:y1, x0:x1]
        vs, us = np.mgrid[y0:y1, x0:x1]
        blobs.append(np.array([(weight * us).sum(), (weight * vs).sum()]) / weight.sum())
    spacing = (
        np.min([np.linalg.norm(a - b) for i, a in enumerate(expected_uv) for b in expected_uv[i + 1 :]])
        if len(expected_uv) > 1
        else np.inf
    )
    out: list[np.ndarray | None] = []
    for e in expected_uv:
        d = [np.linalg.norm(b - e) for b in blobs]
        out.append(blobs[int(np.argmin(d))] if d and min(d) < spacing / 2 else None)
    return out


MARKER_DEPTH_WINDOW = 0.5
"""Share of a marker's side, centred on its found pixel, whose valid depths' median is its depth."""


def marker_depth_m(depth_m: np.ndarray, uv: np.ndarray, side_px: float) -> float:
    """Depth of a marker found at pixel ``uv``: the median of the valid depths (metres, (H, W), NaN
    invalid) over the central :data:`MARKER_DEPTH_WINDOW` of its ``side_px`` square (a flat print:
    one value when the depth is exact; a stereo camera's noise averaged over its pixels); NaN when
    none is valid."""
    h, w = depth_m.shape
    u, v = (int(round(float(c))) for c in uv)
    r = max(0, int(MARKER_DEPTH_WINDOW * side_px / 2.0))
    patch = depth_m[max(0, v - r) : min(h, v + r + 1), max(0, u - r) : min(w, u + r + 1)]
    valid = patch[np.isfinite(patch)]
    return float(np.median(valid)) if valid.size else math.nan


__all__ = ["MARKER_DEPTH_WINDOW", "find_markers", "marker_depth_m", "marker_points"]
