"""Known answers for each step of the paper's Fig. 1, on synthetic images, for both implementations."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.detector import NO_BACKGROUND, NO_GRIP_ZONE, detect
from pipeline.detector import synthetic as syn
from tests.conftest import with_params

IMPLS = ["fast", "reference"]


def angle_error(a: float, b: float) -> float:
    """Smallest difference between two line directions, degrees (period 180)."""
    d = abs(a - b) % 180.0
    return min(d, 180.0 - d)


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("bar_deg", [0.0, 30.0, 60.0, 120.0, 32.0, 147.0])
def test_bar_angle_within_half_grade(detector_params, impl, bar_deg):
    # With IncMax = Grade / 2 only the rotation nearest the bar's direction can pass step 10.
    p = with_params(detector_params, inc_max_deg=detector_params.grade_deg / 2)
    g = detect(syn.bar(bar_deg, length=160, thickness=14), p, impl)
    assert g.found
    assert angle_error(g.angle_deg, bar_deg) <= p.grade_deg / 2 + 1e-9
    # The box centre is off the bar's axis by at most the slack between bar and tips.
    c = (219 / 2.0, 219 / 2.0)
    d = np.array([np.cos(np.radians(bar_deg)), -np.sin(np.radians(bar_deg))])
    rel = np.array([g.u_work - c[0], g.v_work - c[1]])
    slack = (p.A - 2 * p.tip_rows - 14) / 2.0
    assert abs(rel[0] * d[1] - rel[1] * d[0]) <= slack + 1.0  # perpendicular distance, work px


@pytest.mark.parametrize("bar_deg", [0.0, 30.0, 60.0, 120.0])
def test_bar_angle_within_inc_max_with_table1(detector_params, bar_deg):
    # With the paper's Table 1 values the cut may be up to IncMax off the section.
    g = detect(syn.bar(bar_deg, length=160, thickness=14), detector_params)
    assert g.found
    assert angle_error(g.angle_deg, bar_deg) <= detector_params.inc_max_deg + 1e-9


@pytest.mark.parametrize("impl", IMPLS)
def test_disc_wider_than_opening_has_no_grip_zone(detector_params, impl):
    g = detect(syn.disc(radius=45), detector_params, impl)
    assert not g.found and g.n_candidates == 0 and g.reason == NO_GRIP_ZONE
    assert g.u is None and g.angle_deg is None


def hbar(thickness: int, size: int = 120, top: int = 40, cap: int = 15) -> np.ndarray:
    """A horizontal bar of exactly ``thickness`` rows across the image, with 60-row end caps
    ``cap`` columns wide: any box that reaches a cap touches its tip rows (step 8), so only boxes
    on the bar's uniform section can pass."""
    img = syn.blank(size)
    img[top : top + thickness, :] = syn.BLACK
    mid = top + thickness // 2
    img[mid - 30 : mid + 30, :cap] = syn.BLACK
    img[mid - 30 : mid + 30, size - cap :] = syn.BLACK
    return img


def _step_params(base, **kw):
    # One rotation pair (0 and 90 deg) and stride 1, so box positions cover every row offset.
    # B = 60 columns: a section up to 48 rows thick is still longer than it is thick, so its
    # ellipse's major axis is horizontal and step 10 lets it through.
    return with_params(base, **({"work_size": 120, "grade_deg": 90, "stride": 1, "B": 60} | kw))


@pytest.mark.parametrize("impl", IMPLS)
def test_step8_rejects_sections_touching_the_tip_rows(detector_params, impl):
    # Steps 9 and 11 are switched off (Pmax 100 %, wh 0): only step 8 can reject.
    p = _step_params(detector_params, pmax_pct=100, wh_pct=0)
    fits = detect(hbar(48), p, impl)  # rows 1..48 of 50
    touches = detect(hbar(49), p, impl)
    assert fits.found
    assert not touches.found


@pytest.mark.parametrize("impl", IMPLS)
def test_step9_rejects_too_thin_and_too_thick(detector_params, impl):
    p = _step_params(detector_params, wh_pct=0)  # step 11 off; Min = 600 px, Max = 2700 px
    thin_ok = detect(hbar(11), p, impl)  # S2 = 660
    too_thin = detect(hbar(10), p, impl)  # S2 = 600
    thick_ok = detect(hbar(44), p, impl)  # S2 = 2640
    too_thick = detect(hbar(45), p, impl)  # S2 = 2700
    assert thin_ok.found and thick_ok.found
    assert not too_thin.found and not too_thick.found


@pytest.mark.parametrize("impl", IMPLS)
def test_step10_rejects_tilted_sections(detector_params, impl):
    p = _step_params(detector_params, B=30)  # IncMax 15
    assert detect(syn.bar(10, length=90, thickness=12, size=120), p, impl).found
    tilted = detect(syn.bar(25, length=90, thickness=12, size=120), p, impl)
    assert not tilted.found
    assert detect(syn.bar(25, length=90, thickness=12, size=120), with_params(p, inc_max_deg=30), impl).found


def _bar_with_specks(speck: int) -> np.ndarray:
    """A bar exactly filling the gap between the tips (40 rows of 50) with specks right above it,
    every 10 columns, so the only box position that fits the bar has specks under its top tip."""
    img = hbar(40)  # rows 40..79
    for u in range(0, 120, 10):
        img[38 - speck : 38, u : u + speck] = syn.BLACK  # rows 36..37, under the top tip
    return img


@pytest.mark.parametrize("impl", IMPLS)
def test_step11_tolerates_small_specks_not_larger_ones(detector_params, impl):
    p = _step_params(detector_params)  # fp = 5 rows, Pw = 588 of 600 tip pixels: at most 12 specks
    clean = detect(hbar(40), p, impl)
    small = detect(_bar_with_specks(1), p, impl)  # 6 speck pixels per box
    large = detect(_bar_with_specks(2), p, impl)  # 24 speck pixels per box
    assert clean.found and small.found
    assert not large.found


def _bar_and_ellipses(centre_is_rect: bool) -> np.ndarray:
    import cv2

    img = syn.blank(220)
    c = 110
    if centre_is_rect:
        syn.draw_bar(img, (c, c), 40, 12, 0)
        for du in (-75, 75):
            cv2.ellipse(img, (c + du, c), (40, 13), 0, 0, 360, syn.BLACK, -1)
    else:
        cv2.ellipse(img, (c, c), (40, 13), 0, 0, 360, syn.BLACK, -1)
        for du in (-75, 75):
            syn.draw_bar(img, (c + du, c), 40, 12, 0)
    return img


@pytest.mark.parametrize("impl", IMPLS)
def test_step17_best_fit_wins_when_the_rectangle_is_central(detector_params, impl):
    # The ellipses have the largest cuts (step 15) but lie 75 px from the centroid; the
    # perfectly rectangular bar (step 16, fit gap 0) is at the centroid.
    g = detect(_bar_and_ellipses(centre_is_rect=True), detector_params, impl)
    assert g.found and g.criterion == "best_fit"
    assert g.candidates.fit_gap[g.winner] == 0
    assert g.distance_best_fit_px < 20 < 60 < g.distance_largest_area_px


@pytest.mark.parametrize("impl", IMPLS)
def test_step17_largest_area_wins_when_the_big_section_is_central(detector_params, impl):
    g = detect(_bar_and_ellipses(centre_is_rect=False), detector_params, impl)
    assert g.found and g.criterion == "largest_area"
    assert g.distance_largest_area_px < 20 < 60 < g.distance_best_fit_px
    top10 = np.sort(g.candidates.s2)[::-1][: detector_params.top_k_area]
    assert g.candidates.s2[g.winner] >= top10[-1]


def test_step15_takes_smallest_inclination_among_ten_largest(detector_params):
    g = detect(syn.pliers(), detector_params)
    c = g.candidates
    order = np.lexsort((np.arange(len(c)), -c.s2))[: detector_params.top_k_area]
    incs = [abs(c.inc_deg(int(i))) for i in order]
    from pipeline.detector.criteria import select

    sel = select(c, g.centroid_uv_work, detector_params.top_k_area)
    assert sel.largest_area in order
    assert abs(c.inc_deg(sel.largest_area)) == min(incs)
    assert c.fit_gap[sel.best_fit] == c.fit_gap.min()


def test_all_white_finds_nothing(detector_params):
    g = detect(syn.blank(100), detector_params)
    assert not g.found and g.reason == NO_GRIP_ZONE and g.centroid_uv is None


def test_all_black_has_no_background(detector_params):
    g = detect(np.zeros((60, 90), np.uint8), detector_params)
    assert not g.found and g.reason == NO_BACKGROUND


def test_candidates_are_within_the_object_and_counted(detector_params):
    g = detect(syn.scissors(), detector_params)
    im = g.binarized.im_hb
    assert g.n_candidates == len(g.candidates) > 0
    for u, v in g.candidates.uv_work:
        # Every box centre lies in the work image, and its cut holds object pixels (S2 > Min > 0).
        assert 0 <= u < im.shape[1] and 0 <= v < im.shape[0]
    assert np.all(g.candidates.s2 > 0.2 * 50 * 30)


@pytest.mark.parametrize("impl", ["fast", "reference"])
def test_step10_a_bar_thicker_than_the_fingers_edges_pass_and_the_ellipse_fails(detector_params, impl):
    """The cell's derived box (B = 9 px): a 14 px bar at 30 deg. The paper's ellipse of a cut that
    is thicker than it is long points along the closing axis, so step 10 rejects every cut; the
    edges measure the section's own direction."""
    box = dict(A=39, B=9, pg_pct=19.5, pmin_pct=5.0, stride=5)
    img = syn.bar(30.0, 150, 14)
    ellipse = detect(img, with_params(detector_params, **box), impl)
    edges = detect(img, with_params(detector_params, inclination="edges", **box), impl)
    assert not ellipse.found
    assert edges.found
    assert abs((edges.angle_deg - 30.0 + 90) % 180 - 90) <= detector_params.inc_max_deg
    c = edges.candidates
    true = (30.0 - c.angle_deg + 90) % 180 - 90
    assert np.abs(c.edge_inc_deg - true).max() < 8.0  # every stored cut measures its true inclination


def test_step10_edges_reject_a_tilted_thick_bar_and_pass_it_straight(detector_params):
    box = dict(A=39, B=9, pg_pct=19.5, pmin_pct=5.0, stride=5, grade_deg=90.0, inclination="edges")
    p = with_params(detector_params, **box)
    assert detect(syn.bar(0.0, 150, 14), p).found  # searched at 0 and 90 deg: the straight cut
    assert not detect(syn.bar(30.0, 150, 14), p).found  # 30 deg off both searched angles
