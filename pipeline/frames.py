"""Frames, units and pixel conventions: stated here once, used everywhere.

Units
    SI inside the code: metres, radians, seconds, kilograms, newtons. Degrees appear only at the
    edges (config files, command line, reports) and are then named ``*_deg``.

World frame ``world``
    z up, origin at the robot base, the table top at ``scene.table_height_m``.

Camera frame ``cam``
    OpenCV convention: x right, y down, z forward (along the optical axis). PyBullet's OpenGL view and
    projection matrices are converted to this frame exactly once, in :mod:`pipeline.camera`.

Pixels
    ``(u, v)`` = (column, row); u grows to the right, v grows down; arrays are indexed
    ``img[v, u]``. Integer pixel coordinates name pixel *centres*: the top-left pixel's centre is
    ``(0, 0)`` and its outer corner is ``(-0.5, -0.5)``. This is OpenCV's convention for
    ``warpAffine``, ``resize`` and ``projectPoints``.

    Two pixel frames exist and every pixel value says which it is in:

    * the *input* (camera) image, any size, names without suffix (``u``, ``v``, ``uv``);
    * the detector's *work* image (default 220 x 220, as in the paper), names with ``_work``
      (``u_work``, ``uv_work``, ``width_px_work``). :class:`WorkFrame` maps between the two.

Transforms
    ``T_a_b`` is a 4 x 4 homogeneous matrix mapping points in frame b to frame a:
    ``p_a = T_a_b @ p_b``. Compose as ``T_a_c = T_a_b @ T_b_c``. Quaternions are xyzw (PyBullet and
    scipy order).

Grasp angle
    ``angle_deg`` is the paper's Ang: the angle from the image horizontal to the cut's horizontal
    (the direction of the object section held between the jaws), counter-clockwise *as the image is
    displayed* (v down), in [0, 180). The jaws close along the perpendicular. Because v points
    down, a direction at ``angle_deg`` = a has pixel components ``(cos a, -sin a)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


def make_T(R: ArrayLike | None = None, t: ArrayLike | None = None) -> np.ndarray:
    """Homogeneous 4 x 4 transform from a 3 x 3 rotation and a 3-vector translation."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = np.asarray(t, dtype=float).reshape(3)
    return T


def invert_T(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid 4 x 4 transform, ``T_b_a`` from ``T_a_b``."""
    R = T[:3, :3]
    t = T[:3, 3]
    return make_T(R.T, -R.T @ t)


def transform_points(T_a_b: np.ndarray, p_b: np.ndarray) -> np.ndarray:
    """Apply ``T_a_b`` to points ``p_b`` of shape (3,) or (N, 3); returns the same shape."""
    p = np.asarray(p_b, dtype=float)
    return p @ T_a_b[:3, :3].T + T_a_b[:3, 3]


def pose_error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """(translation distance, m; rotation angle, rad in [0, pi]) between two (4, 4) poses in one frame.

    The angle is that of ``R_a^T R_b``, from ``atan2`` of its sine (the skew part) and cosine (the
    trace): accurate at small angles (IK tolerances) and near a half turn, unlike ``acos`` of the trace.
    """
    T_a, T_b = np.asarray(T_a, dtype=float), np.asarray(T_b, dtype=float)
    R = T_a[:3, :3].T @ T_b[:3, :3]
    sin = 0.5 * math.hypot(R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1])
    cos = 0.5 * (float(np.trace(R)) - 1.0)
    return float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3])), math.atan2(sin, cos)


def rpy_matrix(rpy_rad: np.ndarray) -> np.ndarray:
    """3 x 3 rotation from roll, pitch, yaw about fixed x, y, z (URDF order): ``Rz @ Ry @ Rx``."""
    r, p, y = (float(a) for a in rpy_rad)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (rad) of a rotation: the inverse of :func:`rpy_matrix` (gimbal lock: all in yaw)."""
    p = math.asin(float(np.clip(-R[2, 0], -1.0, 1.0)))
    if abs(math.cos(p)) < 1e-9:
        return 0.0, p, math.atan2(-R[0, 1], R[1, 1])
    return math.atan2(R[2, 1], R[2, 2]), p, math.atan2(R[1, 0], R[0, 0])


def rot_z(angle_rad: float) -> np.ndarray:
    """3 x 3 rotation about +z by ``angle_rad`` (right-handed)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def yaw_of(T: np.ndarray) -> float:
    """Yaw (rad) of a pose or rotation (4 x 4 or 3 x 3): the angle of its x axis from world x, CCW
    about world z, seen from above; the inverse of :func:`rot_z` for a turn about z alone."""
    return math.atan2(float(T[1, 0]), float(T[0, 0]))


def image_direction(angle_deg: float) -> np.ndarray:
    """Unit pixel-space vector ``(du, dv)`` of a direction at ``angle_deg`` (CCW as displayed)."""
    a = math.radians(angle_deg)
    return np.array([math.cos(a), -math.sin(a)])


@dataclass(frozen=True)
class WorkFrame:
    """Maps pixels between an input image and the detector's square work image.

    The input (``width`` x ``height`` pixels) is padded with background on its short side to a
    square of side ``side = max(width, height)`` (centred, so angles are preserved) and then
    resized to ``size`` x ``size``. With pixel centres at integers, a work pixel ``u_work`` covers
    the input interval whose centre is ``(u_work + 0.5) * scale - 0.5 - pad_u``.

    Attributes:
        width, height: input image size in pixels.
        size: work image side in pixels (the paper's 220).
    """

    width: int
    height: int
    size: int

    @property
    def side(self) -> int:
        """Side of the padded square input, in input pixels."""
        return max(self.width, self.height)

    @property
    def scale(self) -> float:
        """Input pixels per work pixel."""
        return self.side / self.size

    @property
    def pad_u(self) -> int:
        """Background columns added on the left of the input before resizing."""
        return (self.side - self.width) // 2

    @property
    def pad_v(self) -> int:
        """Background rows added above the input before resizing."""
        return (self.side - self.height) // 2

    def to_input(self, uv_work: np.ndarray) -> np.ndarray:
        """Work-frame pixel(s) ``(..., 2)`` -> input-image pixel(s), same shape."""
        uv_work = np.asarray(uv_work, dtype=float)
        pad = np.array([self.pad_u, self.pad_v], dtype=float)
        return (uv_work + 0.5) * self.scale - 0.5 - pad

    def to_work(self, uv: np.ndarray) -> np.ndarray:
        """Input-image pixel(s) ``(..., 2)`` -> work-frame pixel(s), same shape."""
        uv = np.asarray(uv, dtype=float)
        pad = np.array([self.pad_u, self.pad_v], dtype=float)
        return (uv + 0.5 + pad) / self.scale - 0.5


def quat_from_matrix(R: np.ndarray) -> tuple[float, float, float, float]:
    """3 x 3 rotation -> unit quaternion (x, y, z, w), w >= 0.

    Shepperd's method: the largest of w, x, y, z is taken from the diagonal and the others from
    off-diagonal sums, so half turns (w = 0, every top-down grasp pose) keep their signs.
    """
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    cands = [t, R[0, 0], R[1, 1], R[2, 2]]
    k = int(np.argmax(cands))
    if k == 0:
        w = math.sqrt(1.0 + t) / 2.0
        q = np.array([(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w), w])
    elif k == 1:
        x = math.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2.0
        q = np.array([x, (R[0, 1] + R[1, 0]) / (4 * x), (R[0, 2] + R[2, 0]) / (4 * x), (R[2, 1] - R[1, 2]) / (4 * x)])
    elif k == 2:
        y = math.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2.0
        q = np.array([(R[0, 1] + R[1, 0]) / (4 * y), y, (R[1, 2] + R[2, 1]) / (4 * y), (R[0, 2] - R[2, 0]) / (4 * y)])
    else:
        z = math.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2.0
        q = np.array([(R[0, 2] + R[2, 0]) / (4 * z), (R[1, 2] + R[2, 1]) / (4 * z), z, (R[1, 0] - R[0, 1]) / (4 * z)])
    if q[3] < 0:
        q = -q
    q /= np.linalg.norm(q)
    return float(q[0]), float(q[1]), float(q[2]), float(q[3])


def matrix_from_quat(q_xyzw) -> np.ndarray:
    """Quaternion (x, y, z, w) -> 3 x 3 rotation."""
    x, y, z, w = (float(c) for c in q_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def pose_from_T(T: np.ndarray) -> tuple[list[float], tuple[float, float, float, float]]:
    """4 x 4 transform -> (position, quaternion xyzw) as PyBullet takes them."""
    T = np.asarray(T, dtype=float)
    return [float(c) for c in T[:3, 3]], quat_from_matrix(T[:3, :3])


def T_from_pose(position, quat_xyzw) -> np.ndarray:
    """(position, quaternion xyzw) -> 4 x 4 transform."""
    return make_T(matrix_from_quat(quat_xyzw), np.asarray(position, dtype=float))
