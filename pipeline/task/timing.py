"""Stage wall times, one way for every task: the pick cycle, clearing, calibration and the
gymnasium environments.

Stage times are wall seconds, added up per stage name (``capture``, ``detect``, ``plan``, ...) in a
plain ``dict[str, float]``: what results and reports carry as ``timings_s``. They are measured,
never used: simulated time comes from step counts.

Usage::

    t: Timings = {}
    with timed(t, "detect"):
        grasp = detect(...)
    add_timings(result.timings_s, t)   # an attempt's stages into the cycle's
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager

Timings = dict[str, float]
"""Wall seconds per stage name."""


@contextmanager
def timed(timings: Timings, stage: str) -> Iterator[None]:
    """Add the wall time of the ``with`` block to ``timings[stage]``, s (also when it raises or
    returns from inside)."""
    t0 = time.perf_counter()
    try:
        yield
    finally:
        timings[stage] = timings.get(stage, 0.0) + time.perf_counter() - t0


def add_timings(into: Timings, more: Mapping[str, float]) -> None:
    """Add each stage time of ``more`` to ``into`` (stages new to ``into`` start at 0)."""
    for stage, seconds in more.items():
        into[stage] = into.get(stage, 0.0) + seconds


__all__ = ["Timings", "add_timings", "timed"]
