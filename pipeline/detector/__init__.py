"""The paper's grasp detector: image in, grasp pixel centre and angle out. Pure numpy/OpenCV.

Usage::

    from pipeline.detector import detect
    grasp = detect(gray_image, settings.detector)            # fast implementation
    grasp = detect(gray_image, settings.detector, "reference")

Steps 2-3 are in :mod:`.binarize`, 4-5 in :mod:`.rotation`, 6-12 in :mod:`.reference` (literal) and
:mod:`.fast` (vectorised), the conditionals and 15-17 in :mod:`.criteria`; this module runs them
and packs a :class:`GraspPx`. Around it: :mod:`.overlay` (step 19's drawing), :mod:`.sweep` (the
paper's rotation-step study, ``pickdemo sweep``), :mod:`.synthetic` (images with known answers),
the seam for other detectors (:mod:`.seam`) and two baselines (:mod:`.baselines`). Its benchmarks
are in ``tools/`` (``python -m tools.detector_benchmark``, ``tools.step10_study``).

Takes a gray image and ``DetectorSettings``; returns a :class:`GraspPx`. Imports nothing of the
pipeline but :mod:`pipeline.settings`, :mod:`pipeline.frames` and :mod:`pipeline.errors`.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..settings import DetectorSettings
from . import fast, reference
from .binarize import Binarized, binarize, binarize_with, load_image, to_gray
from .criteria import Candidates, Selection, centroid_uv, select, thresholds
from .rotation import Canvas

IMPLEMENTATIONS: dict[str, Callable[[np.ndarray, DetectorSettings], Candidates]] = {
    "fast": fast.find_candidates,
    "reference": reference.find_candidates,
}

NO_GRIP_ZONE = "no grip zone"  # steps 13-14
NO_BACKGROUND = "no background: the object fills the whole image"  # step 3 calls every input pixel object


@dataclass(frozen=True)
class GraspPx:
    """A grasp in pixels: the detector's output (steps 17-19).

    Attributes:
        found: False when no cut passed steps 8-11 (steps 13-14: "no grip zone").
        reason: why nothing was found (None when found).
        u, v: grasp centre (the paper's Xc, Yc) in input-image pixels; None if not found.
        u_work, v_work: the same point in work-frame pixels.
        angle_deg: the paper's Ang in [0, 180), degrees CCW as displayed: direction of the section
            between the jaws; the jaws close along the perpendicular.
        inc_deg: inclination of the section inside the box (step 10), degrees.
        criterion: "largest_area" (step 15) or "best_fit" (step 16) won step 17.
        n_candidates: number of possible grasps stored by step 12 (the paper's n).
        centroid_uv, centroid_uv_work: object centroid in input and work pixels (None if empty).
        distance_px: grasp centre to centroid, work-frame pixels (the paper's "distance").
        section_uv_work, section_uv (properties): the grasp centre moved along the closing axis onto
            the middle of the object section inside the winning box (work and input pixels). The
            paper's box centre can sit anywhere in the free gap between the tips; a robot closing
            symmetric jaws wants the section centred (see :func:`section_centre`).
        distance_largest_area_px, distance_best_fit_px: the same for the two contenders.
        A, B: box size in work pixels (rows along the closing axis, columns along the section).
        grade_deg, stride: rotation step and box displacement used.
        time_s: wall time of steps 2-17, seconds.
        impl: "fast" or "reference".
        candidates: every stored possible grasp, scan order.
        winner: index of the chosen candidate, or None.
        binarized: the binarized work image (for drawing).
    """

    found: bool
    reason: str | None
    u: float | None
    v: float | None
    u_work: float | None
    v_work: float | None
    angle_deg: float | None
    inc_deg: float | None
    criterion: str | None
    n_candidates: int
    centroid_uv: tuple[float, float] | None
    centroid_uv_work: tuple[float, float] | None
    distance_px: float | None
    distance_largest_area_px: float | None
    distance_best_fit_px: float | None
    A: int
    B: int
    grade_deg: float
    stride: int
    time_s: float
    impl: str
    candidates: Candidates = field(repr=False)
    winner: int | None = None
    binarized: Binarized | None = field(default=None, repr=False, compare=False)
    params: DetectorSettings | None = field(default=None, repr=False, compare=False)

    @functools.cached_property
    def section_uv_work(self) -> tuple[float, float] | None:
        """The section-centred grasp point, work pixels (computed on first use: not part of the
        paper's steps, so not in ``time_s``); None when nothing was found."""
        if not self.found or self.winner is None or self.binarized is None or self.params is None:
            return None
        u, v = section_centre(self.binarized.im_hb, self.candidates, self.winner, self.params)
        return float(u), float(v)

    @property
    def u_section_work(self) -> float | None:
        return None if self.section_uv_work is None else self.section_uv_work[0]

    @property
    def v_section_work(self) -> float | None:
        return None if self.section_uv_work is None else self.section_uv_work[1]

    @property
    def section_uv(self) -> tuple[float, float] | None:
        """The section-centred grasp point in input-image pixels."""
        if self.section_uv_work is None or self.binarized is None:
            return None
        u, v = self.binarized.frame.to_input(np.array(self.section_uv_work))
        return float(u), float(v)

    def to_json(self, params: dict[str, Any] | None = None) -> dict[str, Any]:
        """The ``detect --json`` object."""
        out: dict[str, Any] = {
            "found": self.found,
            "reason": self.reason,
            "u": self.u,
            "v": self.v,
            "u_work": self.u_work,
            "v_work": self.v_work,
            "angle_deg": self.angle_deg,
            "inc_deg": self.inc_deg,
            "criterion": self.criterion,
            "n_candidates": self.n_candidates,
            "centroid_uv": list(self.centroid_uv) if self.centroid_uv else None,
            "centroid_uv_work": list(self.centroid_uv_work) if self.centroid_uv_work else None,
            "distance_px": self.distance_px,
            "u_section": self.section_uv[0] if self.section_uv else None,
            "v_section": self.section_uv[1] if self.section_uv else None,
            "u_section_work": self.u_section_work,
            "v_section_work": self.v_section_work,
            "distance_largest_area_px": self.distance_largest_area_px,
            "distance_best_fit_px": self.distance_best_fit_px,
            "A": self.A,
            "B": self.B,
            "grade": self.grade_deg,
            "stride": self.stride,
            "time_s": self.time_s,
            "impl": self.impl,
        }
        if self.binarized is not None and self.binarized.rule is not None:
            out["binarization"] = self.binarized.rule.to_json()
        if params is not None:
            out["params"] = params
        return out


def detect(image: np.ndarray, p: DetectorSettings, impl: str = "fast") -> GraspPx:
    """Run steps 2-17 on an image.

    Args:
        image: (H, W) gray in [0, 1] (as from :func:`load_image`), or a uint8/uint16/float gray, BGR
            or BGRA array. Any size; it is padded to square and resized to ``p.work_size``.
        p: detector settings.
        impl: "fast" (default) or "reference"; both give the same result.
    """
    if impl not in IMPLEMENTATIONS:
        raise ValueError(f"unknown detector implementation {impl!r} (use fast or reference)")
    t0 = time.perf_counter()
    b = binarize_with(to_gray(image), p)
    if not b.has_background:  # nothing to separate the object from (fixed: the paper needs a white background)
        return _pack(b, Candidates.empty(), None, None, p, impl, time.perf_counter() - t0, NO_BACKGROUND)
    candidates = IMPLEMENTATIONS[impl](b.im_hb, p)
    centroid = centroid_uv(b.im_hb)
    sel: Selection | None = None
    if len(candidates) and centroid is not None:
        sel = select(candidates, centroid, p.top_k_area)
    elapsed = time.perf_counter() - t0
    return _pack(b, candidates, centroid, sel, p, impl, elapsed)


def _sample_rotated(
    im_hb: np.ndarray, canvas: Canvas, angle: float, row0: int, col0: int, h: int, w: int
) -> np.ndarray:
    """Canvas rows ``row0:row0+h``, columns ``col0:col0+w`` of imHB rotated by ``angle``, sampled
    by nearest neighbour straight from the work image (within rounding ties of the warped canvas)."""
    rr, cc = np.mgrid[row0 : row0 + h, col0 : col0 + w]
    uv = np.rint(canvas.to_work(np.stack([cc, rr], axis=-1).astype(float), angle)).astype(np.intp)
    u, v = uv[..., 0], uv[..., 1]
    n = im_hb.shape[0]
    inside = (u >= 0) & (u < n) & (v >= 0) & (v < n)
    return np.where(inside, im_hb[np.clip(v, 0, n - 1), np.clip(u, 0, n - 1)], 0).astype(np.uint8)


def section_centre(im_hb: np.ndarray, c: Candidates, i: int, p: DetectorSettings) -> np.ndarray:
    """Work-frame (u, v) of candidate i's box, moved along the closing axis (the box's rows) by the
    whole number of rows that centres the object pixels of its cut between the tips.

    The moved box must still pass steps 8 and 11 (free first/last rows, free space under the tips)
    and hold the same section (same S2); otherwise the paper's box centre is returned unchanged.
    A refinement for the robot, outside the paper: the pixels are sampled directly (not from the
    shared rotation plan), which can differ from the plan's canvas only at rounding ties.
    """
    angle = float(c.angle_deg[i])
    canvas = Canvas(im_hb.shape[0])
    A, B = p.A, p.B
    row, col = int(c.row[i]), int(c.col[i])
    top = max(0, row - A)
    strip = _sample_rotated(im_hb, canvas, angle, top, col, min(canvas.side, row + 2 * A) - top, B)
    rows = np.nonzero(strip[row - top : row - top + A])[0]
    shift = int(round((rows.min() + rows.max()) / 2.0 - (A - 1) / 2.0)) if rows.size else 0
    r2 = row + shift - top
    limits = thresholds(p)
    fp = limits.tip_rows
    if shift and 0 <= r2 and r2 + A <= strip.shape[0]:
        cut = strip[r2 : r2 + A]
        s3 = 2 * fp * B - int(cut[:fp].sum()) - int(cut[A - fp :].sum())
        same_section = int(cut.sum()) == int(strip[row - top : row - top + A].sum())
        if cut[0].sum() == 0 and cut[A - 1].sum() == 0 and s3 >= limits.s3_min and same_section:
            return canvas.to_work(np.array([col + (B - 1) / 2.0, row + shift + (A - 1) / 2.0]), angle)
    return c.uv_work[i].copy()


def _pack(
    b: Binarized,
    candidates: Candidates,
    centroid: tuple[float, float] | None,
    sel: Selection | None,
    p: DetectorSettings,
    impl: str,
    elapsed: float,
    reason: str = NO_GRIP_ZONE,
) -> GraspPx:
    centroid_in = tuple(float(x) for x in b.frame.to_input(np.array(centroid))) if centroid else None
    common: dict[str, Any] = dict(
        n_candidates=len(candidates),
        centroid_uv=centroid_in,
        centroid_uv_work=centroid,
        A=p.A,
        B=p.B,
        grade_deg=p.grade_deg,
        stride=p.stride,
        time_s=elapsed,
        impl=impl,
        candidates=candidates,
        binarized=b,
        params=p,
    )
    if sel is None:
        return GraspPx(
            found=False,
            reason=reason,
            u=None,
            v=None,
            u_work=None,
            v_work=None,
            angle_deg=None,
            inc_deg=None,
            criterion=None,
            distance_px=None,
            distance_largest_area_px=None,
            distance_best_fit_px=None,
            winner=None,
            **common,
        )
    i = sel.winner
    u_work, v_work = (float(x) for x in candidates.uv_work[i])
    u_in, v_in = (float(x) for x in b.frame.to_input(candidates.uv_work[i]))
    return GraspPx(
        found=True,
        reason=None,
        u=u_in,
        v=v_in,
        u_work=u_work,
        v_work=v_work,
        angle_deg=float(candidates.angle_deg[i]),
        inc_deg=candidates.inc_deg(i),
        criterion=sel.criterion,
        distance_px=min(sel.distance_largest_area_px, sel.distance_best_fit_px),
        distance_largest_area_px=sel.distance_largest_area_px,
        distance_best_fit_px=sel.distance_best_fit_px,
        winner=sel.winner,
        **common,
    )


__all__ = [
    "GraspPx",
    "Candidates",
    "detect",
    "load_image",
    "binarize",
    "binarize_with",
    "IMPLEMENTATIONS",
    "NO_GRIP_ZONE",
    "NO_BACKGROUND",
]
