"""Files on disk: atomic writes, and names safe to put in a file name.

Atomic writes: a crash never leaves a half-written report, result or image. Each writer writes to a
temporary file in the destination folder and renames it over the target (``os.replace`` is atomic
on POSIX), so readers see either the old file or the new one. :func:`safe_name` is the one rule
that turns an object name or path into part of a file or folder name (run folders, bench results,
imported meshes).
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from .errors import InputError

_UMASK = os.umask(0)
os.umask(_UMASK)


def safe_name(text: str, default: str) -> str:
    """``text`` with every run of characters other than ASCII letters, digits, ``_``, ``.`` and ``-``
    replaced by one ``-``, and leading and trailing ``-`` and ``.`` removed (no hidden files, no
    ``..``); ``default`` when nothing is left. Registered object names pass unchanged."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", str(text)).strip("-.") or default


def _atomic(path: Path, write: Callable[[Path], object]) -> Path:
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create folder {path.parent}: {exc.strerror}") from None
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix or ".tmp", dir=path.parent)
    tmp = Path(tmp_name)
    try:  # from here on, an exception or Ctrl-C removes the temporary file
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual permissions
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Atomically write ``data`` to ``path``."""
    return _atomic(Path(path), lambda tmp: tmp.write_bytes(data))


def write_text(path: str | Path, text: str) -> Path:
    """Atomically write UTF-8 ``text`` to ``path``."""
    return write_bytes(path, text.encode("utf-8"))


def json_default(o: Any) -> Any:
    """``json`` fallback for numpy scalars and arrays and paths."""
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_json(path: str | Path, obj: Any) -> Path:
    """Atomically write ``obj`` as indented JSON (numpy scalars and arrays allowed)."""
    return write_text(path, json.dumps(obj, indent=2, default=json_default) + "\n")


def write_image(path: str | Path, image: np.ndarray) -> Path:
    """Atomically write an image (format from the suffix; BGR or gray uint8)."""
    path = Path(path)
    try:
        ok, buf = cv2.imencode(path.suffix or ".png", image)
    except cv2.error:  # OpenCV 5 raises for an unknown suffix where 4 returned False
        ok = False
    if not ok:
        raise InputError(f"cannot encode an image as {path.suffix!r}: {path}")
    return write_bytes(path, buf.tobytes())


def write_figure(path: str | Path, fig: Any, dpi: int = 120) -> Path:
    """Atomically save a matplotlib figure."""
    path = Path(path)
    return _atomic(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png"))
