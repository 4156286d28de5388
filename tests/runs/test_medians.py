"""The figures' median: None for no values, a wrong value refused rather than averaged."""

from __future__ import annotations

import pytest

from pipeline.runs.cycle_bench import _median as cycle_bench_median
from pipeline.runs.medians import median_or_none


def test_median_or_none():
    assert median_or_none([3.0, 1.0, 2.0]) == 2.0 and median_or_none([1.0, 2.0]) == 1.5
    assert median_or_none([]) is None and median_or_none(iter(())) is None
    with pytest.raises(TypeError):
        median_or_none([1.0, None, "x"])  # type: ignore[list-item]


def test_the_cycle_benchs_copy_leaves_out_none_and_agrees():
    values = [None, 4.0, 1.0, None, 2.0]
    assert median_or_none(v for v in values if v is not None) == 2.0 == cycle_bench_median(values)
    assert median_or_none([]) is None and cycle_bench_median([None]) is None
