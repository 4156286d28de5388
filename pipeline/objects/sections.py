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

#: Angular step between tried closing directions, degrees.
SECTION_STEP_DEG = 5.0
#: Spacing of strips along the section direction, metres.
SECTION_STRIDE_M = 0.002
#: Share of the pad width the object must fill for a section to count.
PAD_FILL = 0.9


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


def sections(profile: Polygon, finger_width_m: float) -> list[Section]:
    """Every full-pad section of ``profile`` over closing directions in [0, pi)."""
    out: list[Section] = []
    half = finger_width_m / 2
    for k in range(round(180.0 / SECTION_STEP_DEG)):
        phi = math.radians(k * SECTION_STEP_DEG)
        # Rotate so the closing direction is +y and the strips run along y.
        rot = affinity.rotate(profile, math.pi / 2 - phi, origin=(0, 0), use_radians=True)
        x0, y0, x1, y1 = rot.bounds
        for x in np.arange(x0 + half, x1 - half + 1e-12, SECTION_STRIDE_M):
            piece = rot.intersection(box(x - half, y0 - 1.0, x + half, y1 + 1.0))
            if piece.is_empty:
                continue
            px0, py0, px1, py1 = piece.bounds
            if px1 - px0 < PAD_FILL * finger_width_m:
                continue
            mx, my = float(x), (py0 + py1) / 2  # back to the object frame: rotate by phi - pi/2
            c, s = math.cos(phi - math.pi / 2), math.sin(phi - math.pi / 2)
            out.append(Section(closing_rad=phi, center_m=(c * mx - s * my, s * mx + c * my), width_m=float(py1 - py0)))
    return out


def graspable(profile: Polygon, opening_m: float, finger_width_m: float) -> list[Section]:
    """Sections narrower than ``opening_m``, nearest to the centroid first."""
    ok = [s for s in sections(profile, finger_width_m) if s.width_m <= opening_m]
    return sorted(ok, key=lambda s: s.offset_m)
