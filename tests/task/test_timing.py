"""The one stage timer: wall seconds added up per stage, also when the block raises or returns."""

from __future__ import annotations

import time

import pytest

from pipeline.task.timing import Timings, add_timings, timed


def test_a_stage_adds_up_over_its_blocks_and_counts_a_block_that_raised():
    t: Timings = {}
    with timed(t, "detect"):
        time.sleep(0.01)
    first = t["detect"]
    assert first >= 0.01
    with pytest.raises(RuntimeError), timed(t, "detect"):
        time.sleep(0.01)
        raise RuntimeError("boom")
    assert t["detect"] >= first + 0.01 and set(t) == {"detect"}


def test_a_return_from_inside_still_counts():
    t: Timings = {}

    def stage() -> int:
        with timed(t, "plan"):
            time.sleep(0.005)
            return 3

    assert stage() == 3 and t["plan"] >= 0.005


def test_add_timings_sums_stages_and_keeps_new_ones():
    into: Timings = {"capture": 1.0, "detect": 0.5}
    add_timings(into, {"detect": 0.25, "plan": 2.0})
    assert into == {"capture": 1.0, "detect": 0.75, "plan": 2.0}
