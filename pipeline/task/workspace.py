"""Does the robot fit the cell? The checks a robot spec must pass before a cycle runs.

A robot is data (:mod:`pipeline.robot.spec`), so a user's new arm can be wrong in ways no code
names. :func:`check_workspace` tells which, in one line (``ConfigError``, exit 2):

- **home in view**: at its home pose a link of the arm or the gripper stands in the camera's view
  (its collision box, from PyBullet, against the view's outline at the link's lowest height above
  the table: conservative), so the capture at home would see the robot;
- **an unreachable view**: no top-down TCP pose (yaws :data:`VIEW_YAWS_DEG`) at grasp height
  over the view's corners and centre (each :data:`VIEW_INSET` of the view in from its edge, and
  taken in to ``objects.reach_min_m`` .. ``reach_max_m`` from the base, where objects may rest);
- **an unreachable place**: the place spot (``task.place_pose``) at its height, top-down.

A gripper that cannot open and a TCP off the fingers are refused when the gripper is measured
(:func:`pipeline.robot.gripper.gripper_geometry`); the bin's reach is checked where it is built
(:func:`pipeline.objects.bin.check_bin`).

A pass is kept per process for each robot description and the settings it depends on (a bench
worker checks its robot once), and on disk beside the robot descriptions
(:func:`pipeline.resources.robot_cache_root`, ``workspace/``), under a key that also covers the
composed URDF, its meshes and the code of the checks: the next run of the same robot in the same
cell skips them (1.3 s for the SO-101, whose IK searches long for the poses it cannot take). A
failure is never kept.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
from pathlib import Path

from .. import atomic
from ..camera import rig_camera
from ..errors import ConfigError, OutputError
from ..frames import make_T, rot_z
from ..objects.placement import view_polygon
from ..perception.locate import R_WORLD_TCP_DOWN
from ..resources import robot_cache_root
from ..robot import description_cache
from ..robot.arm import Robot
from ..robot.view import home_view_problem
from ..settings import Settings

VIEW_INSET = 0.1
"""Share of the view's width and height kept clear at each edge when choosing the corners to reach."""
VIEW_YAWS_DEG = (-80.0, 0.0, 80.0)
"""Yaws of the top-down TCP poses tried at each view point (a grasp may come at any yaw)."""
REACH_HEIGHT_M = 0.02
"""Height of the TCP above the table at the view points: about a grasp's."""
PLACE_HEIGHT_M = 0.05
"""Height of the TCP above the table at the place spot: about a place's."""

FORMAT = 1
"""Layout of a pass on disk, part of its key."""
SOURCES: tuple[str, ...] = ("task/workspace.py", "robot/kinematics.py", "robot/arm.py", "camera.py", "frames.py")
SOURCES += (
    "objects/placement.py",
    "perception/locate.py",
    "robot/view.py",
    "robot/clearance.py",
    "robot/link_shapes.py",
)
"""The modules (under ``pipeline/``) whose code decides the checks: a pass on disk holds for this code only."""

_passed: set[tuple[int, str]] = set()
_disk_reads = True


def _key(robot: Robot, settings: Settings) -> tuple[int, str]:
    relevant = {
        "camera": settings.scene.camera.model_dump(mode="json"),
        "table": settings.scene.table_height_m,
        "place": settings.task.place_pose.model_dump(mode="json") if settings.task.place_pose else None,
        "reach": [settings.objects.reach_min_m, settings.objects.reach_max_m],
        "ik": settings.robot.model_dump(mode="json"),
    }
    return id(robot.description), json.dumps(relevant, sort_keys=True)


def check_workspace(robot: Robot, settings: Settings) -> None:
    """Refuse a robot that does not fit the cell (module notes), with one line naming the problem.

    ``robot`` is at its home pose (as :class:`~pipeline.robot.arm.Robot` loads it).

    Raises:
        ConfigError: home in view, an unreachable view or place spot.
    """
    key = _key(robot, settings)
    if key in _passed:
        return
    record = _record_path(robot, key[1])
    if _disk_reads and record is not None and _read_record(record) == record.stem:
        _passed.add(key)
        return
    name = robot.spec.name
    camera = rig_camera(settings.scene.camera)
    table_z = settings.scene.table_height_m
    problem = home_view_problem(robot.kinematics, camera, name)  # the links' collision hulls, not their boxes
    if problem is not None:
        raise ConfigError(problem)
    kin = robot.kinematics
    home = robot.spec.home_rad
    view = view_polygon(camera, table_z)
    (x0, y0, x1, y1) = view.bounds
    dx, dy = (x1 - x0) * VIEW_INSET, (y1 - y0) * VIEW_INSET
    corners = [(x0 + dx, y0 + dy), (x0 + dx, y1 - dy), (x1 - dx, y0 + dy), (x1 - dx, y1 - dy), view.centroid.coords[0]]
    # Objects rest with their centroids within objects.reach_min_m .. reach_max_m of the base: a
    # point of the view beyond that is taken in to it (a small arm sees more than it reaches).
    lo, hi = settings.objects.reach_min_m, settings.objects.reach_max_m
    points = []
    for x, y in corners:
        r = math.hypot(x, y)
        k = 1.0 if r == 0.0 else min(max(r, lo), hi) / r
        points.append((x * k, y * k))
    for x, y in points:
        for yaw in VIEW_YAWS_DEG:
            T = make_T(rot_z(math.radians(yaw)) @ R_WORLD_TCP_DOWN, [x, y, table_z + REACH_HEIGHT_M])
            T_turned = make_T(rot_z(math.radians(yaw) + math.pi) @ R_WORLD_TCP_DOWN, T[:3, 3])  # the jaws swapped
            if kin.reach(T, home, settings.robot) is None and kin.reach(T_turned, home, settings.robot) is None:
                raise ConfigError(
                    f"robot {name}: cannot reach the camera's view top-down at ({x:.2f}, {y:.2f}) m, yaw {yaw:g} deg "
                    f"(move the camera or the robot's cell nearer its base)"
                )
    place = settings.task.place_pose
    if place is not None:
        yaw = math.radians(place.yaw_deg or 0.0)
        T = make_T(rot_z(yaw) @ R_WORLD_TCP_DOWN, [place.x_m, place.y_m, table_z + PLACE_HEIGHT_M])
        if kin.reach(T, home, settings.robot) is None:
            raise ConfigError(
                f"robot {name}: cannot reach the place spot task.place_pose ({place.x_m:g}, {place.y_m:g}) m top-down"
            )
    _passed.add(key)
    if record is not None:
        with contextlib.suppress(OSError, OutputError):  # an unwritable cache only costs the next run the checks
            atomic.write_text(record, record.stem)


def _record_path(robot: Robot, relevant: str) -> Path | None:
    """Where a pass of ``robot`` with the settings ``relevant`` (JSON) is kept; None when its meshes
    cannot be read (no pass is kept then)."""
    desc = robot.description
    h = hashlib.sha256(f"{FORMAT}\n{relevant}\n{desc.spec.model_dump_json()}\n".encode())
    h.update(desc.urdf_xml.encode())
    try:
        h.update(json.dumps(description_cache.mesh_stats(desc.urdf_xml), sort_keys=True).encode())
        package = Path(__file__).resolve().parents[1]
        for name in SOURCES:
            h.update((package / name).read_bytes())
    except OSError:
        return None
    return robot_cache_root() / "workspace" / f"{h.hexdigest()[:32]}.ok"


def _read_record(path: Path) -> str | None:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


def reset_checks() -> None:
    """Forget the robots that passed, and from now on in this process the passes on disk too
    (tests: the checks then run again)."""
    global _disk_reads
    _passed.clear()
    _disk_reads = False


__all__ = ["check_workspace", "reset_checks"]
