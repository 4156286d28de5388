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


def median_of_present(values: Iterable[float | None]) -> float | None:
    """:func:`median_or_none` of the values that are not None (a figure some records lack)."""
    return median_or_none(v for v in values if v is not None)


__all__ = ["median_of_present", "median_or_none"]
