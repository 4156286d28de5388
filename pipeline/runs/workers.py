"""The bench's worker processes: forked, each holding one trial at a time, so a worker that dies
(SIGKILL, the OOM killer, a crash in C) is known by the trial it held, replaced, and its trial run
once more. Used by :mod:`pipeline.runs.bench` (which owns what a trial is and what it reports).
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import os
import pickle
import signal
import sys
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Generator, Iterable
from multiprocessing import connection as mp_connection
from typing import TYPE_CHECKING, Any, Generic, TypeVar, cast

from ..atomic import ctrl_c_deferred

if TYPE_CHECKING:
    from .trial import Trial

R = TypeVar("R")
"""A trial's result as the runner gives it (a bench's trial report, a dataset scene's record)."""


@contextlib.contextmanager
def sigint_ignored():
    """Ignore SIGINT inside the block (main thread only; elsewhere a no-op)."""
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run_in_workers(
    data: dict,
    todo: Iterable[Trial],
    workers: int,
    runner: Callable[[dict, Trial], R],
    dead: Callable[[Trial, str], R],
    while_waiting: Callable[[], None] | None = None,
    timeout_s: float | None = None,
    timed_out: Callable[[Trial, str], R] | None = None,
) -> Generator[tuple[Trial, R], None, None]:
    """Run ``todo`` (taken one at a time, as workers free up) in ``workers`` forked processes, each
    holding one trial at a time: ``runner(data, trial)`` in the worker gives the trial's report,
    ``dead(trial, reason)`` the report of a trial without one (its worker died twice, or its report
    could not be sent). ``while_waiting()`` runs once in this process as soon as the first trials
    are out: work that the caller needs later overlaps them (in this thread: a fork never meets a
    half-done import).

    A worker that dies (SIGKILL, the OOM killer, a crash in C) is replaced and its trial runs once
    more; a trial that kills its worker twice gets a failed report. A trial still running
    ``timeout_s`` after it was sent is stopped from here (its worker killed, whatever it is doing:
    a loop in C, a signal ignored) and gets ``timed_out(trial, reason)``. On Ctrl-C or when the
    caller stops iterating, the workers are terminated (SIGTERM, then SIGKILL after a second); a
    worker whose parent dies, by any signal, dies with it (:func:`_die_with_parent`).
    """
    ctx = mp.get_context("fork")
    pending = iter(todo)
    again: deque[Trial] = deque()  # trials whose worker died once: they run before new ones
    deaths: Counter[str] = Counter()
    idle: list[_Worker[R]] = []
    busy: dict[_Worker[R], tuple[Trial, float]] = {}
    parent = os.getpid()

    def next_trial() -> Trial | None:
        return again.popleft() if again else next(pending, None)

    try:
        while True:
            while len(busy) < workers and (trial := next_trial()) is not None:
                worker = idle.pop() if idle else _Worker(ctx, data, runner, dead, parent)
                try:
                    worker.conn.send(trial)
                except OSError:  # it died while idle: a new one takes the trial
                    worker.stop()
                    worker = _Worker(ctx, data, runner, dead, parent)
                    worker.conn.send(trial)
                busy[worker] = (trial, time.monotonic())
            if not busy:
                return
            if while_waiting is not None:
                while_waiting()
                while_waiting = None
            wait_s = None
            if timeout_s is not None:
                first = min(sent for _, sent in busy.values())
                wait_s = max(0.0, first + timeout_s - time.monotonic())
            ready = set(mp_connection.wait([w.conn for w in busy] + [w.process.sentinel for w in busy], wait_s))
            now = time.monotonic()
            for worker in list(busy):
                trial, sent = busy[worker]
                if worker.conn in ready or worker.process.sentinel in ready:
                    del busy[worker]
                    report = worker.receive()
                    if report is not None:
                        idle.append(worker)
                        yield trial, report
                        continue
                    cause = worker.stop()
                    deaths[trial.key] += 1
                    if deaths[trial.key] >= 2:
                        yield trial, dead(trial, f"worker died twice: {cause}")
                    else:
                        again.append(trial)
                elif timeout_s is not None and now - sent >= timeout_s:
                    del busy[worker]
                    worker.stop()
                    reason = f"timed out: still running after {timeout_s:g} s (its worker was stopped)"
                    yield trial, (timed_out or dead)(trial, reason)
    finally:
        with sigint_ignored():
            _stop_all([w for w in busy], idle)


def _stop_all(busy: list[_Worker[Any]], idle: list[_Worker[Any]]) -> None:
    for w in idle:
        with contextlib.suppress(OSError):
            w.conn.send(None)
    for w in busy:
        w.process.terminate()
    deadline = time.monotonic() + 1.0
    for w in busy + idle:
        w.process.join(max(0.0, deadline - time.monotonic()))
    for w in busy + idle:
        w.stop()


class _Worker(Generic[R]):
    """A forked process that runs the trials it is sent, one at a time, and sends back their reports."""

    def __init__(self, ctx: Any, data: dict, runner: Callable, dead: Callable, parent: int) -> None:
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(
            target=_worker_main, args=(child, self.conn, data, runner, dead, parent), daemon=True
        )
        try:
            with ctrl_c_deferred():  # a Ctrl-C inside the fork's at-fork hooks would be lost
                self.process.start()
        except KeyboardInterrupt:  # it came during the fork: this worker is no one's to stop
            if self.process.pid is not None:
                self.process.terminate()
                self.process.join(1.0)
            raise
        child.close()

    def receive(self) -> R | None:
        """The report of the trial it held, or None if the process died."""
        try:
            if self.conn.poll():
                report = self.conn.recv()
                if isinstance(report, dict):
                    return cast(R, report)  # what the runner gave there
        except (EOFError, OSError, pickle.UnpicklingError):
            pass
        return None

    def stop(self) -> str:
        """Make sure the process is gone; returns how it ended ("killed by SIGKILL", "exit code 1")."""
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5.0)
        self.conn.close()
        code = self.process.exitcode
        if code is not None and code < 0:
            try:
                return f"killed by {signal.Signals(-code).name}"
            except ValueError:
                return f"killed by signal {-code}"
        return "ended without a report" if code is None else f"exit code {code}"


def _worker_main(conn: Any, parent_end: Any, data: dict, runner: Callable, dead: Callable, parent: int) -> None:
    _die_with_parent(parent)
    parent_end.close()  # the parent's end of this pipe: a parent gone then reads as EOF here
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the main process's business
    signal.signal(signal.SIGTERM, _exit_on_sigterm)  # unwind, so temporary files are removed
    while True:
        try:
            trial = conn.recv()
        except (EOFError, OSError):
            return
        if trial is None:
            return
        report = runner(data, trial)
        try:
            conn.send(report)
        except (BrokenPipeError, EOFError):
            return
        except Exception as exc:  # an unpicklable report
            conn.send(dead(trial, f"error: the report could not be sent: {type(exc).__name__}: {exc}"))


PR_SET_PDEATHSIG = 1
"""Linux prctl(2) option: the signal this process gets when the thread that forked it ends."""


def _die_with_parent(parent: int) -> None:
    """Have the kernel send this worker SIGKILL when its parent ends (Linux ``PR_SET_PDEATHSIG``),
    however it ends (SIGKILL included, where no handler of the parent runs); elsewhere, a thread
    that looks each second. A parent gone before this call: exit now."""
    armed = False
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
        except (OSError, AttributeError):
            armed = False
    if not armed:
        threading.Thread(target=_watch_parent, args=(parent,), daemon=True, name="pickdemo-parent").start()
    if os.getppid() != parent:
        os._exit(1)


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(1.0)
    os._exit(1)


def _exit_on_sigterm(signum: int, frame: Any) -> None:
    """Unwind (``finally`` blocks remove temporary files), silently: a worker stopped mid-trial may
    be half-way through building a simulator client, whose destructor then complains on stderr, and
    the bench's stderr is one line."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)
    os.close(devnull)
    raise SystemExit(128 + signum)


__all__ = ["run_in_workers", "sigint_ignored"]
