"""Is a user's URDF physically plausible? Its mass, inertia and friction against its own geometry.

Public URDF collections carry placeholder physics: pybullet_data's ``random_urdfs`` give every
object ``ixx = iyy = 1 kg m^2, izz = 0`` (times an ``<inertia_scaling>`` of 3) for 0.1 kg and 4 cm.
Bullet reads a zero moment as an axis the body cannot turn about, and 3 kg m^2 about the others for
a 4 cm object as one it barely turns about: turning the tool with such an object in the fingers
makes it slip, not turn. The checks here compare a link's inertial with the uniform solid of its
own collision geometry at the same mass (:func:`solid_of`), and each flag says what is off, with
the numbers:

* ``inertia_zero``: a principal moment of (nearly) zero;
* ``inertia_triangle``: principal moments that break ``I1 + I2 >= I3`` (no body has them);
* ``gyration``: a radius of gyration ``sqrt(I / m)`` more than ``objects.check_gyration_ratio_max``
  times larger or smaller than the uniform solid's about the same principal axis order;
* ``density``: mass over the collision volume outside ``objects.check_density_range_kg_m3``;
* ``com``: a centre of mass outside the collision geometry's box;
* ``friction``: no ``<lateral_friction>`` (PyBullet then uses 0.5), or one outside
  ``objects.check_friction_range``; rolling or spinning friction above ``check_rolling_friction_max_m``.

``objects.inertia: from_mesh`` loads, instead of the user's file, a copy whose inertia is the
uniform solid's at the file's mass, about the file's centre of mass, in the link's axes
(:func:`with_mesh_inertia`); the file itself is never changed.

Frames: a link's inertia is about its centre of mass, in the link frame (kg m^2); lengths in metres.
"""

from __future__ import annotations

import hashlib
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from .. import atomic
from ..errors import InputError
from ..frames import make_T, rpy_matrix
from ..settings import ObjectsSettings
from .mesh_file import READABLE_SUFFIXES, mesh_scale, read_mesh
from .mesh_file import solid as solid_of_mesh
from .urdf import shipped_limits, validate_urdf

if TYPE_CHECKING:
    import trimesh

ZERO_MOMENT_SHARE = 1e-6
"""A principal moment below this share of the largest is zero (Bullet inverts it to infinity or near)."""

TRIANGLE_SLACK = 1e-3
"""Relative slack of the triangle inequality (inertia written to a few digits)."""

PYBULLET_DEFAULT_FRICTION = 0.5
"""The lateral friction PyBullet gives a link whose URDF has none (its ``<contact>`` default)."""

INERTIA_BUILDER_VERSION = 3
"""Part of the cache key of the copies :func:`with_mesh_inertia` writes: bump when they change."""


@dataclass(frozen=True)
class Flag:
    """One implausible property of an object file.

    Attributes:
        name: ``inertia_zero``, ``inertia_triangle``, ``gyration``, ``density``, ``com`` or ``friction``.
        link: the URDF link it is on.
        detail: one line for humans, with the numbers.
    """

    name: str
    link: str
    detail: str

    def line(self) -> str:
        return f"{self.name} ({self.link}): {self.detail}"


@dataclass(frozen=True)
class LinkPhysics:
    """What a URDF link says about its physics, and the uniform solid of its collision geometry.

    Attributes:
        link: the link's name.
        mass_kg: ``<mass>``.
        inertia_kg_m2: (3, 3) ``<inertia>`` times ``<inertia_scaling>`` (as PyBullet takes it), about
            the inertial origin, in the inertial frame.
        lateral_friction, rolling_friction_m, spinning_friction_m: ``<contact>`` values (None: absent).
        volume_m3: the collision geometry's volume (watertight parts as they are, others as their
            convex hull), or None when the link has no readable collision geometry.
        solid_com_m: (3,) the solid's centre of mass in the link frame.
        solid_inertia_unit: (3, 3) the solid's inertia at unit density about its centre of mass, in
            the link frame (m^5; times a density gives kg m^2).
        com_m: (3,) the ``<inertial>`` origin (the file's centre of mass) in the link frame.
        solid_bounds_m: (2, 3) the collision geometry's box in the link frame (None: none read).
    """

    link: str
    mass_kg: float
    inertia_kg_m2: np.ndarray = field(repr=False)
    lateral_friction: float | None
    rolling_friction_m: float | None
    spinning_friction_m: float | None
    volume_m3: float | None
    solid_com_m: np.ndarray | None = field(default=None, repr=False)
    solid_inertia_unit: np.ndarray | None = field(default=None, repr=False)
    com_m: np.ndarray = field(default_factory=lambda: np.zeros(3), repr=False)
    solid_bounds_m: np.ndarray | None = field(default=None, repr=False)

    def solid_inertia_kg_m2(self) -> np.ndarray | None:
        """(3, 3) the uniform solid's inertia at this link's mass, about its centre of mass, link frame."""
        if self.volume_m3 is None or self.solid_inertia_unit is None or self.volume_m3 <= 0:
            return None
        return self.solid_inertia_unit * (self.mass_kg / self.volume_m3)


def _float(element: ET.Element | None, attr: str = "value") -> float | None:
    if element is None or element.get(attr) is None:
        return None
    try:
        value = float(element.get(attr, ""))
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _vec3(element: ET.Element, attr: str) -> np.ndarray:
    """(3,) the ``<origin>`` child's ``attr`` (``xyz`` or ``rpy``) of ``element``: zeros when absent,
    as URDF reads it, or when not three finite numbers (the file's loading reports that)."""
    origin = element.find("origin")
    try:
        v = np.array([float(x) for x in (origin.get(attr) or "").split()] if origin is not None else [])
    except ValueError:
        return np.zeros(3)
    return v if v.shape == (3,) and np.isfinite(v).all() else np.zeros(3)


def _origin(element: ET.Element) -> np.ndarray:
    """(4, 4) the pose of ``element``'s ``<origin>`` in the link frame."""
    return make_T(rpy_matrix(_vec3(element, "rpy")), _vec3(element, "xyz"))


def _shape(geometry: ET.Element, folder: Path, settings: ObjectsSettings) -> trimesh.Trimesh | None:
    """The first child of a ``<geometry>`` as a closed trimesh in the geometry frame (None: unreadable)."""
    import trimesh

    for g in geometry:
        if g.tag == "box":
            return trimesh.creation.box(extents=[float(v) for v in g.get("size", "").split()])
        if g.tag == "cylinder":
            return trimesh.creation.cylinder(radius=float(g.get("radius", 0)), height=float(g.get("length", 0)))
        if g.tag == "sphere":
            return trimesh.creation.icosphere(subdivisions=3, radius=float(g.get("radius", 0)))
        if g.tag == "capsule":
            return trimesh.creation.capsule(height=float(g.get("length", 0)), radius=float(g.get("radius", 0)))
        if g.tag == "mesh":
            name = g.get("filename", "")
            if name.startswith("package://"):
                return None
            path = Path(name.removeprefix("file://"))
            path = path if path.is_absolute() else folder / path
            if path.suffix.lower() not in READABLE_SUFFIXES:
                return None
            mesh = read_mesh(path, mesh_scale(g), settings, "collision mesh")  # a bad vertex: refused
            try:
                return solid_of_mesh(mesh, f"collision mesh {path}")
            except InputError:  # flat (a plane): no volume to judge the inertia by
                return None
    return None


def solid_of(link: ET.Element, folder: Path, settings: ObjectsSettings) -> trimesh.Trimesh | None:
    """The link's collision geometry as one body in the link frame (None when nothing is readable).

    A mesh is read through :func:`~.mesh_file.read_mesh` (``InputError`` for a bad file or vertex)."""
    import trimesh

    parts = []
    for collision in link.findall("collision"):
        geometry = collision.find("geometry")
        try:
            shape = None if geometry is None else _shape(geometry, folder, settings)
        except (ValueError, TypeError):
            shape = None
        if shape is not None and shape.volume > 0:
            shape.apply_transform(_origin(collision))
            parts.append(shape)
    if not parts:
        return None
    return cast("trimesh.Trimesh", trimesh.util.concatenate(parts))


def read_physics(path: Path, settings: ObjectsSettings | None = None) -> list[LinkPhysics]:
    """Each link with an ``<inertial>`` of the URDF at ``path`` (checked by :func:`validate_urdf`
    within ``settings``' file limits; default: the shipped ones)."""
    settings = settings if settings is not None else shipped_limits()
    root = validate_urdf(path, settings)
    out = []
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass = _float(inertial.find("mass")) if inertial is not None else None
        inertia_el = inertial.find("inertia") if inertial is not None else None
        if mass is None or inertia_el is None:
            continue
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        v = {k: _float(inertia_el, k) or 0.0 for k in keys}
        inertia = np.array(
            [[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]], [v["ixz"], v["iyz"], v["izz"]]]
        )
        contact = link.find("contact")

        def get(tag: str, contact: ET.Element | None = contact) -> float | None:
            return None if contact is None else _float(contact.find(tag))

        scaling = get("inertia_scaling")
        inertia = inertia * (scaling if scaling is not None and scaling > 0 else 1.0)
        solid = solid_of(link, path.parent, settings)
        out.append(
            LinkPhysics(
                link=link.get("name", "?"),
                mass_kg=mass,
                inertia_kg_m2=inertia,
                lateral_friction=get("lateral_friction"),
                rolling_friction_m=get("rolling_friction"),
                spinning_friction_m=get("spinning_friction"),
                volume_m3=None if solid is None else float(solid.volume),
                solid_com_m=None if solid is None else np.asarray(solid.center_mass, dtype=float),
                solid_inertia_unit=None if solid is None else np.asarray(solid.moment_inertia, dtype=float),
                com_m=_vec3(inertial, "xyz") if inertial is not None else np.zeros(3),
                solid_bounds_m=None if solid is None else np.asarray(solid.bounds, dtype=float),
            )
        )
    return out


def link_flags(p: LinkPhysics, limits: ObjectsSettings) -> list[Flag]:
    """The implausible properties of one link (empty: none found)."""
    flags = []
    moments = np.linalg.eigvalsh(0.5 * (p.inertia_kg_m2 + p.inertia_kg_m2.T))
    listed = ", ".join(f"{m:.3g}" for m in moments)
    if moments[0] <= ZERO_MOMENT_SHARE * max(moments[-1], 1e-30):
        flags.append(
            Flag("inertia_zero", p.link, f"principal moments {listed} kg m^2: Bullet cannot turn it about one axis")
        )
    elif moments[0] + moments[1] < moments[2] * (1 - TRIANGLE_SLACK):
        flags.append(
            Flag("inertia_triangle", p.link, f"principal moments {listed} kg m^2: I1 + I2 < I3, which no body has")
        )
    solid = p.solid_inertia_kg_m2()
    if solid is not None and p.mass_kg > 0:
        ratio_max = limits.check_gyration_ratio_max
        k_file = np.sqrt(np.maximum(moments, 0.0) / p.mass_kg)
        k_solid = np.sqrt(np.maximum(np.linalg.eigvalsh(solid), 1e-30) / p.mass_kg)
        ratio = k_file / k_solid
        nonzero = moments > ZERO_MOMENT_SHARE * max(moments[-1], 1e-30)  # a zero one is flagged above
        off = np.where(nonzero, np.abs(np.log(np.maximum(ratio, 1e-30))), -1.0)
        worst = int(np.argmax(off))
        if nonzero[worst] and not 1.0 / ratio_max <= ratio[worst] <= ratio_max:
            flags.append(
                Flag(
                    "gyration",
                    p.link,
                    f"radius of gyration {k_file[worst] * 1000:.3g} mm where its shape at {p.mass_kg * 1000:.3g} g "
                    f"gives {k_solid[worst] * 1000:.3g} mm ({ratio[worst]:.3g}x; allowed 1/{ratio_max:g}-{ratio_max:g}x)",
                )
            )
    if p.volume_m3 is not None and p.volume_m3 > 0:
        lo, hi = limits.check_density_range_kg_m3
        rho = p.mass_kg / p.volume_m3
        if not lo <= rho <= hi:
            flags.append(
                Flag(
                    "density",
                    p.link,
                    f"{p.mass_kg * 1000:.3g} g in {p.volume_m3 * 1e6:.3g} cm^3 is {rho:.3g} kg/m^3 "
                    f"(real materials: {lo:g}-{hi:g})",
                )
            )
    if p.solid_bounds_m is not None:
        lo_b, hi_b = p.solid_bounds_m
        outside = np.maximum(lo_b - p.com_m, p.com_m - hi_b).max()
        if outside > 0:
            flags.append(
                Flag(
                    "com",
                    p.link,
                    f"centre of mass {', '.join(f'{c * 1000:.3g}' for c in p.com_m)} mm lies {outside * 1000:.3g} mm "
                    "outside the collision shape's box",
                )
            )
    lo_f, hi_f = limits.check_friction_range
    if p.lateral_friction is None:
        flags.append(
            Flag("friction", p.link, f"no lateral friction: PyBullet's default {PYBULLET_DEFAULT_FRICTION} is used")
        )
    elif not lo_f <= p.lateral_friction <= hi_f:
        flags.append(Flag("friction", p.link, f"lateral friction {p.lateral_friction:g} (plausible {lo_f:g}-{hi_f:g})"))
    for what, value in (("rolling", p.rolling_friction_m), ("spinning", p.spinning_friction_m)):
        if value is not None and value > limits.check_rolling_friction_max_m:
            flags.append(
                Flag(
                    "friction", p.link, f"{what} friction {value:g} m (at most {limits.check_rolling_friction_max_m:g})"
                )
            )
    return flags


def urdf_flags(path: Path, limits: ObjectsSettings) -> list[Flag]:
    """Every implausible property of the URDF at ``path``, link by link."""
    return [f for p in read_physics(path, limits) for f in link_flags(p, limits)]


def with_mesh_inertia(path: Path, build_root: Path, settings: ObjectsSettings | None = None) -> Path:
    """A copy of the URDF at ``path`` whose every link with collision geometry has the inertial of
    its uniform solid at the file's mass, about the file's centre of mass in the link's axes, under
    ``build_root/<stem>-<hash>/`` (keyed by the file's bytes and its meshes' sizes); mesh paths made
    absolute, ``<inertia_scaling>`` dropped. The user's file is left as it is. ``settings``: the
    file limits (default: the shipped ones)."""
    settings = settings if settings is not None else shipped_limits()
    root = validate_urdf(path, settings)
    folder = path.parent.resolve()
    key = hashlib.sha256(path.read_bytes() + f"v{INERTIA_BUILDER_VERSION}".encode())
    for element in [*root.iter("mesh"), *root.iter("texture")]:
        name = element.get("filename", "")
        if name and not name.startswith("package://"):
            target = Path(name.removeprefix("file://"))
            target = target if target.is_absolute() else folder / target
            element.set("filename", str(target))
            key.update(f"{target}:{target.stat().st_size if target.is_file() else -1}".encode())
    out = build_root / f"{atomic.safe_name(path.stem, 'object')}-{key.hexdigest()[:12]}" / path.name
    if out.is_file():
        return out
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass = _float(inertial.find("mass")) if inertial is not None else None
        solid = solid_of(link, folder, settings)
        if inertial is None or mass is None or mass <= 0 or solid is None or solid.volume <= 0:
            continue
        # About the file's centre of mass (a user's may be off-centre on purpose: a hammer's head),
        # in the link's own axes, the tensor's diagonal: PyBullet's getAABB inflates a body whose
        # inertial frame is turned against its link frame (a 9 cm blob's box came out 22 cm tall),
        # and the diagonal of an inertia tensor is itself a physical one (I_xx + I_yy >= I_zz).
        com = _vec3(inertial, "xyz")
        d = com - np.asarray(solid.center_mass)
        I = np.asarray(solid.moment_inertia) * (mass / solid.volume) + mass * (d @ d * np.eye(3) - np.outer(d, d))
        moments = np.diag(I)
        for child in list(inertial):
            inertial.remove(child)
        ET.SubElement(inertial, "origin", xyz=" ".join(f"{c:.9g}" for c in com), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=f"{mass:.9g}")
        names = ("ixx", "iyy", "izz")
        ET.SubElement(
            inertial,
            "inertia",
            {n: f"{m:.9g}" for n, m in zip(names, moments, strict=True)} | {"ixy": "0", "ixz": "0", "iyz": "0"},
        )
        contact = link.find("contact")
        if contact is not None:
            for scaling in contact.findall("inertia_scaling"):
                contact.remove(scaling)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        atomic.write_text(out, ET.tostring(root, encoding="unicode") + "\n")
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror}") from None
    return out
