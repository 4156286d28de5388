"""Locate: a pixel grasp (detector output) + an RGB-D frame + the gripper -> a TCP pose in the world.

Chain of frames: detector work pixel ``(u_work, v_work)`` -> mask pixel ``(u, v)``
(:class:`~pipeline.frames.WorkFrame`) -> world point -> TCP pose. The mask pixel is in the camera's
pixel frame; with the cell's depth mask (:mod:`pipeline.perception.segmentation`, flattened onto the table
plane) it maps to the world by ``camera.pixel_to_plane(uv, table_z)``, exactly, at any object
height; with the paper's gray image it is deprojected with the depth under it.

The TCP pose of a top-down grasp: TCP z points down (``-z`` world); TCP x lies along the object
section held between the jaws (the paper's Ang, ``angle_deg``), so the jaws close along TCP y, the
perpendicular. ``yaw_rad`` is the world angle of TCP x from world x, CCW seen from above, folded into
``(-pi/2, pi/2]`` because the two jaws are alike.

Grasp height. The object's height under the grasp is the highest point of the mask's height map
between the jaws (a grid over the opening x the finger width). The pads (length ``L``, ending
``gripper.pad_below_tcp_m`` below the TCP) are centred at ``locate.pad_centre_fraction`` of that
height, then kept: their ends at least ``min_grip_depth_m`` below the top, the hand (``finger_reach_m``
above the pad ends) at least ``hand_clearance_m`` above the top, and the pad ends at least
``table_clearance_m`` above the table, in rising priority.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..camera import RGBDFrame
from ..detector import GraspPx
from ..errors import InputError
from ..frames import WorkFrame, image_direction, make_T, rot_z
from ..settings import LocateSettings
from .segmentation import SceneMask

R_WORLD_TCP_DOWN = np.diag([1.0, -1.0, -1.0])
"""TCP orientation of a top-down grasp at yaw 0: TCP x = world x, TCP z = world -z."""

DIRECTION_STEP_PX = 10.0
"""Pixel length of the image segment mapped to the world to find the section's direction."""


class Jaws(Protocol):
    """The gripper sizes locate needs, metres (:class:`pipeline.robot.gripper.GripperGeometry` has them).

    A protocol rather than an import keeps perception below the robot in the import graph.
    """

    @property
    def max_opening_m(self) -> float: ...
    @property
    def finger_width_m(self) -> float: ...
    @property
    def pad_length_m(self) -> float: ...
    @property
    def pad_below_tcp_m(self) -> float: ...
    @property
    def finger_reach_m(self) -> float: ...
    def pad_below_at(self, opening_m: float) -> float: ...
    def gap_centre_offset_m(self, opening_m: float) -> float: ...


@dataclass(frozen=True)
class GraspPose:
    """A grasp in the world: where the TCP goes and how wide the jaws open.

    Attributes:
        T_world_tcp: (4, 4) TCP pose at the grasp, metres.
        opening_m: pad gap to open to before descending, metres.
        yaw_rad: world angle of the section direction (TCP x), radians, in (-pi/2, pi/2].
        surface_world: (3,) the grasp centre on the object's top under it, world, metres.
        uv: (2,) grasp centre in mask (camera) pixels.
        object_height_m: the object's height under the grasp, above the table, metres.
        pad_end_height_m: where the pad ends go, above the table, metres.
    """

    T_world_tcp: np.ndarray
    opening_m: float
    yaw_rad: float
    surface_world: np.ndarray
    uv: np.ndarray
    object_height_m: float = 0.0
    pad_end_height_m: float = 0.0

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


def flipped(grasp: GraspPose, gripper: Jaws) -> GraspPose:
    """The same grasp with the hand turned half a turn about the vertical: the jaws swap sides,
    the middle of the gap stays where it was (a jaw gripper's TCP moves to the other side of it),
    ``yaw_rad`` half a turn on (unfolded). For an arm whose last joint cannot turn the hand to one
    of the two."""
    T = grasp.T_world_tcp
    offset = gripper.gap_centre_offset_m(grasp.opening_m)
    R = T[:3, :3] @ np.diag([-1.0, -1.0, 1.0])  # half a turn about TCP z
    p = T[:3, 3] + 2.0 * offset * T[:3, 1]
    return dataclasses.replace(grasp, T_world_tcp=make_T(R, p), yaw_rad=grasp.yaw_rad + math.pi)


def fold_yaw(yaw_rad: float) -> float:
    """Fold a yaw into (-pi/2, pi/2] (a parallel gripper is symmetric under a half turn)."""
    y = math.remainder(yaw_rad, math.pi)
    return math.pi / 2 if math.isclose(y, -math.pi / 2, abs_tol=1e-12) else y


def surface_depth_m(depth_m: np.ndarray, uv: np.ndarray, half_window_px: int) -> float:
    """Smallest valid depth (nearest surface) within ``half_window_px`` of pixel ``uv``, metres
    (InputError when the pixel is outside the image or no depth there is valid)."""
    h, w = depth_m.shape
    u, v = (int(round(float(c))) for c in uv)
    if not (0 <= u < w and 0 <= v < h):
        raise InputError(f"grasp pixel ({uv[0]:.1f}, {uv[1]:.1f}) lies outside the {w} x {h} image")
    r = half_window_px
    patch = depth_m[max(0, v - r) : v + r + 1, max(0, u - r) : u + r + 1]
    if not np.isfinite(patch).any():
        raise InputError(f"no valid depth within {r} px of the grasp pixel ({uv[0]:.1f}, {uv[1]:.1f})")
    return float(np.nanmin(patch))


def pad_end_height_m(object_height_m: float, gripper: Jaws, p: LocateSettings) -> float:
    """Height of the pad ends above the table for an object ``object_height_m`` tall (module notes)."""
    h = float(object_height_m)
    z = p.pad_centre_fraction * h - gripper.pad_length_m / 2.0
    z = max(z, h + p.hand_clearance_m - gripper.finger_reach_m)
    z = min(z, h - p.min_grip_depth_m)
    return max(z, p.table_clearance_m)


def _jaw_samples(
    scene: SceneMask,
    camera,
    centre_xy: np.ndarray,
    yaw_rad: float,
    opening_m: float,
    finger_width_m: float,
    step_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """A grid over the jaws' footprint (opening x finger width) at the grasp: (N,) signed offsets
    along the closing axis, metres, and (N, 2) the mask pixels of the grid points."""
    closing = np.array([-math.sin(yaw_rad), math.cos(yaw_rad)])
    section = np.array([math.cos(yaw_rad), math.sin(yaw_rad)])
    a = np.arange(-opening_m / 2.0, opening_m / 2.0 + 1e-12, step_m)
    b = np.arange(-finger_width_m / 2.0, finger_width_m / 2.0 + 1e-12, step_m)
    aa, bb = np.meshgrid(a, b)
    xy = centre_xy + aa.reshape(-1, 1) * closing + bb.reshape(-1, 1) * section
    pts = np.column_stack([xy, np.full(len(xy), scene.table_z)])
    return aa.ravel(), camera.project(pts)


def height_between_jaws(
    scene: SceneMask,
    camera,
    centre_xy: np.ndarray,
    yaw_rad: float,
    opening_m: float,
    finger_width_m: float,
    step_m: float,
) -> float:
    """Highest object point (m above the table) over the jaws' footprint: opening x finger width at the grasp."""
    _, uv = _jaw_samples(scene, camera, centre_xy, yaw_rad, opening_m, finger_width_m, step_m)
    return float(scene.height_at(uv).max())


def preshaped_jaws(
    scene: SceneMask,
    camera,
    centre_xy: np.ndarray,
    yaw_rad: float,
    opening_m: float,
    finger_width_m: float,
    step_m: float,
    clearance_m: float,
) -> tuple[float, float]:
    """The jaws to descend with: (shift of the grasp centre along the closing axis, pad gap), metres.

    The object's footprint under the jaws (within ``opening_m`` x the finger width, sampled every
    ``step_m``) spans ``[lo, hi]`` along the closing axis from ``centre_xy``; the jaws are centred
    on it and open to its width plus ``clearance_m`` and half a sample on each side, never beyond
    the approach opening's own span ``[-opening_m / 2, opening_m / 2]`` (the free space the
    detector checked). No object under the jaws: no shift, ``opening_m``.

    The jaws then close a few millimetres instead of from the approach opening, and both pads meet
    the object together: the close is the dearest phase of a cycle (pads, object pieces and table
    contacts all solved at full effort), and a pad arriving early pushes the object across.
    """
    a, uv = _jaw_samples(scene, camera, centre_xy, yaw_rad, opening_m, finger_width_m, step_m)
    on_object = scene.mask_at(uv) > 0
    if not on_object.any():
        return 0.0, opening_m
    margin = step_m / 2.0 + clearance_m
    half_span = opening_m / 2.0
    lo = max(float(a[on_object].min()) - margin, -half_span)
    hi = min(float(a[on_object].max()) + margin, half_span)
    return (lo + hi) / 2.0, hi - lo


def locate_uv(
    uv: np.ndarray,
    angle_deg: float,
    frame: RGBDFrame,
    scene: SceneMask,
    gripper: Jaws,
    p: LocateSettings,
    opening_m: float | None = None,
    flattened: bool = True,
) -> GraspPose:
    """A mask-pixel grasp ``(u, v)``, ``angle_deg`` -> :class:`GraspPose` (see the module docstring).

    ``flattened``: ``uv`` is a pixel of the flattened depth mask (True) or of the camera image (False).
    """
    cam = frame.camera
    uv = np.asarray(uv, dtype=float)
    table_z = scene.table_z
    if flattened:
        h, w = scene.mask.shape
        if not (-0.5 <= uv[0] < w - 0.5 and -0.5 <= uv[1] < h - 0.5):
            raise InputError(f"grasp pixel ({uv[0]:.1f}, {uv[1]:.1f}) lies outside the {w} x {h} image")
        seen = cam.pixel_to_plane(uv, table_z)  # the mask is drawn at the table plane
    else:
        seen = cam.deproject(uv, surface_depth_m(frame.depth_m, uv, p.depth_window_px))
    # The section's direction: a short image step along Ang, taken to the world at the same height.
    tip = cam.pixel_to_plane(uv + DIRECTION_STEP_PX * image_direction(angle_deg), float(seen[2]))
    yaw = fold_yaw(math.atan2(tip[1] - seen[1], tip[0] - seen[0]))
    foot = np.array([seen[0], seen[1], table_z])
    opening = gripper.max_opening_m if opening_m is None else min(float(opening_m), gripper.max_opening_m)
    closing = np.array([-math.sin(yaw), math.cos(yaw)])
    if p.preshape_clearance_m is not None:
        shift, opening = preshaped_jaws(
            scene, cam, foot[:2], yaw, opening, gripper.finger_width_m, p.height_sample_m, p.preshape_clearance_m
        )
        foot[:2] += shift * closing
    height = height_between_jaws(scene, cam, foot[:2], yaw, opening, gripper.finger_width_m, p.height_sample_m)
    pad_end = pad_end_height_m(height, gripper, p)
    R = rot_z(yaw) @ R_WORLD_TCP_DOWN
    tcp_xy = foot[:2] - gripper.gap_centre_offset_m(opening) * R[:2, 1]  # a jaw: the gap's middle moves as it opens
    T = make_T(R, [tcp_xy[0], tcp_xy[1], table_z + pad_end + gripper.pad_below_at(opening)])
    surface = np.array([foot[0], foot[1], table_z + height])
    return GraspPose(
        T_world_tcp=T,
        opening_m=opening,
        yaw_rad=yaw,
        surface_world=surface,
        uv=uv,
        object_height_m=height,
        pad_end_height_m=pad_end,
    )


def locate(
    grasp: GraspPx,
    frame: RGBDFrame,
    scene: SceneMask,
    *,
    gripper: Jaws,
    p: LocateSettings,
    work_size: int,
    opening_m: float | None = None,
    flattened: bool = True,
) -> GraspPose:
    """Detector output -> TCP pose.

    Args:
        grasp: a found grasp; its section-centred work pixel (else its box centre) and ``angle_deg``.
        frame: the RGB-D frame the detector looked at (its ``camera`` is the model used).
        scene: the segmented frame (flattened mask and height map).
        gripper: gripper geometry (pads, reach, maximum opening).
        p: locate settings.
        work_size: side of the detector's work image, pixels.
        opening_m: jaw opening to use (default the gripper's maximum).
        flattened: the detector ran on the flattened depth mask (True) or on the camera image (False).

    Raises:
        InputError: the grasp was not found or lies outside the image.
    """
    if not grasp.found or grasp.u_work is None or grasp.v_work is None or grasp.angle_deg is None:
        raise InputError("cannot locate a grasp that was not found")
    work = WorkFrame(frame.camera.width, frame.camera.height, work_size)
    # The section-centred point (same box, moved along the closing axis onto the section) when the
    # detector gives one: symmetric jaws then meet the section in the middle of their travel.
    centre = (
        (grasp.u_section_work, grasp.v_section_work)
        if grasp.u_section_work is not None
        else (grasp.u_work, grasp.v_work)
    )
    uv = work.to_input(np.array(centre))
    return locate_uv(uv, grasp.angle_deg, frame, scene, gripper, p, opening_m, flattened)
