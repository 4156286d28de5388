"""The wall clock of a bench's throughput figure."""

from __future__ import annotations

import time


class RunClock:
    """Seconds since the trials started running, and on how many workers.

    It starts when the bench starts. A backend that first sets itself up (Ray: connecting to the
    cluster, shipping the code, starting and warming one worker per CPU) calls :meth:`restart` just
    before it submits its first trial, so the throughput is trials per minute of running them; the
    local backend forks its workers from the warm parent and leaves it running.
    """

    def __init__(self, workers: int) -> None:
        self.workers = workers
        """Trials that run at once (a backend may set it from what it found, e.g. a cluster's CPUs)."""
        self._t0 = time.perf_counter()

    def restart(self, workers: int | None = None) -> None:
        """Start counting from now (and record ``workers``, if given)."""
        self._t0 = time.perf_counter()
        if workers is not None:
            self.workers = workers

    def elapsed(self) -> float:
        """Wall seconds since the (re)start."""
        return time.perf_counter() - self._t0
