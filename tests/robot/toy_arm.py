"""A small six-joint arm made of boxes and cylinders, written as a URDF and a robot spec for tests.

Joints (base to flange): ``pan`` (z), ``shoulder`` (y), ``elbow`` (y), ``wrist_roll`` (z),
``wrist_pitch`` (y), ``flange_roll`` (z); at zero it stands straight up, the flange's z up. The
shoulder is 0.2 m above the base, the upper arm 0.45 m, the forearm 0.4 m: top-down it reaches the
default cell's view (0.28-0.72 m out), elbow up or elbow down, and elbow down puts the elbow under
the table.
"""

from __future__ import annotations

from pathlib import Path

import yaml

JOINTS = ("pan", "shoulder", "elbow", "wrist_roll", "wrist_pitch", "flange_roll")
LINKS = ("base_link", "turret", "upper_arm", "forearm", "wrist_1", "wrist_2", "flange")
# (parent z offset of the joint, axis, the child link's box: size and centre z)
_CHAIN = (
    (0.10, "0 0 1", (0.10, 0.10, 0.10), 0.05),
    (0.10, "0 1 0", (0.07, 0.07, 0.45), 0.225),
    (0.45, "0 1 0", (0.06, 0.06, 0.40), 0.20),
    (0.40, "0 0 1", (0.05, 0.05, 0.05), 0.025),
    (0.05, "0 1 0", (0.05, 0.05, 0.05), 0.025),
    (0.05, "0 0 1", (0.04, 0.04, 0.02), 0.01),
)
HOME_DEG = (0.0, -10.0, 130.0, 0.0, 60.0, 0.0)
"""Folded back over the base, the flange pointing down, out of the default camera's view."""


def _link(name: str, size, z: float, mass: float = 1.0) -> str:
    sx, sy, sz = size
    geometry = f'<geometry><box size="{sx} {sy} {sz}"/></geometry>'
    return (
        f'<link name="{name}"><inertial><origin xyz="0 0 {z}"/><mass value="{mass}"/>'
        f'<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
        f'<visual><origin xyz="0 0 {z}"/>{geometry}</visual>'
        f'<collision><origin xyz="0 0 {z}"/>{geometry}</collision></link>'
    )


def urdf_text(kind: str = "revolute", limit_rad: float = 3.3, continuous: tuple[str, ...] = ()) -> str:
    """The arm's URDF: every joint ``kind`` with limits +-``limit_rad``, those in ``continuous`` continuous."""
    parts = ['<?xml version="1.0"?>', '<robot name="toy_arm">', _link("base_link", (0.16, 0.16, 0.1), 0.05, 5.0)]
    for i, (z, axis, size, centre) in enumerate(_CHAIN):
        joint, parent, child = JOINTS[i], LINKS[i], LINKS[i + 1]
        parts.append(_link(child, size, centre))
        joint_kind = "continuous" if joint in continuous else kind
        limit = (
            '<limit effort="150" velocity="3.2"/>'
            if joint_kind == "continuous"
            else f'<limit lower="{-limit_rad}" upper="{limit_rad}" effort="150" velocity="3.2"/>'
        )
        parts.append(
            f'<joint name="{joint}" type="{joint_kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0 0 {z}"/><axis xyz="{axis}"/>{limit}</joint>'
        )
    parts.append('<link name="tool0"/>')
    parts.append(
        '<joint name="flange_tool0" type="fixed"><parent link="flange"/><child link="tool0"/>'
        '<origin xyz="0 0 0.02"/></joint>'
    )
    parts.append("</robot>")
    return "\n".join(parts)


def spec_data(name: str = "toy_arm", urdf: str = "toy_arm.urdf", home_deg=HOME_DEG) -> dict:
    """A robot spec for the arm with the generated gripper on ``tool0`` (its z along the approach)."""
    return {
        "name": name,
        "arm": {
            "urdf": urdf,
            "package_dir": ".",
            "base_link": "base_link",
            "flange_link": "tool0",
            "joints": list(JOINTS),
            "home_deg": list(home_deg),
            "max_velocity_rad_s": [3.0] * 6,
            "max_acceleration_rad_s2": [8.0] * 6,
            "max_jerk_rad_s3": [4000.0] * 6,
        },
        "gripper": {"kind": "parallel"},
    }


def write_arm(folder: Path, name: str = "toy_arm", home_deg=HOME_DEG, **urdf_options) -> Path:
    """Write ``<name>.urdf`` and ``<name>.yaml`` into ``folder``; returns the spec's path."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.urdf").write_text(urdf_text(**urdf_options))
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec_data(name, f"{name}.urdf", home_deg)))
    return path
