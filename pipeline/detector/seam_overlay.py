"""The picture of a seam detector's grasps (:mod:`pipeline.detector.seam`) on the camera image:
each grasp's two pads at its opening, the executed one in red, the rest faint, and a caption."""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from .overlay import CANDIDATE_BGR, WINNER_BGR, caption_band
from .seam import Grasp

SHOWN_MAX = 20
"""Grasps drawn besides the executed one (the best scores): more only clutter the picture."""
SCALE = 2
"""Display pixels per camera pixel (a 480 px image becomes 960 px, as wide as the paper's view)."""


def _pad_corners(g: Grasp, px_per_m: float, finger_width_m: float, pad_px: float) -> list[np.ndarray]:
    """(4, 2) display-pixel corners of each pad of ``g`` (the section along ``angle_deg`` as
    displayed, v down; the jaws close along its perpendicular)."""
    a = math.radians(g.angle_deg)
    section = np.array([math.cos(a), -math.sin(a)])
    closing = np.array([math.sin(a), math.cos(a)])
    half_w = finger_width_m * px_per_m / 2.0
    half_gap = g.opening_m * px_per_m / 2.0
    centre = np.array([g.u, g.v])
    pads = []
    for side in (-1.0, 1.0):
        inner, outer = centre + side * half_gap * closing, centre + side * (half_gap + pad_px) * closing
        pads.append(
            np.array(
                [inner - half_w * section, inner + half_w * section, outer + half_w * section, outer - half_w * section]
            )
        )
    return [(p + 0.5) * SCALE - 0.5 for p in pads]


def draw_seam(
    rgb: np.ndarray,
    grasps: Sequence[Grasp],
    chosen: int | None,
    px_per_m: float,
    finger_width_m: float,
    finger_thickness_m: float,
    lines: Sequence[str] = (),
) -> np.ndarray:
    """BGR uint8: ``rgb`` (H, W, 3) at :data:`SCALE` with the grasps' pads drawn (``px_per_m``
    camera pixels per metre at the object; pads ``finger_width_m`` x ``finger_thickness_m``),
    then a caption band with ``lines``."""
    img = cv2.resize(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
    layer = img.copy()
    pad_px = finger_thickness_m * px_per_m
    for k, g in enumerate(grasps[:SHOWN_MAX]):
        if k != chosen:
            for pad in _pad_corners(g, px_per_m, finger_width_m, pad_px):
                cv2.polylines(
                    layer, [np.round(pad * 16).astype(np.int32)], True, CANDIDATE_BGR, 1, cv2.LINE_AA, shift=4
                )
    img = cv2.addWeighted(layer, 0.6, img, 0.4, 0)
    if chosen is not None:
        g = grasps[chosen]
        for pad in _pad_corners(g, px_per_m, finger_width_m, pad_px):
            cv2.fillPoly(img, [np.round(pad * 16).astype(np.int32)], WINNER_BGR, cv2.LINE_AA, shift=4)
        centre = (int(round((g.u + 0.5) * SCALE - 0.5)), int(round((g.v + 0.5) * SCALE - 0.5)))
        cv2.circle(img, centre, 4, WINNER_BGR, -1, cv2.LINE_AA)
    return np.vstack([img, caption_band(list(lines), img.shape[1])])


__all__ = ["draw_seam"]
