"""A bench trial's picture: a small grasp overlay, carried from the worker to the driver.

The worker draws it (:func:`cycle_thumbnail`, :func:`clear_thumbnail`), encodes it as PNG and puts
it in the trial's report under :data:`OVERLAY_KEY` as base64 text (:func:`attach`), which any backend
can carry (pickled by forked workers, serialised by a cluster, even JSON). The driver pops it
(:func:`detach`) and writes ``trials/<key>.png`` beside ``trials/<key>.json``, so the trial file holds
no image bytes. A trial without a picture (it raised, its worker died) simply has no PNG.
"""

from __future__ import annotations

import base64
import binascii
from typing import Any, Final, TypeVar

import cv2
import numpy as np

from ...detector.overlay import draw_thumbnail
from ..trial_report import ClearTrialReport, PickTrialReport, TrialReport

OVERLAY_KEY: Final = "_overlay_png_base64"
"""Report key of the worker's picture (base64 PNG text), popped by the driver before writing the trial file."""

GAP_PX = 2
"""White columns between the views of a retried cycle's attempts (or a clearing scene's picks)."""

PNG_COMPRESSION = 1
"""zlib level of the thumbnails (1: fast; the pictures are small either way)."""


def _row(views: list[np.ndarray]) -> np.ndarray | None:
    """The views side by side, separated by white gaps (None when there are none)."""
    if not views:
        return None
    gap = np.full((views[0].shape[0], GAP_PX, 3), 255, dtype=np.uint8)
    parts: list[np.ndarray] = []
    for v in views:
        parts += [gap, v] if parts else [v]
    return np.hstack(parts)


def _square(bgr: np.ndarray, side_px: int) -> np.ndarray:
    """An image shrunk (area averaging) to ``side_px`` high, keeping its aspect ratio."""
    h, w = bgr.shape[:2]
    return cv2.resize(bgr, (max(1, round(w * side_px / h)), side_px), interpolation=cv2.INTER_AREA)


def cycle_thumbnail(result: Any, side_px: int) -> np.ndarray | None:
    """A pick cycle's picture (BGR, ``side_px`` high): each attempt's detection view side by side
    (:func:`~pipeline.detector.overlay.draw_thumbnail`; one for a cycle without retries); the camera
    image for an attempt that saw nothing to detect; None when there is neither."""
    views = []
    for a in result.attempts or []:
        if a.grasp_px is not None and a.grasp_px.binarized is not None:
            views.append(draw_thumbnail(a.grasp_px, side_px))
        elif a.frame is not None:
            views.append(_square(a.frame.bgr, side_px))
    if not views and result.frame is not None:
        views.append(_square(result.frame.bgr, side_px))
    return _row(views)


def clear_thumbnail(result: Any, side_px: int) -> np.ndarray | None:
    """A clearing scene's picture: every pick's detection on the scene, side by side, each the
    picture's image part (without its caption band) shrunk to ``side_px`` high."""
    views = []
    for p in result.picks:
        if p.picture is not None:
            square = p.picture[: p.picture.shape[1]]  # the detection view is square; the caption is below
            views.append(_square(square, side_px))
    return _row(views)


def encode_png(bgr: np.ndarray) -> bytes:
    """PNG bytes of a BGR uint8 image."""
    ok, buf = cv2.imencode(".png", bgr, [cv2.IMWRITE_PNG_COMPRESSION, PNG_COMPRESSION])
    if not ok:  # pragma: no cover - OpenCV encodes any uint8 BGR image as PNG
        raise ValueError("cannot encode the thumbnail as PNG")
    return buf.tobytes()


R = TypeVar("R", PickTrialReport, ClearTrialReport)


def attach(report: R, picture: np.ndarray | None) -> R:
    """``report`` with ``picture`` (if any) under :data:`OVERLAY_KEY` as base64 PNG text."""
    if picture is not None:
        report[OVERLAY_KEY] = base64.b64encode(encode_png(picture)).decode("ascii")
    return report


def detach(report: TrialReport) -> bytes | None:
    """Pop the picture from ``report``: its PNG bytes, or None (none attached, or not base64)."""
    text = report.pop(OVERLAY_KEY, None)
    if not isinstance(text, str):
        return None
    try:
        return base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError):
        return None


__all__ = ["OVERLAY_KEY", "attach", "clear_thumbnail", "cycle_thumbnail", "detach", "encode_png"]
