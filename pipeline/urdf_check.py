"""A URDF checked before any reader of it (PyBullet, Pinocchio, yourdfpy, trimesh) sees it.

PyBullet segfaults on a file with two root links, and a number that is not one (``value="abc"``,
``nan``, ``1e308``) becomes a traceback, a NaN pose or an overflow far from the file. So every URDF
the cell loads, an object's or a robot's, goes through :func:`check_urdf` first:

* the file: a regular file (not a folder, FIFO or device) of at most ``max_mb``, read through
  :func:`pipeline.input_files.read_bytes`, XML with a ``<robot>`` root (:func:`read_urdf`); a file
  the URDF names, which PyBullet opens by its path, gets the same type and size check unread
  (:func:`regular_file`);
* the tree (:func:`check_tree`): named, distinct links; every joint names a parent and a child that
  are links of the file, of a known type; no link is the child of two joints; exactly one root link;
  no cycle;
* the numbers (:func:`check_numbers`): every numeric attribute the URDF format and PyBullet's
  extensions define has the right count of finite numbers, lengths (origins, box sizes, radii,
  cylinder and capsule lengths) at most ``max_length_m`` in magnitude, mesh scales non-zero, the
  others (mass, inertia, friction, rpy, colours, ...) at most ``max_value`` but joint limits and
  controller gains (only finite); masses, sizes, radii, friction, effort and velocity limits are
  not negative.

Every problem is one :class:`~pipeline.errors.InputError` line naming the file, the element and the
problem. Lengths are metres, angles radians, as the URDF format has them.
"""

from __future__ import annotations

import math
import os
import stat
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import InputError
from .input_files import MB, file_kind, read_bytes

if TYPE_CHECKING:
    from .settings import ObjectsSettings

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical")
"""The joint types of the URDF format, and PyBullet's ``spherical``."""

NAMES_SHOWN = 3
"""Names listed in a message about several links (the rest counted)."""

VALUE_SHOWN = 40
"""Characters of a bad attribute value quoted in a message."""


@dataclass(frozen=True)
class UrdfLimits:
    """What a URDF may hold (the callers take them from the config, e.g. ``objects.max_urdf_mb``).

    Attributes:
        max_mb: the URDF file's size, MB (:data:`pipeline.input_files.MB`).
        max_length_m: the magnitude of any length (origin xyz, box size, radius, length), metres.
        max_value: the magnitude of any other number (mass kg, inertia kg m^2, friction, rpy rad,
            mesh scale, colour) but joint limits and controller gains, which need only be finite.
    """

    max_mb: float
    max_length_m: float
    max_value: float

    @classmethod
    def of(cls, objects: ObjectsSettings) -> UrdfLimits:
        """The limits of the ``objects`` settings (``objects.max_urdf_mb``, ``max_length_m``,
        ``max_value``): an object's URDF and a robot's both get them."""
        return cls(objects.max_urdf_mb, objects.max_length_m, objects.max_value)


# (tag, attribute) -> (how many numbers, kind): "length" is bounded by max_length_m, "nonneg" and
# "value" by max_value ("nonneg" also >= 0), "scale" is a non-zero factor bounded by max_value;
# "finite" only finite: joint limits and controller gains, which no geometry is computed from
# (robot URDFs write -1e16 for "no limit" and 2e6 for a gain).
_ATTRIBUTES: dict[tuple[str, str], tuple[tuple[int, ...], str]] = {
    ("origin", "xyz"): ((3,), "length"),
    ("origin", "rpy"): ((3,), "value"),
    ("mass", "value"): ((1,), "nonneg"),
    **{("inertia", k): ((1,), "value") for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
    ("box", "size"): ((3,), "length_nonneg"),
    ("cylinder", "radius"): ((1,), "length_nonneg"),
    ("cylinder", "length"): ((1,), "length_nonneg"),
    ("capsule", "radius"): ((1,), "length_nonneg"),
    ("capsule", "length"): ((1,), "length_nonneg"),
    ("sphere", "radius"): ((1,), "length_nonneg"),
    ("mesh", "scale"): ((1, 3), "scale"),
    ("axis", "xyz"): ((3,), "value"),
    ("limit", "lower"): ((1,), "finite"),
    ("limit", "upper"): ((1,), "finite"),
    ("limit", "effort"): ((1,), "finite_nonneg"),
    ("limit", "velocity"): ((1,), "finite_nonneg"),
    ("dynamics", "damping"): ((1,), "finite_nonneg"),
    ("dynamics", "friction"): ((1,), "finite_nonneg"),
    ("mimic", "multiplier"): ((1,), "finite"),
    ("mimic", "offset"): ((1,), "finite"),
    ("safety_controller", "soft_lower_limit"): ((1,), "finite"),
    ("safety_controller", "soft_upper_limit"): ((1,), "finite"),
    ("safety_controller", "k_position"): ((1,), "finite"),
    ("safety_controller", "k_velocity"): ((1,), "finite"),
    ("calibration", "rising"): ((1,), "finite"),
    ("calibration", "falling"): ((1,), "finite"),
    ("color", "rgba"): ((4,), "value"),
}

_CONTACT_VALUES = (
    "lateral_friction",
    "rolling_friction",
    "spinning_friction",
    "restitution",
    "inertia_scaling",
    "stiffness",
    "damping",
    "contact_cfm",
    "contact_erp",
    "friction_anchor",
)
"""PyBullet's ``<contact>`` children: each a ``value`` that is a number >= 0."""


def regular_file(path: Path, what: str, max_mb: float) -> int:
    """The size in bytes of ``path``, a file another reader opens by its path (PyBullet a URDF's
    meshes), after checking unread that it is a regular file (links followed) of at most ``max_mb``
    MB: a folder, FIFO or device would block or never end that read. ``InputError`` names ``what``."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{what} {path}: not found") from None
    except OSError as exc:
        raise InputError(f"{what} {path}: cannot read it ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{what} {path}: {file_kind(st.st_mode)}, not a regular file")
    if st.st_size > max_mb * MB:
        raise InputError(f"{what} {path}: {st.st_size / MB:.1f} MB, larger than the limit of {max_mb:g} MB")
    return int(st.st_size)


def read_urdf(path: Path, max_mb: float) -> ET.Element:
    """The ``<robot>`` root of the URDF at ``path`` (a regular file of at most ``max_mb`` MB)."""
    data = read_bytes(path, max_mb, "URDF")
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise InputError(f"URDF {path} is not valid XML ({exc})") from None
    if root.tag != "robot":
        raise InputError(f"URDF {path}: root element is <{root.tag}>, expected <robot>")
    return root


def _names(names: Iterable[str]) -> str:
    listed = sorted(names)
    shown = ", ".join(repr(n) for n in listed[:NAMES_SHOWN])
    return shown + (f" and {len(listed) - NAMES_SHOWN} more" if len(listed) > NAMES_SHOWN else "")


def _joint_link(path: Path, joint: ET.Element, end: str, links: set[str]) -> str:
    name = joint.get("name", "?")
    element = joint.find(end)
    link = element.get("link") if element is not None else None
    if not link:
        raise InputError(f"URDF {path}: joint {name!r} has no <{end} link=...>")
    if link not in links:
        raise InputError(f"URDF {path}: joint {name!r} names {end} link {link!r}, which is not a link of the file")
    return link


def check_tree(root: ET.Element, path: Path) -> str:
    """The name of the one root link of the URDF ``root`` (read from ``path``, for messages) after
    checking that its links and joints form one tree (see the module docstring)."""
    links: set[str] = set()
    for link in root.findall("link"):
        name = link.get("name")
        if not name:
            raise InputError(f"URDF {path}: a <link> has no name")
        if name in links:
            raise InputError(f"URDF {path}: link {name!r} is defined twice")
        links.add(name)
    if not links:
        raise InputError(f"URDF {path}: no <link>")
    parent_of: dict[str, tuple[str, str]] = {}  # child link -> (joint, parent link)
    joints: set[str] = set()
    for joint in root.findall("joint"):
        name = joint.get("name")
        if not name:
            raise InputError(f"URDF {path}: a <joint> has no name")
        if name in joints:
            raise InputError(f"URDF {path}: joint {name!r} is defined twice")
        joints.add(name)
        kind = joint.get("type")
        if kind not in JOINT_TYPES:
            raise InputError(f"URDF {path}: joint {name!r} has type {kind!r} (one of {', '.join(JOINT_TYPES)})")
        parent = _joint_link(path, joint, "parent", links)
        child = _joint_link(path, joint, "child", links)
        if child in parent_of:
            raise InputError(
                f"URDF {path}: link {child!r} is the child of two joints ({parent_of[child][0]!r}, {name!r})"
            )
        parent_of[child] = (name, parent)
    roots = links - set(parent_of)
    if len(roots) > 1:
        raise InputError(
            f"URDF {path}: {len(roots)} root links ({_names(roots)}): a URDF is one tree with one root link"
        )
    if not roots:
        raise InputError(f"URDF {path}: its joints form a cycle (every link is a child, none is the root)")
    (top,) = roots
    children: dict[str, list[str]] = {}
    for child, (_, parent) in parent_of.items():
        children.setdefault(parent, []).append(child)
    reached, todo = {top}, [top]
    while todo:
        for child in children.get(todo.pop(), ()):
            if child not in reached:
                reached.add(child)
                todo.append(child)
    if reached != links:
        raise InputError(f"URDF {path}: its joints form a cycle through links {_names(links - reached)}")
    return top


def _numbers(raw: str, counts: tuple[int, ...]) -> list[float] | None:
    """The numbers of an attribute, or None unless there are ``counts`` of them, all finite."""
    try:
        values = [float(v) for v in raw.split()]
    except ValueError:
        return None
    if len(values) not in counts or not all(math.isfinite(v) for v in values):
        return None
    return values


def _problem(values: list[float], kind: str, limits: UrdfLimits) -> str | None:
    if kind.startswith("finite"):
        return "negative" if kind == "finite_nonneg" and any(v < 0 for v in values) else None
    length = kind.startswith("length")
    cap = limits.max_length_m if length else limits.max_value
    if any(abs(v) > cap for v in values):
        return f"beyond the {cap:g}{' m' if length else ''} the cell accepts"
    if kind in ("nonneg", "length_nonneg") and any(v < 0 for v in values):
        return "negative"
    if kind == "scale" and any(v == 0 for v in values):
        return "zero (a mesh scaled to nothing)"
    return None


def _check_element(element: ET.Element, owner: str, path: Path, limits: UrdfLimits) -> None:
    checks = [(attr, spec) for (tag, attr), spec in _ATTRIBUTES.items() if tag == element.tag]
    if element.tag in _CONTACT_VALUES:
        checks.append(("value", ((1,), "nonneg")))
    for attr, (counts, kind) in checks:
        raw = element.get(attr)
        if raw is None:
            continue  # absent: the format's default
        values = _numbers(raw, counts)
        shown = raw if len(raw) <= VALUE_SHOWN else raw[:VALUE_SHOWN] + "..."
        where = f"URDF {path}: {owner}: <{element.tag} {attr}={shown!r}>"
        if values is None:
            need = " or ".join(str(c) for c in counts)
            raise InputError(f"{where}: needs {need} finite number{'s' if max(counts) > 1 else ''}")
        problem = _problem(values, kind, limits)
        if problem is not None:
            raise InputError(f"{where}: {problem}")


def check_numbers(root: ET.Element, path: Path, limits: UrdfLimits) -> None:
    """Check every numeric attribute of the URDF ``root`` (see the module docstring)."""
    for owner in root:
        label = f"{owner.tag} {owner.get('name', '?')!r}"
        for element in owner.iter():
            _check_element(element, label, path, limits)


def check_urdf(path: Path, limits: UrdfLimits) -> ET.Element:
    """The ``<robot>`` root of the URDF at ``path``, its file, tree and numbers checked.

    Raises:
        InputError: one line naming the file and the first problem found.
    """
    root = read_urdf(path, limits.max_mb)
    check_tree(root, path)
    check_numbers(root, path, limits)
    return root
