"""The paper's rotation-step study (Tables 2-4, Fig. 21, Eq. 9-10): run the detector for many Grades.

For each Grade: the detection time, the distance to the centroid of the largest-area cut (step 15)
and of the best-fit cut (step 16), the winning criterion g, the number of possible grasps n and
the final distance; with Grade 1 in the sweep also Eq. 9's prediction ``n1 / Grade`` and Eq. 10's
relative error.
"""

from __future__ import annotations

import statistics
from dataclasses import asdict, dataclass

import numpy as np

from ..settings import DetectorSettings
from . import detect


@dataclass(frozen=True)
class SweepRow:
    """One line of the paper's Tables 2-3 (distances in work-frame pixels, time in seconds)."""

    grade_deg: float
    time_s: float
    found: bool
    distance_largest_area_px: float | None
    distance_best_fit_px: float | None
    criterion: str | None
    n: int
    distance_px: float | None
    n_times_grade: float
    n_calculated: float | None  # Eq. 9: n1 / Grade (needs Grade 1 in the sweep)
    relative_error_pct: float | None  # Eq. 10


def sweep(
    image: np.ndarray, p: DetectorSettings, grades: list[float], impl: str = "fast", repeat: int = 1, progress=None
) -> list[SweepRow]:
    """Detect once per Grade (time = median of ``repeat`` runs). ``progress(i)`` is called per Grade."""
    raw = []
    detect(image, p, impl)  # warm-up: the first calls pay for caches and lazy imports
    for i, grade in enumerate(grades):
        q = DetectorSettings.model_validate(p.model_dump() | {"grade_deg": grade})
        runs = [detect(image, q, impl) for _ in range(repeat)]
        raw.append((grade, statistics.median(r.time_s for r in runs), runs[-1]))
        if progress is not None:
            progress(i)
    n1 = next((g.n_candidates for grade, _, g in raw if grade == 1), None)
    rows = []
    for grade, t, g in raw:
        n_calc = n1 / grade if n1 is not None else None
        err = abs(g.n_candidates - n_calc) / n_calc * 100.0 if n_calc else None
        rows.append(
            SweepRow(
                grade_deg=grade,
                time_s=t,
                found=g.found,
                distance_largest_area_px=g.distance_largest_area_px,
                distance_best_fit_px=g.distance_best_fit_px,
                criterion=g.criterion,
                n=g.n_candidates,
                distance_px=g.distance_px,
                n_times_grade=g.n_candidates * grade,
                n_calculated=n_calc,
                relative_error_pct=err,
            )
        )
    return rows


def format_table(rows: list[SweepRow]) -> str:
    """A plain-text table with the columns of Tables 2-3 plus Eq. 9-10."""

    def f(x, spec):
        return "-" if x is None else format(x, spec)

    head = f"{'Grade':>6} {'time ms':>9} {'d_area':>7} {'d_fit':>7} {'g':>13} {'n':>5} {'distance':>8} {'n*Grade':>8} {'n1/Grade':>9} {'ER %':>6}"
    lines = [head, "-" * len(head)]
    for r in rows:
        g = r.criterion.replace("_", " ") if r.criterion else "not found"
        lines.append(
            f"{r.grade_deg:>6g} {r.time_s * 1000:>9.2f} {f(r.distance_largest_area_px, '7.1f'):>7} "
            f"{f(r.distance_best_fit_px, '7.1f'):>7} {g:>13} {r.n:>5} {f(r.distance_px, '8.1f'):>8} "
            f"{r.n_times_grade:>8g} {f(r.n_calculated, '9.2f'):>9} {f(r.relative_error_pct, '6.2f'):>6}"
        )
    return "\n".join(lines)


def rows_json(rows: list[SweepRow]) -> list[dict]:
    return [asdict(r) for r in rows]


def plot(rows: list[SweepRow], title: str):
    """A figure like the paper's Fig. 21: n, distance and time against Grade."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grades = [r.grade_deg for r in rows]
    fig, ax_n = plt.subplots(figsize=(7.5, 4.5))
    ax_n.plot(grades, [r.n for r in rows], "o-", color="tab:blue", label="n (possible grasps)")
    ax_n.plot(
        grades,
        [np.nan if r.distance_px is None else r.distance_px for r in rows],
        "^-",
        color="tab:green",
        label="distance to centroid (work px)",
    )
    ax_n.set_xlabel("Grade (deg)")
    ax_n.set_ylabel("n, distance (px)")
    ax_t = ax_n.twinx()
    ax_t.plot(grades, [r.time_s * 1000 for r in rows], "s--", color="tab:red", label="time (ms)")
    ax_t.set_ylabel("time (ms)", color="tab:red")
    handles = ax_n.get_legend_handles_labels()[0] + ax_t.get_legend_handles_labels()[0]
    ax_n.legend(handles, [str(h.get_label()) for h in handles], loc="upper right")
    ax_n.set_title(title)
    ax_n.grid(alpha=0.3)
    fig.tight_layout()
    return fig
