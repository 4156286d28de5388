"""``pickdemo robots init``'s search: the mount, the gripper's size, the cell and the home of a new arm.

:mod:`pipeline.robot.spec_init` reads the URDF's chain, flange and limits. Here, with the arm
loaded as the cell would load it (a provisional spec in a temporary folder):

1. **the mount** (:func:`~pipeline.robot.spec_init.mount_of`);
2. **the reach**: the band of distances from the base, along +x, where the TCP reaches top-down at
   every yaw at the grasp, pre-grasp and lift heights (the cell's IK, off the table). An arm that
   reaches less than :data:`SMALL_REACH_M` gets the small gripper (:data:`SMALL_GRIPPER`) and the
   low heights (:data:`LOW_HEIGHTS`, the SO-101's);
3. **the cell**: the default one when every check passes in it; else the camera over the band's
   middle, as high as the band is wide (within :data:`MIN_CAMERA_HEIGHT_M`), the object area the
   band, the place spot and the bin beside the view, the board and markers scaled to it (and, the
   board k times smaller, 1/k^2 times the board poses: calibrate's focal length, and with it the
   camera's distance, is pinned by the corners' spread);
4. **the home**: top-down TCP poses near the base, beside the view, at a few heights, each solved
   by IK; the first whose links keep clear of the table and the camera, stand out of a view
   :data:`VIEW_MARGIN` wider than the camera's, and from which every check passes;
5. **the marker grid**: the widest of :data:`MARKER_FRACTIONS` that calibrate's touch test reaches.
"""

from __future__ import annotations

import json
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..camera import rig_camera
from ..errors import ConfigError, InputError
from ..frames import make_T, rot_z
from ..perception.locate import R_WORLD_TCP_DOWN
from ..robot.home_search import LIMIT_MARGIN_RAD, VIEW_MARGIN, home_candidates, view_corners

SMALL_REACH_M = 0.45
"""An arm reaching top-down no farther than this gets the small gripper and the low heights, m."""
SMALL_GRIPPER = {
    "kind": "parallel",
    "stroke_m": 0.04,
    "finger_length_m": 0.035,
    "finger_width_m": 0.012,
    "finger_thickness_m": 0.005,
    "pad_length_m": 0.015,
    "body_size_m": [0.03, 0.06, 0.04],
    "body_mass_kg": 0.15,
    "finger_mass_kg": 0.01,
    "force_n": 10.0,
}
"""A 40 mm two-finger gripper for a small arm (the SO-101's jaw opens 37 mm)."""
LOW_HEIGHTS = {"motion.pregrasp_height_m": 0.04, "motion.lift_height_m": 0.05, "task.lift_min_m": 0.03}
"""The cycle's heights for a small arm (the SO-101's cell)."""
FEW_JOINTS_IK = {"robot.ik_max_iterations": 300, "robot.ik_tolerance_deg": 0.001}
"""The IK of an arm of fewer than six joints (the SO-101's): a top-down pose leaves it no spare
joint, and the damped steps converge more slowly than the default 100 iterations allow."""
MIN_CAMERA_HEIGHT_M = 0.4
"""Lowest camera written, above the table, m."""
BAND_MARGIN_M = 0.01
"""The object area kept this far inside the reach band at each end, m."""
NEAR_BASE_GAP_M = 0.03
"""The object area starts this far beyond the base's collision hulls and the gripper's half size, m."""
MARKER_FRACTIONS = (0.8, 0.6, 0.5, 0.4, 0.3)
"""calibration.marker_fov_fraction values tried, widest first."""
SHRINKS = (1.0, 0.8, 0.6)
"""Camera heights tried for a cell sized to the reach, as shares of the height that spans the band."""


@dataclass
class InitResult:
    name: str
    yaml_text: str
    notes: list[str] = field(default_factory=list)


def _cell_args(cell: dict[str, Any]) -> list[str]:
    return [f"{k}={json.dumps(v)}" for k, v in cell.items()]


class Probe:
    """The arm loaded from a provisional spec (absolute URDF path) in a temporary folder."""

    def __init__(self, arm, name: str, folder: Path, config: str | None, overrides: list[str]):
        self.arm, self.name, self.folder, self.config, self.overrides = arm, name, folder, config, overrides
        self.count = 0

    def load(self, home_deg, mount, gripper: dict, cell: dict):
        """(description, settings, kinematics kept clear of the cell) of one provisional spec."""
        from ..robot.clearance import keepout
        from ..robot.description import load_robot_description
        from ..robot.kinematics import Kinematics
        from ..robot.spec_init import spec_data
        from ..settings import load_settings

        data = spec_data(self.arm, self.name, list(home_deg), mount, gripper, cell)
        data["arm"]["urdf"] = str(self.arm.urdf_path)
        if self.arm.srdf_path is not None:
            data["arm"]["srdf"] = str(self.arm.srdf_path)
        self.count += 1
        path = self.folder / f"probe_{self.count}.yaml"
        path.write_text(yaml.safe_dump(data))
        settings = load_settings(self.config, [f"robot.description={path}", *self.overrides])
        try:
            desc = load_robot_description(path)
        except ConfigError as exc:
            raise InputError(f"robots init: the arm as found does not load: {exc}") from None
        kin = Kinematics(desc, settings.robot)
        kin.keep_clear(keepout(settings.scene, settings.robot))
        return desc, settings, kin


def _reaches(kin, settings, r: float, heights: list[float]) -> bool:
    from ..robot.fit import VIEW_YAWS_DEG

    for z in heights:
        for yaw in VIEW_YAWS_DEG:
            if not any(
                kin.reach(
                    make_T(rot_z(math.radians(yaw) + t) @ R_WORLD_TCP_DOWN, [r, 0.0, z]),
                    kin.home,
                    settings.robot,
                    from_seed=False,
                )
                is not None
                for t in (0.0, math.pi)
            ):
                return False
    return True


def reach_band(kin, settings, heights: list[float], longest_m: float, nearest_m: float) -> tuple[float, float] | None:
    """(nearest, farthest) distance from the base along +x, at least ``nearest_m``, where every
    height and yaw is reached by a configuration clear of the table and the camera, m."""
    step = max(0.02, longest_m / 40.0)
    radii = np.arange(nearest_m, longest_m + step, step)
    ok = [r for r in radii if _reaches(kin, settings, float(r), heights)]
    if not ok:
        return None
    lo, hi = float(min(ok)), float(max(ok))
    for _ in range(3):  # each end to a few millimetres
        step /= 2.0
        lo = lo - step if lo - step >= nearest_m and _reaches(kin, settings, lo - step, heights) else lo
        hi = hi + step if _reaches(kin, settings, hi + step, heights) else hi
    return lo, hi


def _base_radius(desc) -> float:
    """Farthest horizontal distance of the links fixed to the base from its axis, m."""
    from ..robot.link_shapes import ROOT

    shapes = desc.shapes
    pts = [p for c, p in zip(shapes.carriers, shapes.points, strict=True) if c == ROOT and len(p)]
    return float(max(np.hypot(p[:, 0], p[:, 1]).max() for p in pts)) if pts else 0.0


def custom_cell(settings, band: tuple[float, float], low: bool, small: bool, shrink: float = 1.0) -> dict[str, Any]:
    """The cell sized to the reach band (module notes), as dotted config keys; ``shrink`` < 1 lowers
    the camera (a smaller view) further."""
    from shapely.geometry import Polygon, box

    r_lo, r_hi = band
    table_z = settings.scene.table_height_m
    cam0 = rig_camera(settings.scene.camera)
    h0 = float(cam0.position_m[2]) - table_z
    v0 = view_corners(cam0, table_z)
    ex0 = float(np.ptp(v0[:, 0]))
    k = max(shrink * min(1.0, 1.1 * (r_hi - r_lo) / ex0), MIN_CAMERA_HEIGHT_M / h0)
    x_c = (r_lo + r_hi) / 2.0
    cell: dict[str, Any] = {"scene.camera.position_m": [round(x_c, 3), 0.0, round(table_z + k * h0, 3)]}
    cell["objects.reach_min_m"] = round(r_lo + BAND_MARGIN_M, 3)
    cell["objects.reach_max_m"] = round(r_hi - BAND_MARGIN_M, 3)
    if low:
        cell.update(LOW_HEIGHTS)
    if small:
        cell["robot.grasp_openings_m"] = [0.035]
        cell["objects.primitive_scale"] = 0.5
        cell["objects.primitive_height_max_m"] = 0.05
    camera = rig_camera(settings.scene.camera.model_copy(update={"position_m": tuple(cell["scene.camera.position_m"])}))
    view = Polygon(view_corners(camera, table_z)[:, :2]).buffer(0.02)
    cx, cy = settings.scene.table_center_xy_m
    table = box(
        cx - settings.scene.table_size_m[0] / 2,
        cy - settings.scene.table_size_m[1] / 2,
        cx + settings.scene.table_size_m[0] / 2,
        cy + settings.scene.table_size_m[1] / 2,
    )
    side = settings.task.place_marker_size_m
    for deg in range(10, 125, 5):  # the place spot beside the view, on the band's middle
        a = math.radians(deg)
        p = (x_c * math.cos(a), -x_c * math.sin(a))
        spot = box(p[0] - side, p[1] - side, p[0] + side, p[1] + side)
        if not spot.intersects(view) and table.contains(spot):
            cell["task.place_pose"] = {"x_m": round(p[0], 3), "y_m": round(p[1], 3), "yaw_deg": None}
            break
    scale = min(1.0, (r_hi - r_lo) / 0.45)
    sx, sy = max(0.08, round(0.30 * scale, 3)), max(0.06, round(0.16 * scale, 3))
    for deg in range(10, 125, 5):  # the bin on the other side
        a = math.radians(deg)
        c = (x_c * math.cos(a), x_c * math.sin(a))
        outline = box(c[0] - sx / 2 - 0.01, c[1] - sy / 2 - 0.01, c[0] + sx / 2 + 0.01, c[1] + sy / 2 + 0.01)
        if not outline.intersects(view) and table.contains(outline):
            cell["clear.bin_centre_xy_m"] = [round(c[0], 3), round(c[1], 3)]
            cell["clear.bin_inner_size_m"] = [sx, sy]
            cell["clear.bin_reach_max_m"] = round(max(r_hi, math.hypot(abs(c[0]) + sx / 2, abs(c[1]) + sy / 2)), 3)
            break
    cell["calibration.board_square_m"] = max(0.008, round(0.03 * k, 3))
    cell["calibration.max_offset_m"] = round(0.06 * k, 3)
    if k < 1.0:  # a board k times smaller pins the focal length less: more views, as many corners per area
        cell["calibration.n_poses"] = math.ceil(settings.calibration.n_poses / k**2)
    if low:
        cell["calibration.touch_hover_m"] = 0.03
    return cell


def _failed(desc, settings, kin, calibrate: bool = True) -> list[Any]:
    """The failing required findings of the checks that depend on the home and the cell."""
    from ..calibration.fit import calibration_findings
    from ..robot.fit import cycle_poses, home_findings, reach_finding

    camera = rig_camera(settings.scene.camera)
    out = [f for f in home_findings(kin, camera, desc.spec.name) if not f.ok]
    for check, poses in cycle_poses(camera, settings).items():
        if check != "reach: bin":
            f = reach_finding(kin, check, poses, settings)
            if not f.ok:
                return out + [f]
    if calibrate and not out:
        out += [f for f in calibration_findings(settings, kin, camera, desc.gripper.pad_below_tcp_m) if not f.ok]
    return out


def _search_home(probe, arm, home0, mount, gripper, cell, band, notes):
    """(home rad, settings, failures) of the first home candidate every check passes from, else the best."""
    desc, settings, kin = probe.load(home0, mount, gripper, cell)
    camera = rig_camera(settings.scene.camera)
    best = None
    for q, (deg, rho, z) in home_candidates(kin, settings, camera, band):
        kin.home = q
        failures = _failed(desc, settings, kin, calibrate=False)
        if best is None or len(failures) < len(best[2]):
            best = (q, (deg, rho, z), failures)
        if not failures:
            break
    if best is None:
        return None
    q, (deg, rho, z), failures = best
    notes.append(
        f"home: the TCP top-down at {rho:.2f} m, {deg:+d} deg round the base, {z:.2f} m up: out of a view "
        f"{(VIEW_MARGIN - 1) * 100:.0f} % wider than the camera's, clear of the table and the camera"
    )
    return q, settings, failures


def init_spec(
    target: str, out: Path, gripper: str = "parallel", name: str | None = None, config: str | None = None, overrides=()
) -> InitResult:
    """A spec for the URDF ``target`` (module notes), with the notes of what was chosen and why."""
    from ..robot.description import urdf_model
    from ..robot.link_shapes import link_points
    from ..robot.spec_init import find_arm, mount_of, spec_data, yaml_text

    arm = find_arm(target, out, gripper)
    name = name or arm.robot_name
    notes = list(arm.notes)
    home0 = [
        math.degrees(min(max(0.0, lo + LIMIT_MARGIN_RAD), hi - LIMIT_MARGIN_RAD))
        for lo, hi in zip(arm.lower, arm.upper, strict=True)
    ]
    grip: dict[str, Any] = dict(arm.own_gripper) if arm.own_gripper else {"kind": "parallel"}
    identity = ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    base: dict[str, Any] = dict(FEW_JOINTS_IK) if len(home0) < 6 else {}
    if base:
        notes.append(f"IK: {len(home0)} joints, no spare one top-down: {json.dumps(base)}")
    with tempfile.TemporaryDirectory(prefix="pickdemo_robots_init_") as tmp:
        probe = Probe(arm, name, Path(tmp), config, list(overrides))
        desc, settings, kin = probe.load(home0, identity, grip, base)
        urdf = urdf_model(desc)
        points = {link: link_points(urdf, link) for link in urdf.link_map}
        mount = identity
        if arm.own_gripper is None:  # the generated gripper: mounted along the wrist
            xyz, rpy, why = mount_of(urdf, points, arm)
            mount = (xyz, rpy)
            notes.append(f"mount: xyz {xyz} m, rpy {rpy} deg: {why}")
            desc, settings, kin = probe.load(home0, mount, grip, base)
        longest = 2.0 * float(np.linalg.norm(kin.fk(np.zeros(kin.n))[:3, 3])) + 0.2
        nearest = _base_radius(desc) + max(desc.gripper.hand_half_size_m) + NEAR_BASE_GAP_M
        m, z0 = settings.motion, settings.scene.table_height_m + 0.02
        band = reach_band(kin, settings, [z0, z0 + m.pregrasp_height_m, z0 + m.lift_height_m], longest, nearest)
        small = band is None or band[1] < SMALL_REACH_M
        low = False
        if small and arm.own_gripper is not None:  # its own gripper stays; the cycle's low heights
            low = True
            heights = [z0, z0 + LOW_HEIGHTS["motion.pregrasp_height_m"], z0 + LOW_HEIGHTS["motion.lift_height_m"]]
            band = reach_band(kin, settings, heights, longest, nearest)
        elif small:
            grip = dict(SMALL_GRIPPER)
            desc, settings, kin = probe.load(home0, mount, grip, base)
            low = True
            heights = [z0, z0 + LOW_HEIGHTS["motion.pregrasp_height_m"], z0 + LOW_HEIGHTS["motion.lift_height_m"]]
            band = reach_band(kin, settings, heights, longest, nearest)
        if band is None or band[1] - band[0] < 2 * BAND_MARGIN_M + 0.04:
            raise InputError(
                f"robots init: {arm.urdf_path.name}: the arm reaches top-down over too short a band ({band})"
            )
        notes.append(
            f"reach: top-down at every yaw from {band[0]:.2f} to {band[1]:.2f} m out"
            + (
                f" (low heights {LOW_HEIGHTS})"
                + ("" if arm.own_gripper else f"; the small gripper: {SMALL_GRIPPER['stroke_m']} m stroke")
                if small
                else ""
            )
        )
        result = None
        cells = [base | custom_cell(settings, band, low, small, shrink) for shrink in SHRINKS]
        tries: list[dict[str, Any]] = ([dict(base)] if not small else []) + [
            c for k, c in enumerate(cells) if c not in cells[:k]
        ]
        for cell in tries:
            which = "default" if cell == base else "sized to the reach"
            found = _search_home(probe, arm, home0, mount, grip, cell, band, notes)
            if found is None:
                notes.append(f"cell {which}: no home out of the view found")
                continue
            q, cell_settings, failures = found
            if failures:
                notes.append(f"cell {which}: {failures[0].line()}")
                if result is None:
                    result = (q, cell)
                continue
            result = (q, cell)
            notes.append(
                "cell: the default one fits" if cell == base else f"cell: sized to the reach: {json.dumps(cell)}"
            )
            break
        if result is None:
            raise InputError(f"robots init: {arm.urdf_path.name}: no home pose out of the camera's view found")
        q, cell = result
        home_deg = [round(math.degrees(float(v)), 2) for v in q]
        for fraction in MARKER_FRACTIONS:  # the widest marker grid calibrate's touch test reaches
            trial = {**cell, "calibration.marker_fov_fraction": fraction} if fraction != 0.8 else dict(cell)
            desc, settings, kin = probe.load(home_deg, mount, grip, trial)
            if not _failed(desc, settings, kin):
                cell = trial
                if fraction != 0.8:
                    notes.append(f"calibrate: the marker grid spans {fraction:g} of the view (wider is out of reach)")
                break
        data = spec_data(arm, name, home_deg, mount, grip, cell)
    return InitResult(name=name, yaml_text=yaml_text(data, notes), notes=notes)


__all__ = ["InitResult", "custom_cell", "init_spec", "reach_band"]
