"""Arguments and output helpers shared by several subcommands."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..atomic import json_default
from ..settings import Settings, load_settings


def add_config_arguments(p: argparse.ArgumentParser) -> None:
    """``--config F`` and repeatable ``--set section.key=value``."""
    p.add_argument("--config", metavar="F", help="YAML config file (default: configs/default.yaml)")
    p.add_argument(
        "--set", dest="overrides", metavar="K=V", action="append", default=[],
        help="override a config value, e.g. --set detector.grade=10 (repeatable)",
    )


def settings_from(args: argparse.Namespace) -> Settings:
    """Settings from ``--config`` and ``--set`` (ConfigError on bad input)."""
    return load_settings(args.config, args.overrides)


def print_json(obj: Any) -> None:
    """Print exactly one JSON object on stdout."""
    json.dump(obj, sys.stdout, indent=2, default=json_default)
    sys.stdout.write("\n")
    sys.stdout.flush()


def info(msg: str) -> None:
    """Progress and human-readable logs go to stderr, so stdout stays clean for --json."""
    print(msg, file=sys.stderr, flush=True)
