"""Step 19: the paper's Fig. 11 view of a detection, drawn with OpenCV.

The binarized work image (object black on white, as imHN), every candidate box faint, the winning
box bold with its centre (filled dot), the section-centred grasp point (ring) where it differs, the
object's centroid (cross), and Xc, Yc, Ang, n, the criterion and the step-3 rule written below.
"""

from __future__ import annotations

import cv2
import numpy as np

from . import GraspPx
from .criteria import Candidates
from .rotation import Canvas

# Fig. 11's drawing (how it looks, not what is detected): its scale and colours (BGR)
SCALE = 3  # display pixels per work pixel
CANDIDATE_BGR = (230, 180, 120)
WINNER_BGR = (0, 0, 220)
CENTROID_BGR = (0, 150, 0)
SECTION_BGR = (200, 80, 0)  # the grasp centre moved onto the section (ring)
TEXT_BGR = (20, 20, 20)


def box_corners_work(c: Candidates, i: int, A: int, B: int, canvas: Canvas) -> np.ndarray:
    """(4, 2) corners of candidate i's box in work pixels (outer pixel edges), drawing order."""
    r, col = float(c.row[i]), float(c.col[i])
    rot = np.array(
        [[col - 0.5, r - 0.5], [col + B - 0.5, r - 0.5], [col + B - 0.5, r + A - 0.5], [col - 0.5, r + A - 0.5]]
    )
    return canvas.to_work(rot, float(c.angle_deg[i]))


def _px(uv_work: np.ndarray, scale: float = SCALE) -> np.ndarray:
    """Work pixels -> display pixel coordinates (``scale`` display px per work px), fixed-point with 4
    fractional bits."""
    return np.round(((np.asarray(uv_work) + 0.5) * scale - 0.5) * 16).astype(np.int32)


def draw_detection(g: GraspPx, extra_lines: tuple[str, ...] = ()) -> np.ndarray:
    """BGR uint8 image of the detection, ``SCALE`` x the work size plus a caption band."""
    assert g.binarized is not None
    im_hn = g.binarized.im_hn
    n = im_hn.shape[0]
    base = cv2.resize((im_hn * 255).astype(np.uint8), (n * SCALE, n * SCALE), interpolation=cv2.INTER_NEAREST)
    img = cv2.cvtColor(base, cv2.COLOR_GRAY2BGR)
    canvas = Canvas(n)
    layer = img.copy()
    for i in range(len(g.candidates)):
        cv2.polylines(
            layer,
            [_px(box_corners_work(g.candidates, i, g.A, g.B, canvas))],
            True,
            CANDIDATE_BGR,
            1,
            cv2.LINE_AA,
            shift=4,
        )
    img = cv2.addWeighted(layer, 0.5, img, 0.5, 0)
    if g.centroid_uv_work is not None:
        cx, cy = _px(np.array(g.centroid_uv_work))
        cv2.drawMarker(img, (int(cx) >> 4, int(cy) >> 4), CENTROID_BGR, cv2.MARKER_CROSS, 14, 2)
    if g.found and g.winner is not None:
        cv2.polylines(
            img,
            [_px(box_corners_work(g.candidates, g.winner, g.A, g.B, canvas))],
            True,
            WINNER_BGR,
            2,
            cv2.LINE_AA,
            shift=4,
        )
        cu, cv = _px(np.array([g.u_work, g.v_work]))
        cv2.circle(img, (int(cu), int(cv)), 4 * 16, WINNER_BGR, -1, cv2.LINE_AA, shift=4)
        if g.u_section_work is not None and (g.u_section_work, g.v_section_work) != (g.u_work, g.v_work):
            su, sv = _px(np.array([g.u_section_work, g.v_section_work]))
            cv2.circle(img, (int(su), int(sv)), 4 * 16, SECTION_BGR, 2, cv2.LINE_AA, shift=4)
            cv2.line(img, (int(cu), int(cv)), (int(su), int(sv)), SECTION_BGR, 1, cv2.LINE_AA, shift=4)
        assert g.criterion is not None  # set whenever a grasp was found
        lines = [
            f"Xc={g.u_work:.1f}  Yc={g.v_work:.1f}  Ang={g.angle_deg:g} deg  (work px)",
            f"n={g.n_candidates}  g={g.criterion.replace('_', ' ')}  distance={g.distance_px:.1f} px  t={g.time_s * 1000:.1f} ms",
        ]
    else:
        lines = [f"{g.reason}  (n=0, t={g.time_s * 1000:.1f} ms)"]
    rule = g.binarized.rule
    lines += [
        f"A={g.A} B={g.B} Grade={g.grade_deg:g} stride={g.stride}  impl={g.impl}"
        + (f"  {rule.describe()}" if rule is not None else ""),
        *extra_lines,
    ]
    return np.vstack([img, caption_band(lines, img.shape[1])])


def caption_band(lines: list[str] | tuple[str, ...], width_px: int) -> np.ndarray:
    """A white (n, ``width_px``, 3) BGR band with one caption line per entry of ``lines``."""
    band = np.full((22 * len(lines) + 10, width_px, 3), 255, dtype=np.uint8)
    for k, text in enumerate(lines):
        cv2.putText(band, text, (8, 22 * (k + 1)), cv2.FONT_HERSHEY_SIMPLEX, 0.5, TEXT_BGR, 1, cv2.LINE_AA)
    return band


THUMBNAIL_MARGIN_PX = 6
"""Work pixels kept around the object and the grasp box in a thumbnail."""


def _thumbnail_window(g: GraspPx, n: int) -> tuple[int, int, int]:
    """(u0, v0, side): the square of work pixels a thumbnail shows: the object's pixels, the winning
    box and the centroid, with :data:`THUMBNAIL_MARGIN_PX` around them, inside the n x n image."""
    assert g.binarized is not None
    v, u = np.nonzero(g.binarized.im_hn < 0.5)  # imHN: the object is 0 (black)
    pts = [np.column_stack([u, v]).astype(float)] if len(u) else []
    if g.found and g.winner is not None:
        pts.append(box_corners_work(g.candidates, g.winner, g.A, g.B, Canvas(n)))
    if g.centroid_uv_work is not None:
        pts.append(np.array([g.centroid_uv_work], dtype=float))
    if not pts:
        return 0, 0, n
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0) - THUMBNAIL_MARGIN_PX, allp.max(axis=0) + THUMBNAIL_MARGIN_PX
    side = int(min(n, np.ceil(max(hi - lo))))
    centre = (lo + hi) / 2
    u0, v0 = (int(np.clip(round(c - side / 2), 0, n - side)) for c in centre)
    return u0, v0, side


def draw_thumbnail(g: GraspPx, side_px: int) -> np.ndarray:
    """A small BGR uint8 view of the detection, ``side_px`` x ``side_px``: the binarized work image
    (imHN) around the object (the square holding it, its winning box and centroid, plus a margin)
    with the winning box, its centre and the object's centroid; no candidates, no caption. Cheap
    enough to draw for every bench trial (about a millisecond at 160 px)."""
    assert g.binarized is not None
    im_hn = g.binarized.im_hn
    n = im_hn.shape[0]
    u0, v0, side = _thumbnail_window(g, n)
    scale = side_px / side
    window = (im_hn[v0 : v0 + side, u0 : u0 + side] * 255).astype(np.uint8)
    shrink = cv2.INTER_AREA if side >= side_px else cv2.INTER_NEAREST
    img = cv2.cvtColor(cv2.resize(window, (side_px, side_px), interpolation=shrink), cv2.COLOR_GRAY2BGR)
    offset = np.array([u0, v0], dtype=float)
    if g.centroid_uv_work is not None:
        cx, cy = _px(np.array(g.centroid_uv_work) - offset, scale)
        cv2.drawMarker(img, (int(cx) >> 4, int(cy) >> 4), CENTROID_BGR, cv2.MARKER_CROSS, 11, 2)
    if g.found and g.winner is not None:
        corners = _px(box_corners_work(g.candidates, g.winner, g.A, g.B, Canvas(n)) - offset, scale)
        cv2.polylines(img, [corners], True, WINNER_BGR, 2, cv2.LINE_AA, shift=4)
        cu, cv = _px(np.array([g.u_work, g.v_work]) - offset, scale)
        cv2.circle(img, (int(cu), int(cv)), 3 * 16, WINNER_BGR, -1, cv2.LINE_AA, shift=4)
    return img
