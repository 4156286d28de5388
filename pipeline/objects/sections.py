"""Where a parallel gripper can close on a profile: finger-wide sections and their widths.

A *section* is the part of the profile inside a strip as wide as a finger pad, running along the
closing direction. The gripper can hold it when the section's extent along the closing direction
is at most the gripper's opening and the object fills the strip across the pad's whole width. The
width covers everything of the object inside the strip, so pads placed just beyond it, still inside
the opening, touch nothing: there is free space beside the section for the fingers.
All in the object frame, metres; angles in radians, counter-clockwise from the object's x axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely import affinity
from shapely.geometry import Polygon, box


@dataclass(frozen=True)
class Section:
    """One finger-wide section of a profile.

    Attributes:
        closing_rad: direction the jaws close along, object frame, radians.
        center_m: (2,) middle of the section, object frame, metres.
        width_m: extent along the closing direction: the opening it needs, metres.
    """

    closing_rad: float
    center_m: tuple[float, float]
    width_m: float

    @property
    def offset_m(self) -> float:
        """Distance of the section's middle from the centroid (the object-frame origin), metres."""
        return math.hypot(*self.center_m)


def sections(
    profile: Polygon, finger_width_m: float, step_deg: float, stride_m: float, pad_fill: float
) -> list[Section]:
    """Every full-pad section of ``profile`` over closing directions in [0, pi).

    Args:
        step_deg: angular step between the closing directions tried, degrees.
        stride_m: spacing of the finger-wide strips along the section direction, metres.
        pad_fill: share of the pad width the object must fill for a section to count.
    """
    out: list[Section] = []
    half = finger_width_m / 2
    for k in range(round(180.0 / step_deg)):
        phi = math.radians(k * step_deg)
        # Rotate so the closing direction is +y and the strips run along y.
        rot = affinity.rotate(profile, math.pi / 2 - phi, origin=(0, 0), use_radians=True)
        x0, y0, x1, y1 = rot.bounds
        for x in np.arange(x0 + half, x1 - half + 1e-12, stride_m):
            piece = rot.intersection(box(x - half, y0 - 1.0, x + half, y1 + 1.0))
            if piece.is_empty:
                continue
            px0, py0, px1, py1 = piece.bounds
            if px1 - px0 < pad_fill * finger_width_m:
                continue
            mx, my = float(x), (py0 + py1) / 2  # back to the object frame: rotate by phi - pi/2
            c, s = math.cos(phi - math.pi / 2), math.sin(phi - math.pi / 2)
            out.append(Section(closing_rad=phi, center_m=(c * mx - s * my, s * mx + c * my), width_m=float(py1 - py0)))
    return out


def graspable(
    profile: Polygon, opening_m: float, finger_width_m: float, step_deg: float, stride_m: float, pad_fill: float
) -> list[Section]:
    """Sections narrower than ``opening_m``, nearest to the centroid first (arguments as :func:`sections`)."""
    ok = [s for s in sections(profile, finger_width_m, step_deg, stride_m, pad_fill) if s.width_m <= opening_m]
    return sorted(ok, key=lambda s: s.offset_m)
