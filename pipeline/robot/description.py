"""Robot descriptions: a robot spec (:mod:`pipeline.robot.spec`) made into one URDF, loaded through yourdfpy.

The arm's URDF comes from an installed pip distribution (``example-robot-data``) or a file:
``package://`` paths are resolved from that distribution (or the spec's ``package_dir``), never
from the working directory, and no mesh is copied into this repository. A generated gripper
(:mod:`pipeline.robot.parallel_gripper`) is added to the arm's URDF on its flange link.

:func:`load_description` composes and validates the URDF with yourdfpy, checks that every name in
the spec exists, measures the gripper (:mod:`pipeline.robot.gripper`), and returns a
:class:`Description`: the URDF text with absolute mesh paths (for PyBullet and Pinocchio), its
joints, and the gripper's geometry. The result is cached on disk
(:mod:`pipeline.robot.description_cache`): a cell started again with the same spec, URDF and code
reads it back and never imports yourdfpy or trimesh (0.9 s of a 0.5 s pick cycle's start).
"""

from __future__ import annotations

import functools
import io
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError, InputError
from ..resources import locate
from . import description_cache, jaw_gripper, parallel_gripper
from .gripper import GripperGeometry, measure
from .link_shapes import LinkShapes, measure_shapes
from .spec import JawGripperSpec, ParallelGripperSpec, RobotSpec, load_spec
from .urdf_elements import continuous_as_revolute, frame_inertial
from .urdf_files import arm_file, resolve_package_uri, share_root

if TYPE_CHECKING:
    import yourdfpy

WRIST_JOINTS = 2
"""Moving joints above the flange whose links a generated gripper is never checked against."""


@dataclass(frozen=True)
class JointInfo:
    """One joint of the composed URDF.

    Attributes:
        name, kind (``revolute``, ``prismatic``, ``fixed``, ...), parent and child link names.
        lower, upper: position limits, rad or m (0 for a joint without limits).
        velocity: the URDF's velocity limit, rad/s or m/s; None when it gives none.
        effort: the URDF's effort limit (PyBullet's motor force), N m or N; None when it gives none.
        mimic: (leader joint, multiplier) of a ``<mimic>`` joint, else None.
    """

    name: str
    kind: str
    parent: str
    child: str
    lower: float = 0.0
    upper: float = 0.0
    velocity: float | None = None
    mimic: tuple[str, float] | None = None
    effort: float | None = None


@dataclass(frozen=True)
class Description:
    """A validated robot description.

    Attributes:
        spec: the YAML spec.
        urdf_xml: URDF text with every mesh path absolute, for PyBullet and Pinocchio.
        root: the folder ``package://`` resolved to.
        joints: every joint of the URDF by name.
        gripper: the gripper's geometry, measured from the URDF's collision geometry.
        shapes: every link's collision hull points (:mod:`pipeline.robot.link_shapes`).
    """

    spec: RobotSpec
    urdf_xml: str
    root: Path
    joints: Mapping[str, JointInfo]
    gripper: GripperGeometry
    shapes: LinkShapes

    def disabled_collision_pairs(self) -> list[tuple[str, str]]:
        """Link pairs never checked for self-collision: the SRDF's (adjacent or never in contact) and,
        for a generated gripper, each of its links with the wrist it is mounted on (the links up
        to :data:`WRIST_JOINTS` moving joints above the flange: the body box sits where the arm's
        last links turn) and its two fingers with each other."""
        pairs = self._wrist_gripper_pairs()
        if self.spec.srdf is None:
            return pairs
        path = arm_file(self.spec, self.root, self.spec.srdf)
        if not path.is_file():
            raise ConfigError(f"robot {self.spec.name}: SRDF not found: {path}")
        import xml.etree.ElementTree as ET

        try:
            tree = ET.parse(path)
        except ET.ParseError:
            raise ConfigError(f"robot {self.spec.name}: cannot parse {path.name}") from None
        # A pair missing a link name names no link (the robot skips unknown links anyway).
        return pairs + [
            (a, b)
            for e in tree.getroot().iter("disable_collisions")
            if (a := e.get("link1")) is not None and (b := e.get("link2")) is not None
        ]

    def _wrist_gripper_pairs(self) -> list[tuple[str, str]]:
        flange = self.spec.arm.flange_link
        if not isinstance(self.spec.gripper, ParallelGripperSpec) or flange is None:
            return []
        parent_joint = {j.child: j for j in self.joints.values()}
        wrist, link, moving = [flange], flange, 0
        while link in parent_joint and moving < WRIST_JOINTS:
            joint = parent_joint[link]
            moving += joint.kind != "fixed"
            link = joint.parent
            wrist.append(link)
        gripper = [parallel_gripper.BASE_LINK, *parallel_gripper.FINGER_LINKS]
        return [(g, w) for g in gripper for w in wrist] + [parallel_gripper.FINGER_LINKS]  # the pads meet when shut

    def joint_limits(self, name: str) -> tuple[float, float]:
        """(lower, upper) of a joint from the URDF, radians or metres."""
        joint = self.joints[name]
        return joint.lower, joint.upper

    def to_json(self) -> dict[str, Any]:
        """What a cache entry keeps (the spec and root are the entry's key, not its content)."""
        return {
            "urdf_xml": self.urdf_xml,
            "joints": [asdict(j) for j in self.joints.values()],
            "gripper": self.gripper.to_json(),
            "shapes": self.shapes.to_json(),
        }

    @classmethod
    def from_json(cls, spec: RobotSpec, root: Path, d: dict[str, Any]) -> Description:
        """The inverse of :meth:`to_json`."""
        joints = {}
        for j in d["joints"]:
            mimic = j.get("mimic")
            joints[j["name"]] = JointInfo(**{**j, "mimic": None if mimic is None else (mimic[0], float(mimic[1]))})
        return cls(
            spec=spec,
            urdf_xml=d["urdf_xml"],
            root=root,
            joints=joints,
            gripper=GripperGeometry.from_json(d["gripper"]),
            shapes=LinkShapes.from_json(d["shapes"]),
        )


def urdf_model(desc: Description) -> yourdfpy.URDF:
    """The composed URDF as a yourdfpy model (meshes not loaded), for code that walks its links."""
    import yourdfpy

    return yourdfpy.URDF.load(
        io.BytesIO(desc.urdf_xml.encode("utf-8")), build_collision_scene_graph=False, load_meshes=False
    )


def load_description(spec: RobotSpec) -> Description:
    """Load, compose and validate the robot a spec names: the arm's URDF, with a generated gripper
    (``gripper: kind: parallel``) added on its flange link by the mount, and measure its gripper.

    A description cached for the same spec, URDF and code is read back instead
    (:mod:`pipeline.robot.description_cache`); a fresh one is cached, and returned as read back
    from its entry, so the two are the same to the last bit.

    Raises:
        ConfigError: the distribution or a file is missing, the URDF is invalid, or a name in the
            spec is not in the URDF, or a velocity limit exceeds the URDF's.
    """
    root = share_root(spec)
    path = arm_file(spec, root, spec.arm.urdf)
    if not path.is_file():
        raise ConfigError(f"robot {spec.name}: URDF not found: {path}")
    key = description_cache.key(spec.model_dump_json(), root, path)
    entry = description_cache.read(key)
    if entry is None:
        entry = _measured(spec, root, path).to_json()
        description_cache.write(key, entry)
    return Description.from_json(spec, root, entry)


def _measured(spec: RobotSpec, root: Path, path: Path) -> Description:
    """Check the URDF's file, tree and numbers (:func:`pipeline.urdf_check.check_urdf`: two root
    links would crash PyBullet), then compose, load and validate it with yourdfpy, and measure the
    gripper."""
    import yourdfpy

    from ..settings import load_settings
    from ..urdf_check import UrdfLimits, check_urdf

    try:
        check_urdf(path, UrdfLimits.of(load_settings().objects))  # an object's limits, as shipped
    except InputError as exc:
        raise ConfigError(f"robot {spec.name}: {exc}") from None
    xml = _composed_xml(spec, path)

    def resolve(fname: str) -> str:
        out = resolve_package_uri(fname, root)
        return out if Path(out).is_absolute() else str(path.parent / out)

    try:
        urdf = yourdfpy.URDF.load(
            io.BytesIO(xml),
            build_scene_graph=True,
            load_meshes=False,
            build_collision_scene_graph=False,
            filename_handler=resolve,
        )
    except Exception as exc:  # yourdfpy raises lxml and ValueError alike
        raise ConfigError(f"robot {spec.name}: cannot parse {path.name}: {exc}") from None
    for geometry in _mesh_geometries(urdf):
        geometry.filename = resolve(geometry.filename)
    if not urdf.validate():
        raise ConfigError(f"robot {spec.name}: URDF invalid: {'; '.join(urdf.errors)}")
    missing = [m.filename for m in _mesh_geometries(urdf) if not Path(m.filename).is_file()]
    if missing:
        raise ConfigError(f"robot {spec.name}: mesh not found: {missing[0]}")
    _check_names(spec, urdf)
    gripper = measure(spec, urdf)
    joints = {j.name: _joint_info(j) for j in urdf.robot.joints}
    try:
        shapes = measure_shapes(spec, urdf, gripper_links(spec, joints))
    except ConfigError as exc:
        raise ConfigError(f"robot {spec.name}: {exc}") from None
    return Description(spec=spec, urdf_xml=_xml_text(urdf), root=root, joints=joints, gripper=gripper, shapes=shapes)


def gripper_links(spec: RobotSpec, joints: Mapping[str, JointInfo]) -> set[str]:
    """The gripper's links: its hand link and every link below it."""
    children: dict[str, list[str]] = {}
    for j in joints.values():
        children.setdefault(j.parent, []).append(j.child)
    out, todo = set(), [spec.hand_link]
    while todo:
        link = todo.pop()
        if link not in out:
            out.add(link)
            todo.extend(children.get(link, []))
    return out


def _joint_info(j: Any) -> JointInfo:
    lim, mimic = j.limit, j.mimic
    return JointInfo(
        name=j.name,
        kind=j.type,
        parent=j.parent,
        child=j.child,
        lower=0.0 if lim is None or lim.lower is None else float(lim.lower),
        upper=0.0 if lim is None or lim.upper is None else float(lim.upper),
        velocity=None if lim is None or lim.velocity is None else float(lim.velocity),
        effort=None if lim is None or lim.effort is None else float(lim.effort),
        mimic=None if mimic is None else (mimic.joint, float(mimic.multiplier or 1.0)),
    )


def _composed_xml(spec: RobotSpec, path: Path) -> bytes:
    """The arm's URDF text with the generated gripper (if any) mounted on its flange link, and a
    negligible mass on every link without one (a frame such as ``world`` or ``link_eef``)."""
    from lxml import etree

    try:
        tree = etree.parse(str(path), parser=etree.XMLParser(remove_blank_text=True))
    except (etree.XMLSyntaxError, OSError) as exc:
        raise ConfigError(f"robot {spec.name}: cannot parse {path.name}: {exc}") from None
    robot = tree.getroot()
    continuous_as_revolute(robot)
    for link in robot.findall("link"):
        if link.find("inertial") is None:  # PyBullet would make it 1 kg (a frame: tool0, link_eef)
            link.extend(frame_inertial())
    gripper = spec.gripper
    if isinstance(gripper, JawGripperSpec):
        jaw_gripper.add_jaw(spec.name, gripper, robot)
    if isinstance(gripper, ParallelGripperSpec):
        flange = spec.arm.flange_link
        names = {link.get("name") for link in robot.findall("link")}
        if flange not in names:
            raise ConfigError(f"robot {spec.name}: arm.flange_link {flange!r} not in the URDF")
        clash = names & {parallel_gripper.BASE_LINK, parallel_gripper.TCP_LINK}
        if clash:
            raise ConfigError(f"robot {spec.name}: the arm's URDF already has a link {sorted(clash)[0]!r}")
        assert flange is not None
        rpy = parallel_gripper.rpy_rad(spec.mount.rpy_deg)
        for element in parallel_gripper.gripper_links(gripper, flange, spec.mount.xyz_m, rpy):
            robot.append(element)
    return etree.tostring(robot, xml_declaration=True, encoding="utf-8")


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
    "JointInfo",
    "arm_file",
    "load_spec",
    "load_description",
    "load_robot_description",
    "resolve_package_uri",
    "share_root",
    "urdf_model",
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
