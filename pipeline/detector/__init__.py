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
from .criteria import Candidates, Selection, centroid_uv, select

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
            criterion=None, distance_px=None, distance_largest_area_px=None,
            distance_best_fit_px=None, winner=None, **common,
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


__all__ = ["GraspPx", "Candidates", "detect", "load_image", "binarize", "IMPLEMENTATIONS", "NO_GRIP_ZONE", "NO_BACKGROUND"]
