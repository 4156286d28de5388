"""Robot descriptions: ``robots/<name>.yaml`` plus the URDF it names, loaded through yourdfpy.

The YAML (:class:`RobotSpec`) names the links and joints the pipeline uses, the home pose, the
joint limits and the finger contact settings. The URDF comes from an installed pip distribution
(``example-robot-data`` for the Panda): ``package://`` paths are resolved from that distribution,
never from the working directory, and no mesh is copied into this repository.

:func:`load_description` parses and validates the URDF with yourdfpy, checks that every name in the
spec exists, and returns a :class:`Description` holding the yourdfpy model (for forward kinematics
and geometry) and the URDF text with absolute mesh paths (for PyBullet).
"""

from __future__ import annotations

import functools
import importlib.metadata
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
import yourdfpy
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..errors import ConfigError
from ..resources import locate
from ..settings import parse_yaml, read_text_file, yaml_problem

PACKAGE_PREFIX = "package://"


class RobotSpec(BaseModel):
    """The contents of ``robots/<name>.yaml`` (angles in degrees at this edge, SI otherwise)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    distribution: str = Field(description="pip distribution holding the URDF and meshes")
    share_dir: str = Field(description="folder inside the distribution that package://<name>/ maps to")
    urdf: str = Field(description="URDF path relative to share_dir")
    srdf: str | None = Field(
        None, description="SRDF path relative to share_dir: link pairs never checked for self-collision"
    )
    base_link: str
    hand_link: str
    tcp_link: str
    arm_joints: tuple[str, ...]
    finger_joints: tuple[str, ...]
    home_deg: tuple[float, ...]
    max_velocity_rad_s: tuple[float, ...]
    max_acceleration_rad_s2: tuple[float, ...]
    max_jerk_rad_s3: tuple[float, ...]
    max_arm_force_scale: float = Field(gt=0.0, le=1.0)
    finger_lateral_friction: float = Field(ge=0.0)
    finger_rolling_friction: float = Field(ge=0.0)
    finger_spinning_friction: float = Field(ge=0.0)
    finger_speed_m_s: float = Field(gt=0.0)
    grip_force_n: float = Field(gt=0.0)

    @model_validator(mode="after")
    def _check_lengths(self) -> RobotSpec:
        n = len(self.arm_joints)
        for key in ("home_deg", "max_velocity_rad_s", "max_acceleration_rad_s2", "max_jerk_rad_s3"):
            if len(getattr(self, key)) != n:
                raise ValueError(f"{key}: needs {n} values, one per arm joint")
        if len(self.finger_joints) != 2:
            raise ValueError("finger_joints: needs the two finger joints")
        return self

    @property
    def home_rad(self) -> np.ndarray:
        """(n_arm,) home pose, radians."""
        return np.radians(np.asarray(self.home_deg, dtype=float))


def load_spec(path: str | Path) -> RobotSpec:
    """Read and validate a robot YAML (a relative path names a shipped description, ``robots/panda.yaml``,
    or else a file relative to the current directory: :func:`pipeline.resources.locate`)."""
    path = locate(path)
    if not path.is_file():
        raise ConfigError(f"robot description not found: {path}")
    try:
        return RobotSpec.model_validate(parse_yaml(read_text_file(path, "robot description")) or {})
    except ValidationError as err:
        first = err.errors()[0]
        loc = ".".join(str(p) for p in first["loc"])
        raise ConfigError(f"{path.name}: {loc}: {first['msg'].removeprefix('Value error, ')}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"robot description {path} {yaml_problem(exc)}") from None


def share_root(spec: RobotSpec) -> Path:
    """The installed folder ``package://`` URIs resolve into (``.../share/<package>``)."""
    try:
        dist = importlib.metadata.distribution(spec.distribution)
    except importlib.metadata.PackageNotFoundError:
        raise ConfigError(f"robot {spec.name}: pip distribution {spec.distribution!r} is not installed") from None
    root = Path(str(dist.locate_file(spec.share_dir)))
    if not root.is_dir():
        raise ConfigError(f"robot {spec.name}: {spec.share_dir} not found in {spec.distribution}")
    return root


def resolve_package_uri(uri: str, root: Path) -> str:
    """``package://<pkg>/a/b`` -> ``<root>/a/b`` (absolute); other paths are returned unchanged."""
    if not uri.startswith(PACKAGE_PREFIX):
        return uri
    _, _, rest = uri[len(PACKAGE_PREFIX) :].partition("/")
    return str(root / rest)


@dataclass(frozen=True)
class Description:
    """A validated robot description.

    Attributes:
        spec: the YAML spec.
        urdf: the yourdfpy model (kinematics and collision geometry; meshes not loaded).
        urdf_xml: URDF text with every mesh path absolute, for PyBullet.
        root: the folder ``package://`` resolved to.
    """

    spec: RobotSpec
    urdf: yourdfpy.URDF
    urdf_xml: str
    root: Path

    def disabled_collision_pairs(self) -> list[tuple[str, str]]:
        """Link pairs the SRDF excludes from self-collision checks (adjacent or never in contact)."""
        if self.spec.srdf is None:
            return []
        path = self.root / self.spec.srdf
        if not path.is_file():
            raise ConfigError(f"robot {self.spec.name}: SRDF not found: {path}")
        import xml.etree.ElementTree as ET

        try:
            tree = ET.parse(path)
        except ET.ParseError:
            raise ConfigError(f"robot {self.spec.name}: cannot parse {path.name}") from None
        # A pair missing a link name names no link (the robot skips unknown links anyway).
        return [
            (a, b)
            for e in tree.getroot().iter("disable_collisions")
            if (a := e.get("link1")) is not None and (b := e.get("link2")) is not None
        ]

    def joint_limits(self, name: str) -> tuple[float, float]:
        """(lower, upper) of a joint from the URDF, radians or metres."""
        lim = self.urdf.joint_map[name].limit
        return float(lim.lower), float(lim.upper)


def load_description(spec: RobotSpec) -> Description:
    """Load, resolve and validate the URDF a spec names.

    Raises:
        ConfigError: the distribution or a file is missing, the URDF is invalid, or a name in the
            spec is not in the URDF, or a velocity limit exceeds the URDF's.
    """
    root = share_root(spec)
    path = root / spec.urdf
    if not path.is_file():
        raise ConfigError(f"robot {spec.name}: URDF not found: {path}")
    try:
        urdf = yourdfpy.URDF.load(
            str(path),
            build_scene_graph=True,
            load_meshes=False,
            build_collision_scene_graph=False,
            filename_handler=lambda fname: resolve_package_uri(fname, root),
        )
    except Exception as exc:  # yourdfpy raises lxml and ValueError alike
        raise ConfigError(f"robot {spec.name}: cannot parse {path.name}: {exc}") from None
    for geometry in _mesh_geometries(urdf):
        geometry.filename = resolve_package_uri(geometry.filename, root)
    if not urdf.validate():
        raise ConfigError(f"robot {spec.name}: URDF invalid: {'; '.join(urdf.errors)}")
    missing = [m.filename for m in _mesh_geometries(urdf) if not Path(m.filename).is_file()]
    if missing:
        raise ConfigError(f"robot {spec.name}: mesh not found: {missing[0]}")
    _check_names(spec, urdf)
    return Description(spec=spec, urdf=urdf, urdf_xml=_xml_text(urdf), root=root)


def _mesh_geometries(urdf: yourdfpy.URDF):
    for link in urdf.robot.links:
        for element in list(link.visuals) + list(link.collisions):
            if element.geometry is not None and element.geometry.mesh is not None:
                yield element.geometry.mesh


def _check_names(spec: RobotSpec, urdf: yourdfpy.URDF) -> None:
    for link in (spec.base_link, spec.hand_link, spec.tcp_link):
        if link not in urdf.link_map:
            raise ConfigError(f"robot {spec.name}: link {link!r} not in the URDF")
    for joint in spec.arm_joints + spec.finger_joints:
        if joint not in urdf.joint_map:
            raise ConfigError(f"robot {spec.name}: joint {joint!r} not in the URDF")
    for joint, vmax in zip(spec.arm_joints, spec.max_velocity_rad_s, strict=False):
        urdf_v = urdf.joint_map[joint].limit.velocity
        if urdf_v is not None and vmax > urdf_v + 1e-9:
            raise ConfigError(f"robot {spec.name}: {joint} velocity {vmax} exceeds the URDF's {urdf_v}")
    for joint, q in zip(spec.arm_joints, spec.home_rad, strict=False):
        lim = urdf.joint_map[joint].limit
        if not lim.lower <= q <= lim.upper:
            raise ConfigError(f"robot {spec.name}: home of {joint} outside [{lim.lower}, {lim.upper}] rad")


def load_robot_description(path: str | Path) -> Description:
    """Spec file -> validated description (the one call most code needs).

    Kept per process for each (file, modification time): a bench worker parses the robot once, not
    once per cycle. The description is read-only; an edited spec file is read again."""
    p = locate(path)
    try:
        stat = p.stat()
    except OSError:
        return load_description(load_spec(path))  # load_spec reports the missing file
    return _cached_description(str(p.resolve()), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=4)
def _cached_description(path: str, mtime_ns: int, size: int) -> Description:
    return load_description(load_spec(path))


__all__ = [
    "RobotSpec",
    "Description",
    "load_spec",
    "load_description",
    "load_robot_description",
    "resolve_package_uri",
    "share_root",
]


def _xml_text(urdf: yourdfpy.URDF) -> str:
    """The URDF as indented XML text, one element per line.

    yourdfpy writes everything on one line; PyBullet's URDF reader then fails on some files with
    ``XML_ERROR_PARSING_ATTRIBUTE`` depending on where the (path-length dependent) line happens to
    be cut, so the text is pretty-printed.
    """
    from lxml import etree

    xml = urdf.write_xml_string()
    raw = xml if isinstance(xml, bytes) else xml.encode("utf-8")
    root = etree.fromstring(raw, parser=etree.XMLParser(remove_blank_text=True))
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="utf-8").decode("utf-8")
