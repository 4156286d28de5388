"""Cycle-benchmark workers in two checkouts, fed the same cycles back to back.

:class:`Worker` runs :mod:`pipeline.runs.cycle_bench` ``--serve`` as a subprocess whose working
directory is a checkout's root, so it imports that checkout's ``pipeline`` (the interpreter, and so
the installed libraries, are the same for both). :func:`worktree` checks a commit out into a
temporary git worktree for the other side.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..errors import InputError, PipelineError
from . import cycle_bench

HARNESS = Path(cycle_bench.__file__).resolve()
PACKAGE_ROOT = HARNESS.parents[2]
"""The checkout this package runs from (the parent of ``pipeline/``)."""

STDERR_TAIL_CHARS = 2000
"""How much of a dead worker's stderr the error message quotes."""


class WorkerError(PipelineError):
    """A benchmark worker exited or answered garbage (its stderr is in the message)."""

    exit_code = 1


class Worker:
    """One ``--serve`` process in ``root``; :meth:`run` sends a job and waits for its record."""

    def __init__(self, label: str, root: Path, config: str | None, overrides: list[str]):
        self.label, self.root = label, root
        self._stderr = tempfile.TemporaryFile(mode="w+")
        args = [f"--set={o}" for o in overrides] + ([f"--config={Path(config).resolve()}"] if config else [])
        boot = (
            "import runpy, sys; "
            f"sys.argv = ['cycle_bench', '--serve', *{args!r}]; "
            f"runpy.run_path({str(HARNESS)!r}, run_name='__main__')"
        )
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(root))
        self._proc = subprocess.Popen(
            [sys.executable, "-c", boot],
            cwd=root,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            text=True,
            bufsize=1,
        )
        ready = self._read(cycle_bench.READY_PREFIX)
        package = Path(ready["package"]).resolve()
        if root.resolve() not in package.parents:
            raise WorkerError(f"{label}: the worker imported {package}, not the checkout in {root}")

    def _read(self, prefix: str) -> dict[str, Any]:
        assert self._proc.stdout is not None
        for line in self._proc.stdout:
            if line.startswith(prefix):
                return json.loads(line[len(prefix) :])
        self._stderr.seek(0)
        tail = self._stderr.read()[-STDERR_TAIL_CHARS:].strip().replace("\n", " | ")
        raise WorkerError(f"{self.label}: the benchmark worker stopped (exit {self._proc.wait()}): {tail}")

    def run(self, object_ref: str, seed: int) -> dict[str, Any]:
        """One cycle's record (:func:`pipeline.runs.cycle_bench.measure`)."""
        assert self._proc.stdin is not None
        self._proc.stdin.write(json.dumps({"object": object_ref, "seed": seed}) + "\n")
        self._proc.stdin.flush()
        return self._read(cycle_bench.RESULT_PREFIX)

    def close(self) -> None:
        if self._proc.stdin is not None:
            self._proc.stdin.close()
        try:
            self._proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self._proc.kill()
        self._stderr.close()


def _git(*args: str) -> str:
    try:
        out = subprocess.run(["git", "-C", str(PACKAGE_ROOT), *args], capture_output=True, text=True, check=True)
    except FileNotFoundError:
        raise InputError("--compare needs git on PATH") from None
    except subprocess.CalledProcessError as exc:
        msg = (exc.stderr or exc.stdout).strip().splitlines()
        raise InputError(f"git {' '.join(args)}: {msg[-1] if msg else 'failed'}") from None
    return out.stdout.strip()


@contextmanager
def worktree(rev: str) -> Iterator[tuple[Path, str]]:
    """A temporary detached git worktree of ``rev`` (InputError when it is no commit): (root, short sha)."""
    if not (PACKAGE_ROOT / ".git").exists():
        raise InputError(f"--compare needs a git checkout; {PACKAGE_ROOT} is none")
    sha = _git("rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}")
    parent = Path(tempfile.mkdtemp(prefix="pickdemo-compare-"))
    path = parent / sha[:10]
    _git("worktree", "add", "--detach", str(path), sha)
    try:
        yield path, sha[:10]
    finally:
        try:
            _git("worktree", "remove", "--force", str(path))
        finally:
            shutil.rmtree(parent, ignore_errors=True)


__all__ = ["Worker", "WorkerError", "worktree", "PACKAGE_ROOT"]
