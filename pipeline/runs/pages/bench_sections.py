"""The sections of a bench's report.html (:mod:`pipeline.runs.pages.bench_page` puts them together).

Each function takes the trials as (key, report) pairs in bench order and returns one ``<section>``
of HTML (:mod:`pipeline.runs.pages.html`), its plots from :mod:`pipeline.runs.pages.plots` and its
rates with 95 % Wilson intervals (:mod:`pipeline.runs.pages.rates`). Reports are read with ``.get``: a
trial that raised or whose worker died has no score, grasp or attempts, and still gets its row.
"""

from __future__ import annotations

import re
import statistics
from collections.abc import Callable, Sequence
from pathlib import PurePosixPath

from ...input_files import FolderFiles
from ...settings import ReportSettings
from ..bench_videos import BenchVideo
from ..medians import median_or_none
from ..trials_table import reason_kind, trial_rows
from . import html as h
from . import plots as report_plots
from .items import I, Item, PickItem, final_rate, first_rate, group
from .rates import Rate

PICTURES_DIR = "trials"
"""Sub-folder of a bench's trial pictures (``<key>.png`` beside ``<key>.json``)."""
TABLE_STAGES = ("capture", "perceive", "detect", "plan", "execute", "total_wall")
"""Stage times shown in the page's trial table (``trials.csv`` has every stage)."""


def fmt(value: float | None, digits: int = 0) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def natural_key(name: str) -> list[tuple[int, int | str]]:
    """Sort key that orders embedded numbers by value: primitive_2 before primitive_10."""
    return [(0, int(part)) if part.isdigit() else (1, part) for part in re.split(r"(\d+)", name) if part]


def grid_key(conditions: Sequence[str]) -> str | None:
    """The settings key of a ``--grid`` bench (every condition ``KEY=V`` with one dotted KEY), else None."""
    keys = {c.partition("=")[0] for c in conditions}
    if len(keys) == 1 and all("=" in c for c in conditions):
        key = keys.pop()
        return key if "." in key else None
    return None


def sweep_values(conditions: Sequence[str]) -> tuple[str, list[float]] | None:
    """(KEY, values) when every condition is ``KEY=number`` with one KEY and there are at least
    two (a ``--grid`` or a ``--faults KEY=V1/V2/...`` sweep), else None."""
    keys = {c.partition("=")[0] for c in conditions}
    if len(conditions) < 2 or len(keys) != 1 or not all("=" in c for c in conditions):
        return None
    try:
        return keys.pop(), [float(c.partition("=")[2]) for c in conditions]
    except ValueError:
        return None


def sweep_section(groups: dict[str, list[I]], curves: dict[str, Callable[[Sequence[I]], Rate]]) -> str:
    """Success against the swept value (:func:`sweep_values`), one curve per entry of ``curves``
    (a name and the rate it reads off a condition's trials); empty when the conditions are no sweep."""
    sweep = sweep_values(list(groups))
    if sweep is None:
        return ""
    key, values = sweep
    rates = {name: [fn(items) for items in groups.values()] for name, fn in curves.items()}
    order = sorted(range(len(values)), key=lambda i: values[i])
    rows = [[f"{values[i]:g}"] + [rate_cell(rates[name][i]) for name in curves] for i in order]
    return h.section(
        f"Success against {key}",
        h.figure(report_plots.sweep_chart(key, values, rates), f"Success against {key}"),
        h.table([key, *(f"{n} (95 % CI)" for n in curves)], rows),
        anchor="sweep",
    )


def _detect_ms(items: Sequence[PickItem]) -> float | None:
    v = [1000.0 * r["timings_s"]["detect"] for _, r in items if "detect" in (r.get("timings_s") or {})]
    return median_or_none(v)


def _candidates(items: Sequence[PickItem]) -> float | None:
    v = [((r.get("grasp") or {}).get("pixel") or {}).get("n_candidates") for _, r in items]
    return median_or_none([float(x) for x in v if isinstance(x, int)])


# --- sections ----------------------------------------------------------------------------------------


def rate_cell(r: Rate) -> str:
    return h.esc(r.text())


def rate_section(title: str, groups: dict[str, list[PickItem]], extra: bool, anchor: str) -> str:
    """A chart and a table of final and first-attempt success per group (with the grasp success, the
    detection time and n when ``extra``: the detector comparison of ``--grid task.detector=...``)."""
    labels = list(groups)
    final = [final_rate(v) for v in groups.values()]
    first = [first_rate(v) for v in groups.values()]
    header = ["", "trials", "final success (95 % CI)", "first attempt (95 % CI)", "attempts"]
    header += ["grasp success", "median detect ms", "median n"] if extra else []
    header += ["failures"]
    rows = []
    for name, f, a, items in zip(labels, final, first, groups.values(), strict=True):
        fails = _reason_counts(items)
        row = [h.esc(name or "as configured"), str(f.n), rate_cell(f), rate_cell(a)]
        row += [str(sum(max(1, len(r.get("attempts", []))) for _, r in items))]
        row += [_grasp_rate(items), fmt(_detect_ms(items)), fmt(_candidates(items))] if extra else []
        row += [h.esc(", ".join(f"{k} x{v}" for k, v in fails.items()) or "-")]
        rows.append(row)
    chart = report_plots.rate_chart(labels, final, first, title)
    return h.section(
        title, h.figure(chart, title), h.table(header, rows, text_columns=(0, len(header) - 1)), anchor=anchor
    )


def _grasp_rate(items: Sequence[PickItem]) -> str:
    """The share of trials whose object was lifted and held (the GSR), as a percentage."""
    if not items:
        return "-"
    return f"{100 * sum(bool(r.get('grasp_success')) for _, r in items) / len(items):.0f} %"


def _reason_counts(items: Sequence[Item]) -> dict[str, int]:
    out: dict[str, int] = {}
    for _, r in items:
        if not r.get("success"):
            kind = reason_kind(r.get("failure_reason"))
            out[kind] = out.get(kind, 0) + 1
    return dict(sorted(out.items(), key=lambda kv: (-kv[1], kv[0])))


def trial_link(key: str) -> str:
    return f'<a href="#t-{h.esc(key)}">{h.esc(key)}</a>'


def failures_section(items: Sequence[Item], what: str) -> str:
    failed = [(k, r) for k, r in items if not r.get("success")]
    if not failed:
        return h.section("Failure reasons", h.note(f"No failed {what}."), anchor="failures")
    groups = group(failed, lambda r: reason_kind(r.get("failure_reason")))
    rows = [
        [h.esc(kind), str(len(v)), ", ".join(trial_link(k) for k, _ in v)]
        for kind, v in sorted(groups.items(), key=lambda kv: (-len(kv[1]), kv[0]))
    ]
    return h.section(
        "Failure reasons",
        h.note(f"{len(failed)} of {len(items)} {what} failed; numbers in a reason are shown as #."),
        h.table(["reason", "count", what], rows, text_columns=(0, 2)),
        anchor="failures",
    )


STAGE_CHART_MIN_SAMPLES = 5
"""Fewer values per stage than this: the stage times as a table alone (a box plot of one to four
values says nothing the table does not, and drawing it costs a one-trial bench 0.15 s)."""


def stages_section(stage_s: dict[str, list[float]], what: str) -> str:
    stage_ms = {k: [1000.0 * x for x in v] for k, v in stage_s.items() if v}
    if not stage_ms:
        return ""
    rows = []
    for k, v in stage_ms.items():
        q = statistics.quantiles(v, n=10, method="inclusive") if len(v) > 1 else [v[0]] * 9
        rows.append([h.esc(k), str(len(v)), fmt(q[0], 1), fmt(statistics.median(v), 1), fmt(q[-1], 1), fmt(max(v), 1)])
    title = f"Stage times per {what}"
    enough = max(len(v) for v in stage_ms.values()) >= STAGE_CHART_MIN_SAMPLES
    return h.section(
        title,
        h.figure(report_plots.stage_chart(stage_ms, title), title) if enough else "",
        h.table(["stage", "n", "p10 ms", "median ms", "p90 ms", "max ms"], rows, text_columns=(0,)),
        anchor="stages",
    )


def grade_section(groups: dict[str, list[PickItem]]) -> str:
    grades, detect, n, success = [], [], [], []
    for name, items in groups.items():
        try:
            grades.append(float(name.partition("=")[2]))
        except ValueError:
            return ""
        detect.append(_detect_ms(items))
        n.append(_candidates(items))
        success.append(final_rate(items))
    rows = [
        [f"{g:g} deg", fmt(d), fmt(c), rate_cell(s)]
        for g, d, c, s in sorted(zip(grades, detect, n, success, strict=True))
    ]
    return h.section(
        "Grade trade-off",
        h.note(
            "The paper's Fig. 21 (detection time and candidates n against the rotation step Grade) with pick success added."
        ),
        h.figure(report_plots.grade_chart(grades, detect, n, success), "Grade trade-off"),
        h.table(["Grade", "median detect ms", "median n", "picked and placed (95 % CI)"], rows),
        anchor="grade",
    )


def gallery_selection(items: Sequence[Item], failures_max: int, successes_max: int) -> tuple[list[Item], int, int]:
    """The gallery's trials: every failure (in bench order) up to ``failures_max``, then up to
    ``successes_max`` successes spread evenly over the bench; also the numbers of failures and
    successes there are."""
    failed = [i for i in items if not i[1].get("success")]
    ok = [i for i in items if i[1].get("success")]
    if successes_max and len(ok) > successes_max:
        step = len(ok) / successes_max
        sample = [ok[int(k * step)] for k in range(successes_max)]
    else:
        sample = ok[:successes_max]
    return failed[:failures_max] + sample, len(failed), len(ok)


def gallery_section(items: Sequence[Item], files: FolderFiles, s: ReportSettings, what: str) -> str:
    """The trials' grasp overlays (``trials/<key>.png`` of the bench folder ``files`` reads)."""
    chosen, n_failed, n_ok = gallery_selection(items, s.gallery_failures_max, s.gallery_successes_max)
    if not chosen:
        return ""
    shown_failed = sum(not r.get("success") for _, r in chosen)
    tiles = []
    for key, r in chosen:
        png = files.read(f"{PICTURES_DIR}/{key}.png")
        pic = '<div class="note">no picture</div>' if png is None else h.image(png, f"grasp overlay of {key}")
        outcome = "success" if r.get("success") else f"FAILED: {r.get('failure_reason')}"
        cls = "tile" if r.get("success") else "tile fail"
        tiles.append(
            f'<div class="{cls}"><a href="#t-{h.esc(key)}">{pic}<div>{_breakable(key)}</div><div>{h.esc(outcome)}</div></a></div>'
        )
    counts = (
        f"Showing {shown_failed} of {n_failed} failed and {len(chosen) - shown_failed} of {n_ok} successful {what} "
        f"({len(chosen)} of {len(items)}); failures first, red."
    )
    legend = " Each picture is the detection view (binarized work image): red box the grasp, green cross the centroid; a retried cycle shows every attempt."
    return h.section(
        "Grasp overlays",
        h.note(counts + (legend if what == "trials" else " Each picture shows every pick's detection on the scene.")),
        f'<div class="gallery">{"".join(tiles)}</div>',
        anchor="gallery",
    )


def _breakable(key: str) -> str:
    """A trial key that wraps after its underscores (``scissors_open_<wbr>14001``), not mid-word."""
    return h.esc(key).replace("_", "_<wbr>")


def poster(files: FolderFiles, video_name: str) -> bytes | None:
    """The poster of the folder's video ``video_name`` (its middle frame, ``<stem>_poster.png``
    written beside it by the recorder), if there is one."""
    video = PurePosixPath(video_name)
    return files.read(str(video.with_name(f"{video.stem}_poster.png")))


def videos_section(videos: Sequence[BenchVideo], files: FolderFiles, max_mb: float) -> str:
    """The re-run videos (``videos/<key>.mp4`` of the bench folder ``files`` reads)."""
    if not videos:
        return ""
    parts = []
    for v in videos:
        try:
            name = v.path.relative_to(files.folder).as_posix()
        except ValueError:
            continue
        shown = h.video_source(files, name, max_mb)
        if shown is None:
            continue
        src, size_mb = shown
        again = ""
        if v.success is not None:
            same = v.recorded_success is None or v.success == v.recorded_success
            again = "success" if v.success else f"FAILED: {v.failure_reason}"
            again = f"re-run: {again}" + ("" if same else " (the bench's run differed)")
        where = "embedded" if isinstance(src, bytes) else f"file {src}"
        parts.append(
            f"<figure>{h.video(src, v.key, poster(files, name))}<figcaption>{trial_link(v.key)}: {h.esc(again)} "
            f"({size_mb:.1f} MB, {h.esc(where)})</figcaption></figure>"
        )
    return h.section(
        "Videos",
        h.note(
            "Trials re-run with the side camera after the bench (failures first); a cycle is deterministic given its seed."
        ),
        f'<div class="pictures">{"".join(parts)}</div>',
        anchor="videos",
    )


def trials_section(items: Sequence[Item], clear: bool) -> str:
    columns, rows = trial_rows(items)
    stages = [f"{s}_ms" for s in TABLE_STAGES if f"{s}_ms" in columns]
    if clear:
        fields = [
            "key",
            "layout",
            "seed",
            "condition",
            "success",
            "n_cleared",
            "n_objects",
            "attempts",
            "successful_picks",
            "failure_reason",
        ]
        head = [
            "scene",
            "layout",
            "seed",
            "condition",
            "cleared all",
            "cleared",
            "objects",
            "picks",
            "picks ok",
            "end reason",
        ]
    else:
        fields = [
            "key",
            "object",
            "seed",
            "condition",
            "success",
            "first_attempt_success",
            "failure_reason",
            "attempts",
            "n_candidates",
            "place_error_mm",
        ]
        head = [
            "trial",
            "object",
            "seed",
            "condition",
            "success",
            "first attempt",
            "failure reason",
            "attempts",
            "n",
            "place error mm",
        ]
    if not any(r.get("condition") for r in rows):
        i = fields.index("condition")
        del fields[i], head[i]
    head += [s.removesuffix("_ms").replace("total_wall", "total") + " ms" for s in stages]
    cells = []
    for row in rows:
        line = []
        for f in fields:
            v = row.get(f)
            if f in ("success", "first_attempt_success"):
                line.append(h.mark(bool(v)))
            elif isinstance(v, float):
                line.append(fmt(v, 1))
            else:
                line.append(h.esc(v if v is not None else "-"))
        line += [fmt(row.get(s)) for s in stages]
        cells.append(line)
    text = [i for i, f in enumerate(fields) if f in ("key", "object", "layout", "condition", "failure_reason")]
    return h.section(
        "Every trial" if not clear else "Every scene",
        h.note(f"{len(rows)} rows; failures in red. trials.csv beside this page has every column and stage."),
        '<div class="scroll">'
        + h.table(
            head,
            cells,
            row_classes=["" if r["success"] else "fail" for r in rows],
            text_columns=text,
            row_ids=[f"t-{r['key']}" for r in rows],
            table_id="trials",
        )
        + "</div>",
        anchor="all-trials",
    )
