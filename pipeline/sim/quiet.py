"""Silence what C extensions print straight to the process's stdout/stderr (file descriptors 1, 2).

PyBullet prints a build banner when imported and ``argv[0]=`` when it connects; ``--json`` promises
exactly one JSON object on stdout and errors promise one line on stderr, so those prints are
swallowed here. Python-level output is flushed first and is not affected afterwards.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager


def _flush_std() -> None:
    """Flush Python's own stdout and stderr buffers before their descriptors are moved."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, ValueError):
            pass


@contextmanager
def silenced_fds():
    """Redirect file descriptors 1 and 2 to /dev/null for the duration of the block."""
    _flush_std()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # no real descriptors (embedded interpreter): nothing to silence
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


@contextmanager
def stdout_to_stderr():
    """Send file descriptor 1 to file descriptor 2 for the duration of the block.

    ``--json`` wraps a whole command in this, so whatever C code prints on stdout while the
    simulator runs (PyBullet's URDF warnings, for example) lands on stderr; the command's JSON
    object is printed after the block, on the real stdout.
    """
    _flush_std()
    try:
        saved = os.dup(1)
        os.dup2(2, 1)
    except OSError:  # no real descriptors: nothing to redirect
        yield
        return
    try:
        yield
    finally:
        try:
            sys.stdout.flush()  # Python-level writes made during the block go to stderr too
        except (AttributeError, ValueError):
            pass
        os.dup2(saved, 1)
        os.close(saved)
