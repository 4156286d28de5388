"""``report.html`` of one run folder (``pickdemo run``, ``pickdemo clear``): its pictures, key figures and video.

The page is built from what the folder holds, after its pictures and ``report.json`` are written
(:func:`write_run_page`): the outcome, the key figures of the report (grasp in pixels and in the
world, the score, the limits, the wall time per stage; for a clearing run the objects cleared and
every pick), each attempt of a retried cycle, the pictures (``camera.png``, ``binary.png``,
``grasp.png``, ``attempt_<k>.png``, ``trajectory.svg``; ``picks.png`` of a clearing run) and
``video.mp4`` when ``--video`` was given (embedded up to ``report.video_embed_max_mb``, else linked).
Only the folder's own regular files are embedded (:class:`~pipeline.input_files.FolderFiles`): a
picture that is a link out of the folder, a FIFO or a device is left out and noted.
Self-contained like the bench's page (:mod:`pipeline.runs.pages.html`).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ... import atomic
from ...input_files import FolderFiles
from . import html as h
from .bench_sections import poster

PAGE_NAME = "report.html"
VIDEO_NAME = "video.mp4"
PICTURES = (
    ("camera.png", "what the camera saw"),
    ("binary.png", "the binarized work image (the paper's imHN)"),
    ("grasp.png", "the detection (the paper's Fig. 11) with the grasp's world coordinates"),
    ("picks.png", "every pick's detection on the scene (red: the chosen box; blue: every candidate)"),
    ("trajectory.svg", "joint position, velocity, acceleration and jerk against their limits"),
)
"""The run folder's pictures in page order, with their captions (attempt_<k>.png follow grasp.png)."""
ATTEMPT = re.compile(r"attempt_(\d+)\.png")


def _fmt(value: Any, digits: int = 1) -> str:
    if isinstance(value, bool) or value is None:
        return {True: "yes", False: "no", None: "-"}[value]
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def _pairs(rows: list[tuple[str, Any]]) -> str:
    return h.table(["", "value"], [[h.esc(k), h.esc(_fmt(v))] for k, v in rows], text_columns=(0, 1))


def _pick_figures(r: dict[str, Any]) -> str:
    pixel = (r.get("grasp") or {}).get("pixel") or {}
    world = (r.get("grasp") or {}).get("world") or {}
    score = r.get("score") or {}
    limits = r.get("limits") or {}
    rows: list[tuple[str, Any]] = [
        ("object, seed", f"{r.get('object')}, {r.get('seed')}"),
        ("picked and placed", r.get("success")),
        ("at the first attempt", r.get("first_attempt_success")),
        ("failure reason", r.get("failure_reason")),
        ("attempts", len(r.get("attempts") or [])),
        ("faults", ", ".join(r.get("faults") or []) or "none"),
        ("grasp pixel u, v (camera px), Ang (deg)", _xy(pixel, ("u", "v", "angle_deg"))),
        ("candidates n, criterion", f"{pixel.get('n_candidates', '-')}, {pixel.get('criterion', '-')}"),
        ("grasp world x, y, z (m), yaw (deg)", _xy(world, ("x_m", "y_m", "z_m", "yaw_deg"), 3)),
        ("opening (mm)", None if "opening_m" not in world else 1000 * world["opening_m"]),
        ("lift (mm)", score.get("lift_height_mm")),
        ("place error (mm)", score.get("place_error_mm")),
        ("slip in the hand, lift to set-down (mm)", score.get("slip_mm")),
        ("yaw error (deg)", score.get("yaw_error_deg")),
        (
            "turn at the lift (deg), pad gap change (mm)",
            _xy(score.get("place_turn") or {}, ("turn_deg", "gap_change_mm"), 2),
        ),
        ("turned in the pads: set back down", (score.get("place_turn") or {}).get("slipped")),
        ("release: left the fingers, shakes", _release(score.get("release"))),
        ("object physics", _physics(r.get("object_physics"))),
        ("grasp offset from the true centroid (mm)", score.get("grasp_offset_true_mm")),
        ("limits respected", limits.get("respected")),
        (
            "peak velocity / acceleration / jerk over limit",
            _xy(limits, ("velocity_max_ratio", "acceleration_max_ratio", "jerk_max_ratio"), 2),
        ),
        ("unwanted contacts", None if "unwanted_contacts" not in score else len(score["unwanted_contacts"])),
    ]
    return _pairs(rows)


def _release(release: dict[str, Any] | None) -> str | None:
    if not release:
        return None
    left = "yes" if not release.get("held_after_release") else "after shaking" if release.get("freed") else "no"
    return f"{left}, {release.get('shakes', 0)}"


def _physics(physics: dict[str, Any] | None) -> str | None:
    if not physics:
        return None
    flags = "; ".join(physics.get("flags") or []) or "plausible"
    return f"inertia {physics.get('inertia')}: {flags}"


def _xy(d: dict[str, Any], keys: tuple[str, ...], digits: int = 1) -> str | None:
    if not all(isinstance(d.get(k), int | float) for k in keys):
        return None
    return ", ".join(f"{d[k]:.{digits}f}" for k in keys)


def _timings(r: dict[str, Any]) -> str:
    t = r.get("timings_s") or {}
    return h.table(["stage", "wall ms"], [[h.esc(k), f"{1000 * v:.1f}"] for k, v in t.items()], text_columns=(0,))


def _attempts(r: dict[str, Any]) -> str:
    attempts = r.get("attempts") or []
    if len(attempts) < 2:
        return ""
    rows = []
    for a in attempts:
        px = a.get("pixel") or {}
        rows.append(
            [
                str(a.get("index")),
                h.mark(bool(a.get("success"))),
                h.esc(a.get("failure_reason") or "-"),
                h.esc(_xy(px, ("u", "v", "angle_deg")) or "-"),
                f"{1000 * sum((a.get('timings_s') or {}).values()):.0f}",
            ]
        )
    return h.section(
        "Attempts",
        h.table(["attempt", "success", "failure reason", "u, v, Ang", "wall ms"], rows, text_columns=(2, 3)),
        anchor="attempts",
    )


def _clear_figures(r: dict[str, Any]) -> str:
    rows: list[tuple[str, Any]] = [
        ("layout, seed", f"{r.get('layout')}, {r.get('seed')}"),
        ("objects", ", ".join(r.get("objects") or [])),
        ("cleared", f"{r.get('n_cleared')} of {r.get('n_objects')} ({_fmt(r.get('percent_cleared'), 0)} %)"),
        ("picks", r.get("attempts")),
        (
            "grasp success rate",
            None if r.get("grasp_success_rate") is None else f"{100 * r['grasp_success_rate']:.0f} %",
        ),
        ("the loop ended", r.get("end_reason")),
        ("knocked off the table", ", ".join(r.get("knocked_off") or []) or "-"),
        ("out of the camera's view", ", ".join(r.get("out_of_view") or []) or "-"),
        ("median wall time per pick (s)", r.get("median_pick_wall_s")),
    ]
    return _pairs(rows)


def _picks(r: dict[str, Any]) -> str:
    picks = r.get("picks") or []
    if not picks:
        return ""
    rows = [
        [
            str(p.get("index")),
            h.esc(p.get("object") or "-"),
            h.mark(bool(p.get("success"))),
            h.esc(p.get("reason") or "-"),
            str(p.get("n_objects_seen")),
            f"{1000 * sum((p.get('timings_s') or {}).values()):.0f}",
        ]
        for p in picks
    ]
    return h.section(
        "Picks",
        h.table(
            ["pick", "object", "in the bin", "reason", "objects seen", "wall ms"],
            rows,
            row_classes=["" if p.get("success") else "fail" for p in picks],
            text_columns=(1, 3),
        ),
        anchor="picks",
    )


def _mime(name: str) -> str:
    return "image/svg+xml" if name.endswith(".svg") else "image/png"


def _picture_names(folder: Path) -> list[tuple[str, str]]:
    """The names of the pictures the folder may hold, in page order, with their captions."""
    numbered = {int(m.group(1)): p.name for p in folder.glob("attempt_*.png") if (m := ATTEMPT.fullmatch(p.name))}
    out = []
    for name, caption in PICTURES:
        out.append((name, caption))
        if name == "grasp.png":
            out += [(numbered[k], f"attempt {k}'s detection") for k in sorted(numbered)]
    return out


def run_page(folder: Path, report: dict[str, Any], video_embed_max_mb: float, files: FolderFiles | None = None) -> str:
    """The run folder's page (module notes); its pictures and video read through ``files`` (by
    default a :class:`~pipeline.input_files.FolderFiles` of ``folder``, no size cap: the files it
    leaves out are in its ``skipped``)."""
    folder = Path(folder)
    files = files or FolderFiles(folder)
    clear = report.get("task") == "clear"
    ok = bool(report.get("success"))
    outcome = "SUCCESS" if ok else f"FAILED: {report.get('failure_reason')}"
    robot = (report.get("robot") or {}).get("name")
    where = f"robot {robot}, folder {folder}" if robot else f"folder {folder}"
    body = [f'<p class="{"ok" if ok else "bad"}">{h.esc(outcome)}</p>', h.note(where)]
    body.append(h.section("Key figures", _clear_figures(report) if clear else _pick_figures(report), anchor="figures"))
    body.append(_picks(report) if clear else _attempts(report))
    body.append(h.section("Wall time per stage", _timings(report), anchor="timings"))
    pictures = []
    for name, caption in _picture_names(folder):
        if (data := files.read(name)) is not None:
            pictures.append(
                f"<figure>{h.image(data, caption, _mime(name))}<figcaption>{h.esc(name)}: {h.esc(caption)}</figcaption></figure>"
            )
    if pictures:
        body.append(h.section("Pictures", f'<div class="pictures">{"".join(pictures)}</div>', anchor="pictures"))
    if (shown := h.video_source(files, VIDEO_NAME, video_embed_max_mb)) is not None:
        src, size_mb = shown
        body.append(
            h.section(
                "Video",
                f"<figure>{h.video(src, VIDEO_NAME, poster(files, VIDEO_NAME))}<figcaption>{VIDEO_NAME}: the side camera ({size_mb:.1f} MB)</figcaption></figure>",
                anchor="video",
            )
        )
    title = f"pickdemo {'clear' if clear else 'run'}: {folder.name}"
    return h.document(title, "\n".join(b for b in body if b))


def write_run_page(
    folder: Path, report: dict[str, Any], video_embed_max_mb: float, files: FolderFiles | None = None
) -> Path:
    """Atomically write the run folder's ``report.html``; returns its path. ``files``: as :func:`run_page`."""
    return atomic.write_text(Path(folder) / PAGE_NAME, run_page(folder, report, video_embed_max_mb, files))


__all__ = ["run_page", "write_run_page"]
