"""Feature statistics of a LeRobot v3.0 dataset (``meta/stats.json`` and the episodes table's
``stats/<feature>/<stat>`` columns), computed with numpy.

Per feature: ``min``, ``max``, ``mean``, ``std`` (population), ``count`` and the quantiles ``q01``,
``q10``, ``q50``, ``q90``, ``q99``, each with the feature's shape (a vector feature: (D,); a
scalar: (1,)). Camera features are per colour channel over the frames' pixels, as values in 0-1,
each stat of shape (3, 1, 1) (channel first, as LeRobot's image statistics). An episode's image
statistics come from every ``IMAGE_STRIDE``-th frame; the dataset's from its episodes: counts add,
means and variances pool exactly, quantiles are the count-weighted mean of the episodes' (what
LeRobot's aggregation does too; an approximation of the pooled quantile).
"""

from __future__ import annotations

import numpy as np

QUANTILES = {"q01": 0.01, "q10": 0.10, "q50": 0.50, "q90": 0.90, "q99": 0.99}
"""The quantiles written beside min, max, mean and std."""
IMAGE_STRIDE = 5
"""An episode's image statistics read every this many frames (about 6 a second at 30 fps)."""
IMAGE_PIXEL_STRIDE = 4
"""... and every this many pixels along each axis of them."""


def vector_stats(values: np.ndarray) -> dict[str, np.ndarray]:
    """Stats of (N, D) (or (N,)) values over N, each (D,) (or (1,))."""
    v = np.asarray(values, dtype=np.float64)
    v = v.reshape(len(v), -1)
    out = {
        "min": v.min(axis=0),
        "max": v.max(axis=0),
        "mean": v.mean(axis=0),
        "std": v.std(axis=0),
        "count": np.array([len(v)]),
    }
    for key, q in QUANTILES.items():
        out[key] = np.quantile(v, q, axis=0)
    return out


def image_stats(frames: np.ndarray) -> dict[str, np.ndarray]:
    """Per-channel stats of (T, H, W, 3) uint8 frames in 0-1, each (3, 1, 1); ``count`` is the
    number of frames read (every :data:`IMAGE_STRIDE`-th)."""
    sample = np.asarray(frames)[::IMAGE_STRIDE, ::IMAGE_PIXEL_STRIDE, ::IMAGE_PIXEL_STRIDE]
    pixels = sample.reshape(-1, sample.shape[-1]).astype(np.float64) / 255.0
    s = vector_stats(pixels)
    out = {k: v.reshape(-1, 1, 1) for k, v in s.items() if k != "count"}
    out["count"] = np.array([len(sample)])
    return out


def pooled(per_episode: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The dataset's stats from its episodes' (module notes)."""
    if not per_episode:
        raise ValueError("no episodes to pool")
    counts = np.array([float(s["count"].reshape(-1)[0]) for s in per_episode])
    w = counts / counts.sum()
    shape = per_episode[0]["mean"].shape
    means = np.stack([s["mean"] for s in per_episode])
    mean = np.tensordot(w, means, axes=1)
    second = np.stack([s["std"] ** 2 + s["mean"] ** 2 for s in per_episode])
    var = np.maximum(np.tensordot(w, second, axes=1) - mean**2, 0.0)
    out = {
        "min": np.min(np.stack([s["min"] for s in per_episode]), axis=0),
        "max": np.max(np.stack([s["max"] for s in per_episode]), axis=0),
        "mean": mean.reshape(shape),
        "std": np.sqrt(var).reshape(shape),
        "count": np.array([int(counts.sum())]),
    }
    for key in QUANTILES:
        out[key] = np.tensordot(w, np.stack([s[key] for s in per_episode]), axes=1).reshape(shape)
    return out


def to_json(stats: dict[str, dict[str, np.ndarray]]) -> dict[str, dict[str, list]]:
    """Nested lists for ``meta/stats.json``."""
    return {f: {k: np.asarray(v).tolist() for k, v in s.items()} for f, s in stats.items()}


__all__ = ["IMAGE_STRIDE", "QUANTILES", "image_stats", "pooled", "to_json", "vector_stats"]
