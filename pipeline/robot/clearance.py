"""Where the arm's links are at a configuration: clear of the table and the camera, out of the view.

The links' collision hulls (:mod:`pipeline.robot.link_shapes`) are placed by Pinocchio's forward
kinematics (:class:`~pipeline.robot.kinematics.Kinematics`), so a check costs microseconds and
needs no simulator:

- :meth:`Clearance.problem`: an arm link (not the gripper, not the links fixed to the base) below the
  table top plus ``robot.ik_table_clearance_m``, or any link within ``robot.ik_camera_clearance_m``
  of the camera's optical centre;
- :meth:`Clearance.move_problem`: the same along the straight joint-space move from one
  configuration to another (the planner's joint moves are phase-synchronised: straight in joint space);
- :func:`links_in_view`: the links whose hulls the camera sees (projected into the image; the part
  of a hull behind the camera is cut off at a plane just in front of it, so a link above the
  camera's height is no error).

World frame: the robot base (the URDF root), z up, metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from shapely.geometry import MultiPoint, box

from ..camera import PinholeCamera, rig_camera
from ..settings import RobotSettings, SceneSettings
from .link_shapes import ROOT, LinkShapes

NEAR_PLANE_M = 1e-3
"""Hulls are cut at this distance in front of the camera before they are projected."""


@dataclass(frozen=True)
class Keepout:
    """What the links keep clear of: the table top's height and the camera's optical centre (world, m)."""

    table_z_m: float
    camera_position_m: tuple[float, float, float] | None
    table_clearance_m: float
    camera_clearance_m: float


def keepout(scene: SceneSettings, settings: RobotSettings) -> Keepout:
    """What the links of a robot in the cell of ``scene`` keep clear of (``robot.ik_*_clearance_m``)."""
    x, y, z = (float(v) for v in rig_camera(scene.camera).position_m)
    return Keepout(
        table_z_m=scene.table_height_m,
        camera_position_m=(x, y, z),
        table_clearance_m=settings.ik_table_clearance_m,
        camera_clearance_m=settings.ik_camera_clearance_m,
    )


class Clearance:
    """The links' hull points at arm joints ``q`` and the checks on them (module notes).

    Args:
        model: the arm's reduced Pinocchio model (the kinematics').
        shapes: the links' hull points by carrier.
        keepout: the table and the camera.
    """

    def __init__(self, model: pin.Model, shapes: LinkShapes, keepout: Keepout):
        self.model = model
        self.data = model.createData()
        self.shapes = shapes
        self.keepout = keepout
        self.frames = [
            None if c == ROOT or not model.existFrame(c, pin.BODY) else model.getFrameId(c, pin.BODY)
            for c in shapes.carriers
        ]
        # Arm links only for the table: not the gripper, not what stands fixed on the base.
        self.table_mask = [
            np.zeros(len(g), dtype=bool) if f is None else ~g for f, g in zip(self.frames, shapes.gripper, strict=True)
        ]

    def world_points(self, q: np.ndarray) -> list[np.ndarray]:
        """Per carrier, (n, 3) hull points in the world frame at arm joints ``q`` (rad), m."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        out = []
        for f, pts in zip(self.frames, self.shapes.points, strict=True):
            if f is None:
                out.append(pts)
                continue
            M = self.data.oMf[f]
            out.append(pts @ M.rotation.T + M.translation)
        return out

    def problem(self, q: np.ndarray) -> str | None:
        """Why ``q`` is refused (module notes), in a few words naming the link and the numbers; None: clear."""
        k = self.keepout
        floor = k.table_z_m + k.table_clearance_m
        cam = None if k.camera_position_m is None else np.asarray(k.camera_position_m, dtype=float)
        for i, pts in enumerate(self.world_points(q)):
            mask = self.table_mask[i]
            if mask.any():
                z = np.where(mask, pts[:, 2], np.inf)
                j = int(np.argmin(z))
                if z[j] < floor:
                    return f"link {self.shapes.links[i][j]!r} {(floor - z[j]) * 1000:.0f} mm below the table top"
            if cam is not None and len(pts):
                d = np.linalg.norm(pts - cam, axis=1)
                j = int(np.argmin(d))
                if d[j] < k.camera_clearance_m:
                    return f"link {self.shapes.links[i][j]!r} {d[j] * 1000:.0f} mm from the camera"
        return None

    def move_problem(self, q_from: np.ndarray, q_to: np.ndarray, samples: int) -> str | None:
        """:meth:`problem` at ``samples`` evenly spaced points of the straight joint move, its end
        included (only the end when ``q_from`` itself is not clear: a move out of trouble is no refusal)."""
        q_from, q_to = np.asarray(q_from, dtype=float), np.asarray(q_to, dtype=float)
        why = self.problem(q_to)  # the end first: the common refusal
        if why is not None or self.problem(q_from) is not None:
            return why
        for s in np.linspace(0.0, 1.0, max(samples, 1) + 1)[1:-1]:
            why = self.problem(q_from + s * (q_to - q_from))
            if why is not None:
                return why
        return None


def links_in_view(
    points: list[np.ndarray], links: tuple[tuple[str, ...], ...], camera: PinholeCamera
) -> list[tuple[str, float]]:
    """The links whose hull the camera sees, each with the share of the image its hull covers.

    Args:
        points: per carrier, (n, 3) world points (:meth:`Clearance.world_points`).
        links: per carrier, the link of each point.
        camera: the mounted camera (its image: ``width`` x ``height`` px, pixel centres at integers).

    Returns:
        (link name, covered share of the image in (0, 1]) of every link in view, the largest first.
    """
    image = box(-0.5, -0.5, camera.width - 0.5, camera.height - 0.5)
    T_cam_world = camera.T_cam_world
    found: dict[str, float] = {}
    for pts, names in zip(points, links, strict=True):
        if len(pts) == 0:
            continue
        p_cam = pts @ T_cam_world[:3, :3].T + T_cam_world[:3, 3]
        labels = np.asarray(names)
        for name in dict.fromkeys(names):
            hull = _clipped(p_cam[labels == name])
            if len(hull) == 0:
                continue
            uv = camera.project_cam(hull)
            if not np.isfinite(uv).all():
                continue
            outline = MultiPoint([tuple(p) for p in uv]).convex_hull
            if outline.intersects(image):
                found[name] = max(found.get(name, 0.0), outline.intersection(image).area / image.area)
    return sorted(found.items(), key=lambda kv: -kv[1])


def _clipped(p_cam: np.ndarray) -> np.ndarray:
    """The part of the convex hull of ``p_cam`` (n, 3, camera frame) in front of the near plane, as
    points whose hull it is: the points in front, and where the segments between a point in front
    and one behind cross the plane."""
    z = p_cam[:, 2]
    front, back = p_cam[z >= NEAR_PLANE_M], p_cam[z < NEAR_PLANE_M]
    if len(front) == 0 or len(back) == 0:
        return front
    a, b = front[:, None, :], back[None, :, :]
    t = (a[..., 2] - NEAR_PLANE_M) / (a[..., 2] - b[..., 2])
    cut = a + t[..., None] * (b - a)
    return np.vstack([front, cut.reshape(-1, 3)])


__all__ = ["Clearance", "Keepout", "keepout", "links_in_view"]
