"""Arguments and output helpers shared by several subcommands."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..atomic import json_default
from ..settings import BINARIZATIONS, Settings, load_settings


def add_config_arguments(p: argparse.ArgumentParser) -> None:
    """``--config F`` and repeatable ``--set section.key=value``."""
    p.add_argument("--config", metavar="F", help="YAML config file (default: configs/default.yaml)")
    p.add_argument(
        "--set",
        dest="overrides",
        metavar="K=V",
        action="append",
        default=[],
        help="override a config value, e.g. --set detector.grade=10 (repeatable)",
    )


def add_binarize_argument(p: argparse.ArgumentParser) -> None:
    """``--binarize fixed|otsu|border``: the same as ``--set detector.binarization=...`` (applied after it)."""
    p.add_argument(
        "--binarize",
        choices=BINARIZATIONS,
        default=None,
        help="step 3: fixed threshold (the paper, default), otsu, or border background model",
    )


def settings_from(args: argparse.Namespace) -> Settings:
    """Settings from ``--config``, ``--set`` and ``--binarize`` where given (ConfigError on bad input)."""
    overrides = list(args.overrides)
    if getattr(args, "binarize", None) is not None:
        overrides.append(f"detector.binarization={args.binarize}")
    return load_settings(args.config, overrides)


def print_json(obj: Any) -> None:
    """Print exactly one JSON object on stdout."""
    json.dump(obj, sys.stdout, indent=2, default=json_default)
    sys.stdout.write("\n")
    sys.stdout.flush()


def info(msg: str) -> None:
    """Progress and human-readable logs go to stderr, so stdout stays clean for --json."""
    print(msg, file=sys.stderr, flush=True)
