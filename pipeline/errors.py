"""The project's exceptions and the exit codes they map to at the command line.

``InputError`` (and subclasses) means the user gave something unusable: exit code 2, a one-line
message on stderr, no traceback. A task that ran but did not succeed (no grip zone, failed pick,
calibration out of tolerance) is not an exception: commands report it and exit with code 1.
``OutputError`` means the results could not be written (a full disk): exit code 3.
"""

from __future__ import annotations

# The documented exit codes (README, "Commands"): a contract with scripts and CI, not a setting
EXIT_OK = 0
EXIT_TASK_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_OUTPUT_FAILED = 3


class PipelineError(Exception):
    """Base class of every error this package raises on purpose."""

    exit_code = EXIT_BAD_INPUT


class InputError(PipelineError):
    """Unusable input from the user: a file, an image, an argument. Exit code 2."""


class ConfigError(InputError):
    """A configuration file or ``--set`` override that fails validation. Exit code 2."""


class OutputError(PipelineError):
    """The results could not be written (a full disk, a disk gone read-only): exit code 3. What was
    written before stays, and a resumable command says how to finish."""

    exit_code = EXIT_OUTPUT_FAILED


def disk_of(path: object) -> str:
    """The mount point ``path`` lies on (for a message naming the disk)."""
    import os
    from pathlib import Path

    p = Path(str(path)).expanduser().absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    while not os.path.ismount(p) and p != p.parent:
        p = p.parent
    return str(p)


class ImageError(InputError):
    """A file that is missing, is not an image, or has no pixels. Exit code 2."""
