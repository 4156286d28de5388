"""A robot-side choice among the detector's candidates, beside the paper's steps 15-17.

The paper picks between two contenders (largest area with the least inclination, and the best
rectangular fit) by their distance to the centroid. A parallel gripper holding an object by one
section cares about other things, weighed here for *every* stored candidate (steps 8-12 passed):

* **Torque about the pads.** The jaws pin the object along the closing axis; what turns it out of
  the pads is its weight acting at a lever arm *along the section* (perpendicular to the closing
  axis) from the line through the two pads. ``offset_section`` is the centroid's distance from
  that line; ``offset_closing`` (along the closing axis) only loads one pad more and weighs less.
* **Contact length.** The section's extent under the pads (box columns with object pixels, of B):
  a longer contact resists that torque better. Each missing column costs like a pixel of lever.
* **Clearance.** Free space between the section and each tip (box rows), capped: a tolerance
  for position error. More clearance lowers the cost, and a candidate with less than
  ``min_clearance_m`` on a side is left out when a wider approach opening may still be tried.
* **Inclination.** |inc| from step 10, per degree.

``cost = offset_section + closing_weight * offset_closing + contact_weight * (B - contact)
- clearance_weight * min(clearance, clearance_cap) + inc_weight * |inc|``, all in work pixels (the
cap and the inclination weight are given in metres and converted with the work pixel's size).
The cheapest candidate wins; ties go to the earlier one in scan order. All pure numpy.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..detector import GraspPx
from ..detector.criteria import thresholds
from ..settings import GraspChoiceSettings

CRITERION = "robot"


def clearance_px(grasp: GraspPx) -> np.ndarray:
    """(n,) free rows between each candidate's object pixels and each tip (the smaller side), px."""
    c, params = grasp.candidates, grasp.params
    assert params is not None
    fp = thresholds(params).tip_rows
    return np.maximum(params.A - 2 * fp - c.rows_extent, 0) / 2.0


def candidate_costs(grasp: GraspPx, p: GraspChoiceSettings, m_per_px: float) -> np.ndarray:
    """(n,) cost of every stored candidate of ``grasp`` (work pixels; see the module notes)."""
    c = grasp.candidates
    params = grasp.params
    if params is None or grasp.centroid_uv_work is None:
        raise ValueError("the detector result carries no parameters or centroid")
    rad = np.radians(c.angle_deg)
    section = np.stack([np.cos(rad), -np.sin(rad)], axis=1)  # image direction of Ang (v down)
    closing = np.stack([np.sin(rad), np.cos(rad)], axis=1)
    d = c.uv_work - np.asarray(grasp.centroid_uv_work)
    off_section = np.abs((d * section).sum(axis=1))
    off_closing = np.abs((d * closing).sum(axis=1))
    missing = params.B - c.cols_extent
    clearance = clearance_px(grasp)
    cap = p.clearance_cap_m / m_per_px
    inc = np.abs(np.array([c.inc_deg(k) for k in range(len(c))]))  # step 10's own measure, one definition
    return (
        off_section
        + p.closing_weight * off_closing
        + p.contact_weight * missing
        - p.clearance_weight * np.minimum(clearance, cap)
        + (p.inc_weight_m_per_deg / m_per_px) * inc
    )


def choose(
    grasp: GraspPx,
    p: GraspChoiceSettings,
    m_per_px: float,
    need_clearance: bool = True,
    excluded: np.ndarray | None = None,
) -> GraspPx | None:
    """``grasp`` with its winner replaced by the cheapest candidate (criterion ``"robot"``).

    With ``need_clearance`` only candidates leaving at least ``min_clearance_m`` of free gap on
    each side of the object pixels between the tips compete (a tolerance for the jaws' position);
    None when there is none. ``excluded`` (n,) bool leaves those candidates out too (a retry's
    failed places); None when every candidate is. A result without candidates is returned
    unchanged. ``m_per_px``: size of a work pixel, metres.
    """
    if not grasp.found or len(grasp.candidates) == 0:
        return grasp
    cost = candidate_costs(grasp, p, m_per_px)
    if excluded is not None:
        cost = np.where(excluded, np.inf, cost)
        if not np.isfinite(cost).any():
            return None
    if need_clearance:
        cost = np.where(clearance_px(grasp) * m_per_px >= p.min_clearance_m, cost, np.inf)
        if not np.isfinite(cost).any():
            return None
    i = int(np.argmin(cost))
    c = grasp.candidates
    u_work, v_work = (float(x) for x in c.uv_work[i])
    u_in, v_in = (float(x) for x in grasp.binarized.frame.to_input(c.uv_work[i])) if grasp.binarized else (None, None)
    cu, cv = grasp.centroid_uv_work  # type: ignore[misc]
    return dataclasses.replace(
        grasp,
        u=u_in,
        v=v_in,
        u_work=u_work,
        v_work=v_work,
        angle_deg=float(c.angle_deg[i]),
        inc_deg=c.inc_deg(i),
        criterion=CRITERION,
        winner=i,
        distance_px=math.hypot(u_work - cu, v_work - cv),
    )


__all__ = ["candidate_costs", "clearance_px", "choose", "CRITERION"]
