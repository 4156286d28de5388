"""``pickdemo robots init``: a robot spec written from a URDF alone.

What it finds, from the URDF's tree (yourdfpy) and then from the composed description:

- **the chain**: the URDF's root is the base; the arm's joints are the moving (revolute,
  continuous, prismatic, not ``<mimic>``) joints on the longest path from the root, less the
  trailing ones that are the URDF's own gripper (named like :data:`GRIPPER_WORDS`, or prismatic);
- **the flange**: the last arm joint's child link, or a frame fixed below it named like a flange
  (:data:`FLANGE_NAMES`, best first);
- **limits**: the URDF's (``continuous`` joints become one-turn revolute joints when loaded), each
  velocity at most :data:`MAX_VELOCITY_RAD_S` (180 deg/s), accelerations and jerks as the shipped
  arms' (the base joints the gentlest);
- **the mount**: the flange axis the wrist points along (from the last arm joint towards the
  flange, or the last joint's axis) becomes the generated gripper's approach axis, and the gripper
  sits just beyond the flange link's and everything fixed to it's collision hulls;
- **the cell and the home**: :mod:`pipeline.robot.cell_sizing`.

A URDF inside an installed distribution is written as ``<distribution>:<path>`` (a spec never
needs an absolute path); another file as a path relative to the spec's folder.
"""

from __future__ import annotations

import math
import os
import posixpath
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import resources
from ..errors import InputError
from . import parallel_gripper

GRIPPER_WORDS = re.compile(r"finger|gripper|jaw|hand|claw", re.IGNORECASE)
"""Names of the trailing joints that belong to a URDF's own gripper, not to the arm."""
FLANGE_NAMES = (re.compile(r"^tool0$"), re.compile(r"flange", re.I), re.compile(r"eef|end_?effector|ee_link", re.I))
"""Frames fixed below the last arm link that are taken as the flange, best first."""
MAX_VELOCITY_RAD_S = 3.14
"""Joint speed limit written (the URDF's when lower): the common 180 deg/s of arms of this size."""
MOUNT_GAP_M = 0.002
"""Gap between the flange's collision hulls and the generated gripper's mounting face, m."""
JERK_PER_ACCELERATION_S = 500.0
"""Jerk limit = this x the acceleration limit (the shipped UR5's and xArm7's ratio), 1/s."""


@dataclass
class ArmFound:
    """What the URDF's tree gives (module notes)."""

    urdf_ref: str
    urdf_path: Path
    robot_name: str
    base_link: str
    joints: list[str]
    flange: str
    velocity: list[float]
    lower: list[float]
    upper: list[float]
    notes: list[str] = field(default_factory=list)
    own_fingers: list[str] = field(default_factory=list)
    own_gripper: dict | None = None
    """``--gripper own``: the spec's ``gripper`` section of the URDF's own fingers (:func:`own_gripper`)."""
    srdf_ref: str | None = None
    """The SRDF beside the URDF (:func:`srdf_beside`) as the spec names it, and its file."""
    srdf_path: Path | None = None


def srdf_beside(urdf: Path) -> Path | None:
    """The SRDF a description package ships for ``urdf``: ``<stem>.srdf`` beside it or in the
    package's ``srdf/`` folder, else the one named by the stem's first word (``ur5_robot.urdf``:
    ``ur5.srdf``). Its ``disable_collisions`` pairs are the links that touch by design (a hand and
    its fingers): without them the self-collision check pushes a URDF's own fingers apart."""
    stems = [urdf.stem] + ([urdf.stem.split("_")[0]] if "_" in urdf.stem else [])
    for stem in stems:
        for folder in (urdf.parent, urdf.parent.parent / "srdf"):
            candidate = folder / f"{stem}.srdf"
            if candidate.is_file():
                return candidate
    return None


def _sibling_ref(ref: str, urdf: Path, other: Path, out: Path) -> str:
    """``other`` named as ``ref`` names ``urdf`` (``package://``, ``<distribution>:`` or a path
    relative to ``out``'s folder)."""
    rel = os.path.relpath(other, urdf.parent).replace(os.sep, "/")
    for sep in ("://", ":"):
        head, found, rest = ref.partition(sep)
        if found and (sep == "://" or "/" not in head):
            return head + sep + posixpath.normpath(posixpath.join(posixpath.dirname(rest), rel))
    return os.path.relpath(other.resolve(), out.resolve().parent)


TCP_NAMES = re.compile(r"tcp|tool_?cent(er|re)|grasp_?(frame|point|link)", re.IGNORECASE)
"""Names of a frame between a URDF's own finger pads (the Panda's ``panda_hand_tcp``)."""


def own_gripper(children: dict[str, list[Any]], joints: dict[str, Any], own: list[str], path: Path) -> dict:
    """The ``gripper: kind: urdf`` section of the URDF's own two prismatic fingers: the hand is the
    parent of the first joint left out of the arm, its fingers the two prismatic joints below it
    (a ``<mimic>`` one included: PyBullet ignores mimics, the cell commands both), its TCP a frame
    fixed below it named like :data:`TCP_NAMES`. InputError when the URDF has no such gripper.
    ``joints``: the URDF's joints by name; ``children``: a link's child joints."""
    if not own:
        raise InputError(f"robots init --gripper own: {path.name}: no joint of its own gripper was found")
    hand = joints[own[0]].parent
    fingers = [j.name for j in children.get(hand, []) if j.type == "prismatic"]
    if len(fingers) != 2:
        raise InputError(
            f"robots init --gripper own: {path.name}: {hand} carries {len(fingers)} prismatic joints, not two "
            "parallel fingers (a jaw on a revolute joint is not supported yet: use --gripper parallel)"
        )
    tcp = next((link for link in _fixed_below(hand, children) if TCP_NAMES.search(link)), None)
    if tcp is None:
        raise InputError(
            f"robots init --gripper own: {path.name}: no frame between the pads fixed below {hand} "
            "(a link named like tcp); add one to the URDF, or use --gripper parallel"
        )
    return {"kind": "urdf", "hand_link": hand, "tcp_link": tcp, "finger_joints": fingers}


def urdf_reference(target: str, out: Path) -> tuple[str, Path]:
    """(what the spec's ``arm.urdf`` says, the file): an installed reference as given, a file inside
    an installed distribution as ``<distribution>:<path>``, another file relative to ``out``'s folder."""
    found = resources.installed_file(target)
    if found is not None:
        return target, found
    if resources.split_installed(target) is not None:
        raise InputError(f"robots init: {target} not found in the installed distributions")
    path = Path(target).expanduser()
    if not path.is_file():
        raise InputError(f"robots init: URDF not found: {target}")
    resolved = path.resolve()
    import importlib.metadata

    for dist in importlib.metadata.distributions():
        name = dist.metadata["Name"] if dist.metadata else None
        if not name:
            continue
        for folder in resources._own_folders(name)[:1]:  # the distribution's own folder (no scan)
            if resolved.is_relative_to(folder.resolve()):
                return f"{name}:{resolved.relative_to(folder.resolve()).as_posix()}", resolved
    return os.path.relpath(resolved, out.resolve().parent), resolved


def find_arm(target: str, out: Path, gripper: str) -> ArmFound:
    """The chain, flange and limits of the URDF ``target`` (module notes)."""
    import yourdfpy

    ref, path = urdf_reference(target, out)
    try:
        urdf = yourdfpy.URDF.load(
            str(path), load_meshes=False, build_scene_graph=False, build_collision_scene_graph=False
        )
    except Exception as exc:  # lxml and yourdfpy raise many kinds  # noqa: BLE001
        raise InputError(f"robots init: cannot read {path.name}: {type(exc).__name__}: {exc}") from None
    parent_joint = {j.child: j for j in urdf.robot.joints}
    children: dict[str, list[Any]] = {}
    for j in urdf.robot.joints:
        children.setdefault(j.parent, []).append(j)
    roots = [link.name for link in urdf.robot.links if link.name not in parent_joint]
    if len(roots) != 1:
        raise InputError(
            f"robots init: {path.name} has {len(roots)} root links ({', '.join(roots[:4])}): one is needed"
        )

    def moving(j: Any) -> bool:
        return j.type in ("revolute", "continuous", "prismatic") and j.mimic is None

    best: list[Any] = []
    todo: list[tuple[str, list[Any]]] = [(roots[0], [])]
    while todo:
        link, path_joints = todo.pop()
        kids = children.get(link, [])
        if not kids and len(path_joints) > len(best):
            best = path_joints
        for j in kids:
            todo.append((j.child, path_joints + [j] if moving(j) else path_joints))
    own: list[str] = []
    while best and (GRIPPER_WORDS.search(best[-1].name) or best[-1].type == "prismatic"):
        own.insert(0, best.pop().name)
    notes = []
    if len(best) < 5:
        raise InputError(
            f"robots init: {path.name}: the longest chain has {len(best)} arm joints; a top-down pick needs 5 or more"
        )
    if own:
        notes.append(f"chain: {len(best)} arm joints; left out as the URDF's own gripper: {', '.join(own)}")
    else:
        notes.append(f"chain: {len(best)} arm joints from {roots[0]}")
    last = best[-1].child
    flange, fixed = last, _fixed_below(last, children)
    for pattern in FLANGE_NAMES:
        hit = next((name for name in fixed if pattern.search(name)), None)
        if hit is not None:
            flange = hit
            break
    notes.append(f"flange: {flange} ({'a frame fixed below ' + last if flange != last else 'the last arm link'})")
    velocity, lower, upper = _limits(best, path, notes)
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", urdf.robot.name or path.stem).strip("_.-") or "arm"
    grip = None
    if gripper == "own":
        grip = own_gripper(children, {j.name: j for j in urdf.robot.joints}, own, path)
        notes.append(
            f"gripper: the URDF's own: hand {grip['hand_link']}, fingers {', '.join(grip['finger_joints'])}, "
            f"TCP {grip['tcp_link']}"
        )
    srdf = srdf_beside(path)
    srdf_ref = None if srdf is None else _sibling_ref(ref, path, srdf, out)
    if srdf_ref is not None:
        notes.append(f"srdf: {srdf_ref} (the link pairs it disables are not checked for self-collision)")
    found = [j.name for j in best]
    return ArmFound(ref, path, name, roots[0], found, flange, velocity, lower, upper, notes, own, grip, srdf_ref, srdf)


def _limits(chain: list[Any], path: Path, notes: list[str]) -> tuple[list[float], list[float], list[float]]:
    """(velocity rad/s, lower rad, upper rad) of the chain's joints: continuous ones as one turn
    (noted in ``notes``), velocities capped at :data:`MAX_VELOCITY_RAD_S`; InputError for a joint
    that cannot move."""
    velocity, lower, upper = [], [], []
    for j in chain:
        v = j.limit.velocity if j.limit is not None else None
        if v is not None and not v > 0.0:
            raise InputError(f"robots init: {path.name}: joint {j.name} has velocity limit {v}: it cannot move")
        velocity.append(min(MAX_VELOCITY_RAD_S, v) if v is not None else MAX_VELOCITY_RAD_S)
        lim = j.limit
        cont = j.type == "continuous" or lim is None or lim.lower is None or lim.upper is None
        lower.append(-math.pi if cont else float(lim.lower))
        upper.append(math.pi if cont else float(lim.upper))
    continuous = [j.name for j in chain if j.type == "continuous"]
    if continuous:
        notes.append(f"limits: continuous joints {', '.join(continuous)} taken as one turn, -180 to 180 deg")
    return velocity, lower, upper


def _fixed_below(link: str, children: dict[str, list[Any]]) -> list[str]:
    """Links reached from ``link`` through fixed joints only, breadth first."""
    out, todo = [], [link]
    while todo:
        for j in children.get(todo.pop(0), []):
            if j.type == "fixed":
                out.append(j.child)
                todo.append(j.child)
    return out


def limits_of(n: int) -> tuple[list[float], list[float]]:
    """(acceleration rad/s^2, jerk rad/s^3) per joint: 8 for the two base joints, 15 for the last
    three, 10 between (the shipped UR5's and xArm7's)."""
    acc = [8.0 if i < 2 else 10.0 if i < n - 3 else 15.0 for i in range(n)]
    return acc, [a * JERK_PER_ACCELERATION_S for a in acc]


AXES = {
    (0, 1): (0.0, 90.0, 0.0),
    (0, -1): (0.0, -90.0, 0.0),
    (1, 1): (-90.0, 0.0, 0.0),
    (1, -1): (90.0, 0.0, 0.0),
    (2, 1): (0.0, 0.0, 0.0),
    (2, -1): (180.0, 0.0, 0.0),
}
"""(flange axis index, sign) -> mount roll-pitch-yaw (deg) turning the gripper's z onto it."""


def mount_of(urdf: Any, shapes_points: dict[str, np.ndarray], arm: ArmFound) -> tuple[list[float], list[float], str]:
    """(xyz m, rpy deg, why) of the mount that points the gripper's approach along the wrist.

    Args:
        urdf: the composed URDF (yourdfpy, at zero joints).
        shapes_points: each link's collision hull points in its own frame, m.
        arm: the chain and flange.
    """
    T_flange = np.asarray(urdf.get_transform(arm.flange, arm.base_link))
    last_child = next(j.child for j in urdf.robot.joints if j.name == arm.joints[-1])
    T_last = np.asarray(urdf.get_transform(last_child, arm.base_link))
    R_fw = T_flange[:3, :3].T
    d = R_fw @ (T_flange[:3, 3] - T_last[:3, 3])
    # The flange link, the last arm link and everything fixed below them: where the tool must clear.
    generated = {parallel_gripper.BASE_LINK, parallel_gripper.TCP_LINK, *parallel_gripper.FINGER_LINKS}
    links = {last_child, arm.flange, *_fixed_below(last_child, _children(urdf))} - generated
    pts = [
        (
            R_fw
            @ (
                np.asarray(urdf.get_transform(link, arm.base_link))[:3, :3] @ p.T
                + (np.asarray(urdf.get_transform(link, arm.base_link))[:3, 3] - T_flange[:3, 3])[:, None]
            )
        ).T
        for link in links
        if len(p := shapes_points.get(link, np.zeros((0, 3))))
    ]
    hull = np.vstack(pts) if pts else np.zeros((1, 3))
    if np.linalg.norm(d) > 0.005:
        axis = int(np.argmax(np.abs(d)))
        sign = 1 if d[axis] > 0 else -1
        why = f"the wrist points along the flange's {'+' if sign > 0 else '-'}{'xyz'[axis]} ({np.linalg.norm(d) * 1000:.0f} mm from the last joint)"
    else:
        joint = next(j for j in urdf.robot.joints if j.name == arm.joints[-1])
        a = R_fw @ T_last[:3, :3] @ np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float)
        axis = int(np.argmax(np.abs(a)))
        prev_child = next(j.child for j in urdf.robot.joints if j.name == arm.joints[-2])
        e = R_fw @ (T_flange[:3, 3] - np.asarray(urdf.get_transform(prev_child, arm.base_link))[:3, 3])
        if abs(e[axis]) > 0.005:  # the wrist goes on the way it came from the joint before
            sign = 1 if e[axis] > 0 else -1
            why = (
                f"the last joint's axis, the flange's {'+' if sign > 0 else '-'}{'xyz'[axis]} (away from the joint "
                f"before it, {abs(e[axis]) * 1000:.0f} mm back)"
            )
        else:
            sign = 1 if hull[:, axis].max() >= -hull[:, axis].min() else -1
            why = (
                f"the last joint's axis, the flange's {'+' if sign > 0 else '-'}{'xyz'[axis]} (towards its longer side)"
            )
    reach = max(0.0, float((sign * hull[:, axis]).max())) + MOUNT_GAP_M
    xyz = [0.0, 0.0, 0.0]
    xyz[axis] = round(sign * reach, 4)
    return (
        xyz,
        list(AXES[(axis, sign)]),
        f"{why}; the gripper's face {reach * 1000:.0f} mm out, clear of the flange's hulls",
    )


def _children(urdf: Any) -> dict[str, list[Any]]:
    out: dict[str, list[Any]] = {}
    for j in urdf.robot.joints:
        out.setdefault(j.parent, []).append(j)
    return out


def spec_data(
    arm: ArmFound, name: str, home_deg: list[float], mount: tuple[list[float], list[float]], gripper: dict, cell: dict
) -> dict:
    """The spec as a mapping (its YAML is :func:`yaml_text`)."""
    acc, jerk = limits_of(len(arm.joints))
    return {
        "name": name,
        "arm": {
            "urdf": arm.urdf_ref,
            **({"srdf": arm.srdf_ref} if arm.srdf_ref else {}),
            "base_link": arm.base_link,
            "flange_link": arm.flange,
            "joints": list(arm.joints),
            "home_deg": [round(float(h), 2) for h in home_deg],
            "max_velocity_rad_s": [math.floor(v * 1e4) / 1e4 for v in arm.velocity],  # never above the URDF's
            "max_acceleration_rad_s2": acc,
            "max_jerk_rad_s3": jerk,
        },
        "gripper": gripper,
        **({"mount": {"xyz_m": mount[0], "rpy_deg": mount[1]}} if gripper.get("kind") == "parallel" else {}),
        "cell": cell,
    }


def yaml_text(data: dict, notes: list[str]) -> str:
    """The spec's YAML, its notes (what init chose and why) as a comment header."""
    import yaml

    head = "\n".join(f"# {line}" for line in ["Written by pickdemo robots init (docs/robots.md):", *notes])
    return head + "\n" + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=110)


__all__ = ["ArmFound", "find_arm", "limits_of", "mount_of", "spec_data", "urdf_reference", "yaml_text"]
