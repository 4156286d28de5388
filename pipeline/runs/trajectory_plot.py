"""``trajectory.svg``: the executed joint trajectory against its limits, four panels, as SVG text.

Position, velocity, acceleration and jerk over simulated time, one trace per joint, the limits as
dotted lines in the joint's colour, the phases shaded and named above the top panel, the joints'
legend beside it, and each limited panel titled with its peak share of the limit.

Written as SVG elements straight from numpy rather than drawn with matplotlib: the run folder is
the product of every ``pickdemo run``, and importing and rasterizing matplotlib took 0.8 s of a
0.5 s cycle (issue 23). The plot is vector (sharp at any zoom, 60-90 KB), its text is text, and
the same trajectory gives the same bytes. Each trace is drawn through as few of its samples as
keep it within a quarter pixel of all of them (:func:`simplify`), so no peak is lost.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from html import escape

import numpy as np

WIDTH_PX, PANEL_HEIGHT_PX = 1100, 230
"""The plot's width and each panel's height, px."""
LEFT_PX, RIGHT_PX, TOP_PX, BOTTOM_PX, GAP_PX = 78, 150, 56, 46, 34
"""Margins: left (tick labels, axis label), right (the legend), top (phase names), bottom (time
axis), and between panels (each panel's title)."""
FONT_PX = 12
"""Tick label and title size, px (phase names and the legend: one smaller)."""
TARGET_TICKS = 5
"""About this many ticks per axis."""
Y_PAD = 0.05
"""Space above and below the data and limits, as a share of their span."""
COLORS = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)
"""One colour per joint (the tab10 palette), in joint order, repeating after ten."""
PHASE_SHADE = "#ebebeb"
"""Every other phase's background."""
TOLERANCE_PX = 0.25
"""A trace is drawn through as few of its points as keep it within this of every sample, px."""
SHORT_PHASE_SHARE = 0.05
"""A phase shorter than this share of the trajectory shares its label with its short neighbours."""
PANELS = (
    ("position (rad)", None),
    ("velocity (rad/s)", "velocity"),
    ("acceleration (rad/s²)", "acceleration"),
    ("jerk (rad/s³)", "jerk"),
)
"""Each panel's axis label and the limit it is drawn against."""


def nice_ticks(lo: float, hi: float, target: int = TARGET_TICKS) -> list[float]:
    """About ``target`` round tick values (1, 2, 2.5 or 5 times a power of ten apart) in [lo, hi]."""
    span = hi - lo
    if not math.isfinite(span) or span <= 0.0:
        return [lo]
    raw = span / target
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * mag >= raw * (1 - 1e-9))
    first = math.ceil(lo / step - 1e-9)
    last = math.floor(hi / step + 1e-9)
    return [round(k * step, 12) for k in range(first, last + 1)]


def label_groups(phases: Sequence[tuple[str, float, float]]) -> list[tuple[str, float, float]]:
    """(label, start s, end s): consecutive short phases (the set-down, the stop and the release last
    a few hundredths of a second) as one "a + b + c" label, so their names do not print over each other."""
    if not phases:
        return []
    short = (phases[-1][2] - phases[0][1]) * SHORT_PHASE_SHARE
    out: list[tuple[str, float, float]] = []
    run: list[tuple[str, float, float]] = []
    for p in phases:
        if p[2] - p[1] < short:
            run.append(p)
            continue
        if run:
            out.append((" + ".join(r[0] for r in run), run[0][1], run[-1][2]))
            run = []
        out.append(p)
    if run:
        out.append((" + ".join(r[0] for r in run), run[0][1], run[-1][2]))
    return out


def simplify(xs: np.ndarray, ys: np.ndarray, tolerance: float = TOLERANCE_PX) -> np.ndarray:
    """Indices of the points of the line ``(xs, ys)`` that keep every other point within ``tolerance``
    of the line through them (Ramer-Douglas-Peucker; the ends are always kept)."""
    n = len(xs)
    keep = np.zeros(n, dtype=bool)
    keep[[0, n - 1]] = True
    spans = [(0, n - 1)]
    while spans:
        a, b = spans.pop()
        if b - a < 2:
            continue
        dx, dy = xs[b] - xs[a], ys[b] - ys[a]
        px, py = xs[a + 1 : b] - xs[a], ys[a + 1 : b] - ys[a]
        length = math.hypot(dx, dy)
        d = np.abs(px * dy - py * dx) / length if length > 0 else np.hypot(px, py)
        k = int(np.argmax(d))
        if d[k] > tolerance:
            keep[a + 1 + k] = True
            spans += [(a, a + 1 + k), (a + 1 + k, b)]
    return np.flatnonzero(keep)


def _polyline(xs: np.ndarray, ys: np.ndarray, color: str, width: float, dash: str | None = None) -> str:
    points = " ".join(f"{x:.1f},{y:.1f}" for x, y in zip(xs, ys, strict=True))
    dashed = f' stroke-dasharray="{dash}"' if dash else ""
    return f'<polyline points="{points}" fill="none" stroke="{color}" stroke-width="{width}"{dashed}/>'


def _text(x: float, y: float, text: str, size: int = FONT_PX, anchor: str = "middle", extra: str = "") -> str:
    return f'<text x="{x:.1f}" y="{y:.1f}" font-size="{size}" text-anchor="{anchor}"{extra}>{escape(text)}</text>'


def trajectory_svg(
    t_s: np.ndarray,
    series: Sequence[np.ndarray],
    limits: dict[str, np.ndarray],
    joint_names: Sequence[str],
    phases: Sequence[tuple[str, float, float]],
) -> str:
    """The four-panel plot as SVG text.

    Args:
        t_s: (N,) simulated time, s.
        series: position, velocity, acceleration and jerk, each (N, dof): rad, rad/s, rad/s², rad/s³.
        limits: "velocity", "acceleration", "jerk" -> (dof,) bounds (drawn at plus and minus).
        joint_names: dof names, for the legend.
        phases: (name, start s, end s) spans, shaded every other one and named above the top panel.
    """
    t = np.asarray(t_s, dtype=float)
    t0, t1 = (float(t[0]), float(t[-1])) if len(t) else (0.0, 1.0)
    if t1 <= t0:
        t1 = t0 + 1.0
    plot_w = WIDTH_PX - LEFT_PX - RIGHT_PX
    height = TOP_PX + len(PANELS) * PANEL_HEIGHT_PX + (len(PANELS) - 1) * GAP_PX + BOTTOM_PX

    def x_of(v: np.ndarray | float) -> np.ndarray:
        return LEFT_PX + (np.asarray(v, dtype=float) - t0) / (t1 - t0) * plot_w

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH_PX}" height="{height}" '
        f'viewBox="0 0 {WIDTH_PX} {height}" font-family="sans-serif">',
        f'<rect width="{WIDTH_PX}" height="{height}" fill="white"/>',
    ]
    x_ticks = nice_ticks(t0, t1)
    for k, ((label, key), data) in enumerate(zip(PANELS, series, strict=True)):
        top = TOP_PX + k * (PANEL_HEIGHT_PX + GAP_PX)
        limit = None if key is None else np.asarray(limits[key], dtype=float)
        last = k == len(PANELS) - 1
        out += _panel(top, np.asarray(data, dtype=float), limit, key, label, t, x_of, x_ticks, phases, last)
    for k, (name, a, b) in enumerate(label_groups(phases)):
        y = TOP_PX - 8 - 15 * (k % 2)  # staggered: short phases side by side stay readable
        out.append(_text(float(x_of((a + b) / 2)), y, name, FONT_PX - 1))
    for j, name in enumerate(joint_names):
        y = TOP_PX + 14 + 18 * j
        x = WIDTH_PX - RIGHT_PX + 14
        color = COLORS[j % len(COLORS)]
        out.append(f'<line x1="{x}" y1="{y - 4}" x2="{x + 22}" y2="{y - 4}" stroke="{color}" stroke-width="2"/>')
        out.append(_text(x + 28, y, name, FONT_PX - 1, "start"))
    out.append(_text(LEFT_PX + plot_w / 2, height - 10, "time (s, simulated)"))
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _panel(
    top: float,
    data: np.ndarray,
    limit: np.ndarray | None,
    key: str | None,
    label: str,
    t: np.ndarray,
    x_of: Callable[[np.ndarray | float], np.ndarray],
    x_ticks: list[float],
    phases: Sequence[tuple[str, float, float]],
    last: bool,
) -> list[str]:
    """One panel's elements: shading, grid, ticks, traces, limits, title and axis label."""
    plot_w = WIDTH_PX - LEFT_PX - RIGHT_PX
    bottom = top + PANEL_HEIGHT_PX
    values = [data.ravel()] + ([limit, -limit] if limit is not None else [])
    finite = np.concatenate(values)
    finite = finite[np.isfinite(finite)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (-1.0, 1.0)
    if hi - lo < 1e-12:
        lo, hi = lo - 1.0, hi + 1.0
    pad = (hi - lo) * Y_PAD
    lo, hi = lo - pad, hi + pad

    def y_of(v: np.ndarray | float) -> np.ndarray:
        return bottom - (np.asarray(v, dtype=float) - lo) / (hi - lo) * PANEL_HEIGHT_PX

    clip = f"panel{int(top)}"
    out = [
        f'<clipPath id="{clip}"><rect x="{LEFT_PX}" y="{top}" width="{plot_w}" height="{PANEL_HEIGHT_PX}"/></clipPath>',
        f'<g clip-path="url(#{clip})">',
    ]
    for k, (_name, a, b) in enumerate(phases):
        if k % 2 == 0:
            xa, xb = float(x_of(a)), float(x_of(b))
            out.append(
                f'<rect x="{xa:.1f}" y="{top}" width="{xb - xa:.1f}" height="{PANEL_HEIGHT_PX}" fill="{PHASE_SHADE}"/>'
            )
    for v in nice_ticks(lo, hi):
        y = float(y_of(v))
        out.append(f'<line x1="{LEFT_PX}" y1="{y:.1f}" x2="{LEFT_PX + plot_w}" y2="{y:.1f}" stroke="#dddddd"/>')
    for j in range(data.shape[1]):
        color = COLORS[j % len(COLORS)]
        xs, ys = x_of(t), y_of(data[:, j])
        kept = simplify(xs, ys)
        out.append(_polyline(xs[kept], ys[kept], color, 1.2))
        if limit is not None:
            for bound in (limit[j], -limit[j]):
                y = float(y_of(bound))
                out.append(_polyline(np.array([LEFT_PX, LEFT_PX + plot_w]), np.array([y, y]), color, 0.8, "2 3"))
    out.append("</g>")
    out.append(
        f'<rect x="{LEFT_PX}" y="{top}" width="{plot_w}" height="{PANEL_HEIGHT_PX}" fill="none" stroke="#333333"/>'
    )
    for v in nice_ticks(lo, hi):
        y = float(y_of(v))
        out.append(_text(LEFT_PX - 6, y + 4, f"{v:g}", anchor="end"))
    for v in x_ticks:
        x = float(x_of(v))
        out.append(f'<line x1="{x:.1f}" y1="{bottom}" x2="{x:.1f}" y2="{bottom + 4}" stroke="#333333"/>')
        if last:
            out.append(_text(x, bottom + 17, f"{v:g}"))
    middle = top + PANEL_HEIGHT_PX / 2
    out.append(_text(18, middle, label, extra=f' transform="rotate(-90 18 {middle:.1f})"'))
    if limit is not None and data.size:
        peak = float((np.abs(data).max(axis=0) / limit).max())
        out.append(_text(LEFT_PX + plot_w, top - 6, f"peak |{key}| / limit: max {peak:.2f}", anchor="end"))
    return out


__all__ = ["label_groups", "nice_ticks", "simplify", "trajectory_svg"]
