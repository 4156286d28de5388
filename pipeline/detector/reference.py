"""The ``reference`` implementation of steps 4-14: the paper's Fig. 1, literally, one window at a time.

This is the specification in code. It is slow on purpose: every cut is trimmed from the whole
rotated canvas and tested by the conditionals of steps 8-11 in the paper's order. The ``fast``
implementation must return exactly the candidates this one returns.
"""

from __future__ import annotations

import numpy as np

from ..settings import DetectorSettings
from .criteria import Candidates, edge_inclinations, inclination_ok, measure_cuts, thresholds
from .rotation import Canvas, plan_rotations


def find_candidates(im_hb: np.ndarray, p: DetectorSettings) -> Candidates:
    """Steps 4-12 over every rotation; returns the stored possible grasps in scan order.

    Args:
        im_hb: (N, N) uint8 work image, 1 = object (imHB).
        p: detector settings (A, B, stride, Grade, Table 1).
    """
    canvas = Canvas(im_hb.shape[0])
    limits = thresholds(p)
    A, B, fp = p.A, p.B, limits.tip_rows
    plan = plan_rotations(im_hb, canvas, p.angles_deg, (A, B, p.stride))
    stored: list[tuple] = []
    edges = p.inclination == "edges"
    if plan is None:
        return Candidates.empty(p.inclination)  # nothing to grasp: steps 13-14 follow
    for k, angle in enumerate(plan.angles_deg):
        # Steps 4-5: rotate imHB (and with it imHN) by the current angle.
        im_hb_rot = plan.rotate_canvas(im_hb, k)
        im_hn_rot = 1 - im_hb_rot
        # Steps 6-7: move the box down, then right, cutting imcHB and imcHN.
        for col in canvas.window_starts(B, p.stride):
            for row in canvas.window_starts(A, p.stride):
                imc_hb = im_hb_rot[row : row + A, col : col + B]
                imc_hn = im_hn_rot[row : row + A, col : col + B]
                # Step 8 (Eq. 1): no object pixel under the tips' first and last rows.
                s1 = int(imc_hb[0, :].sum()) + int(imc_hb[A - 1, :].sum())
                if s1 != 0:
                    continue
                # Step 9 (Eq. 2-5): Min < S2 < Max.
                s2 = int(imc_hb.sum())
                if not (limits.s2_min < s2 < limits.s2_max):
                    continue
                # Step 10: inclination of the section no more than IncMax.
                m = measure_cuts(imc_hb[None])
                if edges:
                    e = edge_inclinations(imc_hb[None])
                    edge_inc = float(e.inc_deg[0])
                    if not e.ok(p.inc_max_deg)[0]:
                        continue
                else:
                    edge_inc = 0.0
                    if not inclination_ok(m, p.inc_max_deg)[0]:
                        continue
                # Step 11 (Eq. 6-8): free space for the tips, S3 >= Pw.
                s3 = int(imc_hn[:fp, :].sum()) + int(imc_hn[A - fp :, :].sum())
                if s3 < limits.s3_min:
                    continue
                # Step 12: store the possible grasp (box centre mapped back to the work frame).
                centre = np.array([col + (B - 1) / 2.0, row + (A - 1) / 2.0])
                uv = canvas.to_work(centre, angle)
                stored.append(
                    (
                        k,
                        angle,
                        row,
                        col,
                        s2,
                        m.mu20[0],
                        m.mu02[0],
                        m.mu11[0],
                        m.bbox_area[0],
                        uv,
                        m.rows_extent[0],
                        m.cols_extent[0],
                        edge_inc,
                    )
                )
    if not stored:
        return Candidates.empty(p.inclination)
    cols = list(zip(*stored, strict=False))
    return Candidates(
        rotation=np.array(cols[0], dtype=np.int64),
        angle_deg=np.array(cols[1], dtype=float),
        row=np.array(cols[2], dtype=np.int64),
        col=np.array(cols[3], dtype=np.int64),
        s2=np.array(cols[4], dtype=np.int64),
        mu20=np.array(cols[5], dtype=float),
        mu02=np.array(cols[6], dtype=float),
        mu11=np.array(cols[7], dtype=float),
        bbox_area=np.array(cols[8], dtype=np.int64),
        uv_work=np.array(cols[9], dtype=float).reshape(-1, 2),
        rows_extent=np.array(cols[10], dtype=np.int64),
        cols_extent=np.array(cols[11], dtype=np.int64),
        edge_inc_deg=np.array(cols[12], dtype=float),
        inclination=p.inclination,
    )
