"""``pickdemo detect IMAGE``: run the paper's grasp detector on one image."""

from __future__ import annotations

import argparse
import statistics

from .. import atomic
from ..detector import IMPLEMENTATIONS, detect, load_image
from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from .common import add_binarize_argument, add_config_arguments, info, print_json, settings_from

NAME = "detect"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "image", metavar="IMAGE", help="image file (PNG, JPEG, ...), object on a white background (--binarize fixed)"
    )
    add_config_arguments(p)
    add_binarize_argument(p)
    p.add_argument(
        "--impl", choices=sorted(IMPLEMENTATIONS), default="fast", help="detector implementation (default fast)"
    )
    p.add_argument("--repeat", type=int, default=1, metavar="N", help="run N times; time_s is the median")
    p.add_argument("--overlay", metavar="PNG", help="write the paper's Fig. 11 view of the result")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    if args.repeat < 1:
        raise InputError(f"--repeat {args.repeat}: must be at least 1")
    if args.overlay is not None:
        atomic.check_output_file(args.overlay, "--overlay", atomic.IMAGE_SUFFIXES)
    settings = settings_from(args)
    p = settings.detector
    from ..resources import user_or_shipped

    if str(args.image).strip():  # an empty path stays empty: its reader names the problem
        args.image = str(user_or_shipped(args.image))  # a shipped example image from anywhere
    image = load_image(args.image, p.image_max_pixels, p.image_max_mb)
    runs = [detect(image, p, args.impl) for _ in range(args.repeat)]
    grasp = runs[-1]
    time_s = statistics.median(r.time_s for r in runs)
    out = grasp.to_json(params=p.model_dump()) | {"time_s": time_s, "repeat": args.repeat, "image": str(args.image)}
    if args.overlay is not None:
        from ..detector.overlay import draw_detection

        atomic.write_image(args.overlay, draw_detection(grasp))
        out["overlay"] = str(args.overlay)
    if args.json:
        print_json(out)
    elif grasp.found:
        assert grasp.criterion is not None  # set whenever a grasp was found
        info(
            f"grasp at u={grasp.u:.1f} v={grasp.v:.1f} px (work {grasp.u_work:.1f}, {grasp.v_work:.1f}), "
            f"angle {grasp.angle_deg:g} deg, {grasp.criterion.replace('_', ' ')}, n={grasp.n_candidates}, "
            f"distance {grasp.distance_px:.1f} px, {time_s * 1000:.2f} ms ({args.impl})"
        )
    else:
        info(f"{grasp.reason} ({time_s * 1000:.2f} ms, {args.impl})")
    if args.overlay is not None and not args.json:
        info(f"overlay written to {args.overlay}")
    return EXIT_OK if grasp.found else EXIT_TASK_FAILED
