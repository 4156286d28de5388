"""Success rates with confidence intervals: the Wilson score interval.

For k successes in n trials, p = k / n and z the standard normal quantile of the confidence
(1.96 for 95 %), the interval is

    (p + z^2 / 2n  -/+  z * sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n)

It stays inside [0, 1] and is not empty at k = 0 or k = n (the normal approximation's interval
collapses to a point there), which is why a bench of 20/20 still reports a lower bound below 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist

CONFIDENCE = 0.95
"""The confidence of every interval the reports show."""


def wilson(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval (low, high) of a rate of ``k`` successes in ``n`` trials, both in
    [0, 1]; (0, 1) when ``n`` is 0 (nothing known).

    Raises:
        ValueError: ``k`` outside 0..n, or ``confidence`` outside (0, 1).
    """
    if not 0 <= k <= n:
        raise ValueError(f"{k} successes in {n} trials")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence {confidence}: must be between 0 and 1")
    if n == 0:
        return 0.0, 1.0
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = k / n
    centre = p + z * z / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    scale = 1 + z * z / n
    low = 0.0 if k == 0 else max(0.0, (centre - half) / scale)  # exactly 0 and 1 at the ends, not 1 - 1e-16
    high = 1.0 if k == n else min(1.0, (centre + half) / scale)
    return low, high


@dataclass(frozen=True)
class Rate:
    """``k`` of ``n`` with its Wilson interval ``low`` .. ``high`` (0-1)."""

    k: int
    n: int
    low: float
    high: float

    @property
    def value(self) -> float | None:
        """k / n, None for no trials."""
        return self.k / self.n if self.n else None

    def text(self) -> str:
        """``"19 / 20 = 95 % (76-99 %)"``, or ``"0 / 0"``."""
        if not self.n:
            return "0 / 0"
        return f"{self.k} / {self.n} = {100 * self.k / self.n:.0f} % ({100 * self.low:.0f}-{100 * self.high:.0f} %)"


def rate(k: int, n: int) -> Rate:
    """:class:`Rate` of ``k`` in ``n`` at :data:`CONFIDENCE`."""
    low, high = wilson(k, n)
    return Rate(k, n, low, high)


__all__ = ["CONFIDENCE", "Rate", "rate", "wilson"]
