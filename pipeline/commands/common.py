"""Arguments and output helpers shared by several subcommands."""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from ..atomic import json_default
from ..errors import EXIT_TASK_FAILED, InputError
from ..resources import shipped_robots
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
        help="override a config value, e.g. --set detector.grade_deg=10 (repeatable)",
    )


def add_robot_argument(p: argparse.ArgumentParser) -> None:
    """``--robot NAME|PATH``: a shipped robot (``robots/NAME.yaml``) or a robot YAML of one's own."""
    p.add_argument(
        "--robot",
        metavar="NAME|PATH",
        default=None,
        help=f"the robot: a shipped one ({', '.join(shipped_robots())}) or a robot YAML (docs/robots.md); "
        "default: the config's robot.description",
    )


def add_detector_argument(p: argparse.ArgumentParser) -> None:
    """``--detector NAME|module:callable|path/to/file.py:callable``: the grasp detector (``task.detector``)."""
    p.add_argument(
        "--detector",
        metavar="NAME|MODULE:FN|FILE.py:FN",
        default=None,
        help="the grasp detector: paper (default), pca, antipodal, an importable module:callable or "
        "path/to/file.py:callable taking (rgb, depth_m, mask) (docs/detectors.md); the same as --set task.detector=...",
    )


def add_cycle_set_arguments(p: argparse.ArgumentParser) -> None:
    """``--objects``, ``--trials`` and ``--first-seed``: which cycles a bench runs (see :func:`cycle_set_from`)."""
    p.add_argument(
        "--objects",
        default=None,
        help="comma-separated objects, paths or groups: paper (the paper's five, the default), "
        "catalog (every registered object), primitives:N or primitives:FIRST-LAST (generated), "
        "household:FIRST-LAST (the generated bottles, cans, cartons and tubs among them)",
    )
    p.add_argument("--trials", type=int, default=20, metavar="N", help="seeds per object (default 20)")
    p.add_argument("--first-seed", type=int, default=0, metavar="S", help="first seed (default 0)")


def cycle_set_from(args: argparse.Namespace, settings: Settings) -> list[str]:
    """The object references of ``--objects`` (default the paper's five), checked to exist; InputError
    (exit 2) on a bad ``--trials`` / ``--first-seed`` or an unknown object, before any worker starts."""
    from ..objects.catalog import PAPER_OBJECTS
    from ..objects.source import resolve

    if args.trials < 1:
        raise InputError(f"--trials {args.trials}: must be at least 1")
    if args.first_seed < 0:
        raise InputError(f"--first-seed {args.first_seed}: must be 0 or more")
    objects = expand_objects(args.objects) if args.objects else list(PAPER_OBJECTS)
    if not objects:
        raise InputError("--objects: no object named")
    for ref in objects:
        resolve(ref, settings.objects)
    return objects


def expand_objects(text: str) -> list[str]:
    """``--objects`` -> object references: names and paths as given, groups expanded in place.

    Groups: ``paper`` (the paper's five), ``catalog`` (every registered spec), ``primitives:N``
    (generated primitives 0..N-1) and ``primitives:FIRST-LAST`` (inclusive); ``household:...`` the
    same seeds, only those of the kitchen counter's families (bottles, cans, cartons, tubs).
    """
    from ..objects.catalog import PAPER_OBJECTS, names
    from ..objects.primitives import household_seeds

    out: list[str] = []
    for item in (o.strip() for o in text.split(",")):
        if not item:
            continue
        if item == "paper":
            out.extend(PAPER_OBJECTS)
        elif item == "catalog":
            out.extend(names())
        elif item.startswith(("primitives:", "household:")):
            group, spec = item.split(":", 1)
            try:
                first, last = (int(x) for x in spec.split("-", 1)) if "-" in spec else (0, int(spec) - 1)
            except ValueError:
                raise InputError(f"--objects {item}: expected {group}:N or {group}:FIRST-LAST") from None
            if first < 0 or last < first:
                raise InputError(f"--objects {item}: need 0 <= FIRST <= LAST (or N >= 1)")
            seeds = household_seeds(first, last + 1) if group == "household" else range(first, last + 1)
            out.extend(f"primitive_{k}" for k in seeds)
        else:
            out.append(item)
    return list(dict.fromkeys(out))


def add_binarize_argument(p: argparse.ArgumentParser) -> None:
    """``--binarize fixed|otsu|border``: the same as ``--set detector.binarization=...`` (applied after it)."""
    p.add_argument(
        "--binarize",
        choices=BINARIZATIONS,
        default=None,
        help="step 3: fixed threshold (the paper, default), otsu, or border background model",
    )


def add_calibration_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--calibration",
        metavar="FILE",
        help="calibration.yaml (pickdemo calibrate handeye): the camera model the pipeline trusts, in place of "
        "the configured one; the simulator keeps its true camera (docs/calibration.md)",
    )


def calibration_overrides(path: str) -> list[str]:
    """The ``--set`` overrides of a calibration file: its intrinsics and ``T_base_cam`` as the
    trusted camera model (``camera.intrinsics``, ``camera.T_base_cam``). InputError on a bad file."""
    from ..calibration.calibration_file import read_calibration, trusted_camera

    return [f"{key}={json.dumps(value)}" for key, value in trusted_camera(read_calibration(path))]


def settings_from(args: argparse.Namespace) -> Settings:
    """Settings from ``--config``, ``--set``, ``--binarize`` and ``--calibration`` where given
    (ConfigError on bad input; a calibration's model comes after ``--set``)."""
    overrides = list(args.overrides)
    if getattr(args, "calibration", None) is not None:
        overrides += calibration_overrides(args.calibration)
    if getattr(args, "robot", None) is not None:
        from ..robot.spec import robot_path

        overrides.insert(0, f"robot.description={robot_path(args.robot)}")
    if getattr(args, "binarize", None) is not None:
        overrides.append(f"detector.binarization={args.binarize}")
    if getattr(args, "detector", None) is not None:
        overrides.append(f"task.detector={args.detector}")
    settings = load_settings(args.config, overrides)
    from ..detector.seam import load_detector

    load_detector(settings.task.detector)  # a detector that cannot be loaded: exit 2 before any work
    return settings


def require_display() -> None:
    """``--gui``: InputError (exit 2) without a display, before PyBullet tries to open a window."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InputError("--gui needs a display (DISPLAY is not set); leave it out to run headless")


_pending_json: list[str] | None = None


@contextmanager
def deferred_json() -> Iterator[list[str]]:
    """Within the block, :func:`print_json` collects its text in the list yielded instead of
    printing it (the command line prints it once stdout is its own again, see ``cli._run_json``)."""
    global _pending_json
    previous, _pending_json = _pending_json, []
    try:
        yield _pending_json
    finally:
        _pending_json = previous


def print_json(obj: Any) -> None:
    """Print exactly one JSON object on stdout."""
    text = json.dumps(obj, indent=2, default=json_default) + "\n"
    if _pending_json is not None:
        _pending_json.append(text)
        return
    sys.stdout.write(text)
    sys.stdout.flush()


def info(msg: str) -> None:
    """Progress and human-readable logs go to stderr, so stdout stays clean for --json."""
    print(msg, file=sys.stderr, flush=True)


@contextmanager
def deadline(seconds: float, what: str, setting: str) -> Iterator[None]:
    """Within the block, a watch from another thread: still inside after ``seconds``, the process
    says so in one line on stderr and exits with code 1 (the task did not succeed). Whatever holds
    the main thread (a user's detector looping in C code, an alarm ignored) cannot outwait it;
    what was written before stays, nothing after the block is written."""
    import threading

    def give_up() -> None:
        line = f"pickdemo: error: {what} took more than {seconds:g} s ({setting}); stopped\n"
        os.write(2, line.encode("utf-8", "replace"))
        os._exit(EXIT_TASK_FAILED)

    timer = threading.Timer(seconds, give_up)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
