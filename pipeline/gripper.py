"""Gripper geometry from the robot description, and the detector box (A, B) it implies.

The paper asks the user for the box size A x B in pixels; here it is computed from the gripper's
geometry (read from the URDF's collision boxes with yourdfpy) and the camera's scale at the table,
unless ``robot.detector_box = config`` keeps ``detector.A`` / ``detector.B`` as given.

Frames: the geometry is measured in the TCP frame (z out of the hand towards the fingertips,
fingers closing along y). Each finger's *pad* is its collision box that reaches furthest along
the TCP's z (the rubber tip of the Panda's finger).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .camera import PinholeCamera
from .description import Description
from .errors import ConfigError
from .frames import WorkFrame, invert_T, transform_points
from .settings import DetectorSettings, Settings, validate_settings


@dataclass(frozen=True)
class GripperGeometry:
    """A parallel gripper's size, metres, measured in the TCP frame.

    Attributes:
        max_opening_m: gap between the pads' inner faces with both fingers at their upper limit.
        finger_width_m: pad size across the closing axis (TCP x).
        tip_thickness_m: pad size along the closing axis (TCP y).
        pad_length_m: pad size along the approach axis (TCP z).
        pad_below_tcp_m: how far past the TCP (along TCP z) the pads end.
        finger_travel_m: (2,) upper limit of each finger joint, metres.
        finger_reach_m: from the hand's lowest collision point to the pad ends, along TCP z: the
            deepest an object's top can reach between the fingers before it touches the hand.
    """

    max_opening_m: float
    finger_width_m: float
    tip_thickness_m: float
    pad_length_m: float
    pad_below_tcp_m: float
    finger_travel_m: tuple[float, float]
    finger_reach_m: float

    def finger_positions(self, opening_m: float) -> tuple[float, float]:
        """Finger joint targets (m) that give a pad gap of ``opening_m`` (clipped to the travel)."""
        slack = (self.max_opening_m - float(opening_m)) / 2.0
        return tuple(float(np.clip(t - slack, 0.0, t)) for t in self.finger_travel_m)  # type: ignore[return-value]

    def opening_from(self, finger_q: np.ndarray) -> np.ndarray:
        """Pad gap (m) from finger joint positions ``(..., 2)`` m: the inverse of :meth:`finger_positions`."""
        slack = np.asarray(self.finger_travel_m) - np.asarray(finger_q, dtype=float)
        return self.max_opening_m - slack.sum(axis=-1)


def _pad_box(desc: Description, finger_joint: str) -> tuple[np.ndarray, np.ndarray]:
    """The finger's pad: (8, 3) corners in the TCP frame at the current yourdfpy cfg, and its (3,) size."""
    urdf = desc.urdf
    spec = desc.spec
    link = urdf.joint_map[finger_joint].child
    T_tcp_finger = invert_T(urdf.get_transform(spec.tcp_link, spec.hand_link)) @ urdf.get_transform(link, spec.hand_link)
    best = None
    for c in urdf.link_map[link].collisions:
        if c.geometry is None or c.geometry.box is None:
            continue
        size = np.asarray(c.geometry.box.size, dtype=float)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        origin = np.eye(4) if c.origin is None else np.asarray(c.origin)
        corners = transform_points(T_tcp_finger @ origin, signs * size / 2.0)
        if best is None or corners[:, 2].max() > best[0][:, 2].max():
            best = (corners, size)
    if best is None:
        raise ConfigError(f"robot {spec.name}: finger link {link!r} has no collision box for a pad")
    return best


def _hand_bottom_tcp_z(desc: Description) -> float:
    """TCP-frame z of the hand link's collision geometry nearest the fingertips (largest z), metres."""
    import trimesh

    spec = desc.spec
    urdf = desc.urdf
    T_tcp_hand = invert_T(urdf.get_transform(spec.tcp_link, spec.hand_link))
    best = -math.inf
    for c in urdf.link_map[spec.hand_link].collisions:
        g = c.geometry
        origin = np.eye(4) if c.origin is None else np.asarray(c.origin)
        if g is not None and g.mesh is not None:
            mesh = trimesh.load(g.mesh.filename, force="mesh")
            scale = 1.0 if g.mesh.scale is None else np.asarray(g.mesh.scale, dtype=float)
            pts = np.asarray(mesh.vertices) * scale
        elif g is not None and g.box is not None:
            size = np.asarray(g.box.size, dtype=float)
            pts = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size / 2.0
        else:
            continue
        best = max(best, float(transform_points(T_tcp_hand @ origin, pts)[:, 2].max()))
    if not math.isfinite(best):
        raise ConfigError(f"robot {spec.name}: hand link {spec.hand_link!r} has no collision mesh or box")
    return best


def gripper_geometry(desc: Description) -> GripperGeometry:
    """Measure the gripper from the URDF (yourdfpy collision geometry).

    Raises:
        ConfigError: a finger without a collision box, or pads that do not face each other.
    """
    spec = desc.spec
    travel = tuple(desc.joint_limits(j)[1] for j in spec.finger_joints)
    urdf = desc.urdf
    # Both fingers at their upper limit (a <mimic> finger follows its leader inside yourdfpy).
    open_cfg = dict(zip(spec.finger_joints, travel))
    urdf.update_cfg({j: open_cfg.get(j, 0.0) for j in urdf.actuated_joint_names})
    pads = [_pad_box(desc, j) for j in spec.finger_joints]
    (c0, s0), (c1, s1) = pads
    # Inner faces along the closing axis (TCP y): the pad with the larger y is on the +y side.
    hi, lo = (c0, c1) if c0[:, 1].mean() > c1[:, 1].mean() else (c1, c0)
    opening = float(hi[:, 1].min() - lo[:, 1].max())
    if opening <= 0.0:
        raise ConfigError(f"robot {spec.name}: finger pads do not leave a gap at full opening")
    desc.urdf.update_cfg({j: 0.0 for j in desc.urdf.actuated_joint_names})
    pad_below = float(max(c0[:, 2].max(), c1[:, 2].max()))
    return GripperGeometry(
        max_opening_m=opening,
        finger_width_m=float(s0[0]),
        tip_thickness_m=float(s0[1]),
        pad_length_m=float(s0[2]),
        pad_below_tcp_m=pad_below,
        finger_travel_m=(float(travel[0]), float(travel[1])),
        finger_reach_m=pad_below - _hand_bottom_tcp_z(desc),
    )


def work_pixel_size_m(camera: PinholeCamera, work_size: int, table_z: float) -> float:
    """Size of one detector work-frame pixel on the table plane at the image centre, metres."""
    centre = np.array([(camera.width - 1) / 2.0, (camera.height - 1) / 2.0])
    p_table = camera.pixel_to_plane(centre, table_z)
    distance = float(transform_points(camera.T_cam_world, p_table)[2])
    return camera.metres_per_pixel(distance) * WorkFrame(camera.width, camera.height, work_size).scale


def grasp_openings_m(gripper: GripperGeometry, settings: Settings) -> tuple[float, ...]:
    """The jaw openings a grasp may approach with, in the order tried: ``robot.grasp_openings_m``,
    each clipped to the gripper's maximum, duplicates dropped."""
    out: list[float] = []
    for wanted in settings.robot.grasp_openings_m:
        o = min(float(wanted), gripper.max_opening_m)
        if not any(math.isclose(o, x, abs_tol=1e-6) for x in out):
            out.append(o)
    return tuple(out)


def _to_px(length_m: float, m_per_px: float) -> int:
    """A length in metres as whole work pixels, rounded half up, at least 1."""
    return max(1, math.floor(length_m / m_per_px + 0.5))


def _box_px(gripper: GripperGeometry, opening_m: float, m_per_px: float) -> tuple[int, int]:
    return _to_px(opening_m + 2.0 * gripper.tip_thickness_m, m_per_px), _to_px(gripper.finger_width_m, m_per_px)


def derive_box_px(gripper: GripperGeometry, camera: PinholeCamera, work_size: int, table_z: float,
                  opening_m: float | None = None) -> tuple[int, int]:
    """The detector's A and B, work-frame pixels, from the gripper and the camera's scale at the table.

    A (rows along the closing axis) = the opening (default: the maximum) plus both tips'
    thickness; B (columns) = the finger width. Each is rounded to the nearest pixel, at least 1.
    """
    opening = gripper.max_opening_m if opening_m is None else opening_m
    return _box_px(gripper, opening, work_pixel_size_m(camera, work_size, table_z))


def detector_settings(settings: Settings, gripper: GripperGeometry, camera: PinholeCamera,
                      opening_m: float | None = None) -> DetectorSettings:
    """The detector settings the pipeline runs with: ``detector`` with A and B derived or as configured.

    ``robot.detector_box = derived`` replaces ``detector.A`` / ``detector.B`` by :func:`derive_box_px`
    and ``detector.pg_pct`` / ``detector.pmin_pct`` by the tips' and the thinnest section's
    (``robot.min_section_m``) real shares of the box's opening + 2 tips, and ``detector.stride`` by
    ``robot.box_stride_m`` in work pixels, and step 10's measure by ``robot.inclination``;
    ``config`` keeps them (explicit override). ``opening_m``: the approach opening the box is
    made for (default: the first of ``robot.grasp_openings_m``).

    Raises:
        ConfigError: the derived box does not fit the detector's constraints.
    """
    p = settings.detector
    if settings.robot.detector_box == "config":
        return p
    opening = grasp_openings_m(gripper, settings)[0] if opening_m is None else min(float(opening_m), gripper.max_opening_m)
    m_per_px = work_pixel_size_m(camera, p.work_size, settings.scene.table_height_m)
    A, B = _box_px(gripper, opening, m_per_px)
    data = settings.model_dump()
    # With A measured from the gripper, the shares of A the paper sets by hand are measured too:
    # Pg (Eq. 6) is each tip's share, Pmin (Eq. 4) the thinnest graspable section's share.
    box_m = opening + 2.0 * gripper.tip_thickness_m
    pg_pct = 100.0 * gripper.tip_thickness_m / box_m
    pmin_pct = 100.0 * settings.robot.min_section_m / box_m
    stride = _to_px(settings.robot.box_stride_m, m_per_px)
    data["detector"].update(A=A, B=B, pg_pct=round(pg_pct, 3), pmin_pct=round(pmin_pct, 3), stride=stride,
                            inclination=settings.robot.inclination)
    try:
        return validate_settings(data).detector
    except ConfigError as exc:
        raise ConfigError(f"derived detector box A={A}, B={B}: {exc}") from None
