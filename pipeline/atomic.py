"""Files on disk: atomic writes, and names safe to put in a file name.

Atomic writes: a crash never leaves a half-written report, result or image. Each writer writes to a
temporary file in the destination folder and renames it over the target (``os.replace`` is atomic
on POSIX), so readers see either the old file or the new one; a Ctrl-C at any point removes the
temporary file (a Ctrl-C while it is created is deferred until the writer knows its name). :func:`safe_name` is the one rule
that turns an object name or path into part of a file or folder name (run folders, bench results,
imported meshes).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import tempfile
from collections.abc import Callable, Iterator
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


IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
"""What :func:`write_image` writes (OpenCV picks the format from the suffix)."""
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".tif", ".tiff", ".eps", ".ps")
"""What :func:`write_figure` writes (matplotlib picks the format from the suffix)."""
JSON_SUFFIXES = (".json",)


def _writable_folder(path: Path, option: str) -> None:
    """``path`` (a folder to be, or a file's folder) exists as a writable folder or can be created:
    checked by doing it. The folders it lacks are made, a file is written in it and removed, and the
    folders made are removed again: permissions alone say yes to root under /proc or on a
    read-only file system, where the command would only fail at its end."""
    ancestor = path
    while not ancestor.exists() and ancestor != ancestor.parent:
        if ancestor.is_symlink():  # a dangling link: mkdir would fail on it
            raise InputError(f"{option} {path}: {ancestor} is a broken link")
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(f"{option} {path}: {ancestor} is not a folder")
    made = [p for p in (path, *path.parents) if not p.exists() and p != ancestor][::-1]  # outermost first
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".pickdemo-probe-", dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise InputError(f"{option} {path}: cannot write there ({reason})") from None
    finally:
        for folder in reversed(made):
            with contextlib.suppress(OSError):
                folder.rmdir()


def check_output_file(path: str | Path | None, option: str, suffixes: tuple[str, ...]) -> Path:
    """A file the command will write, checked before any work starts (exit 2 on a bad one): not
    empty, ending in one of ``suffixes``, not an existing folder, in a folder that exists or can be
    created and may be written in. ``option`` (e.g. ``--overlay``) names it in the message."""
    if path is None or not str(path).strip():
        raise InputError(f"{option}: empty path")
    p = Path(path).expanduser()
    if p.is_dir():
        raise InputError(f"{option} {p}: is a folder, not a file")
    if p.suffix.lower() not in suffixes:
        raise InputError(f"{option} {p}: must end in {' '.join(suffixes)} (got {p.suffix or 'no suffix'!r})")
    if p.exists() and not os.access(p, os.W_OK):
        raise InputError(f"{option} {p}: cannot be overwritten (permission denied)")
    _writable_folder(p.parent, option)
    return p


def check_output_dir(path: str | Path | None, option: str) -> Path:
    """A folder the command will write into, checked before any work starts (exit 2 on a bad one):
    not empty, not an existing file, existing or creatable, writable."""
    if path is None or not str(path).strip():
        raise InputError(f"{option}: empty path")
    p = Path(path).expanduser()
    if p.exists() and not p.is_dir():
        raise InputError(f"{option} {p}: is a file, not a folder")
    _writable_folder(p, option)
    return p


def _hold_sigint() -> tuple[Any, list[int]] | None:
    """Defer Ctrl-C: SIGINT only noted until :func:`_release_sigint` (main thread; elsewhere None,
    as Python raises KeyboardInterrupt only in the main thread)."""
    pending: list[int] = []
    try:
        previous = signal.signal(signal.SIGINT, lambda signum, frame: pending.append(signum))
    except ValueError:  # not the main thread
        return None
    return previous, pending


def _release_sigint(held: tuple[Any, list[int]] | None) -> None:
    """Restore the SIGINT handler :func:`_hold_sigint` replaced, and act on a Ctrl-C that came meanwhile
    as that handler would (the default raises KeyboardInterrupt; an ignoring one does nothing)."""
    if held is None:
        return
    previous, pending = held
    signal.signal(signal.SIGINT, signal.SIG_DFL if previous is None else previous)
    if pending:
        pending.clear()  # acted on once: a second release (the cleanup after it raised) does nothing
        if callable(previous):
            previous(signal.SIGINT, None)
        elif previous in (signal.SIG_DFL, None):
            raise KeyboardInterrupt


@contextlib.contextmanager
def ctrl_c_deferred() -> Iterator[None]:
    """A Ctrl-C (SIGINT) that arrives inside the block acts at its end, as the handler it found
    would have (main thread; elsewhere the block runs as is). For work a KeyboardInterrupt must not
    cut in two: a temporary file being created, a worker being forked (an interrupt inside the
    fork's at-fork hooks is printed and lost, and the bench would run on)."""
    held = _hold_sigint()
    try:
        yield
    finally:
        _release_sigint(held)


def _atomic(path: Path, write: Callable[[Path], object]) -> Path:
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create folder {path.parent}: {exc.strerror}") from None
    tmp: Path | None = None
    held = _hold_sigint()  # a Ctrl-C between creating the temporary file and knowing its name would leave it
    try:  # from here on, an exception or Ctrl-C removes the temporary file
        try:
            fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix or ".tmp", dir=path.parent)
        except OSError as exc:
            raise InputError(f"cannot write {path}: {exc.strerror}") from None
        tmp = Path(tmp_name)
        _release_sigint(held)
        held = None
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual permissions
        write(tmp)
        try:
            os.replace(tmp, path)
        except OSError as exc:  # e.g. the target is a folder
            raise InputError(f"cannot write {path}: {exc.strerror}") from None
    except BaseException:
        _release_sigint(held)
        if tmp is not None:
            tmp.unlink(missing_ok=True)
        raise
    return path


def remove_temporaries(folder: str | Path) -> list[Path]:
    """Remove the temporary files of atomic writes that never finished in ``folder`` (``.<name>.*``,
    left by a process killed mid-write: never a complete file). Returns those removed."""
    removed = []
    for p in Path(folder).glob(".*"):
        target = p.name[1:].rsplit(".", 2)[0] if p.name.count(".") >= 3 else ""
        if p.is_file() and target:
            p.unlink(missing_ok=True)
            removed.append(p)
    return removed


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
