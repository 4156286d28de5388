"""URDF elements the project writes into a robot's URDF: origins, boxes, inertials (lxml).

Used by the generated grippers (:mod:`pipeline.robot.parallel_gripper`,
:mod:`pipeline.robot.jaw_gripper`) and by :mod:`pipeline.robot.description` for frame links and
continuous joints.
Units: metres, kilograms, radians.
"""

from __future__ import annotations

import math
from typing import Any

from lxml import etree

CONTINUOUS_LIMIT_RAD = math.pi
"""Limits a ``continuous`` joint gets (+-, rad): one full turn (:func:`continuous_as_revolute`)."""
FRAME_MASS_KG = 1e-4
"""Mass of a link that is only a frame (PyBullet gives a link without ``<inertial>`` 1 kg), kg."""
FRAME_BOX_M = (0.01, 0.01, 0.01)
"""Box whose inertia such a frame link takes, m."""


def num(*values: float) -> str:
    """Numbers as a URDF attribute: space-separated, 9 significant digits."""
    return " ".join(f"{v:.9g}" for v in values)


def _box_inertia(mass: float, size: tuple[float, float, float]) -> tuple[float, float, float]:
    x, y, z = size
    return mass * (y * y + z * z) / 12.0, mass * (x * x + z * z) / 12.0, mass * (x * x + y * y) / 12.0


def origin(parent: etree._Element, xyz, rpy=(0.0, 0.0, 0.0)) -> None:
    """An ``<origin>`` (translation m, roll-pitch-yaw rad) under ``parent``."""
    etree.SubElement(parent, "origin", xyz=num(*xyz), rpy=num(*rpy))


def box(link: etree._Element, size, centre, rgba=None, name: str | None = None, rpy=(0.0, 0.0, 0.0)) -> None:
    """A collision box (and, with ``rgba``, the same box as its visual) at ``centre``, turned by ``rpy`` (rad)."""
    for tag in ("visual", "collision") if rgba is not None else ("collision",):
        element = etree.SubElement(link, tag, **({"name": name} if name and tag == "collision" else {}))
        origin(element, centre, rpy)
        geometry = etree.SubElement(element, "geometry")
        etree.SubElement(geometry, "box", size=num(*size))
        if tag == "visual":
            material = etree.SubElement(element, "material", name=f"pickdemo_{'_'.join(f'{c:.2f}' for c in rgba)}")
            etree.SubElement(material, "color", rgba=num(*rgba))


def inertial(link: etree._Element, mass: float, centre, size) -> None:
    """An ``<inertial>``: ``mass`` kg, that of a solid box ``size`` (m) centred at ``centre``."""
    element = etree.SubElement(link, "inertial")
    origin(element, centre)
    etree.SubElement(element, "mass", value=num(mass))
    ixx, iyy, izz = _box_inertia(mass, size)
    etree.SubElement(element, "inertia", ixx=num(ixx), ixy="0", ixz="0", iyy=num(iyy), iyz="0", izz=num(izz))


def frame_inertial() -> list[etree._Element]:
    """An ``<inertial>`` of :data:`FRAME_MASS_KG` for a link that is only a frame."""
    holder = etree.Element("link")
    inertial(holder, FRAME_MASS_KG, (0.0, 0.0, 0.0), FRAME_BOX_M)
    return list(holder)


def continuous_as_revolute(robot: Any) -> list[str]:
    """Make every ``continuous`` joint of the URDF tree ``robot`` (lxml) a ``revolute`` one limited to
    +-pi rad (:data:`CONTINUOUS_LIMIT_RAD`), in place; returns their names.

    Pinocchio gives a continuous joint two coordinates (cos, sin: nq = 2, nv = 1), PyBullet one
    angle: as a revolute joint of one full turn both read it as one angle, and IK, the planner's
    limits and the home check treat it like any other joint. Its effort and velocity limits are kept."""
    names = []
    for joint in robot.findall("joint"):
        if joint.get("type") != "continuous":
            continue
        joint.set("type", "revolute")
        limit = joint.find("limit")
        if limit is None:
            limit = etree.SubElement(joint, "limit")
        limit.set("lower", f"{-CONTINUOUS_LIMIT_RAD:.17g}")
        limit.set("upper", f"{CONTINUOUS_LIMIT_RAD:.17g}")
        for key in ("effort", "velocity"):  # URDF requires both for a revolute joint
            if limit.get(key) is None:
                limit.set(key, "0")
        names.append(str(joint.get("name")))
    return names


__all__ = [
    "CONTINUOUS_LIMIT_RAD",
    "continuous_as_revolute",
    "FRAME_BOX_M",
    "FRAME_MASS_KG",
    "box",
    "frame_inertial",
    "inertial",
    "num",
    "origin",
]
