"""A serial kinematic chain in plain numpy, built from a yourdfpy URDF: fast FK, Jacobian and IK.

:func:`pipeline.kinematics.solve_ik` is the careful, cross-checked solver for isolated targets. A
straight Cartesian line needs an IK solution at every control sample (hundreds per line), each
warm-started from the previous one; this module does those in tens of microseconds each.

The chain runs from ``base_link`` to ``tip_link`` through revolute, prismatic and fixed joints;
joints not in ``active`` (e.g. fingers) are held at 0. Frames: ``T_base_tip`` maps tip points to
the base frame (here the base is the world origin). Jacobian rows are (linear m/rad, angular
rad/rad) in the base frame, about the tip origin.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .frames import make_T


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return np.array([
        [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
        [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
        [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
    ])


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """Axis * angle of a rotation matrix (small and moderate angles; used for IK errors)."""
    c = float(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    angle = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return 0.5 * v
    return angle / (2.0 * math.sin(angle)) * v


@dataclass(frozen=True)
class Joint:
    """One joint of the chain: parent-to-joint origin (4, 4), unit axis (3,), kind, active index."""

    origin: np.ndarray
    axis: np.ndarray
    kind: str  # "revolute" | "prismatic" | "fixed"
    index: int | None  # position in the active-joint vector, None if not driven

    @property
    def about_z(self) -> bool:
        """A revolute joint about +z or -z of its frame (the common case: a cheaper update)."""
        return abs(abs(self.axis[2]) - 1.0) < 1e-12


class Chain:
    """FK, Jacobian and damped-least-squares IK of ``base_link -> tip_link``.

    Args:
        urdf: a loaded ``yourdfpy.URDF``.
        base_link, tip_link: link names.
        active: names of the driven joints, in the order of ``q``.
        lower, upper: (n,) joint limits of the active joints (rad or m).
    """

    def __init__(self, urdf, base_link: str, tip_link: str, active: tuple[str, ...],
                 lower: np.ndarray, upper: np.ndarray):
        by_child = {j.child: j for j in urdf.robot.joints}
        path = []
        link = tip_link
        while link != base_link:
            if link not in by_child:
                raise ValueError(f"{tip_link} is not below {base_link} in the URDF")
            j = by_child[link]
            path.append(j)
            link = j.parent
        path.reverse()
        self.joints: tuple[Joint, ...] = tuple(
            Joint(
                origin=np.asarray(j.origin if j.origin is not None else np.eye(4), dtype=float),
                axis=np.asarray(j.axis if j.axis is not None else [1.0, 0.0, 0.0], dtype=float),
                kind="fixed" if j.type == "fixed" or j.name not in active else
                ("prismatic" if j.type == "prismatic" else "revolute"),
                index=active.index(j.name) if j.name in active else None,
            )
            for j in path
        )
        missing = set(active) - {j.name for j in path}
        if missing:
            raise ValueError(f"joints not on the chain: {sorted(missing)}")
        self.n = len(active)
        self._prismatic = np.zeros(self.n, dtype=bool)
        for j in self.joints:
            if j.index is not None and j.kind == "prismatic":
                self._prismatic[j.index] = True
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)

    @functools.cached_property
    def _steps(self) -> tuple[list[tuple[np.ndarray, np.ndarray, str, int, float]], np.ndarray]:
        """The chain folded once: per driven joint (fixed transforms before it, its origin included;
        axis; kind; index; axis z sign for a z joint, else 0), and the fixed transform after the last."""
        steps = []
        pending = np.eye(4)
        for j in self.joints:
            pending = pending @ j.origin
            if j.index is None:
                continue
            sign = float(np.sign(j.axis[2])) if j.kind == "revolute" and j.about_z else 0.0
            steps.append((pending, j.axis, j.kind, j.index, sign))
            pending = np.eye(4)
        return steps, pending

    def _frames(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tip pose and, per active joint, its world origin (n, 3) and world axis (n, 3)."""
        steps, tail = self._steps
        T = np.eye(4)
        origins = np.empty((self.n, 3))
        axes = np.empty((self.n, 3))
        for pre, axis, kind, i, z_sign in steps:
            T = T @ pre
            R = T[:3, :3]
            origins[i] = T[:3, 3]
            value = float(q[i])
            if z_sign:
                axes[i] = R[:, 2] * z_sign
                c, s = math.cos(value), math.sin(value * z_sign)
                c0, c1 = R[:, 0].copy(), R[:, 1].copy()
                T[:3, 0] = c * c0 + s * c1
                T[:3, 1] = c * c1 - s * c0
            else:
                axes[i] = R @ axis
                if kind == "prismatic":
                    T[:3, 3] += axes[i] * value
                else:
                    T[:3, :3] = R @ _axis_angle(axis, value)
        return T @ tail, origins, axes

    def fk(self, q: np.ndarray) -> np.ndarray:
        """(4, 4) ``T_base_tip`` at joint positions ``q`` (n,)."""
        return self._frames(q)[0]

    def jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(``T_base_tip``, (6, n) geometric Jacobian) at ``q``."""
        T, origins, axes = self._frames(q)
        J = np.empty((6, self.n))
        r = T[:3, 3] - origins  # (n, 3) joint origin -> tip
        ax, ay, az = axes[:, 0], axes[:, 1], axes[:, 2]
        J[0], J[1], J[2] = ay * r[:, 2] - az * r[:, 1], az * r[:, 0] - ax * r[:, 2], ax * r[:, 1] - ay * r[:, 0]
        J[3:] = axes.T
        prismatic = self._prismatic
        if prismatic.any():
            J[:3, prismatic] = axes[prismatic].T
            J[3:, prismatic] = 0.0
        return T, J

    def ik(self, T_target: np.ndarray, q_seed: np.ndarray, tol_m: float = 1e-7, tol_rad: float = 1e-6,
           max_iter: int = 50, damping: float = 1e-3) -> tuple[np.ndarray, float, float]:
        """Damped least squares from ``q_seed`` to ``T_target``.

        Returns:
            (q, position error m, rotation error rad) of the last iterate (within the limits).
        """
        q = np.minimum(np.maximum(np.asarray(q_seed, dtype=float), self.lower), self.upper)
        dp = dr = math.inf
        damp = damping * damping * np.eye(6)
        e = np.empty(6)
        for _ in range(max_iter):
            T, J = self.jacobian(q)
            e[:3] = T_target[:3, 3] - T[:3, 3]
            e[3:] = _rotation_vector(T_target[:3, :3] @ T[:3, :3].T)
            dp, dr = math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2), math.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2)
            if dp <= tol_m and dr <= tol_rad:
                break
            q = np.minimum(np.maximum(q + J.T @ np.linalg.solve(J @ J.T + damp, e), self.lower), self.upper)
        return q, dp, dr


def chain_for(robot) -> Chain:
    """The arm chain (base -> TCP) of a :class:`pipeline.robot.Robot`."""
    spec = robot.description.spec
    limits = [robot.description.joint_limits(n) for n in spec.arm_joints]
    return Chain(robot.description.urdf, spec.base_link, spec.tcp_link, tuple(spec.arm_joints),
                 np.array([lo for lo, _ in limits]), np.array([hi for _, hi in limits]))


__all__ = ["Chain", "chain_for", "make_T"]
