"""The numpy not-a-knot spline against scipy's CubicSpline (its reference)."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from pipeline.motion.spline import not_a_knot


@pytest.mark.parametrize("n", [3, 4, 5, 9, 17, 33])
def test_it_is_scipys_not_a_knot_spline(n):
    rng = np.random.default_rng(n)
    xk = np.linspace(0.0, 1.0, n)
    yk = rng.normal(size=(n, 7))
    x = np.concatenate([rng.uniform(0.0, 1.0, 500), xk])
    np.testing.assert_allclose(not_a_knot(xk, yk, x), CubicSpline(xk, yk, axis=0)(x), rtol=0, atol=1e-12)


def test_it_passes_through_its_knots_and_two_knots_make_a_line():
    xk = np.linspace(0.0, 2.0, 6)
    yk = np.sin(xk)[:, None]
    np.testing.assert_allclose(not_a_knot(xk, yk, xk), yk, atol=1e-14)
    line = not_a_knot(np.array([0.0, 1.0]), np.array([[0.0], [2.0]]), np.array([0.25, 0.5]))
    np.testing.assert_allclose(line[:, 0], [0.5, 1.0])


def test_a_cubic_is_reproduced_exactly():
    xk = np.linspace(-1.0, 1.0, 7)
    cubic = lambda x: 2 * x**3 - x**2 + 0.5 * x - 3  # noqa: E731
    x = np.linspace(-1.0, 1.0, 101)
    np.testing.assert_allclose(not_a_knot(xk, cubic(xk)[:, None], x)[:, 0], cubic(x), atol=1e-12)


def test_too_few_knots_is_an_error():
    with pytest.raises(ValueError, match="at least two knots"):
        not_a_knot(np.array([0.0]), np.array([[1.0]]), np.array([0.0]))
