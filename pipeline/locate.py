"""Locate: a pixel grasp (detector output) + an RGB-D frame + the gripper -> a TCP pose in the world.

Chain of frames: detector work pixel ``(u_work, v_work)`` -> camera pixel ``(u, v)``
(:class:`~pipeline.frames.WorkFrame`) -> world point on the surface under the grasp (camera model
and metric depth) -> TCP pose.

The TCP pose of a top-down grasp: TCP z points down (``-z`` world); TCP x lies along the object
section held between the jaws (the paper's Ang, ``angle_deg``), so the jaws close along TCP y, the
perpendicular. ``yaw_rad`` is the world angle of TCP x from world x, CCW seen from above, folded into
``(-pi/2, pi/2]`` because the two jaws are alike. The pads end ``gripper.pad_below_tcp_m`` below the
TCP; they are sent ``locate.grasp_depth_m`` below the surface under the grasp, but never lower than
``locate.table_clearance_m`` above the table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .camera import RGBDFrame
from .detector import GraspPx
from .errors import InputError
from .frames import WorkFrame, image_direction, make_T, rot_z
from .gripper import GripperGeometry
from .settings import LocateSettings

R_WORLD_TCP_DOWN = np.diag([1.0, -1.0, -1.0])
"""TCP orientation of a top-down grasp at yaw 0: TCP x = world x, TCP z = world -z."""

DIRECTION_STEP_PX = 10.0
"""Pixel length of the image segment mapped to the world to find the section's direction."""


@dataclass(frozen=True)
class GraspPose:
    """A grasp in the world: where the TCP goes and how wide the jaws open.

    Attributes:
        T_world_tcp: (4, 4) TCP pose at the grasp, metres.
        opening_m: pad gap to open to before descending, metres.
        yaw_rad: world angle of the section direction (TCP x), radians, in (-pi/2, pi/2].
        surface_world: (3,) point of the surface under the grasp centre, metres.
        uv: (2,) grasp centre in camera pixels.
    """

    T_world_tcp: np.ndarray
    opening_m: float
    yaw_rad: float
    surface_world: np.ndarray
    uv: np.ndarray

    @property
    def position_m(self) -> np.ndarray:
        """(3,) TCP position, metres."""
        return self.T_world_tcp[:3, 3].copy()

    @property
    def closing_axis(self) -> np.ndarray:
        """(3,) unit vector the jaws close along (TCP y), world frame."""
        return self.T_world_tcp[:3, 1].copy()

    @property
    def section_axis(self) -> np.ndarray:
        """(3,) unit vector along the section between the jaws (TCP x), world frame."""
        return self.T_world_tcp[:3, 0].copy()


def fold_yaw(yaw_rad: float) -> float:
    """Fold a yaw into (-pi/2, pi/2] (a parallel gripper is symmetric under a half turn)."""
    y = math.remainder(yaw_rad, math.pi)
    return math.pi / 2 if math.isclose(y, -math.pi / 2, abs_tol=1e-12) else y


def surface_depth_m(depth_m: np.ndarray, uv: np.ndarray, half_window_px: int) -> float:
    """Smallest depth (nearest surface) within ``half_window_px`` of pixel ``uv``, metres."""
    h, w = depth_m.shape
    u, v = (int(round(float(c))) for c in uv)
    if not (0 <= u < w and 0 <= v < h):
        raise InputError(f"grasp pixel ({uv[0]:.1f}, {uv[1]:.1f}) lies outside the {w} x {h} image")
    r = half_window_px
    patch = depth_m[max(0, v - r): v + r + 1, max(0, u - r): u + r + 1]
    return float(patch.min())


def locate_uv(uv: np.ndarray, angle_deg: float, frame: RGBDFrame, gripper: GripperGeometry, p: LocateSettings,
              table_z: float, opening_m: float | None = None) -> GraspPose:
    """A camera-pixel grasp ``(u, v)``, ``angle_deg`` -> :class:`GraspPose` (see the module docstring)."""
    cam = frame.camera
    uv = np.asarray(uv, dtype=float)
    depth = surface_depth_m(frame.depth_m, uv, p.depth_window_px)
    surface = cam.deproject(uv, depth)
    tip = cam.pixel_to_plane(uv + DIRECTION_STEP_PX * image_direction(angle_deg), float(surface[2]))
    d = tip - surface
    yaw = fold_yaw(math.atan2(d[1], d[0]))
    z_pads = max(table_z + p.table_clearance_m, float(surface[2]) - p.grasp_depth_m)
    T = make_T(rot_z(yaw) @ R_WORLD_TCP_DOWN, [surface[0], surface[1], z_pads + gripper.pad_below_tcp_m])
    opening = gripper.max_opening_m if opening_m is None else min(float(opening_m), gripper.max_opening_m)
    return GraspPose(T_world_tcp=T, opening_m=opening, yaw_rad=yaw, surface_world=surface, uv=uv)


def locate(grasp: GraspPx, frame: RGBDFrame, gripper: GripperGeometry, p: LocateSettings, table_z: float,
           work_size: int, opening_m: float | None = None) -> GraspPose:
    """Detector output -> TCP pose.

    Args:
        grasp: a found grasp; its work-frame pixel ``(u_work, v_work)`` and ``angle_deg`` are used.
        frame: the RGB-D frame the detector looked at (its ``camera`` is the model used).
        gripper: gripper geometry (pad offset below the TCP, maximum opening).
        p: locate settings.
        table_z: z of the table top, metres.
        work_size: side of the detector's work image, pixels.
        opening_m: jaw opening to use (default the gripper's maximum).

    Raises:
        InputError: the grasp was not found or lies outside the image.
    """
    if not grasp.found or grasp.u_work is None or grasp.v_work is None or grasp.angle_deg is None:
        raise InputError("cannot locate a grasp that was not found")
    work = WorkFrame(frame.camera.width, frame.camera.height, work_size)
    # The section-centred point (same box, moved along the closing axis onto the section) when the
    # detector gives one: symmetric jaws then meet the section in the middle of their travel.
    centre = (grasp.u_section_work, grasp.v_section_work) if grasp.u_section_work is not None else (grasp.u_work, grasp.v_work)
    uv = work.to_input(np.array(centre))
    return locate_uv(uv, grasp.angle_deg, frame, gripper, p, table_z, opening_m)
