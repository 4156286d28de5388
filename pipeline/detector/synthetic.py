"""Synthetic white-background images with known answers, for tests, benchmarks and examples.

Every function returns a uint8 gray image (H, W): 255 background, 0 object. Angles are degrees
counter-clockwise as displayed (see :mod:`pipeline.frames`), lengths are pixels.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

# The synthetic images' gray levels (uint8): a white object on a black table, as the paper's photos
WHITE = 255
BLACK = 0


def blank(size: int = 220) -> np.ndarray:
    """An empty white image (size, size)."""
    return np.full((size, size), WHITE, dtype=np.uint8)


def _rect_points(cu: float, cv: float, length: float, thickness: float, angle_deg: float) -> np.ndarray:
    a = math.radians(angle_deg)
    d = np.array([math.cos(a), -math.sin(a)])  # along the bar, pixel axes (v down)
    n = np.array([math.sin(a), math.cos(a)])  # perpendicular
    c = np.array([cu, cv])
    hl, ht = length / 2.0, thickness / 2.0
    pts = [c + hl * d + ht * n, c - hl * d + ht * n, c - hl * d - ht * n, c + hl * d - ht * n]
    return np.array(pts)


def draw_bar(
    img: np.ndarray, centre: tuple[float, float], length: float, thickness: float, angle_deg: float
) -> np.ndarray:
    """Draw a filled rectangle (a bar) in place; returns ``img``."""
    pts = _rect_points(centre[0], centre[1], length, thickness, angle_deg)
    shift = 4  # sub-pixel vertex precision
    cv2.fillPoly(img, [np.round(pts * (1 << shift)).astype(np.int32)], BLACK, lineType=cv2.LINE_8, shift=shift)
    return img


def bar(
    angle_deg: float = 0.0,
    length: float = 150,
    thickness: float = 14,
    size: int = 220,
    centre: tuple[float, float] | None = None,
) -> np.ndarray:
    """A single bar through the image centre (or ``centre``)."""
    c = centre if centre is not None else ((size - 1) / 2.0, (size - 1) / 2.0)
    return draw_bar(blank(size), c, length, thickness, angle_deg)


def disc(radius: float, size: int = 220, centre: tuple[float, float] | None = None) -> np.ndarray:
    """A filled disc."""
    img = blank(size)
    c = centre if centre is not None else (size // 2, size // 2)
    cv2.circle(img, (int(c[0]), int(c[1])), int(radius), BLACK, -1, lineType=cv2.LINE_8)
    return img


def ring(outer: float, inner: float, size: int = 220, centre: tuple[int, int] | None = None) -> np.ndarray:
    """An annulus (a scissors' finger ring)."""
    img = disc(outer, size, centre)
    c = centre if centre is not None else (size // 2, size // 2)
    cv2.circle(img, (int(c[0]), int(c[1])), int(inner), WHITE, -1, lineType=cv2.LINE_8)
    return img


def random_shape(rng: np.random.Generator, size: int = 220) -> np.ndarray:
    """A random union of bars, discs and rings: graspable sections of many widths and angles."""
    img = blank(size)
    n = int(rng.integers(1, 4))
    for _ in range(n):
        kind = rng.choice(["bar", "bar", "disc", "ring"])
        cu, cv = rng.uniform(0.25 * size, 0.75 * size, 2)
        if kind == "bar":
            draw_bar(img, (cu, cv), rng.uniform(0.2, 0.7) * size, rng.uniform(0.02, 0.12) * size, rng.uniform(0, 180))
        elif kind == "disc":
            cv2.circle(img, (int(cu), int(cv)), int(rng.uniform(0.03, 0.12) * size), BLACK, -1)
        else:
            r = rng.uniform(0.06, 0.14) * size
            cv2.circle(img, (int(cu), int(cv)), int(r), BLACK, max(2, int(rng.uniform(0.015, 0.05) * size)))
    return img


def scissors(size: int = 220, angle_deg: float = 20.0) -> np.ndarray:
    """A pair of open scissors: two finger rings, two handles, two tapered blades, a pivot."""
    img = blank(size)
    s = size / 220.0
    pivot = np.array([0.55 * size, 0.45 * size])
    for side in (-1, 1):
        a = math.radians(angle_deg + side * 12)
        d = np.array([math.cos(a), -math.sin(a)])
        tip = pivot + 95 * s * d
        n = np.array([d[1], -d[0]]) * side
        blade = np.array([pivot + 7 * s * n, pivot - 5 * s * n, tip - 1.0 * s * n, tip + 1.0 * s * n])
        cv2.fillPoly(img, [np.round(blade).astype(np.int32)], BLACK)
        ring_c = pivot - 62 * s * np.array([math.cos(a + side * 0.35), -math.sin(a + side * 0.35)])
        draw_bar(
            img,
            tuple((pivot + ring_c) / 2),
            45 * s,
            7 * s,
            math.degrees(math.atan2(-(ring_c - pivot)[1], (ring_c - pivot)[0])),
        )
        cv2.circle(img, tuple(int(x) for x in np.round(ring_c)), int(19 * s), BLACK, max(2, int(6 * s)))
    cv2.circle(img, tuple(int(x) for x in np.round(pivot)), int(7 * s), BLACK, -1)
    return img


def pliers(size: int = 220, angle_deg: float = -30.0) -> np.ndarray:
    """Pliers (the paper's clamp): two long handles, a pivot, short serrated jaws."""
    img = blank(size)
    s = size / 220.0
    centre = np.array([0.5 * size, 0.5 * size])
    a = math.radians(angle_deg)
    d = np.array([math.cos(a), -math.sin(a)])
    n = np.array([d[1], -d[0]])
    pivot = centre + 30 * s * d
    for side in (-1, 1):
        end = pivot - 120 * s * d + side * 22 * s * n
        handle = np.array(
            [pivot + side * 6 * s * n, pivot - side * 4 * s * n, end - side * 4 * s * n, end + side * 7 * s * n]
        )
        cv2.fillPoly(img, [np.round(handle).astype(np.int32)], BLACK)
        jaw_tip = pivot + 42 * s * d + side * 3 * s * n
        jaw = np.array([pivot + side * 10 * s * n, pivot, jaw_tip, jaw_tip + side * 6 * s * n])
        cv2.fillPoly(img, [np.round(jaw).astype(np.int32)], BLACK)
    cv2.circle(img, tuple(int(x) for x in np.round(pivot)), int(11 * s), BLACK, -1)
    return img


def scalpel(size: int = 220, angle_deg: float = 45.0) -> np.ndarray:
    """A scalpel: a flat handle and a short curved blade."""
    img = blank(size)
    s = size / 220.0
    c = np.array([0.5 * size, 0.5 * size])
    draw_bar(img, tuple(c), 120 * s, 12 * s, angle_deg)
    a = math.radians(angle_deg)
    d = np.array([math.cos(a), -math.sin(a)])
    n = np.array([d[1], -d[0]])
    base = c + 60 * s * d
    blade = np.array([base + 6 * s * n, base - 6 * s * n, base + 38 * s * d - 1 * s * n, base + 30 * s * d + 7 * s * n])
    cv2.fillPoly(img, [np.round(blade).astype(np.int32)], BLACK)
    return img


EXAMPLES = {"scissors": scissors, "pliers": pliers, "scalpel": scalpel}
