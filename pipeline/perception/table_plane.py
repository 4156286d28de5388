"""The table plane in the camera frame: from the camera model (``known``) or fitted to the depth (``fit``).

A plane is ``n . P = d`` for camera-frame points ``P`` (metres): ``n`` the unit normal pointing from
the camera towards the table, ``d > 0`` the camera's distance to it. A point's height above the
table is ``d - n . P`` (positive towards the camera) and its foot on the table is ``P + h n``.

``known`` takes the plane from ``T_world_cam`` and the table's world height: exact when the camera
model is, and as wrong as it is otherwise; a 0.5 deg tilt of the model makes the table appear
2 mm above or below itself at the edge of the view, which is already more than a thin plate's
height. ``fit`` measures the plane in the depth image itself, so heights no longer depend on the
extrinsics: a least-squares plane ``Z = a X + b Y + c`` through every ``fit_stride_px``-th finite
pixel, refitted ``fit_iterations`` times on the points within ``max(fit_inlier_k x`` robust
spread, ``fit_inlier_min_m)`` of the last plane (objects, and any outlier, drop out; the table
fills most of the view). Too few points (a view the table does not dominate) fall back to
``known``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..camera import PinholeCamera, RGBDFrame
from ..settings import PerceptionSettings

MAD_TO_SIGMA = 1.4826
"""A normal distribution's standard deviation per median absolute deviation."""

MIN_FIT_SHARE = 0.3
"""The fitted plane must rest on at least this share of the sampled pixels, else ``known``."""


@dataclass(frozen=True)
class TablePlane:
    """``n . P = d`` in the camera frame (module notes); ``fitted`` says where it came from."""

    n: np.ndarray
    d: float
    fitted: bool


def known_plane(camera: PinholeCamera, table_z: float) -> TablePlane:
    """The plane ``z = table_z`` of the world, seen from ``camera`` (its model pose)."""
    R, t = camera.T_world_cam[:3, :3], camera.T_world_cam[:3, 3]
    n = R.T @ np.array([0.0, 0.0, -1.0])
    return TablePlane(n=n, d=float(t[2] - table_z), fitted=False)


def camera_points(frame: RGBDFrame) -> np.ndarray:
    """(H, W, 3) float32 camera-frame points of every pixel, metres (NaN where depth is not finite)."""
    h, w = frame.depth_m.shape
    Kinv = np.linalg.inv(frame.camera.K).astype(np.float32)
    u = np.arange(w, dtype=np.float32)[None, :]
    v = np.arange(h, dtype=np.float32)[:, None]
    rays = np.stack(
        [Kinv[0, 0] * u + Kinv[0, 1] * v + Kinv[0, 2], np.broadcast_to(Kinv[1, 1] * v + Kinv[1, 2], (h, w))], axis=-1
    )
    z = frame.depth_m.astype(np.float32)
    return np.concatenate([rays * z[..., None], z[..., None]], axis=-1)


def fit_plane(points: np.ndarray, p: PerceptionSettings) -> TablePlane | None:
    """The table plane through (N, 3) camera-frame points (module notes); None if it rests on too few."""
    pts = points[np.isfinite(points).all(axis=1)].astype(np.float64)
    if len(pts) < 3:
        return None
    keep = np.ones(len(pts), dtype=bool)
    coef = np.zeros(3)
    for _ in range(p.fit_iterations):
        if keep.sum() < 3:
            return None
        A = np.column_stack([pts[keep, 0], pts[keep, 1], np.ones(int(keep.sum()))])
        coef, *_ = np.linalg.lstsq(A, pts[keep, 2], rcond=None)
        res = pts[:, 2] - (coef[0] * pts[:, 0] + coef[1] * pts[:, 1] + coef[2])
        spread = MAD_TO_SIGMA * float(np.median(np.abs(res[keep] - np.median(res[keep]))))
        keep = np.abs(res) <= max(p.fit_inlier_k * spread, p.fit_inlier_min_m)
    if keep.mean() < MIN_FIT_SHARE:
        return None
    a, b, c = coef
    norm = float(np.sqrt(a * a + b * b + 1.0))
    return TablePlane(n=np.array([-a, -b, 1.0]) / norm, d=float(c) / norm, fitted=True)


def table_plane(frame: RGBDFrame, points: np.ndarray, table_z: float, p: PerceptionSettings) -> TablePlane:
    """The plane ``perception.table_plane`` asks for (``fit`` falls back to ``known``; module notes)."""
    if p.table_plane == "fit":
        k = p.fit_stride_px
        fitted = fit_plane(points[::k, ::k].reshape(-1, 3), p)
        if fitted is not None:
            return fitted
    return known_plane(frame.camera, table_z)


def heights(points: np.ndarray, plane: TablePlane) -> np.ndarray:
    """(H, W) float32 height of each point above the plane, metres (NaN where the point is)."""
    return (np.float32(plane.d) - points @ plane.n.astype(np.float32)).astype(np.float32)


__all__ = ["TablePlane", "camera_points", "fit_plane", "heights", "known_plane", "table_plane"]
