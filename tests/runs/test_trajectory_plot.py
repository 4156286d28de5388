"""trajectory.svg: the four panels, their limits and phases, simplification that keeps peaks."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from pipeline.runs.trajectory_plot import label_groups, nice_ticks, simplify, trajectory_svg

SVG = "{http://www.w3.org/2000/svg}"


def _plot(n=2000, dof=3):
    t = np.arange(n) / 240
    q = np.sin(np.outer(t, [1.0, 2.0, 3.0][:dof]))
    jerk = np.zeros_like(q)
    jerk[n // 2, 1] = 80.0  # one sample's spike
    lim = {"velocity": np.ones(dof), "acceleration": np.full(dof, 10.0), "jerk": np.full(dof, 100.0)}
    phases = [("approach", 0.0, t[-1] / 2), ("hold", t[-1] / 2, t[-1])]
    return trajectory_svg(t, (q, q, q, jerk), lim, ["a", "b", "c"][:dof], phases)


def test_the_plot_is_valid_svg_with_four_titled_panels_a_legend_and_the_phases():
    root = ET.fromstring(_plot())
    texts = [e.text for e in root.iter(f"{SVG}text")]
    for label in ("position (rad)", "velocity (rad/s)", "acceleration (rad/s²)", "jerk (rad/s³)"):
        assert label in texts
    assert "peak |jerk| / limit: max 0.80" in texts  # the spike's 80 over the limit's 100
    assert {"a", "b", "c", "approach", "hold", "time (s, simulated)"} <= set(texts)
    # three traces and three pairs of limit lines per limited panel, three traces on the first
    assert len(list(root.iter(f"{SVG}polyline"))) == 3 + 3 * (3 + 6)


def test_a_one_sample_spike_survives_the_simplification():
    root = ET.fromstring(_plot())
    jerk_traces = list(root.iter(f"{SVG}polyline"))[-9:]
    trace_b = [p for p in jerk_traces if p.get("stroke") == "#ff7f0e" and not p.get("stroke-dasharray")][0]
    ys = [float(pt.split(",")[1]) for pt in trace_b.get("points").split()]
    assert max(ys) - min(ys) > 50  # the spike reaches far up the 230 px panel


def test_the_same_trajectory_gives_the_same_bytes_and_a_small_file():
    a, b = _plot(), _plot()
    assert a == b
    assert len(a) < 60_000  # 12 smooth traces of 2000 samples, simplified


def test_simplify_keeps_the_ends_and_corners_and_drops_collinear_points():
    xs = np.arange(11, dtype=float)
    ys = np.where(xs <= 5, xs, 10 - xs)  # a tent: up, then down
    assert list(simplify(xs, ys)) == [0, 5, 10]
    assert list(simplify(xs, np.zeros(11))) == [0, 10]


@pytest.mark.parametrize(
    ("lo", "hi", "want"),
    [(0, 7, [0, 2, 4, 6]), (-2.3, 2.3, [-2, -1, 0, 1, 2]), (0, 1e4, [0, 2000, 4000, 6000, 8000, 10000])],
)
def test_ticks_are_round_numbers_inside_the_range(lo, hi, want):
    assert nice_ticks(lo, hi) == want


def test_short_phases_share_one_label():
    phases = [
        ("transport", 0.0, 1.0),
        ("set_down", 1.0, 1.01),
        ("stop", 1.01, 1.02),
        ("release", 1.02, 1.03),
        ("home", 1.03, 2.0),
    ]
    assert [g[0] for g in label_groups(phases)] == ["transport", "set_down + stop + release", "home"]
