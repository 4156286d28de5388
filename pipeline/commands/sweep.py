"""``pickdemo sweep IMAGE --grades ...``: the paper's Tables 2-3 and Fig. 21 for one image."""

from __future__ import annotations

import argparse
from pathlib import Path

from tqdm import tqdm

from .. import atomic
from ..detector import IMPLEMENTATIONS, load_image
from ..detector.sweep import format_table, plot, rows_json, sweep
from ..errors import EXIT_OK, InputError
from ..settings import MIN_GRADE_DEG
from .common import add_binarize_argument, add_config_arguments, info, print_json, settings_from

NAME = "sweep"
DEFAULT_GRADES = "1,2,3,4,5,10,20,30,40,50,60,70,80,90"


def _grades(text: str) -> list[float]:
    try:
        grades = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--grades {text[:60]!r}: expected comma-separated numbers, e.g. 1,5,10") from None
    bad = [g for g in grades if not MIN_GRADE_DEG <= g < 180]  # also NaN and inf
    if not grades or bad:
        raise InputError(f"--grades {text[:60]!r}: every Grade must be in [{MIN_GRADE_DEG:g}, 180) degrees")
    return grades


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("image", metavar="IMAGE")
    p.add_argument(
        "--grades", default=DEFAULT_GRADES, help=f"comma-separated Grades in degrees (default {DEFAULT_GRADES})"
    )
    add_config_arguments(p)
    add_binarize_argument(p)
    p.add_argument("--impl", choices=sorted(IMPLEMENTATIONS), default="fast")
    p.add_argument(
        "--repeat", type=int, default=3, metavar="N", help="time each Grade as the median of N runs (default 3)"
    )
    p.add_argument("--plot", metavar="PNG", help="write a plot like the paper's Fig. 21")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    grades = _grades(args.grades)
    if args.repeat < 1:
        raise InputError(f"--repeat {args.repeat}: must be at least 1")
    if args.plot is not None:
        atomic.check_output_file(args.plot, "--plot", atomic.FIGURE_SUFFIXES)
    p = settings_from(args).detector
    from ..resources import user_or_shipped

    if str(args.image).strip():  # an empty path stays empty: its reader names the problem
        args.image = str(user_or_shipped(args.image))  # a shipped example image from anywhere
    image = load_image(args.image, p.image_max_pixels, p.image_max_mb)
    with tqdm(total=len(grades), desc="sweep", unit="grade", disable=None, leave=False) as bar:
        rows = sweep(image, p, grades, args.impl, args.repeat, progress=lambda i: bar.update())
    if args.plot is not None:
        import matplotlib.pyplot as plt

        fig = plot(rows, f"{Path(args.image).name}: A={p.A} B={p.B} stride={p.stride} ({args.impl}, {p.binarization})")
        atomic.write_figure(args.plot, fig)
        plt.close(fig)
    if args.json:
        print_json(
            {
                "image": str(args.image),
                "impl": args.impl,
                "params": p.model_dump(),
                "rows": rows_json(rows),
                "plot": args.plot,
            }
        )
    else:
        print(format_table(rows), flush=True)
        if args.plot is not None:
            info(f"plot written to {args.plot}")
    return EXIT_OK
