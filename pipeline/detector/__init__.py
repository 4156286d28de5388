"""The paper's grasp detector: image in, grasp pixel centre and angle out. Pure numpy/OpenCV.

Usage::

    from pipeline.detector import detect
    grasp = detect(gray_image, settings.detector)            # fast implementation
    grasp = detect(gray_image, settings.detector, "reference")

Steps 2-3 are in :mod:`.binarize`, 4-5 in :mod:`.rotation`, 6-12 in :mod:`.reference` (literal) and
:mod:`.fast` (vectorised), the conditionals and 15-17 in :mod:`.criteria`; this module runs them
and packs a :class:`GraspPx`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..settings import DetectorSettings
from . import fast, reference
from .binarize import Binarized, binarize, load_image, to_gray
from .criteria import Candidates, Selection, centroid_uv, select, thresholds
from .rotation import Canvas, plan_rotations

IMPLEMENTATIONS: dict[str, Callable[[np.ndarray, DetectorSettings], Candidates]] = {
    "fast": fast.find_candidates,
    "reference": reference.find_candidates,
}

NO_GRIP_ZONE = "no grip zone"  # steps 13-14
NO_BACKGROUND = "no background: the object fills the whole image"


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
        u_section, v_section, u_section_work, v_section_work: the grasp centre moved along the
            closing axis onto the middle of the object section inside the winning box (input and
            work pixels). The paper's box centre can sit anywhere in the free gap between the tips;
            a robot closing symmetric jaws wants the section centred (see :func:`section_centre`).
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
    u_section: float | None
    v_section: float | None
    u_section_work: float | None
    v_section_work: float | None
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

    def to_json(self, params: dict[str, Any] | None = None) -> dict[str, Any]:
        """The ``detect --json`` object (keys of DESIGN.md)."""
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
            "u_section": self.u_section,
            "v_section": self.v_section,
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
    gray = to_gray(image)
    b = binarize(gray, p.work_size, p.threshold)
    if not (gray > p.threshold).any():  # nothing to separate the object from: the paper needs a white background
        return _pack(b, Candidates.empty(), None, None, p, impl, time.perf_counter() - t0, NO_BACKGROUND)
    candidates = IMPLEMENTATIONS[impl](b.im_hb, p)
    centroid = centroid_uv(b.im_hb)
    sel: Selection | None = None
    if len(candidates) and centroid is not None:
        sel = select(candidates, centroid, p.top_k_area)
    elapsed = time.perf_counter() - t0
    return _pack(b, candidates, centroid, sel, p, impl, elapsed)


def section_centre(im_hb: np.ndarray, c: Candidates, i: int, p: DetectorSettings) -> np.ndarray:
    """Work-frame (u, v) of candidate i's box, moved along the closing axis (the box's rows) by the
    whole number of rows that centres the object pixels of its cut between the tips.

    The moved box must still pass steps 8 and 11 (free first/last rows, free space under the tips)
    and hold the same section (same S2); otherwise the paper's box centre is returned unchanged.
    """
    angle = float(c.angle_deg[i])
    canvas = Canvas(im_hb.shape[0])
    plan = plan_rotations(im_hb, canvas, (angle,), (p.A, p.B, p.stride))
    rot = plan.rotate_canvas(im_hb, 0)
    A, B = p.A, p.B
    row, col = int(c.row[i]), int(c.col[i])
    rows = np.nonzero(rot[row : row + A, col : col + B])[0]
    shift = int(round((rows.min() + rows.max()) / 2.0 - (A - 1) / 2.0)) if rows.size else 0
    r2 = row + shift
    limits = thresholds(p)
    fp = limits.tip_rows
    if shift and 0 <= r2 and r2 + A <= rot.shape[0]:
        cut = rot[r2 : r2 + A, col : col + B]
        s3 = 2 * fp * B - int(cut[:fp].sum()) - int(cut[A - fp :].sum())
        if cut[0].sum() == 0 and cut[A - 1].sum() == 0 and s3 >= limits.s3_min and int(cut.sum()) == int(c.s2[i]):
            row = r2
    return canvas.to_work(np.array([col + (B - 1) / 2.0, row + (A - 1) / 2.0]), angle)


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
    common = dict(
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
    )
    if sel is None:
        return GraspPx(
            found=False, reason=reason, u=None, v=None, u_work=None, v_work=None, angle_deg=None, inc_deg=None,
            criterion=None, distance_px=None, u_section=None, v_section=None, u_section_work=None,
            v_section_work=None, distance_largest_area_px=None,
            distance_best_fit_px=None, winner=None, **common,
        )
    i = sel.winner
    u_work, v_work = (float(x) for x in candidates.uv_work[i])
    u_in, v_in = (float(x) for x in b.frame.to_input(candidates.uv_work[i]))
    sec_work = section_centre(b.im_hb, candidates, i, p)
    u_sec, v_sec = (float(x) for x in b.frame.to_input(sec_work))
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
        u_section=u_sec,
        v_section=v_sec,
        u_section_work=float(sec_work[0]),
        v_section_work=float(sec_work[1]),
        distance_largest_area_px=sel.distance_largest_area_px,
        distance_best_fit_px=sel.distance_best_fit_px,
        winner=sel.winner,
        **common,
    )


__all__ = ["GraspPx", "Candidates", "detect", "load_image", "binarize", "IMPLEMENTATIONS", "NO_GRIP_ZONE", "NO_BACKGROUND"]
