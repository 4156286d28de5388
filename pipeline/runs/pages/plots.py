"""The plots of report.html, drawn with matplotlib (Agg, imported when the first is drawn) and returned as SVG bytes.

Text stays text in the SVG (``svg.fonttype: none``: the browser draws it in a local sans-serif font,
nothing is fetched), and the SVG's ids are salted by a fixed string so the same data gives the same
bytes. Each function takes plain numbers and returns one figure's SVG.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence

from .rates import CONFIDENCE, Rate

FIGURE_WIDTH_IN = 9.0
"""Width of every plot, inches (at 72 px per inch in the page: 648 px)."""
ROW_HEIGHT_IN = 0.28
"""Height per group of a rate chart and per stage of the stage-time chart, inches."""
MIN_HEIGHT_IN = 1.8
"""Smallest plot height, inches (margins, axis labels)."""
MAX_GROUPS_PLOTTED = 40
"""A rate chart shows at most this many groups (the lowest rates); the table beside it lists all."""
LABEL_CHAR_IN = 0.07
"""Width of one character of an 8 pt axis label, inches (the left margin grows with the longest label)."""
LABEL_PAD_IN, BOTTOM_IN, TOP_IN, RIGHT_IN = 0.35, 0.6, 0.35, 0.2
"""Margins around the axes, inches: beside the labels, below (tick labels and axis label), above (title), right."""
GRADE_PANEL_GAP = 0.35
"""Space between the Grade chart's panels, as a fraction of a panel's width."""
FINAL_COLOR = "#1f5fa8"
FIRST_COLOR = "#d9822b"
SVG_SALT = "pickdemo-report"


def _figure(**kwargs):
    """A matplotlib Figure (the object API: no pyplot, no global figure list, 0.15 s less to import)."""
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def load() -> None:
    """Import matplotlib, its SVG backend and its font now (about 0.4 s): a bench calls this while
    its first trials run, so that the import hides behind them and writing the page after a Ctrl-C
    does not wait for it."""
    fig = _figure(figsize=(1, 1))
    fig.text(0.5, 0.5, "0")
    _svg(fig)


def _margins(fig, left_in: float, bottom_in: float = BOTTOM_IN, top_in: float = TOP_IN) -> None:
    """Fixed margins in inches (instead of a tight bounding box, which draws the figure twice)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=min(0.6, left_in / w), right=1 - RIGHT_IN / w, bottom=bottom_in / h, top=1 - top_in / h)


def _svg(fig) -> bytes:
    import matplotlib

    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": SVG_SALT}):
        fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


def _errors(rates: Sequence[Rate]) -> tuple[list[float], list[list[float]]]:
    """Percentages and their asymmetric error bars (below, above)."""
    values = [100.0 * (r.value or 0.0) for r in rates]
    low = [v - 100.0 * r.low for v, r in zip(values, rates, strict=True)]
    high = [100.0 * r.high - v for v, r in zip(values, rates, strict=True)]
    return values, [low, high]


def rate_chart(labels: Sequence[str], final: Sequence[Rate], first: Sequence[Rate] | None, title: str) -> bytes:
    """Success per group (one row each, top to bottom in the given order): final success as filled
    dots and first-attempt success (if given) as hollow ones, each with its Wilson interval. More than
    :data:`MAX_GROUPS_PLOTTED` groups: the lowest final rates only (the title says so)."""
    idx = list(range(len(labels)))
    if len(idx) > MAX_GROUPS_PLOTTED:
        idx = sorted(sorted(idx, key=lambda i: (final[i].value or 0.0, i))[:MAX_GROUPS_PLOTTED])
        title += f" (the {MAX_GROUPS_PLOTTED} lowest of {len(labels)})"
    height = max(MIN_HEIGHT_IN, ROW_HEIGHT_IN * len(idx) * (2 if first else 1) + 1.2)
    fig = _figure(figsize=(FIGURE_WIDTH_IN, height))
    ax = fig.subplots()
    ys = list(range(len(idx)))[::-1]
    offset = 0.18 if first else 0.0
    v, err = _errors([final[i] for i in idx])
    ax.errorbar(v, [y - offset for y in ys], xerr=err, fmt="o", color=FINAL_COLOR, capsize=3, label="final")
    if first:
        v1, err1 = _errors([first[i] for i in idx])
        ax.errorbar(
            v1,
            [y + offset for y in ys],
            xerr=err1,
            fmt="o",
            mfc="white",
            color=FIRST_COLOR,
            capsize=3,
            label="first attempt",
        )
    ax.set_yticks(ys, [f"{labels[i] or 'as configured'}  ({final[i].k}/{final[i].n})" for i in idx], fontsize=8)
    ax.set_xlim(-2, 102)
    ax.set_ylim(-0.7, len(idx) - 0.3)
    ax.set_xlabel(f"success, % (bars: {100 * CONFIDENCE:.0f} % Wilson interval)")
    ax.grid(axis="x", color="0.9")
    ax.set_title(title, fontsize=10, loc="left")
    ax.legend(fontsize=8, loc="lower left")
    ticks = [t.get_text() for t in ax.get_yticklabels()]
    _margins(fig, LABEL_PAD_IN + LABEL_CHAR_IN * max((len(t) for t in ticks), default=0))
    return _svg(fig)


def stage_chart(stage_ms: dict[str, list[float]], title: str) -> bytes:
    """Box plots of the wall time per stage (ms, log scale), one row per stage in the given order;
    whiskers at 1.5 IQR, outliers as dots, the median written beside each box."""
    from matplotlib.ticker import FuncFormatter

    names = [k for k, v in stage_ms.items() if v]
    fig = _figure(figsize=(FIGURE_WIDTH_IN, max(MIN_HEIGHT_IN, ROW_HEIGHT_IN * 1.6 * len(names) + 1.0)))
    ax = fig.subplots()
    data = [[max(x, 1e-3) for x in stage_ms[k]] for k in names][::-1]
    ax.boxplot(data, orientation="horizontal", widths=0.6, flierprops={"markersize": 3, "alpha": 0.5})
    ax.set_yticks(range(1, len(names) + 1), names[::-1], fontsize=8)
    ax.set_xscale("log")
    ax.minorticks_off()  # the minor ticks of a log axis, and its mathtext labels, cost most of the drawing
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.set_xlabel("wall time, ms (log scale)")
    ax.grid(axis="x", color="0.9")
    for y, values in enumerate(data, start=1):
        median = sorted(values)[len(values) // 2]
        ax.annotate(f"{median:.0f}" if median >= 10 else f"{median:.2g}", (median, y + 0.33), fontsize=7, ha="center")
    ax.set_title(title, fontsize=10, loc="left")
    _margins(fig, LABEL_PAD_IN + LABEL_CHAR_IN * max((len(n) for n in names), default=0))
    return _svg(fig)


def grade_chart(
    grades: Sequence[float], detect_ms: Sequence[float | None], n: Sequence[float | None], success: Sequence[Rate]
) -> bytes:
    """The paper's Fig. 21 with pick success added: median detection time, median n (candidates of
    step 12) and pick success (Wilson interval) against Grade, one panel each, Grade on a log axis."""
    fig = _figure(figsize=(FIGURE_WIDTH_IN * 1.2, 3.0))
    axes = fig.subplots(1, 3)
    order = sorted(range(len(grades)), key=lambda i: grades[i])
    g = [grades[i] for i in order]

    def panel(ax, values, label):
        pts = [(x, y) for x, y in zip(g, values, strict=True) if y is not None]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=FINAL_COLOR)
        ax.set_ylabel(label)

    panel(axes[0], [detect_ms[i] for i in order], "median detection, ms")
    panel(axes[1], [n[i] for i in order], "median n (candidates)")
    v, err = _errors([success[i] for i in order])
    axes[2].errorbar(g, v, yerr=err, fmt="o-", color=FINAL_COLOR, capsize=3)
    axes[2].set_ylabel("picked and placed, %")
    axes[2].set_ylim(-2, 102)
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xticks(g, [f"{x:g}" for x in g])
        ax.minorticks_off()
        ax.set_xlabel("Grade, deg")
        ax.grid(color="0.9")
    fig.suptitle("Grade trade-off: detection time, candidates and pick success", fontsize=10, x=0.01, ha="left")
    _margins(fig, 0.6, top_in=0.45)
    fig.subplots_adjust(wspace=GRADE_PANEL_GAP)
    return _svg(fig)


def sweep_chart(key: str, values: Sequence[float], curves: Mapping[str, Sequence[Rate]]) -> bytes:
    """Success against one setting's value (a noise curve): one line per named rate (e.g. picked
    and placed, first attempt; objects cleared, picks succeeded), each point with its Wilson
    interval, the values in increasing order on a linear axis."""
    fig = _figure(figsize=(FIGURE_WIDTH_IN, 3.2))
    ax = fig.subplots()
    order = sorted(range(len(values)), key=lambda i: values[i])
    x = [values[i] for i in order]
    for k, (name, rates) in enumerate(curves.items()):
        v, err = _errors([rates[i] for i in order])
        ax.errorbar(
            x,
            v,
            yerr=err,
            fmt="o-" if k == 0 else "s--",
            capsize=3,
            label=name,
            color=FINAL_COLOR if k == 0 else None,
            mfc=None if k == 0 else "none",
        )
    ax.set_xticks(x, [f"{v:g}" for v in x])
    ax.set_xlabel(key)
    ax.set_ylabel("%")
    ax.set_ylim(-2, 102)
    ax.grid(color="0.9")
    ax.legend(loc="lower left", fontsize=8, frameon=False)
    fig.suptitle(f"Success against {key}", fontsize=10, x=0.01, ha="left")
    _margins(fig, 0.6, top_in=0.45)
    return _svg(fig)


def calibration_error_chart(
    translation_mm: Sequence[float], success: Sequence[Rate], place_mm: Sequence[float | None]
) -> bytes:
    """Success (left, with Wilson intervals) and the median place error of the successes (right)
    against the estimated calibration's T_base_cam translation error, one point per calibration,
    sorted by that error."""
    fig = _figure(figsize=(FIGURE_WIDTH_IN, 3.2))
    left, right = fig.subplots(1, 2)
    order = sorted(range(len(translation_mm)), key=lambda i: translation_mm[i])
    x = [translation_mm[i] for i in order]
    v, err = _errors([success[i] for i in order])
    left.errorbar(x, v, yerr=err, fmt="o-", capsize=3, color=FINAL_COLOR)
    left.set_ylim(-2, 102)
    left.set_ylabel("picked and placed, %")
    placed = [(x[k], place_mm[i]) for k, i in enumerate(order) if place_mm[i] is not None]
    if placed:
        right.plot([a for a, _ in placed], [b for _, b in placed], "s-", color=FIRST_COLOR)
    right.set_ylim(bottom=0)
    right.set_ylabel("median place error, mm")
    for ax in (left, right):
        ax.set_xlabel("T_base_cam translation error, mm")
        ax.grid(color="0.9")
    fig.suptitle("Picks against the calibration's error", fontsize=10, x=0.01, ha="left")
    fig.subplots_adjust(wspace=GRADE_PANEL_GAP)
    _margins(fig, 0.6, top_in=0.45)
    return _svg(fig)


__all__ = ["calibration_error_chart", "grade_chart", "rate_chart", "stage_chart", "sweep_chart"]
