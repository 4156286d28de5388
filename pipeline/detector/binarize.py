"""Steps 2-3 of the paper's Fig. 1: the work image and its two binarizations.

Step 2 resizes the image to the work size (220 x 220 by default). An input that is not square is
first padded with background on its short side (centred), so the resize is uniform and angles
survive it; :class:`~pipeline.frames.WorkFrame` maps pixels between the two frames. The padding is
white (1.0) for ``fixed`` and the median gray of the image border for ``otsu`` and ``border``.

Step 3 converts to gray in [0, 1] and decides, pixel by pixel, object or background. ``imHB`` is
the object white (1) on black (0); ``imHN = 1 - imHB``. Three rules (``detector.binarization``):

- ``fixed`` (default, the paper): a pixel brighter than ``detector.threshold`` (0.9) is background.
  Needs a white background.
- ``otsu``: Otsu's threshold ``t`` (``cv2.threshold`` with ``THRESH_OTSU``) on the gray work image
  quantised to 8 bits, the cut taken half a level above ``t`` (``(t + 0.5) / 255``). The darker
  class is the object, unless the image border says the background is dark (the border's median
  is in the darker class): then the lighter class is. Otsu always splits the histogram in two, so
  an image without an object, or a strongly textured background, gives a meaningless mask.
- ``border``: a background model from the image border, the outermost ``detector.border_px`` rows
  and columns of the input image: its median gray ``m`` and robust spread ``s`` (the median
  absolute deviation from ``m``, times :data:`MAD_TO_SIGMA`, the standard deviation of Gaussian
  noise). A pixel is object when ``|gray - m| > max(detector.border_floor, detector.border_k * s)``:
  objects darker or lighter than any uniform or finely textured background, as long as the object
  covers less than half of the border. With a white border and the default floor 0.1 it is the
  paper's rule at 0.9.

Whatever the rule, steps 4-19 read only imHB, so the implementations still agree. The rule fitted
to an image is kept as :class:`Rule` (for reports and the overlay). "No background" (the
detector's own failure reason) means the rule calls every pixel of the input image object.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from ..errors import ImageError
from ..frames import WorkFrame
from .image_file import check_image_size, read_image_bytes

if TYPE_CHECKING:
    from ..settings import DetectorSettings

FIXED, OTSU, BORDER = "fixed", "otsu", "border"
"""The step-3 rules (``detector.binarization``)."""

WHITE = 1.0
"""Gray level of the paper's background, and of the ``fixed`` rule's padding."""

MAD_TO_SIGMA = 1.4826
"""Median absolute deviation -> standard deviation for Gaussian noise (the ``border`` spread)."""

GRAY_LEVELS = 255
"""Otsu's threshold is taken on the work image quantised to 0..255."""


@dataclass(frozen=True)
class BorderModel:
    """How the image border is read (``otsu`` and ``border`` rules).

    Attributes:
        width_px: rows and columns of the input image's edge taken as background samples, input px.
        k: ``border``: object when the gray differs from the median by more than k spreads ...
        floor: ... or by more than this gray difference (0-1), whichever is larger.
    """

    width_px: int
    k: float
    floor: float

    def samples(self, gray: np.ndarray) -> np.ndarray:
        """(N,) gray levels of the outermost ``width_px`` rows and columns of (H, W) ``gray``
        (each pixel once; the width is clipped to half the shorter side)."""
        h, w = gray.shape
        n = max(1, min(self.width_px, (min(h, w) + 1) // 2))
        ring = np.ones(gray.shape, dtype=bool)
        ring[n : h - n, n : w - n] = False
        return gray[ring]

    def statistics(self, gray: np.ndarray) -> tuple[float, float]:
        """(median, spread) of the border's gray levels: spread = MAD x :data:`MAD_TO_SIGMA`."""
        g = self.samples(gray).astype(np.float64)
        median = float(np.median(g))
        return median, float(np.median(np.abs(g - median))) * MAD_TO_SIGMA


@dataclass(frozen=True)
class Rule:
    """A step-3 rule fitted to one image: which gray levels (0-1) are object.

    Attributes:
        mode: ``fixed``, ``otsu`` or ``border``.
        level: fixed, otsu: the threshold; border: the background's median gray.
        tolerance: border: the largest ``|gray - level|`` that is background (0 otherwise).
        spread: border: the background's robust spread (0 otherwise).
        dark_background: otsu: the background is the lighter class (False) or the darker (True).
    """

    mode: str
    level: float
    tolerance: float = 0.0
    spread: float = 0.0
    dark_background: bool = False

    def is_object(self, gray: np.ndarray) -> np.ndarray:
        """Boolean mask of the same shape as ``gray``: True where a pixel is object."""
        if self.mode == BORDER:
            return np.abs(gray - self.level) > self.tolerance
        if self.dark_background:
            return gray > self.level
        return gray <= self.level

    def to_json(self) -> dict[str, Any]:
        """The rule as reported by ``detect --json`` (key ``binarization``)."""
        out: dict[str, Any] = {"mode": self.mode, "level": self.level}
        if self.mode == BORDER:
            out |= {"tolerance": self.tolerance, "spread": self.spread}
        if self.mode == OTSU:
            out["dark_background"] = self.dark_background
        return out

    def describe(self) -> str:
        """One short line, e.g. ``binarize=otsu (0.502)``, for captions."""
        if self.mode == BORDER:
            return f"binarize=border ({self.level:.3f} +- {self.tolerance:.3f})"
        dark = ", dark background" if self.dark_background else ""
        return f"binarize={self.mode} ({self.level:.3g}{dark})"


@dataclass(frozen=True)
class Binarized:
    """The binarized work image.

    Attributes:
        im_hb: (size, size) uint8, 1 = object, 0 = background (the paper's imHB).
        frame: maps work-frame pixels to the input image's pixels.
        rule: the step-3 rule fitted to the image.
        has_background: False when the rule calls every input pixel object ("no background").
    """

    im_hb: np.ndarray
    frame: WorkFrame
    rule: Rule | None = None
    has_background: bool = True

    @property
    def im_hn(self) -> np.ndarray:
        """The paper's imHN: background white (1), object black (0)."""
        return 1 - self.im_hb


def load_image(path: str | Path, max_pixels: int | None = None, max_mb: float | None = None) -> np.ndarray:
    """Read an image file as gray float32 in [0, 1], shape (H, W).

    Colour images are converted with the ITU-R 601 luma weights (OpenCV's BGR2GRAY); an alpha
    channel is composited over white. The file is checked before OpenCV decodes it
    (:mod:`.image_file`): a regular file of at most ``max_mb`` MB whose header declares at most
    ``max_pixels`` pixels (``detector.image_max_mb``, ``image_max_pixels``; None: no cap). Raises
    :class:`ImageError` for a missing file, a file that is not an image, an image without pixels
    or over a cap.
    """
    if not str(path).strip():
        raise ImageError("empty image path")
    p = Path(path)
    data = read_image_bytes(p, max_mb)
    check_image_size(data, str(p), max_pixels)
    try:
        decoded = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    except cv2.error:
        decoded = None
    if decoded is None:
        raise ImageError(f"not a readable image: {p}")
    return to_gray(decoded, name=str(p))


def to_gray(image: np.ndarray, name: str = "image") -> np.ndarray:
    """Gray float32 (H, W) in [0, 1] from an 8/16-bit or float gray, BGR or BGRA array."""
    img = np.asarray(image)
    if img.size == 0 or img.ndim not in (2, 3) or img.shape[0] == 0 or img.shape[1] == 0:
        raise ImageError(f"{name} has no pixels")
    f: np.ndarray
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


def work_image(gray: np.ndarray, work_size: int, pad_value: float = WHITE) -> tuple[np.ndarray, WorkFrame]:
    """Step 2: (H, W) gray -> (work_size, work_size) float32 gray and its :class:`WorkFrame`.

    A non-square input is centred on a square of ``pad_value`` (the background), then resized
    (area averaging when shrinking, bilinear when enlarging).
    """
    h, w = gray.shape
    frame = WorkFrame(width=w, height=h, size=work_size)
    side = frame.side
    if (h, w) != (side, side):
        square = np.full((side, side), pad_value, dtype=np.float32)
        square[frame.pad_v : frame.pad_v + h, frame.pad_u : frame.pad_u + w] = gray
        gray = square
    if side != work_size:
        interp = cv2.INTER_AREA if side > work_size else cv2.INTER_LINEAR
        gray = cv2.resize(gray, (work_size, work_size), interpolation=interp)
    return gray, frame


def otsu_rule(work: np.ndarray, background: float) -> Rule:
    """Otsu's threshold on the (n, n) gray work image; the class holding the gray level
    ``background`` (the border's median) is the background."""
    levels = np.rint(np.clip(work, 0.0, 1.0) * GRAY_LEVELS).astype(np.uint8)
    t, _ = cv2.threshold(levels, 0, GRAY_LEVELS, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    level = (float(t) + 0.5) / GRAY_LEVELS
    return Rule(OTSU, level, dark_background=background <= level)


def border_rule(median: float, spread: float, border: BorderModel) -> Rule:
    """The ``border`` rule: object when ``|gray - median| > max(floor, k * spread)``."""
    return Rule(BORDER, median, tolerance=max(border.floor, border.k * spread), spread=spread)


def binarize(
    gray: np.ndarray, work_size: int, threshold: float, mode: str = FIXED, border: BorderModel | None = None
) -> Binarized:
    """Steps 2-3: pad to square with background, resize to ``work_size``, binarize.

    Args:
        gray: (H, W) float in [0, 1], as from :func:`load_image` (or any array :func:`to_gray` takes).
        work_size: side of the work image in pixels.
        threshold: ``fixed``: gray level above which a pixel is background.
        mode: ``fixed``, ``otsu`` or ``border`` (see the module docstring).
        border: how the image border is read; required for ``otsu`` and ``border``.
    """
    gray = to_gray(gray)
    if mode == FIXED:
        work, frame = work_image(gray, work_size)
        rule = Rule(FIXED, float(threshold))
    elif mode in (OTSU, BORDER):
        if border is None:
            raise ValueError(f"binarization {mode!r} needs a BorderModel")
        median, spread = border.statistics(gray)
        work, frame = work_image(gray, work_size, pad_value=median)
        rule = otsu_rule(work, median) if mode == OTSU else border_rule(median, spread, border)
    else:
        raise ValueError(f"unknown binarization {mode!r} (use {FIXED}, {OTSU} or {BORDER})")
    im_hb = rule.is_object(work).astype(np.uint8)
    return Binarized(im_hb=im_hb, frame=frame, rule=rule, has_background=not bool(rule.is_object(gray).all()))


def binarize_with(gray: np.ndarray, p: DetectorSettings) -> Binarized:
    """Steps 2-3 with the detector settings' work size and rule (``binarization``, ``threshold``,
    ``border_px``, ``border_k``, ``border_floor``)."""
    border = BorderModel(width_px=p.border_px, k=p.border_k, floor=p.border_floor)
    return binarize(gray, p.work_size, p.threshold, p.binarization, border)
