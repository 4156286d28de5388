"""The Wilson score interval against published values and its edge cases."""

from __future__ import annotations

import pytest

from pipeline.runs.pages.rates import rate, wilson


@pytest.mark.parametrize(
    "k, n, low, high",
    [
        (0, 10, 0.0, 0.2775),  # Wilson (1927) / Newcombe (1998) table values at 95 %
        (10, 10, 0.7225, 1.0),
        (5, 10, 0.2366, 0.7634),
        (81, 263, 0.2553, 0.3662),  # Newcombe 1998, example (81/263)
        (1, 29, 0.0061, 0.1718),
    ],
)
def test_wilson_matches_published_values(k, n, low, high):
    lo, hi = wilson(k, n)
    assert lo == pytest.approx(low, abs=5e-4) and hi == pytest.approx(high, abs=5e-4)


def test_wilson_is_inside_0_1_and_contains_the_rate():
    for n in (1, 2, 7, 50, 1000):
        for k in range(0, n + 1, max(1, n // 7)):
            lo, hi = wilson(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0
            assert hi - lo > 0


def test_wilson_narrows_with_more_trials():
    assert wilson(95, 100)[0] > wilson(19, 20)[0]
    assert wilson(20, 20)[0] < 1.0  # all successes still leave doubt


def test_wilson_edges():
    assert wilson(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson(3, 2)
    with pytest.raises(ValueError):
        wilson(1, 2, confidence=1.0)
    assert wilson(5, 10, confidence=0.99)[0] < wilson(5, 10)[0]


def test_rate_text():
    r = rate(19, 20)
    assert r.value == 0.95 and r.text().startswith("19 / 20 = 95 % (")
    assert rate(0, 0).value is None and rate(0, 0).text() == "0 / 0"
