"""The detector seam: any grasp detector the cell can judge, beside the paper's.

The simplest detector is a plain Python callable that needs nothing from pickdemo::

    def detect(rgb, depth_m, mask):
        return [(u, v, angle_deg, opening_m, score), ...]

* ``rgb``: (H, W, 3) uint8, the camera's colour image; ``depth_m``: (H, W) float32 metres along
  the optical axis, NaN where the sensor gives none; ``mask``: (H, W) bool, the camera pixels
  perception called object.
* Each grasp: the grasp centre ``(u, v)`` in the camera image's pixels (u right, v down, the centre
  of the top-left pixel at (0, 0)); ``angle_deg`` the project's angle: the direction of the object
  section held between the jaws, degrees counter-clockwise from image +u as displayed (the jaws
  close along the perpendicular), any real number (taken modulo 180); ``opening_m`` the jaw opening
  to approach with, metres (more than the gripper opens is clipped to it); ``score``: higher is
  better. An empty list: nothing to grasp.

The project's own detectors take a richer view, :class:`DetectorView` (the camera model, the
table, the gripper's size); :func:`takes_view` marks such a callable.

Choosing one (:func:`load_detector`): a name in :data:`BUILTIN` (``paper`` is the cell's own path,
:mod:`pipeline.task.detection`), ``module:callable`` (an importable module), or
``path/to/file.py:callable``. :func:`run_detector` calls it with a deadline and checks what it
returns; a detector that raises, returns garbage or overruns gives a :class:`DetectorFailure`
whose message is the trial's failure reason. It never takes the bench down.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import math
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError

PAPER = "paper"
"""The paper's detector: the cell's own detection path, not a seam callable."""
VIEW_ATTR = "pickdemo_takes_view"
"""Attribute :func:`takes_view` sets on a callable that takes a :class:`DetectorView`."""
ROW_FIELDS = ("u", "v", "angle_deg", "opening_m", "score")
"""What each returned grasp holds, in order."""
MIN_ALARM_S = 1e-3
"""A caller's alarm that came due during the detector's call is re-armed this soon after it."""


@dataclass(frozen=True)
class DetectorView:
    """What a detector sees of one capture.

    Attributes:
        rgb: (H, W, 3) uint8 colour image.
        depth_m: (H, W) float32 depth along the optical axis, metres; NaN where invalid.
        mask: (H, W) bool, camera pixels perception called object.
        K: (3, 3) the camera's intrinsics, pixels.
        T_world_cam: (4, 4) the camera's pose (OpenCV axes: x right, y down, z forward), metres.
        table_z: world z of the table top, metres.
        max_opening_m: the gripper's widest pad gap, metres.
        finger_width_m: the pads' size across the closing axis, metres.
        finger_thickness_m: the pads' size along the closing axis, metres.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    mask: np.ndarray
    K: np.ndarray
    T_world_cam: np.ndarray
    table_z: float
    max_opening_m: float
    finger_width_m: float
    finger_thickness_m: float

    @property
    def table_depth_m(self) -> float:
        """Depth of the table plane at the image centre (a top-down camera: everywhere), metres."""
        return float(self.T_world_cam[2, 3] - self.table_z) / max(-float(self.T_world_cam[2, 2]), 1e-9)

    def pixel_size_m(self, depth_m: float | None = None) -> float:
        """Metres per pixel at ``depth_m`` (default the table's), from the focal length."""
        d = self.table_depth_m if depth_m is None else float(depth_m)
        return d / float(self.K[0, 0])


@dataclass(frozen=True)
class Grasp:
    """One grasp a detector proposes, in camera pixels (module notes)."""

    u: float
    v: float
    angle_deg: float
    opening_m: float
    score: float


class DetectorFailure(Exception):
    """A detector raised, returned garbage or overran: the message is the trial's failure reason."""


Detect = Callable[..., Any]


def takes_view(fn: Detect) -> Detect:
    """Mark ``fn`` as taking one :class:`DetectorView` instead of ``(rgb, depth_m, mask)``."""
    setattr(fn, VIEW_ATTR, True)
    return fn


def builtin() -> dict[str, Detect]:
    """The shipped detectors that go through the seam, by name (the paper's is :data:`PAPER`)."""
    from . import baselines

    return {"pca": baselines.pca, "antipodal": baselines.antipodal}


def names() -> list[str]:
    """Every shipped detector's name, the paper's first."""
    return [PAPER, *builtin()]


def load_detector(spec: str) -> Detect | None:
    """The detector ``spec`` names: None for :data:`PAPER`; a shipped one by name;
    ``module:callable``; or ``path/to/file.py:callable`` (imported under a name made from its path,
    so two files of one name do not clash).

    Raises:
        InputError: unknown name, a module or file that cannot be imported, no such callable.
    """
    spec = str(spec).strip()
    if spec == PAPER:
        return None
    shipped = builtin()
    if spec in shipped:
        return shipped[spec]
    if ":" not in spec:
        raise InputError(
            f"unknown detector {spec!r}: one of {', '.join(names())}, module:callable or path/to/file.py:callable"
        )
    where, _, attr = spec.rpartition(":")
    if not where or not attr:
        raise InputError(f"detector {spec!r}: expected module:callable or path/to/file.py:callable")
    module = _import_file(where) if where.endswith(".py") else _import_module(where)
    fn = getattr(module, attr, None)
    if fn is None:
        raise InputError(f"detector {spec!r}: {where} has no {attr!r}")
    if not callable(fn):
        raise InputError(f"detector {spec!r}: {attr!r} is not callable")
    return fn


def _import_module(name: str) -> Any:
    try:
        return importlib.import_module(name)
    except Exception as exc:  # a user's module: any error of its import is the user's to see
        raise InputError(f"detector module {name!r} cannot be imported: {type(exc).__name__}: {exc}") from None


def _import_file(path_text: str) -> Any:
    path = Path(path_text).expanduser().resolve()
    if not path.is_file():
        raise InputError(f"detector file not found: {path_text}")
    name = "pickdemo_detector_" + hashlib.sha1(str(path).encode()).hexdigest()[:12]
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise InputError(f"detector file {path_text}: not a Python file")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[name]
        raise InputError(f"detector file {path_text} cannot be imported: {type(exc).__name__}: {exc}") from None
    return module


def detector_file(spec: str) -> Path | None:
    """The file a ``path/to/file.py:callable`` spec names (None for names and modules)."""
    where, sep, _ = str(spec).strip().rpartition(":")
    return Path(where).expanduser() if sep and where.endswith(".py") else None


def checked(returned: Any, shape: tuple[int, int], max_opening_m: float, max_grasps: int) -> list[Grasp]:
    """``returned`` as grasps, best score first (openings clipped to ``max_opening_m``), at most
    ``max_grasps`` of them (the best; the rest are dropped before any is checked further).

    Raises:
        DetectorFailure: not a sequence of 5-number rows, a value not finite (or too large for a
            float), a centre outside the ``shape`` (H, W) image, an opening not above 0.
    """
    if returned is None:
        raise DetectorFailure("returned None (an empty list means no grasp)")
    try:
        rows = np.asarray(returned, dtype=float)
    except OverflowError:
        raise DetectorFailure("returned a number too large for a float") from None
    except (TypeError, ValueError) as exc:
        raise DetectorFailure(
            f"returned {type(returned).__name__}, not rows of {', '.join(ROW_FIELDS)}: {exc}"
        ) from None
    if rows.size == 0:
        return []
    if rows.ndim == 1 and rows.shape[0] == len(ROW_FIELDS):
        rows = rows[None, :]
    if rows.ndim != 2 or rows.shape[1] != len(ROW_FIELDS):
        raise DetectorFailure(f"returned an array of shape {rows.shape}, not rows of {', '.join(ROW_FIELDS)}")
    if len(rows) > max_grasps:  # the best by score (a NaN score sorts last, and fails below if kept)
        scores = np.nan_to_num(rows[:, -1], nan=-np.inf)
        rows = rows[np.argsort(-scores, kind="stable")[:max_grasps]]
    h, w = shape
    grasps = []
    for k, (u, v, angle, opening, score) in enumerate(rows):
        bad = [name for name, x in zip(ROW_FIELDS, (u, v, angle, opening, score), strict=True) if not math.isfinite(x)]
        if bad:
            raise DetectorFailure(f"grasp {k}: {', '.join(bad)} not finite")
        if not (-0.5 <= u < w - 0.5 and -0.5 <= v < h - 0.5):
            raise DetectorFailure(f"grasp {k}: centre ({u:.1f}, {v:.1f}) outside the {w} x {h} image")
        if opening <= 0.0:
            raise DetectorFailure(f"grasp {k}: opening {opening:g} m is not above 0")
        grasps.append(Grasp(float(u), float(v), float(angle) % 180.0, min(float(opening), max_opening_m), float(score)))
    return sorted(grasps, key=lambda g: -g.score)


class _Overrun(BaseException):
    """Raised inside a detector when its deadline passes (a BaseException: its own ``except
    Exception`` does not swallow it)."""


def _call_with_deadline(fn: Detect, args: Sequence[Any], timeout_s: float) -> Any:
    """``fn(*args)``, stopped after ``timeout_s``: by SIGALRM in the main thread (the detector's
    own Python code is interrupted), else in a daemon thread that is left behind."""
    if threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer"):

        def overrun(signum, frame):  # noqa: ARG001 - the signal handler's signature
            raise _Overrun

        previous = signal.signal(signal.SIGALRM, overrun)
        outer_s, outer_interval = signal.setitimer(signal.ITIMER_REAL, timeout_s)
        t0 = time.monotonic()
        try:
            return fn(*args)
        except _Overrun:
            raise DetectorFailure(f"took more than {timeout_s:g} s") from None
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, previous)
            if outer_s > 0:  # an alarm set before this call (a caller's own time limit) runs on
                left = outer_s - (time.monotonic() - t0)
                signal.setitimer(signal.ITIMER_REAL, max(left, MIN_ALARM_S), outer_interval)
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = fn(*args)
        except BaseException as exc:  # handed to the caller below
            box["error"] = exc

    thread = threading.Thread(target=target, daemon=True, name="pickdemo-detector")
    thread.start()
    thread.join(timeout_s)
    if thread.is_alive():
        raise DetectorFailure(f"took more than {timeout_s:g} s")
    if "error" in box:
        raise box["error"]
    return box.get("value")


def run_detector(fn: Detect, view: DetectorView, timeout_s: float, max_grasps: int) -> tuple[list[Grasp], float]:
    """Call ``fn`` on ``view`` (its plain arguments unless :func:`takes_view` marked it), within
    ``timeout_s``; returns its grasps, best first (at most ``max_grasps``), and its wall time, seconds.

    Raises:
        DetectorFailure: it raised (the message names the exception; ``SystemExit`` and
            ``KeyboardInterrupt`` too: a detector's own exit ends its attempt, not the program),
            overran or returned garbage.
    """
    args = (view,) if getattr(fn, VIEW_ATTR, False) else (view.rgb.copy(), view.depth_m.copy(), view.mask.copy())
    t0 = time.perf_counter()
    try:
        returned = _call_with_deadline(fn, args, timeout_s)
    except DetectorFailure:
        raise
    except (Exception, SystemExit, KeyboardInterrupt) as exc:  # a user's detector: whatever it raises fails its attempt
        raise DetectorFailure(f"raised {type(exc).__name__}: {_said(exc)}") from None
    elapsed = time.perf_counter() - t0
    return checked(returned, view.mask.shape, view.max_opening_m, max_grasps), elapsed


def _said(exc: BaseException) -> str:
    """An exception's message, at most :data:`MESSAGE_MAX_CHARS` long (``str()`` of an exception
    that cannot say itself is its type's name)."""
    try:
        text = str(exc)
    except Exception:
        text = type(exc).__name__
    return text if len(text) <= MESSAGE_MAX_CHARS else text[: MESSAGE_MAX_CHARS - 3] + "..."


MESSAGE_MAX_CHARS = 300
"""Longest message of a detector's exception that a failure reason repeats (a trial's reason is one line)."""


__all__ = [
    "PAPER",
    "DetectorFailure",
    "DetectorView",
    "Grasp",
    "builtin",
    "checked",
    "detector_file",
    "load_detector",
    "names",
    "run_detector",
    "takes_view",
]
