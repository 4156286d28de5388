"""The median the bench's figures use: ``None`` for no values (a figure a table shows as "-"),
one definition for the summary, the clearing summary and the report page (the cycle benchmark,
which also runs inside other commits' checkouts, restates it)."""

from __future__ import annotations

import statistics
from collections.abc import Iterable


def median_or_none(values: Iterable[float]) -> float | None:
    """The median of ``values``; None when there are none. A value that is not a number raises
    (``TypeError``): a trial file with a wrong field is refused by the summary, not averaged."""
    vals = list(values)
    return statistics.median(vals) if vals else None


__all__ = ["median_or_none"]
