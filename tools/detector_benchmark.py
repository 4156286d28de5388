"""Detector benchmark: ``reference`` vs ``fast`` vs a lower bound, side by side, on one core.

Run ``python -m tools.detector_benchmark`` (or ``make bench-detector``). For each shape, stride
and Grade it prints the median wall time of

* ``reference`` — the literal loop (fewer repeats at stride 1: it takes seconds per run);
* ``fast`` — the default implementation;
* ``bound`` — only rotating the full canvas (nearest neighbour) plus one integral image per
  rotation: the work any rotate-then-scan implementation must at least do;

and the ratios reference/fast and fast/bound. The process pins itself to one CPU and OpenCV to one
thread. Absolute times drift on shared machines; the ratios are the figures to quote.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import statistics
import sys
import time
from collections.abc import Callable

import cv2
import numpy as np

from pipeline.detector import detect, synthetic
from pipeline.detector.binarize import binarize
from pipeline.detector.rotation import Canvas
from pipeline.settings import DetectorSettings, load_settings

SHAPES = {"scissors": synthetic.scissors, "pliers": synthetic.pliers}
GRADES = (1.0, 5.0, 10.0, 20.0)
STRIDES = (10, 1)


def median_time(fn: Callable[[], object], repeat: int, warmup: int = 1) -> float:
    """Median wall time of ``fn()`` over ``repeat`` runs after ``warmup`` untimed ones, s."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def lower_bound(im_hb: np.ndarray, p: DetectorSettings) -> None:
    """Rotate the whole canvas for every angle and take one integral image of each."""
    canvas = Canvas(im_hb.shape[0])
    side = canvas.side
    for M in canvas.forward(p.angles_deg):
        rot = cv2.warpAffine(im_hb, M, (side, side), flags=cv2.INTER_NEAREST, borderValue=0)
        cv2.integral(rot, sdepth=cv2.CV_32S)


def run(
    shapes: list[str],
    grades: tuple[float, ...],
    strides: tuple[int, ...],
    repeat: int,
    ref_repeat: int,
    ref_repeat_stride1: int,
    log=print,
) -> list[dict]:
    base = load_settings().detector
    rows = []
    for name in shapes:
        image = SHAPES[name]()
        im_hb = binarize(image, base.work_size, base.threshold).im_hb
        for stride in strides:
            for grade in grades:
                p = DetectorSettings.model_validate(base.model_dump() | {"grade_deg": grade, "stride": stride})
                n_ref = ref_repeat_stride1 if stride == 1 else ref_repeat
                t_ref = median_time(functools.partial(detect, image, p, "reference"), n_ref, warmup=0)
                t_fast = median_time(functools.partial(detect, image, p, "fast"), repeat, warmup=3)
                t_bound = median_time(functools.partial(lower_bound, im_hb, p), repeat, warmup=3)
                n = detect(image, p, "fast").n_candidates
                row = dict(
                    shape=name,
                    stride=stride,
                    grade=grade,
                    n=n,
                    reference_ms=t_ref * 1e3,
                    fast_ms=t_fast * 1e3,
                    bound_ms=t_bound * 1e3,
                    reference_over_fast=t_ref / t_fast,
                    fast_over_bound=t_fast / t_bound,
                )
                rows.append(row)
                log(_format_row(row))
    return rows


HEADER = f"{'shape':>9} {'stride':>6} {'Grade':>5} {'n':>6} {'reference ms':>13} {'fast ms':>9} {'bound ms':>9} {'ref/fast':>9} {'fast/bound':>10}"


def _format_row(r: dict) -> str:
    return (
        f"{r['shape']:>9} {r['stride']:>6} {r['grade']:>5g} {r['n']:>6} {r['reference_ms']:>13.1f} "
        f"{r['fast_ms']:>9.2f} {r['bound_ms']:>9.2f} {r['reference_over_fast']:>8.0f}x {r['fast_over_bound']:>9.2f}x"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.detector_benchmark", description=__doc__.splitlines()[0])
    ap.add_argument("--shapes", default=",".join(SHAPES), help="comma-separated: " + ", ".join(SHAPES))
    ap.add_argument("--grades", default=",".join(f"{g:g}" for g in GRADES))
    ap.add_argument("--strides", default=",".join(str(s) for s in STRIDES))
    ap.add_argument("--repeat", type=int, default=21, help="runs per fast/bound median (default 21)")
    ap.add_argument("--ref-repeat", type=int, default=3, help="reference runs at stride > 1 (default 3)")
    ap.add_argument("--ref-repeat-stride1", type=int, default=1, help="reference runs at stride 1 (default 1)")
    ap.add_argument("--cpu", type=int, default=None, help="CPU to pin to (default: the last one)")
    ap.add_argument("--json", action="store_true", help="print one JSON object on stdout instead of the table")
    args = ap.parse_args(argv)
    try:
        shapes = [s for s in args.shapes.split(",") if s]
        unknown = [s for s in shapes if s not in SHAPES]
        if unknown:
            raise ValueError(f"unknown shape {unknown[0]!r}")
        grades = tuple(float(g) for g in args.grades.split(","))
        strides = tuple(int(s) for s in args.strides.split(","))
    except ValueError as exc:
        print(f"benchmark: error: {exc}", file=sys.stderr)
        return 2
    cpus = sorted(os.sched_getaffinity(0))
    cpu = args.cpu if args.cpu is not None else cpus[-1]
    os.sched_setaffinity(0, {cpu})
    cv2.setNumThreads(1)
    log = (lambda s: print(s, file=sys.stderr, flush=True)) if args.json else (lambda s: print(s, flush=True))
    log(
        f"one core (cpu {cpu}), OpenCV threads 1, numpy {np.__version__}, OpenCV {cv2.__version__}; medians of {args.repeat} (fast, bound)"
    )
    log(HEADER)
    rows = run(shapes, grades, strides, args.repeat, args.ref_repeat, args.ref_repeat_stride1, log)
    if args.json:
        print(json.dumps({"rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
