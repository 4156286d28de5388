"""Run folders and what goes in them: ``logs/<UTC time>_<object>_<seed>/``.

Everything is written atomically (:mod:`pipeline.atomic`): ``report.json`` last, so a folder with a
report is a complete run. Plots use matplotlib's Agg backend (headless).
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import os
import platform
import re
from pathlib import Path
from typing import Any

import numpy as np

from .. import atomic

LOGS_SUBDIR = "logs"
DISTRIBUTION = "pickdemo"


def utc_stamp(now: _dt.datetime | None = None) -> str:
    """``20261212T210455Z``: sortable, filesystem-safe UTC time."""
    now = now or _dt.datetime.now(_dt.timezone.utc)
    return now.strftime("%Y%m%dT%H%M%SZ")


def logs_dir() -> Path:
    """``logs/`` of the current directory: where runs go unless ``--out`` says otherwise."""
    return Path.cwd() / LOGS_SUBDIR


def run_dir(object_name: str, seed: int, root: Path | None = None) -> Path:
    """A new, unique run folder ``<root>/<UTC time>_<object>_<seed>`` (created)."""
    base = (root or logs_dir()) / f"{utc_stamp()}_{atomic.safe_name(object_name, 'object')}_{seed}"
    os.makedirs(base.parent, exist_ok=True)
    path, k = base, 1
    while True:  # mkdir itself decides: two runs starting in the same second get different folders
        try:
            path.mkdir()
            return path
        except FileExistsError:
            k += 1
            path = base.with_name(f"{base.name}-{k}")


def package_versions() -> dict[str, str]:
    """Installed versions of this package and of what it requires (from its own metadata), and Python's."""
    out = {"python": platform.python_version()}
    try:
        requires = importlib.metadata.requires(DISTRIBUTION) or []
    except importlib.metadata.PackageNotFoundError:
        requires = []
    names = [re.split(r"[\s<>=!~;\[]", r, maxsplit=1)[0] for r in requires if "extra ==" not in r]
    for name in [DISTRIBUTION, *names]:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            pass
    return out


def write_report(folder: Path, report: dict[str, Any]) -> Path:
    """Atomically write ``report.json`` into ``folder``."""
    return atomic.write_json(Path(folder) / "report.json", report)


def plot_trajectory(
    t_s: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    jerk: np.ndarray,
    limits: dict[str, np.ndarray],
    joint_names: list[str],
    phases: list[tuple[str, float, float]],
):
    """Joint position, velocity, acceleration and jerk over time with their limits (4 panels).

    Args:
        t_s: (N,) time, s. q, qd, qdd, jerk: (N, dof) rad, rad/s, rad/s^2, rad/s^3.
        limits: "velocity", "acceleration", "jerk" -> (dof,) bounds.
        phases: (name, start_s, end_s) spans shaded and labelled on every panel.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(TRAJECTORY_WIDTH_IN, TRAJECTORY_HEIGHT_IN), sharex=True)
    panels = [
        ("position (rad)", q, None),
        ("velocity (rad/s)", qd, "velocity"),
        ("acceleration (rad/s²)", qdd, "acceleration"),
        ("jerk (rad/s³)", jerk, "jerk"),
    ]
    colors = plt.cm.tab10(np.arange(q.shape[1]))
    for ax, (label, data, key) in zip(axes, panels, strict=False):
        for j in range(data.shape[1]):
            ax.plot(t_s, data[:, j], color=colors[j], lw=1.0, label=joint_names[j] if key is None else None)
            if key is not None:
                lim = float(limits[key][j])
                ax.axhline(lim, color=colors[j], lw=0.6, ls=":")
                ax.axhline(-lim, color=colors[j], lw=0.6, ls=":")
        if key is not None:
            peak = np.abs(data).max(axis=0) / np.asarray(limits[key])
            ax.set_title(f"peak |{key}| / limit: max {peak.max():.2f}", fontsize=9, loc="right")
        ax.set_ylabel(label)
        for k, (_name, t0, t1) in enumerate(phases):
            if k % 2 == 0:
                ax.axvspan(t0, t1, color="0.92", lw=0)
    for k, (name, t0, t1) in enumerate(_label_groups(phases)):
        axes[0].text(
            (t0 + t1) / 2,
            1.01 + 0.07 * (k % 2),  # staggered: short phases side by side stay readable
            name,
            transform=axes[0].get_xaxis_transform(),
            ha="center",
            va="bottom",
            fontsize=7,
        )
    # The joints' legend beside the top panel, where it covers no trace.
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.005, 1.0), borderaxespad=0.0, frameon=False)
    axes[-1].set_xlabel("time (s, simulated)")
    fig.subplots_adjust(**TRAJECTORY_MARGINS)  # fixed margins: tight_layout costs a draw of its own
    return fig


TRAJECTORY_WIDTH_IN, TRAJECTORY_HEIGHT_IN = 11.0, 11.0
"""trajectory.png's size, inches (at the figure's dpi): four panels and the legend beside them."""
TRAJECTORY_MARGINS = {"left": 0.08, "right": 0.86, "top": 0.95, "bottom": 0.05, "hspace": 0.22}
"""Its margins as figure fractions: the legend in the right margin, the phase names above the top panel."""


SHORT_PHASE_SHARE = 0.05
"""A phase shorter than this share of the trajectory shares its label with its short neighbours."""


def _label_groups(phases: list[tuple[str, float, float]]) -> list[tuple[str, float, float]]:
    """(label, start s, end s) for the trajectory plot: consecutive short phases (the set-down, the
    stop and the release last a few hundredths of a second) as one "a + b + c" label, so their names
    do not print over each other."""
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
