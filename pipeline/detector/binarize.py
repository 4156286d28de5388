"""Steps 2-3 of the paper's Fig. 1: the work image and its two binarizations.

Step 2 resizes the image to the work size (220 x 220 by default). An input that is not square is
first padded with white background on its short side (centred), so the resize is uniform and
angles survive it; :class:`~pipeline.frames.WorkFrame` maps pixels between the two frames.

Step 3 converts to gray in [0, 1] and thresholds at 0.9: a pixel brighter than the threshold is
background. ``imHB`` is the object white (1) on black (0); ``imHN = 1 - imHB``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..errors import ImageError
from ..frames import WorkFrame


@dataclass(frozen=True)
class Binarized:
    """The binarized work image.

    Attributes:
        im_hb: (size, size) uint8, 1 = object, 0 = background (the paper's imHB).
        frame: maps work-frame pixels to the input image's pixels.
    """

    im_hb: np.ndarray
    frame: WorkFrame

    @property
    def im_hn(self) -> np.ndarray:
        """The paper's imHN: background white (1), object black (0)."""
        return 1 - self.im_hb


def load_image(path: str | Path) -> np.ndarray:
    """Read an image file as gray float32 in [0, 1], shape (H, W).

    Colour images are converted with the ITU-R 601 luma weights (OpenCV's BGR2GRAY); an alpha
    channel is composited over white. Raises :class:`ImageError` for a missing file, a file that
    is not an image, or an image without pixels.
    """
    p = Path(path)
    if not p.is_file():
        raise ImageError(f"image not found: {p}")
    if p.stat().st_size == 0:
        raise ImageError(f"image file is empty: {p}")
    data = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
    if data is None:
        raise ImageError(f"not a readable image: {p}")
    return to_gray(data, name=str(p))


def to_gray(image: np.ndarray, name: str = "image") -> np.ndarray:
    """Gray float32 (H, W) in [0, 1] from an 8/16-bit or float gray, BGR or BGRA array."""
    img = np.asarray(image)
    if img.size == 0 or img.ndim not in (2, 3) or img.shape[0] == 0 or img.shape[1] == 0:
        raise ImageError(f"{name} has no pixels")
    if img.dtype == np.uint8:
        f = img.astype(np.float32) / 255.0
    elif img.dtype == np.uint16:
        f = img.astype(np.float32) / 65535.0
    elif np.issubdtype(img.dtype, np.floating):
        f = np.clip(img.astype(np.float32), 0.0, 1.0)
    elif img.dtype == bool:
        f = img.astype(np.float32)
    else:
        raise ImageError(f"{name} has unsupported pixel type {img.dtype}")
    if f.ndim == 3:
        channels = f.shape[2]
        if channels == 4:
            alpha = f[:, :, 3:4]
            f = f[:, :, :3] * alpha + (1.0 - alpha)
        elif channels == 1:
            f = f[:, :, 0]
        elif channels != 3:
            raise ImageError(f"{name} has {channels} channels (expected 1, 3 or 4)")
        if f.ndim == 3:
            f = cv2.cvtColor(np.ascontiguousarray(f), cv2.COLOR_BGR2GRAY)
    return f


def binarize(gray: np.ndarray, work_size: int, threshold: float) -> Binarized:
    """Steps 2-3: pad to square with background, resize to ``work_size``, threshold.

    Args:
        gray: (H, W) float in [0, 1], as from :func:`load_image`.
        work_size: side of the work image in pixels.
        threshold: gray level above which a pixel is background.
    """
    gray = to_gray(gray)
    h, w = gray.shape
    frame = WorkFrame(width=w, height=h, size=work_size)
    side = frame.side
    if (h, w) != (side, side):
        square = np.ones((side, side), dtype=np.float32)
        square[frame.pad_v : frame.pad_v + h, frame.pad_u : frame.pad_u + w] = gray
        gray = square
    if side != work_size:
        interp = cv2.INTER_AREA if side > work_size else cv2.INTER_LINEAR
        gray = cv2.resize(gray, (work_size, work_size), interpolation=interp)
    im_hb = (gray <= threshold).astype(np.uint8)
    return Binarized(im_hb=im_hb, frame=frame)
