"""A not-a-knot cubic spline through evenly spaced knots, in numpy.

The Cartesian lines of :mod:`pipeline.motion.planning` pass their joints through IK knots with this
spline. It is the spline ``scipy.interpolate.CubicSpline`` makes with its default (not-a-knot) end
conditions, to within rounding (``tests/motion/test_spline.py`` checks it against scipy), written
here because importing ``scipy.interpolate`` costs 0.6 s: more than the whole pick cycle it serves.

The spline is solved for its second derivatives ``M`` at the knots (spacing ``h``): at each inner
knot ``M[i-1] + 4 M[i] + M[i+1] = 6 (y[i-1] - 2 y[i] + y[i+1]) / h**2``, and not-a-knot at the
second and the second-to-last knot (the third derivative is continuous there:
``M[0] - 2 M[1] + M[2] = 0``). Three knots give the parabola through them; four, one cubic.
"""

from __future__ import annotations

import numpy as np


def not_a_knot(x_knots: np.ndarray, y_knots: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Evaluate the not-a-knot cubic spline through ``(x_knots, y_knots)`` at ``x``.

    Args:
        x_knots: (n,) evenly spaced, increasing knot positions, n >= 2.
        y_knots: (n, d) values at the knots.
        x: (m,) positions to evaluate at, within ``[x_knots[0], x_knots[-1]]``.

    Returns:
        (m, d) spline values. Two knots: the straight line between them.
    """
    xk = np.asarray(x_knots, dtype=float)
    y = np.asarray(y_knots, dtype=float)
    n = len(xk)
    if n < 2 or y.shape[0] != n:
        raise ValueError(f"need at least two knots with one value row each (got {n} knots, {y.shape[0]} rows)")
    h = (xk[-1] - xk[0]) / (n - 1)
    curvature = (y[:-2] - 2.0 * y[1:-1] + y[2:]) * (6.0 / h**2)  # (n - 2, d)
    if n == 2:
        m = np.zeros_like(y)
    elif n == 3:
        m = np.repeat(curvature / 6.0, 3, axis=0)  # one parabola: the same second derivative throughout
    else:
        a = np.zeros((n, n))
        rhs = np.zeros_like(y)
        inner = np.arange(1, n - 1)
        a[inner, inner - 1], a[inner, inner], a[inner, inner + 1] = 1.0, 4.0, 1.0
        rhs[1:-1] = curvature
        a[0, :3] = (1.0, -2.0, 1.0)
        a[-1, -3:] = (1.0, -2.0, 1.0)
        m = np.linalg.solve(a, rhs)
    xq = np.asarray(x, dtype=float)
    i = np.clip(((xq - xk[0]) / h).astype(int), 0, n - 2)
    left = (xk[i + 1] - xq)[:, None]  # distance to the right knot
    right = (xq - xk[i])[:, None]  # distance from the left knot
    m0, m1, y0, y1 = m[i], m[i + 1], y[i], y[i + 1]
    return (m0 * left**3 + m1 * right**3) / (6.0 * h) + (y0 / h - m0 * h / 6.0) * left + (y1 / h - m1 * h / 6.0) * right


__all__ = ["not_a_knot"]
