"""A jaw gripper: one moving jaw on a revolute joint against a fixed one (``gripper: kind: jaw``).

The SO-101's gripper is of this kind. Its jaws are meshes whose convex hulls (what PyBullet
collides) fill the gap between them, so the spec gives each jaw a *pad*, a box, and the hand a few
body boxes; :mod:`pipeline.robot.description` replaces the hand's and the jaw's collision meshes by
them. Each pad's own frame has +y pointing at the other pad (its inner face is the +y face) and +z
towards the tip.

:class:`JawModel` maps the jaw's angle to the gap between the pads: the distance from the fixed
pad's inner face to the nearest corner of the moving pad's inner face, along the fixed face's
normal. The moving pad turns as the jaw opens, so the gap is not linear in the angle and the faces
are parallel at one angle only; the usable range is where they are within :data:`MAX_PAD_TILT_RAD`
of parallel. The TCP (a generated link, :data:`TCP_LINK`) is the middle of the gap at the spec's
``approach_opening_m``, with y along the fixed face's normal (towards the moving jaw) and z along
the pads towards the tips, as for every gripper. A grasp opened to another gap keeps the fixed pad
where it is, so its middle moves with the gap (:meth:`~pipeline.robot.gripper.GripperGeometry.gap_centre_offset_m`).

Frames: the hand link's (``hand_link``); the moving pad is given in the jaw joint's child link.
Units: metres, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from lxml import etree

from ..errors import ConfigError
from ..frames import make_T, rpy_matrix, rpy_of, transform_points
from .parallel_gripper import TCP_LINK
from .urdf_elements import box, frame_inertial, origin

if TYPE_CHECKING:
    from .spec import BoxSpec, JawGripperSpec

MAX_PAD_TILT_RAD = 0.5
"""Largest angle between the pads' inner faces at which the jaw still counts as open for a grasp."""
ANGLE_SAMPLES = 401
"""Jaw angles sampled over the joint's range for the angle <-> gap table."""
PAD_NAME = "pad"
"""Name of a pad's collision element (the hand's other boxes are its body)."""


def axis_rotation(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """(4, 4) rotation by ``angle_rad`` about the unit ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    R = np.eye(3) + math.sin(angle_rad) * K + (1.0 - math.cos(angle_rad)) * K @ K
    return make_T(R, np.zeros(3))


def _inner_face(T: np.ndarray, size: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A pad's inner (+y) face: its centre (3,), unit normal (3,) and four corners (4, 3)."""
    sx, sy, sz = size / 2.0
    corners = np.array([[a * sx, sy, b * sz] for a in (-1, 1) for b in (-1, 1)])
    return transform_points(T, np.array([[0.0, sy, 0.0]]))[0], T[:3, 1].copy(), transform_points(T, corners)


@dataclass(frozen=True)
class JawModel:
    """The jaw's geometry in the hand link's frame (module notes).

    Attributes:
        T_hand_fixed: (4, 4) the fixed pad's box frame.
        fixed_size: (3,) its size, m (x across, y thick, z long).
        T_hand_joint: (4, 4) the jaw joint's frame at angle 0 (its URDF origin).
        axis: (3,) the joint axis in that frame.
        T_jaw_moving: (4, 4) the moving pad's box frame in the jaw link.
        moving_size: (3,) its size, m.
        lower, upper: the joint's limits, rad.
    """

    T_hand_fixed: np.ndarray
    fixed_size: np.ndarray
    T_hand_joint: np.ndarray
    axis: np.ndarray
    T_jaw_moving: np.ndarray
    moving_size: np.ndarray
    lower: float
    upper: float

    def T_hand_moving(self, angle_rad: float) -> np.ndarray:
        """(4, 4) the moving pad's frame in the hand at jaw angle ``angle_rad``."""
        return self.T_hand_joint @ axis_rotation(self.axis, angle_rad) @ self.T_jaw_moving

    def gap_m(self, angle_rad: float) -> float:
        """Gap between the pads' inner faces at ``angle_rad`` (negative: they overlap), m."""
        c, n, _ = _inner_face(self.T_hand_fixed, self.fixed_size)
        _, _, corners = _inner_face(self.T_hand_moving(angle_rad), self.moving_size)
        return float(((corners - c) @ n).min())

    def tilt_rad(self, angle_rad: float) -> float:
        """Angle between the two inner faces (0: parallel), rad."""
        _, n_fixed, _ = _inner_face(self.T_hand_fixed, self.fixed_size)
        _, n_moving, _ = _inner_face(self.T_hand_moving(angle_rad), self.moving_size)
        return math.acos(float(np.clip(-n_fixed @ n_moving, -1.0, 1.0)))

    def table(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(angles, gaps): the usable range (faces within :data:`MAX_PAD_TILT_RAD`, the gap growing
        as the jaw opens), sampled; gaps ascending, each angle's gap after it. ValueError when the
        jaw has no usable range."""
        angles = np.linspace(self.lower, self.upper, ANGLE_SAMPLES)
        gaps = np.array([self.gap_m(a) for a in angles])
        tilts = np.array([self.tilt_rad(a) for a in angles])
        if gaps[-1] < gaps[0]:  # the jaw opens towards its lower limit
            angles, gaps, tilts = angles[::-1], gaps[::-1], tilts[::-1]
        usable = tilts <= MAX_PAD_TILT_RAD
        if not usable.any():
            raise ValueError("the pads are never within 0.5 rad of parallel")
        first = int(np.argmax(usable))
        last = first
        while last + 1 < len(angles) and usable[last + 1] and gaps[last + 1] > gaps[last]:
            last += 1
        if last == first:
            raise ValueError("the gap does not grow as the jaw opens")
        return tuple(float(a) for a in angles[first : last + 1]), tuple(float(g) for g in gaps[first : last + 1])

    def T_hand_tcp(self, opening_m: float) -> np.ndarray:
        """(4, 4) the TCP in the hand: the middle of a gap of ``opening_m`` at the fixed face's
        centre, y along its normal, z along the fixed pad towards the tip."""
        c, n, _ = _inner_face(self.T_hand_fixed, self.fixed_size)
        z = self.T_hand_fixed[:3, 2]
        x = np.cross(n, z)
        return make_T(np.column_stack([x, n, z]), c + n * (opening_m / 2.0))

    def lever_m(self) -> float:
        """Distance from the joint axis to the moving pad's face centre, m (force at the pad = torque / lever)."""
        centre, _, _ = _inner_face(self.T_jaw_moving, self.moving_size)
        k = np.asarray(self.axis, dtype=float) / np.linalg.norm(self.axis)
        return float(np.linalg.norm(centre - (centre @ k) * k))


def box_T(box: BoxSpec) -> np.ndarray:
    """(4, 4) a box spec's frame in its link."""
    return make_T(rpy_matrix(np.radians(np.asarray(box.rpy_deg, dtype=float))), np.asarray(box.xyz_m, dtype=float))


def jaw_model(g: JawGripperSpec, joint_origin: np.ndarray, axis: np.ndarray, lower: float, upper: float) -> JawModel:
    """The jaw's geometry from its spec and its joint (origin (4, 4) in the hand, axis (3,), limits rad)."""
    return JawModel(
        T_hand_fixed=box_T(g.fixed_pad),
        fixed_size=np.asarray(g.fixed_pad.size_m, dtype=float),
        T_hand_joint=np.asarray(joint_origin, dtype=float),
        axis=np.asarray(axis, dtype=float),
        T_jaw_moving=box_T(g.moving_pad),
        moving_size=np.asarray(g.moving_pad.size_m, dtype=float),
        lower=lower,
        upper=upper,
    )


def _origin_T(element: etree._Element) -> np.ndarray:
    """(4, 4) of a URDF element's ``<origin>`` (identity without one)."""
    found = element.find("origin")
    if found is None:
        return np.eye(4)
    xyz = [float(v) for v in found.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in found.get("rpy", "0 0 0").split()]
    return make_T(rpy_matrix(np.asarray(rpy)), np.asarray(xyz))


def add_jaw(robot_name: str, g: JawGripperSpec, robot: etree._Element) -> None:
    """Into a URDF's ``<robot>``: the pads and the hand's body boxes in place of the hand's and the
    jaw's collision meshes, and the TCP link at the middle of the approach gap (module notes).

    Raises:
        ConfigError: the jaw joint is not a revolute joint hanging from ``hand_link``, or the URDF
            already has a link of the TCP's name.
    """
    links = {link.get("name"): link for link in robot.findall("link")}
    joint = next((j for j in robot.findall("joint") if j.get("name") == g.jaw_joint), None)
    if joint is None or joint.get("type") != "revolute":
        raise ConfigError(f"robot {robot_name}: gripper.jaw_joint {g.jaw_joint!r} is no revolute joint of the URDF")
    parent, child = joint.find("parent").get("link"), joint.find("child").get("link")
    if parent != g.hand_link or g.hand_link not in links:
        raise ConfigError(f"robot {robot_name}: gripper.jaw_joint {g.jaw_joint!r} does not hang from {g.hand_link!r}")
    if TCP_LINK in links:
        raise ConfigError(f"robot {robot_name}: the arm's URDF already has a link {TCP_LINK!r}")
    for name in (parent, child):
        for collision in links[name].findall("collision"):
            links[name].remove(collision)
    boxes = [(parent, g.fixed_pad, PAD_NAME), (child, g.moving_pad, PAD_NAME)] + [(parent, b, "body") for b in g.body]
    for link, spec_box, name in boxes:
        rpy = tuple(math.radians(a) for a in spec_box.rpy_deg)
        box(links[link], spec_box.size_m, spec_box.xyz_m, name=name, rpy=rpy)
    limit, axis_el = joint.find("limit"), joint.find("axis")
    axis = [float(v) for v in (axis_el.get("xyz") if axis_el is not None else "1 0 0").split()]
    model = jaw_model(g, _origin_T(joint), np.asarray(axis), float(limit.get("lower")), float(limit.get("upper")))
    T_tcp = model.T_hand_tcp(g.approach_opening_m)
    tcp = etree.SubElement(robot, "link", name=TCP_LINK)
    tcp.extend(frame_inertial())
    fixed = etree.SubElement(robot, "joint", name=f"{TCP_LINK}_joint", type="fixed")
    origin(fixed, T_tcp[:3, 3], rpy_of(T_tcp[:3, :3]))
    etree.SubElement(fixed, "parent", link=g.hand_link)
    etree.SubElement(fixed, "child", link=TCP_LINK)


__all__ = ["JawModel", "MAX_PAD_TILT_RAD", "PAD_NAME", "TCP_LINK", "add_jaw", "axis_rotation", "box_T", "jaw_model"]
