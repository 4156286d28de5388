"""The ``fast`` implementation of steps 4-14: whole-array computation, same answers as ``reference``.

How it differs from the literal loop (and why the result is identical):

* Per rotation only the patch of box positions that reach the rotated object is evaluated (the
  :class:`~.rotation.RotationPlan` both implementations share); every other cut has S2 = 0 and
  fails step 9 (``Min < S2`` with ``Min >= 0``).
* One integral image of the patch per rotation gives S1 (Eq. 1), S2 (Eq. 2) and S3 (Eq. 7) for every
  box position at once: with ``Q[d]`` = object pixels in the box's columns above row d, each is a
  difference of ``Q`` rows. S3 is ``2 fp B - (object pixels in the tip rows)`` because
  imHN = 1 - imHB everywhere on the canvas, padding included.
* Step 10 (moments) and step 16's bounding rectangle are computed only for cuts that survive steps
  8, 9 and 11, in one batch over all rotations, with the same :func:`~.criteria.measure_cuts` the
  reference applies to single cuts. Filtering by 8, 9, 11 before 10 yields the same set as the
  paper's order, and the scan order (rotation, column, row) is kept.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.lib.stride_tricks import as_strided

from ..settings import DetectorSettings
from .criteria import Candidates, inclination_ok, measure_cuts, thresholds
from .rotation import Canvas, plan_rotations


def find_candidates(im_hb: np.ndarray, p: DetectorSettings) -> Candidates:
    """Steps 4-12, vectorised; same contract and same output as ``reference.find_candidates``."""
    canvas = Canvas(im_hb.shape[0])
    limits = thresholds(p)
    A, B, s, fp = p.A, p.B, p.stride, limits.tip_rows
    plan = plan_rotations(im_hb, canvas, p.angles_deg, (A, B, s))
    if plan is None:
        return Candidates.empty()
    heights = plan.grid[:, 1] - plan.grid[:, 0]
    widths = plan.grid[:, 3] - plan.grid[:, 2]
    active = np.flatnonzero((heights >= A) & (widths >= B))
    if active.size == 0:
        return Candidates.empty()

    # Every rotation's grid region, top-left aligned in one zero-padded stack.
    H, W = int(heights[active].max()), int(widths[active].max())
    nt, nl = (H - A) // s + 1, (W - B) // s + 1  # box positions down and across
    row_end, col_end = s * (nt - 1) + 1, s * (nl - 1) + 1
    patches = np.zeros((active.size, H, W), dtype=np.uint8)
    Q = np.empty((active.size, H + 1, nl), dtype=np.int32)  # object pixels in a box's columns above row d
    for j, k in enumerate(active.tolist()):
        plan.rotate_into_grid(im_hb, k, patches[j])
        ii = cv2.integral(patches[j], sdepth=cv2.CV_32S)
        np.subtract(ii[:, B : B + col_end : s], ii[:, 0:col_end:s], out=Q[j])

    def q(d: int) -> np.ndarray:
        return Q[:, d : d + row_end : s]  # (rotations, nt, nl): box rows [0, d)

    q0, qA = q(0), q(A)
    s2 = qA - q0  # Eq. 2
    ok = (s2 > limits.s2_min) & (s2 < limits.s2_max)  # step 9
    ok &= (q(1) - q0 + qA - q(A - 1)) == 0  # step 8, Eq. 1
    tips = q(fp) - q0 + qA - q(A - fp)
    ok &= (2 * fp * B - tips) >= limits.s3_min  # step 11, Eq. 7-8 (S3 = tip area - object pixels)
    jj, li, ti = np.nonzero(ok.transpose(0, 2, 1))  # scan order: rotation, column, row
    if jj.size == 0:
        return Candidates.empty()

    st_k, st_r, st_c = patches.strides
    windows = as_strided(
        patches, shape=(active.size, nt, nl, A, B), strides=(st_k, st_r * s, st_c * s, st_r, st_c), writeable=False
    )
    m = measure_cuts(windows[jj, ti, li])
    keep = np.flatnonzero(inclination_ok(m, p.inc_max_deg))  # step 10
    jj, ti, li = jj[keep], ti[keep], li[keep]
    rot = active[jj]
    row = plan.grid[rot, 0] + ti * s
    col = plan.grid[rot, 2] + li * s
    angle = np.asarray(plan.angles_deg, dtype=float)[rot]
    centres = np.stack([col + (B - 1) / 2.0, row + (A - 1) / 2.0], axis=1)
    return Candidates(
        rotation=rot,
        angle_deg=angle,
        row=row,
        col=col,
        s2=s2[jj, ti, li],
        mu20=m.mu20[keep],
        mu02=m.mu02[keep],
        mu11=m.mu11[keep],
        bbox_area=m.bbox_area[keep],
        uv_work=canvas.to_work(centres, angle),
    )
