"""The seam's baseline detectors (``pca``, ``antipodal``) on synthetic top-down views of bars."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.detector import baselines
from pipeline.detector.seam import DetectorView, checked

SIZE = 480
F = 840.0  # the table at 0.84 m: ~1 mm pixels
TABLE_DEPTH = 0.84
BAR_TOP = 0.82  # a 2 cm tall bar
MAX_OPENING = 0.08
CENTRE = (250.3, 230.6)  # off the pixel grid, so no ties on the bar's edge
C = baselines.CLEARANCE_M
PX_TOP = BAR_TOP / F
DETECTORS = [baselines.pca, baselines.antipodal]


def angle_error(a: float, b: float) -> float:
    """Smallest difference between two line directions, degrees (period 180)."""
    d = abs(a - b) % 180.0
    return min(d, 180.0 - d)


def bar_mask(theta_deg: float, length: float, width: float, centre=CENTRE) -> np.ndarray:
    """Pixels whose centre lies in a length x width px rectangle along theta (CCW as displayed)."""
    v, u = np.mgrid[0:SIZE, 0:SIZE].astype(float)
    a = np.radians(theta_deg)
    du, dv = u - centre[0], v - centre[1]
    along = du * np.cos(a) - dv * np.sin(a)  # onto (cos a, -sin a): v points down
    across = du * np.sin(a) + dv * np.cos(a)
    return (np.abs(along) < length / 2) & (np.abs(across) < width / 2)


def make_view(mask: np.ndarray, depth: np.ndarray | None = None) -> DetectorView:
    if depth is None:
        depth = np.full(mask.shape, TABLE_DEPTH, dtype=np.float32)
        depth[mask] = BAR_TOP
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # top-down, OpenCV axes: z forward = world -z
    T[:3, 3] = (0.5, 0.0, TABLE_DEPTH)
    K = np.array([[F, 0.0, 239.5], [0.0, F, 239.5], [0.0, 0.0, 1.0]])
    rgb = np.full((*mask.shape, 3), 200, dtype=np.uint8)
    rgb[mask] = (30, 60, 90)
    return DetectorView(rgb, depth.astype(np.float32), mask, K, T, 0.0, MAX_OPENING, 0.02, 0.01)


def bar_view(theta_deg: float = 30.0) -> DetectorView:
    return make_view(bar_mask(theta_deg, 100, 20))


def test_view_geometry():
    view = bar_view()
    assert view.table_depth_m == pytest.approx(TABLE_DEPTH)
    assert view.pixel_size_m(BAR_TOP) == pytest.approx(PX_TOP)
    assert abs(int(view.mask.sum()) - 2000) <= 20


@pytest.mark.parametrize("theta", [0.0, 30.0, 77.0, 90.0, 145.0])
def test_pca_on_a_bar(theta):
    rows = baselines.pca(bar_view(theta))
    assert len(rows) == 1
    u, v, angle, opening, score = rows[0]
    assert np.hypot(u - CENTRE[0], v - CENTRE[1]) <= 1.0
    assert angle_error(angle, theta) <= 2.0
    assert opening == pytest.approx(20 * PX_TOP + 2 * C, abs=0.002)
    assert score == baselines.PCA_SCORE


@pytest.mark.parametrize("theta", [0.0, 30.0, 77.0, 90.0, 145.0])
def test_antipodal_on_a_bar(theta):
    view = bar_view(theta)
    rows = baselines.antipodal(view)
    assert 1 <= len(rows) <= baselines.TOP_K
    scores = [r[4] for r in rows]
    assert scores == sorted(scores, reverse=True)
    u, v, angle, opening, _ = rows[0]
    assert angle_error(angle, theta) <= 10.0  # the jaws close across the bar
    assert view.mask[int(round(v)), int(round(u))]
    assert 0.020 <= opening <= 0.020 + 2 * C + 0.003
    for u, v, angle, opening, _ in rows:  # every antipodal pair of a bar spans its width
        assert view.mask[int(round(v)), int(round(u))]
        assert angle_error(angle, theta) <= baselines.FRICTION_CONE_DEG
        assert opening <= MAX_OPENING - 1e-12


def test_antipodal_suppresses_near_duplicates():
    rows = baselines.antipodal(bar_view(30.0))
    for a in range(len(rows)):
        for b in range(a):
            near = np.hypot(rows[a][0] - rows[b][0], rows[a][1] - rows[b][1]) <= baselines.NMS_PX
            assert not (near and angle_error(rows[a][2], rows[b][2]) <= baselines.NMS_DEG)


def test_antipodal_avoids_a_pad_landing_on_a_neighbour():
    theta = 30.0
    a = np.radians(theta)
    across = np.array([np.sin(a), np.cos(a)])  # unit, perpendicular to the bar in (u, v)
    blob_c = np.array(CENTRE) + 21.0 * across  # where a pad of the centre grasp would land
    mask = bar_mask(theta, 100, 20) | bar_mask(theta, 24, 12, centre=tuple(blob_c))
    clear = baselines.antipodal(bar_view(theta))[0]
    blocked = baselines.antipodal(make_view(mask))[0]
    assert np.hypot(clear[0] - CENTRE[0], clear[1] - CENTRE[1]) <= 10.0
    along = np.array([np.cos(a), -np.sin(a)])
    assert abs(float(np.dot(np.array(blocked[:2]) - CENTRE, along))) >= 14.0  # pads now clear the blob
    assert blocked[4] < clear[4]


def test_antipodal_centres_stay_on_a_u_shape():
    # Outer face to outer face of the two prongs is antipodal and 40 mm wide, but centred in the slot.
    theta = 30.0
    a = np.radians(theta)
    along, across = np.array([np.cos(a), -np.sin(a)]), np.array([np.sin(a), np.cos(a)])
    c = np.array(CENTRE)
    mask = bar_mask(theta, 80, 10, centre=tuple(c + 15 * across)) | bar_mask(
        theta, 80, 10, centre=tuple(c - 15 * across)
    )
    mask |= bar_mask(theta, 10, 40, centre=tuple(c - 35 * along))
    rows = baselines.antipodal(make_view(mask))
    assert rows
    for u, v, *_ in rows:
        assert mask[int(round(v)), int(round(u))]


def test_too_wide_for_the_gripper():
    wide = make_view(bar_mask(20.0, 120, 120))  # >= 117 mm across every direction
    assert baselines.antipodal(wide) == []
    (row,) = baselines.pca(wide)
    (thin,) = baselines.pca(bar_view())
    assert row[4] < thin[4]
    assert row[3] == pytest.approx(MAX_OPENING)


@pytest.mark.parametrize("detect", DETECTORS)
def test_empty_mask(detect):
    assert detect(make_view(np.zeros((SIZE, SIZE), dtype=bool))) == []


@pytest.mark.parametrize("detect", DETECTORS)
def test_nan_depth_off_the_object_changes_nothing(detect):
    view = bar_view()
    depth = np.full((SIZE, SIZE), np.nan, dtype=np.float32)
    depth[view.mask] = BAR_TOP
    assert detect(make_view(view.mask, depth)) == detect(view)


def test_nan_depth_everywhere_falls_back_to_the_table():
    view = bar_view()
    nan = make_view(view.mask, np.full((SIZE, SIZE), np.nan, dtype=np.float32))
    (top,) = baselines.pca(view)
    (table,) = baselines.pca(nan)
    assert table[:3] == top[:3]
    # The same pixels measured at the table's depth: width scales by 0.84 / 0.82.
    assert table[3] - 2 * C == pytest.approx((top[3] - 2 * C) * TABLE_DEPTH / BAR_TOP, rel=1e-6)  # float32 depth
    rows = baselines.antipodal(nan)
    assert rows and angle_error(rows[0][2], 30.0) <= 10.0


def test_a_small_second_component_is_ignored():
    view = bar_view()
    mask = view.mask | bar_mask(0.0, 6, 6, centre=(60.2, 400.3))
    for detect in DETECTORS:
        rows = detect(make_view(mask))
        assert rows and np.hypot(rows[0][0] - CENTRE[0], rows[0][1] - CENTRE[1]) <= 50.0


@pytest.mark.parametrize("detect", DETECTORS)
@pytest.mark.parametrize(
    "mask",
    [
        bar_mask(30.0, 100, 20),
        bar_mask(20.0, 120, 120),
        bar_mask(0.0, 1, 1),
        bar_mask(45.0, 3, 30),
        np.zeros((SIZE, SIZE), bool),
    ],
    ids=["bar", "wide", "pixel", "sliver", "empty"],
)
def test_outputs_pass_the_seam(detect, mask):
    rows = detect(make_view(mask))
    assert all(isinstance(x, float) for row in rows for x in row)
    grasps = checked(rows, (SIZE, SIZE), MAX_OPENING, 1000)
    assert len(grasps) == len(rows)
