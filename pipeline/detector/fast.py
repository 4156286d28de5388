"""The ``fast`` implementation of steps 4-14: whole-array computation, same answers as ``reference``.

How it differs from the literal loop (and why the result is identical):

* **Only the computed regions.** Per rotation only the canvas region of the shared
  :class:`~.rotation.RotationPlan` is filled (every other canvas pixel is 0 for both
  implementations), from one resampled patch per pair of rotations 90 degrees apart, as the plan
  prescribes; only the box positions of the plan's grid are evaluated; every other cut has S2 = 0
  and fails step 9 (``Min < S2`` with ``Min >= 0``).
* **One transposed strip for all rotations.** The regions are stored *transposed*, side by side,
  in one ``(width, total height)`` uint8 strip: strip row = canvas column minus a per-rotation
  shift that is a multiple of the stride (so every rotation's box columns fall on the same strip
  rows), strip column = the rotation's offset plus the canvas row. A box's column range is then a
  range of strip *rows*, and the few rows that bound box columns are read out of one integral
  image of the strip as whole rows. Integrals are cumulative across rotations, but every sum used
  is a difference within one rotation's columns, where the other rotations cancel.
* **Window prefixes.** ``Q[w, d]`` = object pixels of box-column window w in strip columns < d.
  S2 (Eq. 2) of every box is a difference of ``Q`` rows; step 9 is applied first, and S1 (Eq. 1)
  and S3 (Eq. 7) only for the boxes that pass it (the same set as the paper's order). A box row
  that falls outside its rotation's region is clipped to the region's edge (no pixels there). S3
  is ``2 fp B - (object pixels in the tip rows)`` because imHN = 1 - imHB everywhere on the
  canvas, padding included.
* **Moments from the same sums.** Step 10 and step 16 are computed only for cuts that survive
  steps 8, 9 and 11 (filtering by 8, 9, 11 before 10 yields the same set as the paper's order). A
  survivor's per-row counts come from ``Q``, its per-column counts from the integral, and its
  per-row sums of the column coordinate from block sums of the strip weighted by strip row
  (``cv2.reduce`` between window edges: no second full-size integral). These give the exact
  integer raw moments and bounding rectangle, which :func:`~.criteria.measures_from_moments`
  turns into the same floats the reference gets.
* The scan order (rotation, column, row) is kept.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import cv2
import numpy as np

from ..settings import DetectorSettings
from .criteria import (
    Candidates,
    CutMeasures,
    edge_inclinations,
    extent,
    inclination_ok,
    measures_from_moments,
    thresholds,
)
from .rotation import Canvas, RotationPlan, plan_rotations


@dataclass(frozen=True)
class _Strip:
    """Where the J evaluated rotations sit in the transposed strip (all arrays (J,) int64 unless noted).

    Attributes:
        rot: rotation index k of each strip slot.
        offset: first strip column of the slot; the slot holds canvas rows [row0, row0 + height).
        row0, height: the rotation's computed region rows on the canvas.
        shift: canvas column of strip row 0 for this rotation (a multiple of the stride).
        width: strip rows (canvas columns covered), int.
        top0, n_tops: canvas row of the first box top of the grid, and how many tops.
        win0: index of the first window (box-column range) of all slots: window w covers strip rows
            [(win0 + w) * s, (win0 + w) * s + B), int.
        win_ok: (n_windows, J) bool, window w is a box position of rotation j's grid.
    """

    rot: np.ndarray
    offset: np.ndarray
    row0: np.ndarray
    height: np.ndarray
    shift: np.ndarray
    width: int
    top0: np.ndarray
    n_tops: np.ndarray
    win0: int
    win_ok: np.ndarray

    @property
    def columns(self) -> int:
        return int(self.offset[-1] + self.height[-1])


def _layout(plan: RotationPlan, A: int, B: int, s: int) -> _Strip | None:
    """Place the rotations whose grid holds a box and whose region is not empty; None if there are none."""
    g, w = plan.grid, plan.warp
    rot = np.flatnonzero(
        (g[:, 1] - g[:, 0] >= A) & (g[:, 3] - g[:, 2] >= B) & (w[:, 1] > w[:, 0]) & (w[:, 3] > w[:, 2])
    )
    if rot.size == 0:
        return None
    g, w = g[rot], w[rot]
    height = w[:, 1] - w[:, 0]
    offset = np.concatenate([[0], np.cumsum(height)[:-1]])
    shift = w[:, 2] // s * s
    first = (g[:, 2] - shift) // s  # window index of each grid's first box column
    last = first + (g[:, 3] - g[:, 2] - B) // s
    win0 = int(first.min())
    wins = np.arange(win0, int(last.max()) + 1)[:, None]
    return _Strip(
        rot=rot,
        offset=offset,
        row0=w[:, 0],
        height=height,
        shift=shift,
        width=int((w[:, 3] - shift).max()),
        top0=g[:, 0],
        n_tops=(g[:, 1] - g[:, 0] - A) // s + 1,
        win0=win0,
        win_ok=(wins >= first) & (wins <= last),
    )


def _fill(plan: RotationPlan, im_hb: np.ndarray, st: _Strip) -> np.ndarray:
    """Steps 4-5: the (width, columns) uint8 strip holding every slot's region, transposed.

    Each source patch is resampled once; a rotation turned a quarter from its source is that
    patch's piece flipped upside down (the transpose of a clockwise quarter turn).
    """
    strip = np.zeros((st.width, st.columns), dtype=np.uint8)
    order = np.argsort(plan.source[st.rot], kind="stable")  # a pair's two slots one after the other
    source, patch = -1, None
    for k, c0, c1, sh, off, h in zip(
        st.rot[order].tolist(),
        plan.warp[st.rot[order], 2].tolist(),
        plan.warp[st.rot[order], 3].tolist(),
        st.shift[order].tolist(),
        st.offset[order].tolist(),
        st.height[order].tolist(),
        strict=False,
    ):
        j, r0, r1, p0, p1, turned = plan.pieces[k]
        if j != source:
            source, patch = j, plan.patch_pixels(im_hb, j)
        assert patch is not None  # source starts at -1, so the first piece loads its patch
        piece, slot = patch[r0:r1, p0:p1], strip[c0 - sh : c1 - sh, off : off + h]
        if turned:
            cv2.flip(piece, 0, dst=slot)
        else:
            cv2.transpose(piece, dst=slot)
    return strip


def _window_prefix(ii: np.ndarray, st: _Strip, B: int, s: int) -> np.ndarray:
    """``Q[w, d]``: sum of the integrated quantity over window w's strip rows and strip columns < d."""
    starts = (st.win0 + np.arange(st.win_ok.shape[0])) * s
    return ii[_clip(starts + B, 0, st.width)] - ii[_clip(starts, 0, st.width)]


def _clip(x: np.ndarray, lo, hi) -> np.ndarray:
    """``np.clip`` without its Python-level overhead (hot path)."""
    return np.minimum(np.maximum(x, lo), hi)


def _take(a: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """``a[i, j]`` for a C-contiguous 2-D array and broadcasting index arrays (a flat take: faster)."""
    return a.ravel().take(i * a.shape[1] + j)


def _rows(st: _Strip, j: np.ndarray, tops: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Strip columns of canvas rows ``tops + offsets`` of slots j, clipped to each slot's region."""
    return st.offset[j] + _clip(tops + offsets - st.row0[j], 0, st.height[j])


def _box_tests(
    Q: np.ndarray, st: _Strip, p: DetectorSettings, s: int, slots: range
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steps 8, 9 and 11 for every box of the given slots; the passing (slot, window, top index) in scan order."""
    A, B = p.A, p.B
    limits = thresholds(p)
    fp = limits.tip_rows
    j = np.arange(slots.start, slots.stop)
    t = np.arange(int(st.n_tops[j].max()))
    tops = (st.top0[j, None] + t * s)[:, :, None]
    offs = np.array([0, 1, fp, A - fp, A - 1, A])
    cols = np.where(
        t[None, :, None] < st.n_tops[j, None, None], _rows(st, j[:, None, None], tops, offs), st.offset[j, None, None]
    )
    w = np.arange(Q.shape[0])[:, None, None]
    s2 = _take(Q, w, cols[:, :, 5]) - _take(Q, w, cols[:, :, 0])  # Eq. 2, (windows, slots, tops)
    ok = (s2 > limits.s2_min) & (s2 < limits.s2_max) & st.win_ok[:, j, None]  # step 9, on the grid
    jj, wi, ti = np.nonzero(ok.transpose(1, 0, 2))  # scan order: rotation, column, row
    cols, jj = cols[jj, ti], jj + slots.start
    q0, q1, qf, qAf, qA1, qA = _take(Q, wi[:, None], cols).T  # the few boxes left: (6, n)
    ok = (q1 - q0 + qA - qA1) == 0  # step 8, Eq. 1
    ok &= (2 * fp * B - (qf - q0 + qA - qAf)) >= limits.s3_min  # step 11, Eq. 7-8 (S3 = tip area - object pixels)
    return jj[ok], wi[ok], ti[ok]


def _measure(ii: np.ndarray, Q: np.ndarray, X: tuple, st: _Strip, jj, wi, tops, A: int, B: int, s: int) -> CutMeasures:
    """Exact moments and bounding rectangles of n surviving cuts (slot jj, window wi, canvas top row).

    ``ii`` is the strip's integral, ``Q`` its window prefixes, ``X`` the row-weighted window sums
    as returned by :func:`_row_weighted_prefix`.
    """
    rows = _rows(st, jj[:, None], tops[:, None], np.arange(A + 1))  # (n, A + 1) strip columns
    counts = np.diff(_take(Q, wi[:, None], rows), axis=1).astype(np.float64)  # (n, A) pixels per box row
    inside = rows[:, 1:] > rows[:, :-1]  # box rows inside the slot's region
    prefix, hi, lo = X
    at = np.minimum(rows[:, :-1], prefix.shape[1] - 1)
    xsum = np.where(inside, _take(prefix, hi[wi][:, None], at) - _take(prefix, lo[wi][:, None], at), 0).astype(
        np.float64
    )
    left = (st.win0 + wi) * s  # strip row of the box's first column
    edges = _clip(left[:, None] + np.arange(B + 1), 0, st.width)
    below = _take(ii, edges, rows[:, -1:]).astype(np.int64) - _take(ii, edges, rows[:, :1])
    per_col = np.diff(below, axis=1).astype(np.float64)  # (n, B) pixels per box column
    y = np.arange(A, dtype=np.float64)
    x = np.arange(B, dtype=np.float64)
    m01 = counts @ y
    return measures_from_moments(
        m00=counts.sum(axis=1),
        m10=per_col @ x,
        m01=m01,
        m20=per_col @ (x * x),
        m02=counts @ (y * y),
        m11=xsum @ y - left * m01,
        rows_extent=extent(counts > 0),
        cols_extent=extent(per_col > 0),
    )


def _row_weighted_prefix(strip: np.ndarray, st: _Strip, B: int, s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Window sums of (strip row index) over object pixels, per strip column, as block prefixes.

    Returns ``(prefix, hi, lo)``: window w's sum at strip column d is ``prefix[hi[w], d] -
    prefix[lo[w], d]``. Rows are summed in blocks between consecutive window edges
    (``cv2.reduce``, exact integers), so no second full-size integral is needed.
    """
    width, columns = strip.shape
    weighted: np.ndarray
    dtype: type[np.int32] | type[np.float64]
    if width <= 256:
        weighted, depth, dtype = strip * np.arange(width, dtype=np.uint8)[:, None], cv2.CV_32S, np.int32
    else:
        weighted, depth, dtype = strip * np.arange(width, dtype=np.float32)[:, None], cv2.CV_64F, np.float64
    starts = (st.win0 + np.arange(st.win_ok.shape[0])) * s
    lo, hi = _clip(starts, 0, width), _clip(starts + B, 0, width)
    edges = np.array(sorted(set(lo.tolist()) | set(hi.tolist())))
    prefix = np.zeros((edges.size, columns), dtype=dtype)  # row i: sums over strip rows [edges[0], edges[i])
    for i, (a, b) in enumerate(zip(edges[:-1].tolist(), edges[1:].tolist(), strict=False)):
        cv2.reduce(weighted[a:b], 0, cv2.REDUCE_SUM, dst=prefix[i + 1 : i + 2], dtype=depth)
        prefix[i + 1] += prefix[i]
    return prefix, np.searchsorted(edges, hi), np.searchsorted(edges, lo)


_BOXES_PER_CHUNK = 1 << 19  # bounds the temporary arrays (stride 1 has millions of boxes)
_CUTS_PER_CHUNK = 1 << 13  # likewise for the cut positions tested at once (memory, not results)


def _passing_boxes(Q: np.ndarray, st: _Strip, p: DetectorSettings, s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_box_tests` over all slots, a few slots at a time, in scan order."""
    per_slot = Q.shape[0] * int(st.n_tops.max())
    step = max(1, _BOXES_PER_CHUNK // per_slot)
    parts = [_box_tests(Q, st, p, s, range(a, min(a + step, st.rot.size))) for a in range(0, st.rot.size, step)]
    jj, wi, ti = (np.concatenate(x) for x in zip(*parts, strict=False))
    return jj, wi, ti


def _measure_all(ii, Q, X, st: _Strip, jj, wi, tops, A: int, B: int, s: int) -> CutMeasures:
    """:func:`_measure` over all survivors, a chunk at a time."""
    parts = [
        _measure(
            ii,
            Q,
            X,
            st,
            jj[a : a + _CUTS_PER_CHUNK],
            wi[a : a + _CUTS_PER_CHUNK],
            tops[a : a + _CUTS_PER_CHUNK],
            A,
            B,
            s,
        )
        for a in range(0, jj.size, _CUTS_PER_CHUNK)
    ]
    return CutMeasures(*(np.concatenate([getattr(m, f.name) for m in parts]) for f in fields(CutMeasures)))


def _cut_pixels(
    strip: np.ndarray, st: _Strip, jj: np.ndarray, wi: np.ndarray, tops: np.ndarray, A: int, B: int, s: int
) -> np.ndarray:
    """The (n, A, B) uint8 cuts imcHB of n boxes (slot jj, window wi, canvas top row), read from the strip.

    Box rows outside the slot's computed region and box columns off the strip are 0, as on the
    reference's full canvas.
    """
    k = tops[:, None] - st.row0[jj][:, None] + np.arange(A)  # (n, A) rows inside the slot's region
    inside_r = (k >= 0) & (k < st.height[jj][:, None])
    cols = st.offset[jj][:, None] + _clip(k, 0, st.height[jj][:, None] - 1)
    rows = ((st.win0 + wi) * s)[:, None] + np.arange(B)  # (n, B) strip rows = box columns
    inside_c = (rows >= 0) & (rows < st.width)
    px = strip[_clip(rows, 0, st.width - 1)[:, None, :], cols[:, :, None]]  # (n, A, B)
    return px * (inside_r[:, :, None] & inside_c[:, None, :])


def find_candidates(im_hb: np.ndarray, p: DetectorSettings) -> Candidates:
    """Steps 4-12, vectorised; same contract and same output as ``reference.find_candidates``."""
    canvas = Canvas(im_hb.shape[0])
    A, B, s = p.A, p.B, p.stride
    plan = plan_rotations(im_hb, canvas, p.angles_deg, (A, B, s))
    st = _layout(plan, A, B, s) if plan is not None else None
    if plan is None or st is None:
        return Candidates.empty(p.inclination)
    strip = _fill(plan, im_hb, st)
    ii = cv2.integral(strip, sdepth=cv2.CV_32S)
    Q = _window_prefix(ii, st, B, s)
    jj, wi, ti = _passing_boxes(Q, st, p, s)
    if jj.size == 0:
        return Candidates.empty(p.inclination)
    row = st.top0[jj] + ti * s
    m = _measure_all(ii, Q, _row_weighted_prefix(strip, st, B, s), st, jj, wi, row, A, B, s)
    if p.inclination == "edges":  # step 10 from the section's edges, on the survivors' own pixels
        e = edge_inclinations(_cut_pixels(strip, st, jj, wi, row, A, B, s))
        keep = np.flatnonzero(e.ok(p.inc_max_deg))
        edge_inc = e.inc_deg[keep]
    else:  # step 10 as the paper: the equal-moment ellipse
        keep = np.flatnonzero(inclination_ok(m, p.inc_max_deg))
        edge_inc = np.zeros(keep.size)
    jj, row = jj[keep], row[keep]
    col = st.shift[jj] + (st.win0 + wi[keep]) * s
    rot = st.rot[jj]
    angle = np.asarray(plan.angles_deg, dtype=float)[rot]
    centres = np.stack([col + (B - 1) / 2.0, row + (A - 1) / 2.0], axis=1)
    return Candidates(
        rotation=rot,
        angle_deg=angle,
        row=row,
        col=col,
        s2=m.s2[keep],
        mu20=m.mu20[keep],
        mu02=m.mu02[keep],
        mu11=m.mu11[keep],
        bbox_area=m.bbox_area[keep],
        uv_work=canvas.to_work(centres, angle),
        rows_extent=m.rows_extent[keep],
        cols_extent=m.cols_extent[keep],
        edge_inc_deg=edge_inc,
        inclination=p.inclination,
    )
