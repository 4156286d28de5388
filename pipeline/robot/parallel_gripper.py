"""A two-finger parallel gripper generated from a few numbers (``gripper: kind: parallel``).

:func:`gripper_links` writes the gripper as URDF elements, mounted on the arm's flange link by a
fixed joint (the spec's ``mount``), for :mod:`pipeline.robot.description` to add to the arm's URDF.
The result is read like any hand: :mod:`pipeline.robot.gripper` measures its pads from the
collision boxes, :class:`~pipeline.robot.arm.Robot` drives its two prismatic fingers, and the
second finger ``<mimic>``-s the first, so the fingers are coupled while an object is held as the
Panda's are.

Frame of the base link (:data:`BASE_LINK`): origin at the mounting face's centre, z along the
approach (away from the flange), the fingers closing along y, x across them. The body is a box
``body_size_m`` deep along z from the face; the fingers stand ``finger_length_m`` out of the body's
far face. Each finger is two collision boxes: the pad (the last ``pad_length_m``, its inner face
at the finger's inner side) and the finger behind it, set back :data:`PAD_PROUD_M` from the
closing plane so that an object meets the pads first. A finger joint at 0 has the pads touching
(gap 0); at its upper limit ``stroke_m / 2`` the gap is the stroke. The TCP
(:data:`TCP_LINK`) sits between the pads' centres, with the base frame's axes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from lxml import etree

from .urdf_elements import box, frame_inertial, inertial, num, origin

if TYPE_CHECKING:
    from .spec import ParallelGripperSpec

BASE_LINK = "gripper_base"
"""The generated gripper's body (the fingers' parent): the hand."""
TCP_LINK = "gripper_tcp"
"""Between the pads' centres, z along the approach, fingers closing along y."""
FINGER_JOINTS = ("gripper_finger_joint_1", "gripper_finger_joint_2")
"""The two prismatic finger joints: the first on the +y side, the second (its ``<mimic>``) on -y."""
FINGER_LINKS = ("gripper_finger_1", "gripper_finger_2")
"""The finger links the joints move, in the same order."""
MOUNT_JOINT = "gripper_mount"
"""The fixed joint from the arm's flange link to :data:`BASE_LINK`."""

PAD_PROUD_M = 0.002
"""How far the pads stand proud of the finger behind them, towards the closing plane, m."""
FINGER_EFFORT_SCALE = 5.0
"""A finger joint's URDF effort limit as a multiple of the grip force (the motors are limited to the
grip force when they close; the URDF limit only bounds what an opening may use)."""
BODY_RGBA = (0.25, 0.25, 0.28, 1.0)
FINGER_RGBA = (0.6, 0.6, 0.62, 1.0)
"""The generated hand's colours (RGBA): dark body, light fingers; the camera never sees them (the
hand is out of view when it captures), only the side video does."""


def gripper_links(
    g: ParallelGripperSpec,
    flange_link: str,
    mount_xyz_m: tuple[float, float, float],
    mount_rpy_rad: tuple[float, float, float],
) -> list[etree._Element]:
    """The gripper's URDF ``<link>`` and ``<joint>`` elements, mounted on ``flange_link`` (module notes).

    Args:
        g: the gripper's numbers, metres, kilograms, newtons, metres per second.
        flange_link: the arm's link the body is fixed to.
        mount_xyz_m, mount_rpy_rad: the base frame in the flange link's frame (URDF roll-pitch-yaw).
    """
    out: list[etree._Element] = []
    bx, by, bz = g.body_size_m
    body = etree.Element("link", name=BASE_LINK)
    inertial(body, g.body_mass_kg, (0.0, 0.0, bz / 2.0), g.body_size_m)
    box(body, g.body_size_m, (0.0, 0.0, bz / 2.0), BODY_RGBA)
    out.append(body)
    mount = etree.Element("joint", name=MOUNT_JOINT, type="fixed")
    origin(mount, mount_xyz_m, mount_rpy_rad)
    etree.SubElement(mount, "parent", link=flange_link)
    etree.SubElement(mount, "child", link=BASE_LINK)
    out.append(mount)

    length, width, thick, pad = g.finger_length_m, g.finger_width_m, g.finger_thickness_m, g.pad_length_m
    behind = length - pad
    for i, side in enumerate((1.0, -1.0)):
        name = FINGER_LINKS[i]
        finger = etree.Element("link", name=name)
        inertial(finger, g.finger_mass_kg, (0.0, side * thick / 2.0, length / 2.0), (width, thick, length))
        box(finger, (width, thick, pad), (0.0, side * thick / 2.0, length - pad / 2.0), FINGER_RGBA, name="pad")
        if behind > 1e-6:
            set_back = thick - PAD_PROUD_M
            box(
                finger,
                (width, set_back, behind),
                (0.0, side * (PAD_PROUD_M + set_back / 2.0), behind / 2.0),
                FINGER_RGBA,
            )
        out.append(finger)
        joint = etree.Element("joint", name=FINGER_JOINTS[i], type="prismatic")
        origin(joint, (0.0, 0.0, bz))
        etree.SubElement(joint, "parent", link=BASE_LINK)
        etree.SubElement(joint, "child", link=name)
        etree.SubElement(joint, "axis", xyz=num(0.0, side, 0.0))
        etree.SubElement(
            joint,
            "limit",
            lower="0",
            upper=num(g.stroke_m / 2.0),
            effort=num(FINGER_EFFORT_SCALE * g.force_n),
            velocity=num(g.speed_m_s),
        )
        if i == 1:
            etree.SubElement(joint, "mimic", joint=FINGER_JOINTS[0], multiplier="1", offset="0")
        out.append(joint)

    tcp = etree.Element("link", name=TCP_LINK)
    tcp.extend(frame_inertial())  # without one PyBullet makes it 1 kg
    out.append(tcp)
    tcp_joint = etree.Element("joint", name=f"{TCP_LINK}_joint", type="fixed")
    origin(tcp_joint, (0.0, 0.0, bz + length - pad / 2.0))
    etree.SubElement(tcp_joint, "parent", link=BASE_LINK)
    etree.SubElement(tcp_joint, "child", link=TCP_LINK)
    out.append(tcp_joint)
    return out


def rpy_rad(rpy_deg: tuple[float, float, float]) -> tuple[float, float, float]:
    """Degrees -> radians, per angle."""
    r, p, y = (math.radians(a) for a in rpy_deg)
    return r, p, y


__all__ = [
    "BASE_LINK",
    "FINGER_JOINTS",
    "MOUNT_JOINT",
    "PAD_PROUD_M",
    "TCP_LINK",
    "gripper_links",
    "rpy_rad",
]
