"""The paper's acceptance tests (steps 8-11) and final selection (steps 15-17), shared by both
implementations so that they cannot drift apart.

Decisions the paper leaves open, made once here:

* **fp (Eq. 6)** is ``A * Pg`` rounded half up, at least 1 row (``DetectorSettings.tip_rows``), and
  Pw (Eq. 8) is computed with that integer ``fp`` (``Pw = 2 * wh * fp * B``), which equals the
  paper's ``2 * wh * A * B * Pg`` whenever ``A * Pg`` is a whole number of rows (the defaults).
* **Steps 10 and 16 use one region:** all white pixels of the cut imcHB, not its connected
  components. Noise specks therefore count against a cut's best fit, which is what step 16 wants.
* **Inclination (step 10)** is the orientation of the major axis of the ellipse with the same second
  central moments as the cut's white pixels, ``inc = -0.5 * atan2(2 mu11, mu20 - mu02)`` in degrees,
  counter-clockwise as displayed, in (-90, 90]. A cut whose moments are isotropic (mu20 = mu02,
  mu11 = 0) has inc 0. A section thicker (rows) than it is long (columns) has |inc| near 90.
* **Inclination from the edges** (``inclination: edges``, beyond the paper, for the robot cell):
  the pads touch the section's two edges, not its ellipse. For every box column holding object
  pixels the first and the last object row are the top and bottom edges; a least-squares line is
  fitted to each edge over those columns; inc is the mean of the two lines' angles and step 10
  passes when *both* lines are within IncMax. A straight section of any thickness up to the gap
  then measures its true direction, where the ellipse of a section thicker than B columns points
  along the closing axis (see :func:`edge_inclinations`).
* **Ties.** Candidates are numbered in scan order (rotation, then box column left to right, then box
  row top to bottom, as the box moves down and then right). Step 15 takes the ``top_k`` largest S2,
  ties going to the earlier candidate, and among them the smallest |inc|, ties to the earlier one;
  step 16 takes the smallest ``bbox_area - S2``, ties to the earlier one; step 17 prefers the largest
  area cut when both are equally near the centroid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..settings import DetectorSettings


@dataclass(frozen=True)
class Thresholds:
    """Numeric bounds of steps 9 and 11 for one settings object (pixel counts)."""

    s2_min: float  # Eq. 4: Px * Pmin
    s2_max: float  # Eq. 3: Px * Pmax
    tip_rows: int  # Eq. 6: fp
    s3_min: float  # Eq. 8: Pw


def thresholds(p: DetectorSettings) -> Thresholds:
    """Eq. 3-8 for the settings ``p``."""
    px = p.A * p.B  # Eq. 5
    fp = p.tip_rows
    return Thresholds(
        s2_min=px * p.pmin_pct / 100.0,
        s2_max=px * p.pmax_pct / 100.0,
        tip_rows=fp,
        s3_min=2.0 * (p.wh_pct / 100.0) * fp * p.B,
    )


@dataclass(frozen=True)
class CutMeasures:
    """Exact measures of n cuts of imHB, each (A, B): arrays of shape (n,).

    ``s2`` is Eq. 2; ``mu20, mu02, mu11`` are the central second moments of the white pixels, computed
    from exact integer raw moments taken about the cut's top-left pixel (x = column, y = row), so
    every implementation that feeds the same pixels gets bit-identical values; ``bbox_area`` is the
    area of the rectangle covering the white pixels (step 16), px.
    """

    s2: np.ndarray
    mu20: np.ndarray
    mu02: np.ndarray
    mu11: np.ndarray
    bbox_area: np.ndarray
    rows_extent: np.ndarray
    cols_extent: np.ndarray


# float32 adds integers exactly below 2**24: the per-row sums of x**2 stay below that for B <= 250.
_F32_MAX_B = 250


def extent(any_: np.ndarray) -> np.ndarray:
    """Length from the first to the last True along axis 1 of an (n, L) boolean array."""
    L = any_.shape[1]
    return L - np.argmax(any_[:, ::-1], axis=1) - np.argmax(any_, axis=1)


def measure_cuts(cuts_hb: np.ndarray) -> CutMeasures:
    """Moments and bounding rectangles of a stack of cuts, (n, A, B) uint8 0/1, each with S2 > 0.

    Per-row sums of 1, x and x^2 come from one matrix product (exact: integer-valued floats far
    below the mantissa limit), the rest from small products over rows.
    """
    n, A, B = cuts_hb.shape
    dtype = np.float32 if B <= _F32_MAX_B else np.float64
    x: np.ndarray = np.arange(B, dtype=dtype)
    flat: np.ndarray = cuts_hb.reshape(n * A, B).astype(dtype)
    per_row = (flat @ np.stack([np.ones(B, dtype), x, x * x], axis=1)).reshape(n, A, 3).astype(np.float64)
    per_col = np.einsum("nab->nb", flat.reshape(n, A, B))  # (n, B) white pixels per column
    y = np.arange(A, dtype=np.float64)
    rows, rows_x, rows_xx = per_row[:, :, 0], per_row[:, :, 1], per_row[:, :, 2]
    return measures_from_moments(
        m00=rows.sum(axis=1),
        m10=rows_x.sum(axis=1),
        m01=rows @ y,
        m20=rows_xx.sum(axis=1),
        m02=rows @ (y * y),
        m11=rows_x @ y,
        rows_extent=extent(rows > 0),
        cols_extent=extent(per_col > 0),
    )


def measures_from_moments(
    m00: np.ndarray,
    m10: np.ndarray,
    m01: np.ndarray,
    m20: np.ndarray,
    m02: np.ndarray,
    m11: np.ndarray,
    rows_extent: np.ndarray,
    cols_extent: np.ndarray,
) -> CutMeasures:
    """:class:`CutMeasures` from the raw moments of n cuts, each (n,) float64 holding exact integers.

    Raw moments are about each cut's top-left pixel (x = column, y = row): ``m_pq = sum x^p y^q``
    over white pixels. Every implementation that obtains them exactly, by whatever route, ends here,
    so the central moments are bit-identical. ``rows_extent`` and ``cols_extent`` (n,) are the
    height and width of the rectangle covering the white pixels, px.
    """
    rows_extent = np.asarray(rows_extent).astype(np.int64)
    cols_extent = np.asarray(cols_extent).astype(np.int64)
    return CutMeasures(
        s2=m00.astype(np.int64),
        mu20=m20 - (m10 * m10) / m00,
        mu02=m02 - (m01 * m01) / m00,
        mu11=m11 - (m10 * m01) / m00,
        bbox_area=rows_extent * cols_extent,
        rows_extent=rows_extent,
        cols_extent=cols_extent,
    )


def inclination_ok(m: CutMeasures, inc_max_deg: float) -> np.ndarray:
    """Step 10 for every cut: ``|inc| <= IncMax``, as a boolean array (n,).

    With ``x = mu20 - mu02`` and ``y = 2 mu11`` the ellipse's axis makes ``2 inc = atan2(y, x)``;
    ``|2 inc| <= 2 IncMax`` is tested as ``x >= sqrt(x^2 + y^2) cos(2 IncMax)``, which needs no
    trigonometry per cut and gives every implementation the same answer.
    """
    x = m.mu20 - m.mu02
    y = 2.0 * m.mu11
    cos_limit = math.cos(math.radians(min(2.0 * inc_max_deg, 180.0)))
    return x >= np.sqrt(x * x + y * y) * cos_limit


@dataclass(frozen=True)
class EdgeInclinations:
    """Step 10 from the section's edges, for n cuts (arrays (n,)).

    Attributes:
        inc_deg: mean angle of the top and bottom edge lines, degrees CCW as displayed.
        worst_deg: the larger |angle| of the two edge lines, degrees (step 10 compares it with IncMax).
    """

    inc_deg: np.ndarray
    worst_deg: np.ndarray
    worst_slope: np.ndarray

    def ok(self, inc_max_deg: float) -> np.ndarray:
        """Step 10: both edges within IncMax (compared as slopes: no trigonometry per cut)."""
        if inc_max_deg >= 90.0:
            return np.ones(self.worst_slope.shape, dtype=bool)
        return self.worst_slope <= math.tan(math.radians(inc_max_deg))


def edge_inclinations(cuts_hb: np.ndarray) -> EdgeInclinations:
    """Edge lines of the section in each cut, (n, A, B) uint8 0/1 (see the module notes).

    For each column with object pixels the top edge is its first object row and the bottom edge its
    last; each edge's slope (rows per column) is the least-squares fit over those columns, computed
    from exact integer sums and one division. A cut with object pixels in fewer than two columns has
    slope 0 (nothing to tell a direction from; Pmin decides on such slivers).
    """
    n, A, B = cuts_hb.shape
    if n == 0:
        z = np.zeros(0)
        return EdgeInclinations(z, z, z)
    white = cuts_hb != 0
    has = white.any(axis=1)  # (n, B)
    top = np.argmax(white, axis=1).astype(np.int64)  # first object row per column
    bottom = (A - 1) - np.argmax(white[:, ::-1, :], axis=1).astype(np.int64)
    w = has.astype(np.int64)
    x = np.arange(B, dtype=np.int64)
    k = w.sum(axis=1)
    sx, sxx = w @ x, w @ (x * x)
    den = (k * sxx - sx * sx).astype(np.float64)  # exact integers
    safe = np.where(den > 0, den, 1.0)
    slopes = []
    for edge in (top, bottom):
        e = edge * w
        num = (k * ((e * x).sum(axis=1)) - sx * e.sum(axis=1)).astype(np.float64)
        slopes.append(np.where(den > 0, num / safe, 0.0))
    # Angles from scalar math.atan: a value never depends on the batch it is computed in, so both
    # implementations (one cut at a time, or all survivors at once) store the same floats.
    # v grows downwards, so an edge falling to the right (positive slope) turns clockwise: negative.
    a_top, a_bottom = (np.array([-math.degrees(math.atan(v)) for v in sl.tolist()]) for sl in slopes)
    return EdgeInclinations(
        inc_deg=(a_top + a_bottom) / 2.0,
        worst_deg=np.maximum(np.abs(a_top), np.abs(a_bottom)),
        worst_slope=np.maximum(np.abs(slopes[0]), np.abs(slopes[1])),
    )


def inclination_deg(mu20: float, mu02: float, mu11: float) -> float:
    """Step 10's inc, degrees CCW as displayed, in (-90, 90] (0 for isotropic moments)."""
    inc = -math.degrees(0.5 * math.atan2(2.0 * float(mu11), float(mu20) - float(mu02)))
    return 90.0 if inc <= -90.0 else inc + 0.0


def centroid_uv(im_hb: np.ndarray) -> tuple[float, float] | None:
    """Centroid ``(u, v)`` of imHB's white pixels in work-frame pixels, or None if there are none.

    Exact integer moments from the column and row counts, then one division each.
    """
    obj = (im_hb != 0).astype(np.uint8)
    per_col = cv2.reduce(obj, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel().astype(np.int64)
    m00 = int(per_col.sum())
    if m00 == 0:
        return None
    per_row = cv2.reduce(obj, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel().astype(np.int64)
    m10 = int(per_col @ np.arange(per_col.size))
    m01 = int(per_row @ np.arange(per_row.size))
    return m10 / m00, m01 / m00


@dataclass(frozen=True, eq=False)
class Candidates:
    """The possible grasps stored by step 12, in scan order, as arrays of shape (n,).

    Attributes:
        rotation: index k of the rotation (Ang = k * Grade).
        angle_deg: the image rotation Ang of each cut, degrees (the paper's IgAh).
        row, col: top-left corner of the box on the rotated canvas, canvas px (Igy, Igx).
        s2: white pixels in the cut, Eq. 2 (its grasp area).
        mu20, mu02, mu11: central second moments of those pixels (:class:`CutMeasures`).
        bbox_area: area of the rectangle covering those pixels (step 16), px.
        uv_work: (n, 2) box centres in the work frame, px.
        rows_extent, cols_extent: height (closing axis) and width (along the pads) of that
            rectangle, px.
        edge_inc_deg: step 10's inc from the section's edges (``inclination: edges``); zeros when
            step 10 used the paper's ellipse.
        inclination: "ellipse" or "edges", how step 10 measured inc (not compared by ``==``).
    """

    rotation: np.ndarray
    angle_deg: np.ndarray
    row: np.ndarray
    col: np.ndarray
    s2: np.ndarray
    mu20: np.ndarray
    mu02: np.ndarray
    mu11: np.ndarray
    bbox_area: np.ndarray
    uv_work: np.ndarray
    rows_extent: np.ndarray
    cols_extent: np.ndarray
    edge_inc_deg: np.ndarray
    inclination: str = "ellipse"

    FIELDS = (
        "rotation",
        "angle_deg",
        "row",
        "col",
        "s2",
        "mu20",
        "mu02",
        "mu11",
        "bbox_area",
        "uv_work",
        "rows_extent",
        "cols_extent",
        "edge_inc_deg",
    )

    def __len__(self) -> int:
        return int(self.rotation.shape[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Candidates):
            return NotImplemented
        return all(np.array_equal(getattr(self, f), getattr(other, f)) for f in self.FIELDS)

    @property
    def fit_gap(self) -> np.ndarray:
        """Step 16's measure: bounding rectangle area minus S2, px (0 = perfectly rectangular)."""
        return self.bbox_area - self.s2

    def inc_deg(self, i: int) -> float:
        """Inclination of candidate i (the paper's IgAr), degrees CCW as displayed."""
        if self.inclination == "edges":
            return float(self.edge_inc_deg[i])
        return inclination_deg(self.mu20[i], self.mu02[i], self.mu11[i])

    @classmethod
    def empty(cls, inclination: str = "ellipse") -> Candidates:
        z = np.zeros(0)
        zi = np.zeros(0, dtype=np.int64)
        return cls(zi, z, zi, zi, zi, z, z, z, zi, np.zeros((0, 2)), zi, zi, z, inclination)


@dataclass(frozen=True)
class Selection:
    """Result of steps 15-17 over a non-empty candidate set (indices into it)."""

    largest_area: int  # iBest1
    best_fit: int  # iBest2
    winner: int  # iBest
    criterion: str  # "largest_area" | "best_fit"
    distance_largest_area_px: float
    distance_best_fit_px: float


def select(c: Candidates, centroid: tuple[float, float], top_k: int) -> Selection:
    """Steps 15-17 (see the module notes for ties). ``c`` must not be empty."""
    n = len(c)
    order = np.lexsort((np.arange(n), -c.s2))  # S2 descending, scan order among equals
    i1 = min((int(i) for i in order[:top_k]), key=lambda i: (abs(c.inc_deg(i)), i))  # step 15
    i2 = int(np.argmin(c.fit_gap))  # step 16: argmin returns the first of equals
    cu, cv = centroid

    def dist(i: int) -> float:
        return math.hypot(float(c.uv_work[i, 0]) - cu, float(c.uv_work[i, 1]) - cv)

    d1, d2 = dist(i1), dist(i2)
    if d1 <= d2:  # step 17
        return Selection(i1, i2, i1, "largest_area", d1, d2)
    return Selection(i1, i2, i2, "best_fit", d1, d2)
