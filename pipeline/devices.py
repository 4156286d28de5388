"""Published figures of the camera devices the cell models: the colour stream of each preset.

A device preset (``scene.camera.sensor``: ``d415``, ``d435``) fixes the colour camera's pixels:
its native resolution and field of view, hence its focal length in pixels. The cell does not take
the whole stream: it takes the centred *region of interest* that spans the rig's ``fov_deg`` (the
pick area, 0.45 m of table at the default; the whole 69 deg stream would also see the bin and the
place marker), at the stream's pixel density. The depth side of each preset is
:data:`pipeline.sim.stereo.PRESETS`.

Units: pixels and degrees. The focal length assumes square pixels, from the horizontal field of
view (the datasheets round both angles to whole degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["COLOUR_STREAMS", "ColourStream"]


@dataclass(frozen=True)
class ColourStream:
    """A camera's colour stream at the resolution the cell uses.

    Attributes:
        width_px: image width, pixels.
        height_px: image height, pixels.
        hfov_deg: horizontal field of view, degrees.
        vfov_deg: vertical field of view, degrees (as published; the focal length uses ``hfov_deg``).
    """

    width_px: int
    height_px: int
    hfov_deg: float
    vfov_deg: float

    @property
    def focal_px(self) -> float:
        """Focal length, pixels: ``(width_px / 2) / tan(hfov_deg / 2)``."""
        return (self.width_px / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    def max_fov_deg(self, aspect: float) -> float:
        """Widest vertical field of view a centred region of ``aspect`` (width / height) can span, deg."""
        half_h = min(self.height_px / 2.0, self.width_px / 2.0 / aspect)
        return math.degrees(2.0 * math.atan(half_h / self.focal_px))

    def region_px(self, fov_deg: float, aspect: float) -> tuple[int, int]:
        """``(width, height)`` in pixels of the centred region spanning ``fov_deg`` vertically.

        Raises:
            ValueError: when the region would not fit in the stream.
        """
        widest = self.max_fov_deg(aspect)
        if fov_deg > widest + 1e-9:
            raise ValueError(
                f"fov_deg = {fov_deg:g}: wider than the {self.width_px} x {self.height_px} colour stream's region "
                f"of interest can be at this aspect (at most {widest:.1f} deg)"
            )
        height = round(2.0 * self.focal_px * math.tan(math.radians(fov_deg) / 2.0))
        width = round(height * aspect)
        return min(width, self.width_px), min(height, self.height_px)


COLOUR_STREAMS: dict[str, ColourStream] = {
    # Both datasheets (Intel RealSense D400 series) list the same RGB module (OmniVision OV2740):
    # 1920 x 1080 full, 1280 x 720 used here, field of view 69 x 42 deg.
    "d415": ColourStream(width_px=1280, height_px=720, hfov_deg=69.0, vfov_deg=42.0),
    "d435": ColourStream(width_px=1280, height_px=720, hfov_deg=69.0, vfov_deg=42.0),
}
"""Colour stream of each device preset (``scene.camera.sensor``)."""
