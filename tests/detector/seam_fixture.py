"""A detector importable as ``tests.detector.seam_fixture:centre`` (the module:callable spelling)."""

from __future__ import annotations

import numpy as np


def centre(rgb: np.ndarray, depth_m: np.ndarray, mask: np.ndarray) -> list[tuple[float, float, float, float, float]]:
    """The middle of the image, along +u, 5 cm open."""
    h, w = mask.shape
    return [((w - 1) / 2, (h - 1) / 2, 0.0, 0.05, 1.0)]
