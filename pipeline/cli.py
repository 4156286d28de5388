"""The ``pickdemo`` command line (also ``python -m pipeline``).

Each subcommand lives in its own module under :mod:`pipeline.commands` and exposes ``NAME``,
``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``. This module only wires them up and
maps errors to exit codes (README, "Commands"): 0 done, 1 the task did not succeed, 2 bad input —
with a one-line message on stderr and never a traceback. SIGTERM is taken as Ctrl-C: a bench
stopped by it writes its summary and says what is kept (exit 130).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

from .commands import COMMANDS
from .errors import EXIT_BAD_INPUT, PipelineError


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser(chosen: str | None = None) -> tuple[argparse.ArgumentParser, dict[str, ModuleType]]:
    """The parser of every command, with the arguments of ``chosen`` only (None: none; ``ALL``:
    every command's, for tools that read them all). Only the chosen commands' modules are imported:
    ``pickdemo --help`` loads no simulator, no mesh library and no plotting."""
    from . import __version__

    parser = _Parser(prog="pickdemo", description="Headless PyBullet pick-and-place around a classical grasp detector.")
    parser.add_argument("--version", action="version", version=f"pickdemo {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    modules: dict[str, ModuleType] = {}
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        SUBPARSERS[name] = p
        if chosen in (name, ALL):
            mod = importlib.import_module(f".commands.{module}", __package__)
            mod.add_arguments(p)
            modules[name] = mod
    return parser, modules


SUBPARSERS: dict[str, argparse.ArgumentParser] = {}
"""Each command's parser, as :func:`build_parser` last made them (its usage errors name the command)."""


def _unrecognized(extras: list[str], argv: list[str], parser: argparse.ArgumentParser) -> str:
    """The usage error for arguments ``parser`` does not take, with a hint: the closest option for a
    misspelled one, ``KEY=VALUE`` for a ``--set`` given its value apart."""
    import difflib

    message = f"unrecognized arguments: {' '.join(extras)}"
    options = [o for a in parser._actions for o in a.option_strings]
    for extra in extras:
        if extra.startswith("--"):
            close = difflib.get_close_matches(extra.split("=")[0], options, n=1, cutoff=0.6)
            if close:
                return f"{message} (did you mean {close[0]}?)"
    for before, value in zip(argv, argv[1:], strict=False):
        if before == "--set" and "=" not in value:
            return f"{message} (--set takes KEY=VALUE in one word: --set {value}=...)"
    return message


ALL = "*"
"""``build_parser(ALL)``: every command's arguments."""


def _chosen(argv: Sequence[str]) -> str | None:
    """The command ``argv`` names (its first word), if it names one."""
    return argv[0] if argv and argv[0] in COMMANDS else None


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    chosen = _chosen(argv)
    parser, modules = build_parser(chosen)
    try:
        args, extras = parser.parse_known_args(argv)
        if extras:
            owner = SUBPARSERS[chosen] if chosen else parser  # the command's own errors name it
            owner.error(_unrecognized(extras, argv, owner))
    except SystemExit as exc:  # --help or --version (0) or a usage error (2), already printed by argparse
        return int(exc.code or 0)
    if args.command is None:
        print(f"pickdemo: error: a command is required ({', '.join(COMMANDS)}; see pickdemo --help)", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        with _sigterm_as_ctrl_c():
            if getattr(args, "json", False):
                return _run_json(modules[args.command], args)
            return int(modules[args.command].run(args))
    except PipelineError as exc:
        print(f"pickdemo {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt as exc:
        how = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        print(f"pickdemo {args.command}: {how}", file=sys.stderr)
        return 130


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C would be: the command stops the same way (workers stopped,
    what is finished kept and summarised)."""


def _raise_terminated(signum: int, frame: object) -> None:  # noqa: ARG001 - a signal handler's signature
    raise Terminated(f"signal {signum}")


@contextlib.contextmanager
def _sigterm_as_ctrl_c():
    """SIGTERM raises :class:`Terminated` inside the block (main thread only; elsewhere a no-op)."""
    try:
        previous = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread (an embedding program's worker thread)
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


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
