"""The ``pickdemo`` command line (also ``python -m pipeline``).

Each subcommand lives in its own module under :mod:`pipeline.commands` and exposes ``NAME``,
``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``. This module only wires them up and
maps errors to exit codes (README, "Commands"): 0 done, 1 the task did not succeed, 2 bad input —
with a one-line message on stderr and never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

from .errors import EXIT_BAD_INPUT, PipelineError

COMMANDS = ("detect", "sweep", "calibrate", "objects", "run", "clear", "bench", "bench_cycle", "dataset", "report")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, ModuleType]]:
    parser = _Parser(prog="pickdemo", description="Headless PyBullet pick-and-place around a classical grasp detector.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    modules: dict[str, ModuleType] = {}
    for name in COMMANDS:
        mod = importlib.import_module(f".commands.{name}", __package__)
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        modules[mod.NAME] = mod
    return parser, modules


def main(argv: Sequence[str] | None = None) -> int:
    parser, modules = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2), already printed by argparse
        return int(exc.code or 0)
    if args.command is None:
        print(f"pickdemo: error: a command is required ({', '.join(modules)}; see pickdemo --help)", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        if getattr(args, "json", False):
            return _run_json(modules[args.command], args)
        return int(modules[args.command].run(args))
    except PipelineError as exc:
        print(f"pickdemo {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"pickdemo {args.command}: interrupted", file=sys.stderr)
        return 130


def _run_json(module: ModuleType, args: argparse.Namespace) -> int:
    """Run a ``--json`` command with file descriptor 1 sent to stderr (C code printing while the
    simulator runs cannot break stdout's one JSON object), then print the object on the real stdout."""
    from .commands.common import deferred_json
    from .sim.quiet import stdout_to_stderr

    with deferred_json() as pending:
        with stdout_to_stderr():
            code = int(module.run(args))
    for text in pending:
        sys.stdout.write(text)
    sys.stdout.flush()
    return code


if __name__ == "__main__":
    sys.exit(main())
