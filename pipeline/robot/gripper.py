"""Gripper geometry from the robot description (the URDF's collision geometry, read with yourdfpy).

The detector box (A, B) this geometry implies is derived in :mod:`pipeline.task.detector_box`.

Frames: the geometry is measured in the TCP frame (z out of the hand towards the fingertips,
fingers closing along y). Each finger's *pad* is its collision box that reaches furthest along
the TCP's z (the rubber tip of the Panda's finger).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError
from ..frames import invert_T, transform_points
from .jaw_gripper import PAD_NAME, jaw_model
from .spec import JawGripperSpec, RobotSpec

if TYPE_CHECKING:  # the measurement reads a yourdfpy model; a cached description needs none
    import yourdfpy

    from .description import Description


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
        hand_half_size_m: (2,) half extent of the hand's collision geometry along TCP x and y
            (its footprint seen along the approach axis).
        jaw_table: a jaw gripper's (angles rad, gaps m), gaps ascending; None: two fingers.
        effort_per_n: joint effort per newton at a pad (a jaw: its lever, m; fingers: 1).
        tcp_opening_m: a jaw's gap whose middle is the TCP (fingers: unused).
        jaw_pad_below_m: a jaw's pad depth per gap of ``jaw_table`` (see :meth:`pad_below_at`).
    """

    max_opening_m: float
    finger_width_m: float
    tip_thickness_m: float
    pad_length_m: float
    pad_below_tcp_m: float
    finger_travel_m: tuple[float, ...]
    finger_reach_m: float
    hand_half_size_m: tuple[float, float] = (0.0, 0.0)
    jaw_table: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    effort_per_n: float = 1.0
    tcp_opening_m: float = 0.0
    jaw_pad_below_m: tuple[float, ...] | None = None

    def to_json(self) -> dict[str, Any]:
        """The geometry as JSON values (floats exact: JSON keeps a float's shortest repr)."""

        def plain(v: Any) -> Any:
            if isinstance(v, (tuple, list, np.ndarray)):
                return [plain(x) for x in v]
            return None if v is None else float(v)

        return {k: plain(v) for k, v in asdict(self).items()}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> GripperGeometry:
        """The inverse of :meth:`to_json`; every sequence becomes a tuple of floats."""

        def floats(v: Any) -> Any:
            return None if v is None else tuple(float(x) for x in v)

        table = d.get("jaw_table")
        return cls(
            **{k: float(v) for k, v in d.items() if k in _SCALARS},
            finger_travel_m=floats(d["finger_travel_m"]),
            hand_half_size_m=floats(d["hand_half_size_m"]),
            jaw_table=None if table is None else (floats(table[0]), floats(table[1])),
            jaw_pad_below_m=floats(d.get("jaw_pad_below_m")),
        )

    @property
    def n_joints(self) -> int:
        """The gripper's moving joints: 2 fingers, or 1 jaw."""
        return 1 if self.jaw_table is not None else 2

    @property
    def is_jaw(self) -> bool:
        """One moving jaw against a fixed one (:mod:`pipeline.robot.jaw_gripper`)."""
        return self.jaw_table is not None

    def finger_positions(self, opening_m: float) -> tuple[float, ...]:
        """Finger joint targets (m; a jaw: rad) that give a pad gap of ``opening_m`` (clipped to the travel)."""
        if self.jaw_table is not None:
            angles, gaps = self.jaw_table
            return (float(np.interp(float(opening_m), gaps, angles)),)
        slack = (self.max_opening_m - float(opening_m)) / 2.0
        return tuple(float(np.clip(t - slack, 0.0, t)) for t in self.finger_travel_m)

    def opening_from(self, finger_q: np.ndarray) -> np.ndarray:
        """Pad gap (m) from finger joint positions ``(..., n_joints)``: the inverse of :meth:`finger_positions`."""
        q = np.asarray(finger_q, dtype=float)
        if self.jaw_table is not None:
            angles, gaps = self.jaw_table
            order = np.argsort(angles)
            return np.interp(q[..., 0], np.asarray(angles)[order], np.asarray(gaps)[order])
        slack = np.asarray(self.finger_travel_m) - q
        return self.max_opening_m - slack.sum(axis=-1)

    def pad_below_at(self, opening_m: float) -> float:
        """How far past the TCP (along TCP z) the pads reach when they descend opened to
        ``opening_m`` and then close, m. Two fingers: :attr:`pad_below_tcp_m`. A jaw: the moving
        pad's lowest point over the gaps it passes through from ``opening_m`` shut (its arc), and
        the fixed pad's end; at most :attr:`pad_below_tcp_m` (the whole range)."""
        if self.jaw_table is None or self.jaw_pad_below_m is None:
            return self.pad_below_tcp_m
        return float(np.interp(float(opening_m), self.jaw_table[1], self.jaw_pad_below_m))

    def gap_centre_offset_m(self, opening_m: float) -> float:
        """Where the middle of a gap of ``opening_m`` lies along TCP y: a jaw's fixed pad stays put,
        so the middle moves by half the change from the opening the TCP was set at; a parallel
        gripper's stays at the TCP. Metres."""
        return (float(opening_m) - self.tcp_opening_m) / 2.0 if self.is_jaw else 0.0


_SCALARS = (
    "max_opening_m",
    "finger_width_m",
    "tip_thickness_m",
    "pad_length_m",
    "pad_below_tcp_m",
    "finger_reach_m",
    "effort_per_n",
    "tcp_opening_m",
)


def _pad_box(spec: RobotSpec, urdf: yourdfpy.URDF, finger_joint: str) -> tuple[np.ndarray, np.ndarray]:
    """The finger's pad: (8, 3) corners in the TCP frame at the current yourdfpy cfg, and its (3,) size."""
    link = urdf.joint_map[finger_joint].child
    T_tcp_finger = invert_T(urdf.get_transform(spec.tcp_link, spec.hand_link)) @ urdf.get_transform(
        link, spec.hand_link
    )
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


def _hand_points_tcp(spec: RobotSpec, urdf: yourdfpy.URDF) -> np.ndarray:
    """(N, 3) points of the hand link's collision geometry (mesh vertices, box corners), TCP frame, m."""
    import trimesh

    T_tcp_hand = invert_T(urdf.get_transform(spec.tcp_link, spec.hand_link))
    out = []
    for c in urdf.link_map[spec.hand_link].collisions:
        g = c.geometry
        if c.name == PAD_NAME:  # a jaw gripper's fixed pad: a finger, not the hand
            continue
        origin = np.eye(4) if c.origin is None else np.asarray(c.origin)
        if g is not None and g.mesh is not None:
            mesh = trimesh.load(g.mesh.filename, force="mesh")
            assert isinstance(mesh, trimesh.Trimesh)
            scale = 1.0 if g.mesh.scale is None else np.asarray(g.mesh.scale, dtype=float)
            pts = np.asarray(mesh.vertices) * scale
        elif g is not None and g.box is not None:
            size = np.asarray(g.box.size, dtype=float)
            pts = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size / 2.0
        else:
            continue
        out.append(transform_points(T_tcp_hand @ origin, pts))
    if not out:
        raise ConfigError(f"robot {spec.name}: hand link {spec.hand_link!r} has no collision mesh or box")
    return np.vstack(out)


TCP_CENTRE_TOLERANCE_M = 0.002
"""How far off the middle between the open pads, along the closing axis, a TCP may lie."""


def _check_tcp(robot: str, tcp_link: str, hi: np.ndarray, lo: np.ndarray, pad_below: float, pad_length: float) -> None:
    """ConfigError unless the TCP lies between the open pads: midway along the closing axis, across
    the pads' width, and along their length (the pads' (8, 3) corners ``hi``, ``lo`` in the TCP frame)."""
    mid_y = (hi[:, 1].min() + lo[:, 1].max()) / 2.0
    x_lo, x_hi = max(hi[:, 0].min(), lo[:, 0].min()), min(hi[:, 0].max(), lo[:, 0].max())
    where = None
    if not 0.0 <= pad_below <= pad_length:
        ahead = pad_below - pad_length if pad_below > pad_length else -pad_below
        where = f"{1e3 * ahead:.0f} mm {'behind' if pad_below > pad_length else 'past'} the pads along the approach"
    elif abs(mid_y) > TCP_CENTRE_TOLERANCE_M:
        where = f"{1e3 * abs(mid_y):.1f} mm off the middle between the pads"
    elif not x_lo <= 0.0 <= x_hi:
        where = "beside the pads, across their width"
    if where is not None:
        raise ConfigError(f"robot {robot}: the TCP ({tcp_link}) is off the fingers: {where}")


def gripper_geometry(desc: Description) -> GripperGeometry:
    """The gripper's geometry, measured when the description was loaded (:func:`measure`)."""
    return desc.gripper


def measure(spec: RobotSpec, urdf: yourdfpy.URDF) -> GripperGeometry:
    """Measure the gripper from the composed URDF's collision geometry (a yourdfpy model).

    Raises:
        ConfigError: a finger without a collision box, or pads that do not face each other.
    """
    if isinstance(spec.gripper, JawGripperSpec):
        return _jaw_geometry(spec, urdf, spec.gripper)
    return _finger_geometry(spec, urdf)


def _finger_geometry(spec: RobotSpec, urdf: yourdfpy.URDF) -> GripperGeometry:
    travel = tuple(float(urdf.joint_map[j].limit.upper) for j in spec.finger_joints)
    # Both fingers at their upper limit (a <mimic> finger follows its leader inside yourdfpy).
    open_cfg = dict(zip(spec.finger_joints, travel, strict=False))
    urdf.update_cfg({j: open_cfg.get(j, 0.0) for j in urdf.actuated_joint_names})
    pads = [_pad_box(spec, urdf, j) for j in spec.finger_joints]
    (c0, s0), (c1, s1) = pads
    # Inner faces along the closing axis (TCP y): the pad with the larger y is on the +y side.
    hi, lo = (c0, c1) if c0[:, 1].mean() > c1[:, 1].mean() else (c1, c0)
    opening = float(hi[:, 1].min() - lo[:, 1].max())
    if opening <= 0.0:
        raise ConfigError(
            f"robot {spec.name}: the gripper cannot open: its pads leave no gap with the finger joints at their "
            f"upper limits ({', '.join(f'{t:g}' for t in travel)} m)"
        )
    urdf.update_cfg({j: 0.0 for j in urdf.actuated_joint_names})
    pad_below = float(max(c0[:, 2].max(), c1[:, 2].max()))
    _check_tcp(spec.name, spec.tcp_link, hi, lo, pad_below, float(s0[2]))
    hand = _hand_points_tcp(spec, urdf)
    return GripperGeometry(
        max_opening_m=opening,
        finger_width_m=float(s0[0]),
        tip_thickness_m=float(s0[1]),
        pad_length_m=float(s0[2]),
        pad_below_tcp_m=pad_below,
        finger_travel_m=(float(travel[0]), float(travel[1])),
        finger_reach_m=pad_below - float(hand[:, 2].max()),
        hand_half_size_m=(float(np.abs(hand[:, 0]).max()), float(np.abs(hand[:, 1]).max())),
    )


def _jaw_geometry(spec: RobotSpec, urdf: yourdfpy.URDF, g: JawGripperSpec) -> GripperGeometry:
    """A jaw gripper's geometry from its pads (:class:`~pipeline.robot.jaw_gripper.JawModel`)."""
    joint = urdf.joint_map[g.jaw_joint]
    model = jaw_model(g, np.asarray(joint.origin), np.asarray(joint.axis), joint.limit.lower, joint.limit.upper)
    try:
        angles, gaps = model.table()
    except ValueError as exc:
        raise ConfigError(f"robot {spec.name}: the gripper cannot open: {exc}") from None
    if gaps[-1] < g.approach_opening_m:
        raise ConfigError(
            f"robot {spec.name}: gripper.approach_opening_m {g.approach_opening_m:g} m is more than the jaw opens "
            f"with its pads near parallel ({gaps[-1]:.3f} m)"
        )
    T_tcp_hand = invert_T(model.T_hand_tcp(g.approach_opening_m))
    pad = np.asarray(g.fixed_pad.size_m, dtype=float)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    fixed = transform_points(T_tcp_hand @ model.T_hand_fixed, signs * pad / 2.0)
    moving_corners = signs * np.asarray(g.moving_pad.size_m) / 2
    moving = transform_points(T_tcp_hand @ model.T_hand_moving(angles[-1]), moving_corners)
    # The moving pad swings on an arc as it closes: its lowest point over the whole usable range
    # sets how high the pads go above the table (else it digs in and stalls the close).
    lowest = [float(transform_points(T_tcp_hand @ model.T_hand_moving(a), moving_corners)[:, 2].max()) for a in angles]
    depth = np.maximum.accumulate(np.maximum(np.asarray(lowest), float(fixed[:, 2].max())))  # gaps ascending
    pad_below = float(depth[-1])
    hand = _hand_points_tcp(spec, urdf)
    pts = np.vstack([hand, fixed, moving])
    return GripperGeometry(
        max_opening_m=float(gaps[-1]),
        finger_width_m=float(pad[0]),
        tip_thickness_m=float(pad[1]),
        pad_length_m=float(pad[2]),
        pad_below_tcp_m=pad_below,
        finger_travel_m=(float(angles[-1]),),
        finger_reach_m=pad_below - float(hand[:, 2].max()),
        hand_half_size_m=(float(np.abs(pts[:, 0]).max()), float(np.abs(pts[:, 1]).max())),
        jaw_table=(angles, gaps),
        effort_per_n=model.lever_m(),
        tcp_opening_m=g.approach_opening_m,
        jaw_pad_below_m=tuple(float(d) for d in depth),
    )
