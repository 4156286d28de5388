"""Does the arm fit its cell? Every pose the cycle, clearing and calibrate ask of it, checked up front.

Each check gives a :class:`Finding`: its name, pass or fail, the numbers, and on a failure the
setting to change. ``pickdemo robots check`` prints them (:mod:`pipeline.commands.robots`), and
``pickdemo robots init`` searches a spec that passes them.

The poses (TCP top-down, :data:`~pipeline.perception.locate.R_WORLD_TCP_DOWN`, yaws
:data:`VIEW_YAWS_DEG`, either way round: the jaws may be swapped):

- over the object area (the view's corners, :data:`VIEW_INSET` in from its edges, and its centre,
  taken in to ``objects.reach_min_m`` .. ``reach_max_m`` from the base) at the grasp height
  (:data:`GRASP_HEIGHT_M` above the table), the pre-grasp height (+ ``motion.pregrasp_height_m``)
  and the lift height (+ ``motion.lift_height_m``);
- over the place spot (``task.place_pose``) at :data:`PLACE_HEIGHT_M`, and at the lift height over it;
- over the bin (``clear.bin_centre_xy_m``) at its wall top plus the lift.

Every pose is solved from home with the cell's IK (:meth:`Kinematics.reach`), which keeps the arm's
links off the table and away from the camera, so a pose reached only through the table fails and
says so. World frame: the robot base, z up, metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..camera import PinholeCamera
from ..frames import make_T, rot_z
from ..perception.locate import R_WORLD_TCP_DOWN
from ..settings import Settings
from .description import Description
from .kinematics import Kinematics
from .view import home_view_problem

VIEW_INSET = 0.1
"""Share of the view's width and height kept clear at each edge when choosing the corners to reach."""
VIEW_YAWS_DEG = (-80.0, 0.0, 80.0)
"""Yaws of the top-down TCP poses tried at each point (a grasp may come at any yaw)."""
GRASP_HEIGHT_M = 0.02
"""Height of the TCP above the table at a grasp (about a thin part's)."""
PLACE_HEIGHT_M = 0.05
"""Height of the TCP above the table at the place spot (about a place's)."""


@dataclass(frozen=True)
class Finding:
    """One check's result.

    Attributes:
        check: its name (``reach: lift``, ``home: view``, ...).
        ok: passed.
        detail: what was found, with the numbers.
        fix: on a failure, the setting to change.
        required: a failure fails the robot; else it is a warning (the bin: ``pickdemo clear`` only).
    """

    check: str
    ok: bool
    detail: str
    fix: str = ""
    required: bool = True

    @property
    def failed(self) -> bool:
        """A required check that did not pass."""
        return self.required and not self.ok

    def line(self) -> str:
        """``PASS check: detail``, or ``FAIL`` (``WARN`` when not required) ``check: detail; change fix``."""
        tail = f"; change {self.fix}" if self.fix and not self.ok else ""
        verdict = "PASS" if self.ok else ("FAIL" if self.required else "WARN")
        return f"{verdict} {self.check}: {self.detail}{tail}"

    def to_json(self) -> dict[str, object]:
        return {"check": self.check, "ok": self.ok, "required": self.required, "detail": self.detail, "fix": self.fix}


@dataclass(frozen=True)
class Pose:
    """A TCP position to reach top-down (world, m) at any of the yaws, and where it comes from."""

    what: str
    xyz: tuple[float, float, float]
    fix: str


def view_points(camera: PinholeCamera, settings: Settings) -> list[tuple[float, float]]:
    """(x, y) of the object area's corners and centre (module notes), world, m."""
    table_z = settings.scene.table_height_m
    w, h = camera.width, camera.height
    corners = np.array([[-0.5, -0.5], [w - 0.5, -0.5], [w - 0.5, h - 0.5], [-0.5, h - 0.5]])
    view = camera.pixel_to_plane(corners, table_z)[:, :2]
    (x0, y0), (x1, y1) = view.min(axis=0), view.max(axis=0)
    dx, dy = (x1 - x0) * VIEW_INSET, (y1 - y0) * VIEW_INSET
    centre = camera.pixel_to_plane(np.array([(w - 1) / 2, (h - 1) / 2]), table_z)[:2]
    points = [(x0 + dx, y0 + dy), (x0 + dx, y1 - dy), (x1 - dx, y0 + dy), (x1 - dx, y1 - dy), tuple(centre)]
    lo, hi = settings.objects.reach_min_m, settings.objects.reach_max_m
    out = []
    for x, y in points:
        r = math.hypot(x, y)
        k = 1.0 if r == 0.0 else min(max(r, lo), hi) / r
        out.append((float(x * k), float(y * k)))
    return out


def cycle_poses(camera: PinholeCamera, settings: Settings) -> dict[str, list[Pose]]:
    """The poses of the cycle and of clearing, by check name (module notes)."""
    z0, m = settings.scene.table_height_m, settings.motion
    grasp = z0 + GRASP_HEIGHT_M
    area = "scene.camera.position_m (nearer the base) or objects.reach_min_m/reach_max_m"
    out: dict[str, list[Pose]] = {}
    for check, z, fix in (
        ("reach: grasp", grasp, area),
        (
            "reach: pre-grasp",
            grasp + m.pregrasp_height_m,
            f"motion.pregrasp_height_m ({m.pregrasp_height_m:g} m) or {area}",
        ),
        ("reach: lift", grasp + m.lift_height_m, f"motion.lift_height_m ({m.lift_height_m:g} m) or {area}"),
    ):
        out[check] = [Pose("the object area", (x, y, z), fix) for x, y in view_points(camera, settings)]
    place = settings.task.place_pose
    if place is not None:
        fix = f"task.place_pose ({place.x_m:g}, {place.y_m:g})"
        out["reach: place"] = [
            Pose("the place spot", (place.x_m, place.y_m, z0 + PLACE_HEIGHT_M), fix),
            Pose("above the place spot", (place.x_m, place.y_m, grasp + m.lift_height_m), fix),
        ]
    c = settings.clear
    (bx, by), (sx, sy) = c.bin_centre_xy_m, c.bin_inner_size_m
    fix = f"clear.bin_centre_xy_m {list(c.bin_centre_xy_m)} (task clear only)"
    z_bin = z0 + c.bin_wall_height_m + m.lift_height_m
    out["reach: bin"] = [
        Pose("over the bin", (bx + i * sx / 4, by + j * sy / 4, z_bin), fix) for i, j in ((0, 0), (-1, -1), (1, 1))
    ]
    return out


def reach_finding(
    kin: Kinematics, check: str, poses: list[Pose], settings: Settings, yaws=VIEW_YAWS_DEG, required: bool = True
) -> Finding:
    """Every pose reached from home at every yaw (either way round), or the first that is not
    (``required`` False: a warning, :attr:`Finding.required`)."""
    r = settings.robot
    switched = 0
    for pose in poses:
        for yaw in yaws:
            reached = False
            why = None
            for turn in (0.0, math.pi):
                T = make_T(rot_z(math.radians(yaw) + turn) @ R_WORLD_TCP_DOWN, pose.xyz)
                before = kin.branch_switches
                if kin.reach(T, kin.home, r) is not None:
                    reached, switched = True, switched + (kin.branch_switches > before)
                    break
                why = why or kin.refusal
            if not reached:
                x, y, z = pose.xyz
                cause = f"every IK solution runs {why}" if why else "out of reach"
                return Finding(
                    check,
                    False,
                    f"{pose.what}: the TCP top-down at ({x:.3f}, {y:.3f}, {z:.3f}) m, yaw {yaw:g} deg is {cause}",
                    pose.fix,
                    required,
                )
    n = len(poses) * len(yaws)
    heights = sorted({round(p.xyz[2], 3) for p in poses})
    extra = f"; {switched} solved on another IK branch, off the table" if switched else ""
    detail = f"{n} top-down poses at z = {', '.join(f'{h:g}' for h in heights)} m{extra}"
    return Finding(check, True, detail, required=required)


def home_findings(kin: Kinematics, camera: PinholeCamera, name: str) -> list[Finding]:
    """Home clear of the table and the camera, and out of the camera's view."""
    out = []
    why = None if kin.clearance is None else kin.clearance.problem(kin.home)
    out.append(
        Finding(
            "home: clear",
            why is None,
            why or "the arm's links above the table and away from the camera",
            "arm.home_deg",
        )
    )
    seen = home_view_problem(kin, camera, name)
    out.append(
        Finding(
            "home: out of view",
            seen is None,
            "no link's collision hull projects into the image" if seen is None else seen.split(": ", 1)[1],
            "arm.home_deg (pickdemo robots init finds a home out of view)",
        )
    )
    return out


def gripper_findings(desc: Description, settings: Settings) -> list[Finding]:
    """The gripper opens to the cell's approach openings; the TCP lies on the pads."""
    g = desc.gripper
    openings = settings.robot.grasp_openings_m
    ok = g.max_opening_m + 1e-9 >= min(openings)
    opening = Finding(
        "gripper: opening",
        ok,
        f"opens {g.max_opening_m * 1000:.1f} mm; the cell approaches {', '.join(f'{o * 1000:g}' for o in openings)} mm open",
        f"robot.grasp_openings_m (at most {g.max_opening_m:g} m) in the spec's cell",
    )
    tcp = Finding(
        "gripper: TCP",
        True,
        f"between the pads, {g.pad_below_tcp_m * 1000:.1f} mm above their ends ({g.pad_length_m * 1000:.1f} mm pads)",
    )
    return [opening, tcp]


def joint_findings(desc: Description, efforts: dict[str, float]) -> list[Finding]:
    """Every arm joint has a motor: the URDF's effort limit (PyBullet's motor force) is positive."""
    spec = desc.spec
    weak = [j for j in spec.arm_joints if not efforts.get(j, 0.0) > 0.0]
    if weak:
        return [
            Finding(
                "joints: effort",
                False,
                f"the URDF gives {weak[0]} no effort limit (0 N m): its motor could not hold the arm",
                "the URDF's <limit effort=...> of that joint",
            )
        ]
    detail = ", ".join(f"{j} {efforts[j]:g}" for j in spec.arm_joints)
    return [Finding("joints: effort", True, f"motor limits {detail} (N m or N)")]


__all__ = [
    "Finding",
    "GRASP_HEIGHT_M",
    "PLACE_HEIGHT_M",
    "Pose",
    "VIEW_INSET",
    "VIEW_YAWS_DEG",
    "cycle_poses",
    "gripper_findings",
    "home_findings",
    "joint_findings",
    "reach_finding",
    "view_points",
]
