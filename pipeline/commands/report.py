"""``pickdemo report DIR``: build report.html (and a bench's trials.csv) again from a folder on disk.

Only the folder's own regular files are read (:mod:`pipeline.runs.pages.rebuild`): what is left out
(a link out of the folder, a FIFO, a device, a file over ``report.max_json_mb`` or
``report.picture_embed_max_mb``, a trial file of the wrong types) is said on stderr, one line per
kind. A run folder's report.json that cannot be read or has a field of the wrong type is exit 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..atomic import check_output_dir
from ..errors import EXIT_OK, InputError
from .common import add_config_arguments, info, print_json, settings_from

NAME = "report"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "folder",
        metavar="DIR",
        help="a bench's --out folder, or a run folder of pickdemo run / clear (only its own regular files are read)",
    )
    add_config_arguments(p)
    p.add_argument("--json", action="store_true", help="print what was written as one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    from ..runs.pages.rebuild import rebuild

    if not str(args.folder).strip():
        raise InputError("DIR: empty path")
    folder = Path(args.folder).expanduser()
    if not folder.exists():
        raise InputError(f"{folder}: no such folder")
    check_output_dir(folder, "DIR")
    settings = settings_from(args)
    done = rebuild(folder, settings.report, info)
    if args.json:
        print_json(done)
    else:
        extra = f" and {done['trials_csv']} ({done['trials']} trials)" if done["kind"] == "bench" else ""
        info(f"wrote {done['report_html']}{extra}")
    return EXIT_OK
