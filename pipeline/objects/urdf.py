"""Write a one-link URDF for a rigid object, and check a user's URDF before loading it.

The link (named :data:`LINK_NAME`) has its frame at the centre of mass (the inertial origin is the
identity), so PyBullet's base pose of the loaded body *is* the object's centroid pose.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..settings import ObjectsSettings
from ..urdf_check import UrdfLimits, check_urdf, regular_file

LINK_NAME = "object"


@dataclass(frozen=True)
class Contact:
    """PyBullet contact coefficients written in the link's ``<contact>`` tag (dimensionless)."""

    lateral_friction: float
    rolling_friction: float
    spinning_friction: float
    restitution: float


@dataclass(frozen=True)
class Geometry:
    """One URDF ``<geometry>`` child and the rotation of its ``<origin>`` in the link frame.

    Attributes:
        tag: ``mesh`` or a URDF primitive (``box``, ``cylinder``, ``sphere``).
        attributes: the element's XML attributes, in order (lengths in metres).
        rpy_rad: roll, pitch, yaw of the geometry in the link frame, radians.
    """

    tag: str
    attributes: tuple[tuple[str, str], ...]
    rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)


def mesh_geometry(filename: str, scale: float = 1.0) -> Geometry:
    """A mesh file (OBJ groups = convex pieces for collision) scaled by ``scale`` in x, y and z."""
    return Geometry("mesh", (("filename", filename), ("scale", " ".join([f"{scale:.9g}"] * 3))))


def box_geometry(size_m: tuple[float, float, float]) -> Geometry:
    """A box of full extents ``size_m`` (x, y, z) metres centred on the link origin."""
    return Geometry("box", (("size", " ".join(f"{v:.9g}" for v in size_m)),))


def _add_geometry(parent: ET.Element, geometry: Geometry) -> None:
    ET.SubElement(parent, "origin", xyz="0 0 0", rpy=" ".join(f"{a:.9g}" for a in geometry.rpy_rad))
    ET.SubElement(ET.SubElement(parent, "geometry"), geometry.tag, dict(geometry.attributes))


def link_urdf_text(
    name: str,
    visual: Geometry,
    collision: Geometry,
    mass_kg: float,
    inertia_kg_m2: np.ndarray,
    rgba: tuple[float, float, float, float],
    contact: Contact,
) -> str:
    """URDF XML of one link with a visual and a collision geometry, the inertia tensor (kg m^2,
    about the COM at the link origin) and contact coefficients."""
    robot = ET.Element("robot", name=name)
    link = ET.SubElement(robot, "link", name=LINK_NAME)
    c = ET.SubElement(link, "contact")
    ET.SubElement(c, "lateral_friction", value=f"{contact.lateral_friction:.9g}")
    ET.SubElement(c, "rolling_friction", value=f"{contact.rolling_friction:.9g}")
    ET.SubElement(c, "spinning_friction", value=f"{contact.spinning_friction:.9g}")
    ET.SubElement(c, "restitution", value=f"{contact.restitution:.9g}")
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=f"{mass_kg:.9g}")
    I = inertia_kg_m2
    ET.SubElement(
        inertial,
        "inertia",
        ixx=f"{I[0, 0]:.9g}",
        ixy=f"{I[0, 1]:.9g}",
        ixz=f"{I[0, 2]:.9g}",
        iyy=f"{I[1, 1]:.9g}",
        iyz=f"{I[1, 2]:.9g}",
        izz=f"{I[2, 2]:.9g}",
    )
    vis = ET.SubElement(link, "visual")
    _add_geometry(vis, visual)
    material = ET.SubElement(vis, "material", name=f"{name}_color")
    ET.SubElement(material, "color", rgba=" ".join(f"{x:.4g}" for x in rgba))
    _add_geometry(ET.SubElement(link, "collision"), collision)
    ET.indent(robot)
    return ET.tostring(robot, encoding="unicode") + "\n"


def urdf_text(
    name: str,
    visual_file: str,
    collision_file: str,
    mass_kg: float,
    inertia_kg_m2: np.ndarray,
    rgba: tuple[float, float, float, float],
    contact: Contact,
    mesh_scale: float = 1.0,
) -> str:
    """URDF XML of one link with a visual mesh, a collision mesh (OBJ groups = convex pieces),
    the inertia tensor (kg m^2, about the COM at the link origin) and contact coefficients."""
    return link_urdf_text(
        name,
        mesh_geometry(visual_file, mesh_scale),
        mesh_geometry(collision_file, mesh_scale),
        mass_kg,
        inertia_kg_m2,
        rgba,
        contact,
    )


@lru_cache(maxsize=1)
def shipped_limits() -> ObjectsSettings:
    """The shipped defaults' ``objects`` section: the limits of a caller that gives none."""
    from ..settings import load_settings

    return load_settings().objects


def validate_urdf(path: Path, settings: ObjectsSettings | None = None) -> ET.Element:
    """Check that ``path`` is a URDF the cell can load: a regular file within ``objects.max_urdf_mb``,
    one tree of links with sane numbers (:func:`pipeline.urdf_check.check_urdf`), and local mesh and
    texture files that are regular files within ``objects.max_mesh_mb`` (their contents:
    :func:`~.mesh_file.check_mesh_files`). ``settings`` defaults to the shipped ones.

    Returns the parsed root. Raises ``InputError`` with one line naming the problem. ``package://``
    mesh paths are accepted as they are (PyBullet resolves them from its search path).
    """
    limits = settings if settings is not None else shipped_limits()
    root = check_urdf(path, UrdfLimits.of(limits))
    for mesh in root.iter("mesh"):
        if not mesh.get("filename"):
            raise InputError(f"URDF {path}: a <mesh> has no filename")
    for element, target in local_files(root, path):
        if element.tag == "mesh" and not target.exists():
            raise InputError(f"URDF {path}: mesh file not found: {element.get('filename')}")
        if target.exists():  # a missing texture is PyBullet's to skip
            regular_file(target, f"URDF {path}: {element.tag} file", limits.max_mesh_mb)
    return root


def local_files(root: ET.Element, path: Path) -> list[tuple[ET.Element, Path]]:
    """The ``<mesh>`` and ``<texture>`` elements of the URDF read from ``path`` that name a local
    file, with that file's path: ``file://`` dropped, a relative name taken from the URDF's folder.
    ``package://`` names are left out (PyBullet resolves them from its search path)."""
    out = []
    for element in [*root.iter("mesh"), *root.iter("texture")]:
        filename = element.get("filename")
        if not filename or filename.startswith("package://"):
            continue
        target = Path(filename.removeprefix("file://"))
        out.append((element, target if target.is_absolute() else path.parent / target))
    return out


ROUND_GEOMETRIES = ("cylinder", "sphere", "capsule", "mesh")
"""URDF collision shapes that can roll: the round primitives, and meshes (Bullet collides with their
convex hulls, and the hull of a fruit or a bottle rolls like the thing itself)."""


def one_link(path: Path) -> bool:
    """Whether the URDF at ``path`` (checked by :func:`validate_urdf`) has no joints: one link,
    which PyBullet may load as a plain rigid body (maximal coordinates). False if unreadable."""
    try:
        return ET.parse(path).getroot().find("joint") is None
    except (ET.ParseError, OSError):
        return False


def rolls_freely(path: Path) -> bool:
    """Whether a URDF has round collision shapes (:data:`ROUND_GEOMETRIES`) and gives no rolling
    friction of its own (PyBullet's ``<contact><rolling_friction>``): a body that, in Bullet, never
    stops rolling. False for a file that cannot be read (its loading reports that)."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return False
    round_shape = any(
        g.tag in ROUND_GEOMETRIES for c in root.iter("collision") for geo in c.iter("geometry") for g in geo
    )
    rolling = []
    for e in root.iter("rolling_friction"):
        try:
            rolling.append(float(e.get("value", "0") or 0))
        except ValueError:  # not a number: refused where the file is checked (validate_urdf)
            continue
    return round_shape and not any(v > 0 for v in rolling)
