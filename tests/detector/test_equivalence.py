"""``fast`` must return exactly the candidates and the grasp that ``reference`` returns."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.detector import detect
from pipeline.detector import synthetic as syn
from tests.conftest import with_params

SEEDS = range(50)


def _compare(img, p):
    ref = detect(img, p, "reference")
    fast = detect(img, p, "fast")
    assert fast.candidates == ref.candidates
    a, b = ref.to_json(), fast.to_json()
    for key in ("time_s", "impl"):
        a.pop(key), b.pop(key)
    assert a == b
    return ref


@pytest.mark.parametrize("seed", SEEDS)
def test_random_shapes_stride_10(detector_params, seed):
    rng = np.random.default_rng(seed)
    p = with_params(
        detector_params,
        grade_deg=float(rng.choice([5, 7.5, 10, 20])),
        A=int(rng.integers(36, 64)),
        B=int(rng.integers(16, 40)),
        inc_max_deg=float(rng.choice([5, 15, 30])),
    )
    _compare(syn.random_shape(rng, 220), p)


@pytest.mark.parametrize("seed", SEEDS)
def test_random_shapes_stride_1(detector_params, seed):
    rng = np.random.default_rng(1000 + seed)
    p = with_params(
        detector_params,
        work_size=80,
        stride=1,
        grade_deg=float(rng.choice([30, 45, 60])),
        A=int(rng.integers(16, 26)),
        B=int(rng.integers(8, 16)),
    )
    _compare(syn.random_shape(rng, 80), p)


@pytest.mark.parametrize("name", sorted(syn.EXAMPLES))
@pytest.mark.parametrize("stride", [10, 3])
def test_tool_silhouettes(detector_params, name, stride):
    g = _compare(syn.EXAMPLES[name](), with_params(detector_params, stride=stride))
    assert g.found


def test_some_random_shapes_have_grasps(detector_params):
    # Guard against a vacuous equivalence: most random shapes must yield candidates.
    found = 0
    for seed in range(20):
        rng = np.random.default_rng(seed)
        found += detect(syn.random_shape(rng, 220), detector_params).found
    assert found >= 10


@pytest.mark.parametrize("seed", range(25))
def test_random_shapes_edges_inclination(detector_params, seed):
    """Step 10 from the section's edges: both implementations store the same cuts and values."""
    rng = np.random.default_rng(3000 + seed)
    p = with_params(
        detector_params,
        inclination="edges",
        grade_deg=float(rng.choice([5, 10, 20])),
        A=int(rng.integers(30, 60)),
        B=int(rng.integers(6, 30)),
        stride=int(rng.choice([3, 5, 10])),
        inc_max_deg=float(rng.choice([5, 15, 30])),
    )
    _compare(syn.random_shape(rng, 220), p)


@pytest.mark.parametrize("name", sorted(syn.EXAMPLES))
def test_tool_silhouettes_edges_inclination(detector_params, name):
    g = _compare(syn.EXAMPLES[name](), with_params(detector_params, inclination="edges", stride=5))
    assert g.found
