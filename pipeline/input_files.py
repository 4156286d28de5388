"""Files read back from a folder the user hands over, within limits: regular files only, of a
bounded size, inside the folder; JSON parsed with one-line problems.

A run or bench folder can hold anything by the time ``pickdemo report DIR`` or ``bench --resume``
reads it: a FIFO named like a trial file (``open`` would wait for a writer forever), ``/dev/zero``
as ``summary.json`` (read whole: MemoryError), a link named like a picture pointing at
``/etc/passwd`` (embedded in the page). Two doors keep that out:

* :func:`read_json_file` (and :func:`read_bytes`): "read a JSON file the user handed over". The path
  is checked with ``os.stat`` before it is opened (a regular file, at most ``max_mb`` MB), opened
  without blocking and checked again on the open descriptor, then read up to the cap, decoded as
  UTF-8 and parsed. Any problem is an :class:`~pipeline.errors.InputError` with one line naming the
  file and the problem (exit code 2); a caller that skips bad files catches it.
* :class:`FolderFiles`: the files of one folder a page may embed. A name is taken only when it is a
  regular file whose real path (links followed) lies inside the folder; one that exists but is
  refused (a link out of the folder, a FIFO, a device, a folder named like a file, over the size
  cap) is noted in :attr:`FolderFiles.skipped`, and :meth:`FolderFiles.notice` says so in one line.

Sizes are in MB of 2**20 bytes (:data:`MB`); ``None`` as a cap means no size cap (the type and
place checks still apply).
"""

from __future__ import annotations

import json
import os
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import InputError

MB = 1024 * 1024
"""Bytes in a megabyte (the ``*_mb`` caps)."""
_OPEN_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
# (O_NONBLOCK: opening a FIFO that replaced the file after the check returns at once instead of
# waiting for a writer; reads of a regular file are not affected.)


def file_kind(mode: int) -> str:
    """What a file of ``st_mode`` ``mode`` is, in words (``a regular file``, ``a FIFO``, ...)."""
    kinds = (
        (stat.S_ISREG, "a regular file"),
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
        (stat.S_ISLNK, "a link"),
    )
    return next((word for test, word in kinds if test(mode)), "not a regular file")


def _size_text(n_bytes: int) -> str:
    return f"{n_bytes / MB:.1f} MB" if n_bytes >= MB // 10 else f"{n_bytes} bytes"


def _over(n_bytes: int, max_mb: float | None) -> bool:
    return max_mb is not None and n_bytes > max_mb * MB


def read_bytes(path: Path, max_mb: float | None, what: str = "file") -> bytes:
    """The bytes of the regular file ``path`` (links followed), at most ``max_mb`` MB.

    Raises:
        InputError: missing, unreadable, not a regular file, or over ``max_mb`` (one line naming
            ``what`` and ``path``).
    """
    label = f"{what} {path}"
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{label}: not found") from None
    except OSError as exc:
        raise InputError(f"{label}: cannot read it ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{label}: {file_kind(st.st_mode)}, not a regular file")
    if _over(st.st_size, max_mb):
        raise InputError(f"{label}: {_size_text(st.st_size)}, larger than the limit of {max_mb:g} MB")
    try:
        fd = os.open(path, _OPEN_FLAGS)
    except OSError as exc:
        raise InputError(f"{label}: cannot read it ({exc.strerror or exc})") from None
    with os.fdopen(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # replaced between the check and the open
            raise InputError(f"{label}: {file_kind(os.fstat(fd).st_mode)}, not a regular file")
        try:
            data = f.read() if max_mb is None else f.read(int(max_mb * MB) + 1)
        except OSError as exc:
            raise InputError(f"{label}: cannot read it ({exc.strerror or exc})") from None
    if _over(len(data), max_mb):
        raise InputError(f"{label}: grew past the limit of {max_mb:g} MB while read")
    return data


def read_json_file(path: Path, max_mb: float | None, what: str = "JSON file") -> Any:
    """The JSON value in the user's file ``path``: a regular file of at most ``max_mb`` MB, UTF-8,
    one JSON document (module notes). The value's shape is the caller's to check (a typed model).

    Raises:
        InputError: as :func:`read_bytes`, or not UTF-8, not JSON, nested too deeply.
    """
    data = read_bytes(path, max_mb, what)
    label = f"{what} {path}"
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{label}: not UTF-8 text (byte {exc.start})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{label}: not valid JSON ({exc.msg}, line {exc.lineno} column {exc.colno})") from None
    except RecursionError:
        raise InputError(f"{label}: not readable JSON (nested too deeply)") from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise InputError(f"{label}: not readable JSON ({exc})") from None


def read_json_object(path: Path, max_mb: float | None, what: str = "JSON file") -> dict[str, Any]:
    """:func:`read_json_file` of a file that must hold a JSON object.

    Raises:
        InputError: as :func:`read_json_file`, or the value is not an object.
    """
    value = read_json_file(path, max_mb, what)
    if not isinstance(value, dict):
        raise InputError(f"{what} {path}: not a JSON object (a {type(value).__name__})")
    return value


@dataclass
class FolderFiles:
    """The files of ``folder`` a page may embed (module notes); ``max_mb`` caps each one read.

    ``skipped`` collects ``name (why)`` of each file that exists but was refused.
    """

    folder: Path
    max_mb: float | None = None
    skipped: list[str] = field(default_factory=list)

    def _check(self, name: str) -> tuple[Path | None, str | None]:
        """(the real path of ``folder/name``, None) when it is a regular file inside the folder, else
        (None, why): ``not found``, ``a link out of the folder``, ``a FIFO``, ..."""
        candidate = Path(self.folder) / name
        try:
            os.lstat(candidate)
        except OSError:
            return None, "not found"
        try:
            real = candidate.resolve(strict=True)
            root = Path(self.folder).resolve(strict=True)
        except (OSError, RuntimeError):  # a broken link, a loop of links
            return None, "a broken link"
        if not real.is_relative_to(root):
            return None, "a link out of the folder"
        try:
            st = os.stat(real)
        except OSError as exc:
            return None, f"unreadable: {exc.strerror or exc}"
        if not stat.S_ISREG(st.st_mode):
            return None, file_kind(st.st_mode)
        return real, None

    def path(self, name: str) -> Path | None:
        """The real path of ``folder/name`` (``name`` relative, may hold ``/``) when it is a regular
        file inside the folder, else None: absent (nothing noted), or refused (noted)."""
        real, why = self._check(name)
        if why is not None and why != "not found":
            self.refuse(name, why)
        return real

    def require(self, name: str, what: str) -> Path:
        """The real path of ``folder/name``, which must be a regular file inside the folder.

        Raises:
            InputError: it is not (``<what> <folder/name>: a link out of the folder``), or absent.
        """
        real, why = self._check(name)
        if real is None:
            raise InputError(f"{what} {Path(self.folder) / name}: {why}")
        return real

    def size_mb(self, name: str) -> float | None:
        """The size of ``folder/name`` in MB when :meth:`path` takes it, else None."""
        real = self.path(name)
        return None if real is None else os.stat(real).st_size / MB

    def read(self, name: str, limit_mb: float | None = None) -> bytes | None:
        """The bytes of ``folder/name`` when :meth:`path` takes it and it is at most ``limit_mb`` MB
        (``max_mb`` when not given), else None (refusals noted)."""
        real = self.path(name)
        if real is None:
            return None
        try:
            return read_bytes(real, self.max_mb if limit_mb is None else limit_mb, "file")
        except InputError as exc:
            self.refuse(name, str(exc).rpartition(": ")[2])
            return None

    def refuse(self, name: str, why: str) -> None:
        """Note ``name`` as left out for ``why`` (once)."""
        entry = f"{name} ({why})"
        if entry not in self.skipped:
            self.skipped.append(entry)

    def notice(self, shown: int = 5) -> str | None:
        """One line naming the files left out (the first ``shown`` of them), or None."""
        if not self.skipped:
            return None
        more = f", and {len(self.skipped) - shown} more" if len(self.skipped) > shown else ""
        return (
            f"left out {len(self.skipped)} file(s) of {self.folder} that are not its own regular files: "
            f"{', '.join(self.skipped[:shown])}{more}"
        )


__all__ = ["MB", "FolderFiles", "file_kind", "read_bytes", "read_json_file", "read_json_object"]
