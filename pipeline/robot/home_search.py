"""The search for a new arm's home (``pickdemo robots init``): top-down TCP poses near the base,
beside the camera's view, at a few heights, each solved by the cell's IK; a home is one whose links
keep clear of the table and the camera, stand out of a view :data:`VIEW_MARGIN` wider than the
camera's, lie :data:`LIMIT_MARGIN_RAD` inside the joint limits,
and from which the cell's IK reaches the object area's corners and centre.
"""

from __future__ import annotations

import math

import numpy as np

from ..camera import PinholeCamera
from ..frames import make_T, rot_z
from ..perception.locate import R_WORLD_TCP_DOWN
from .fit import view_points
from .view import seen_links

VIEW_MARGIN = 1.15
"""Home stays out of a view this much wider (focal length divided by it) than the camera's."""
LIMIT_MARGIN_RAD = math.radians(5.0)
"""Home stays this far inside every joint's limits."""
HOME_TRIES_PER_POSE = 3
"""Home search: the IK solutions of one TCP pose tried as home, the least turned first."""


def view_corners(camera: PinholeCamera, z: float) -> np.ndarray:
    """(4, 3) the image corners on the plane at height ``z``, world metres."""
    w, h = camera.width, camera.height
    return camera.pixel_to_plane(np.array([[-0.5, -0.5], [w - 0.5, -0.5], [w - 0.5, h - 0.5], [-0.5, h - 0.5]]), z)


def home_candidates(kin, settings, camera: PinholeCamera, band: tuple[float, float], limit: int = 2):
    """Home joint configurations (rad) out of a widened view, clear of the table and the camera,
    and from which the cell's IK reaches the object area's corners and centre (module notes)."""
    wide = PinholeCamera(
        camera.width,
        camera.height,
        camera.K * np.array([[1 / VIEW_MARGIN], [1 / VIEW_MARGIN], [1.0]]),
        camera.T_world_cam,
        camera.near_m,
        camera.far_m,
    )
    table_z = settings.scene.table_height_m
    view = view_corners(camera, table_z)
    x_near = max(band[0], float(view[:, 0].min()) - 0.08)
    height = float(camera.position_m[2]) - table_z
    r, mid = settings.robot, np.clip(np.zeros(kin.n), kin.lower, kin.upper)
    tol_rad = math.radians(r.ik_tolerance_deg)
    probes = [
        make_T(rot_z(math.radians(yaw)) @ R_WORLD_TCP_DOWN, [x, y, table_z + 0.02])
        for x, y in view_points(camera, settings)
        for yaw in (-80.0, 0.0, 80.0)
    ]

    def reached(q: np.ndarray) -> int:
        """How many of the probes the cell's IK reaches with ``q`` as home (it stops at the first miss)."""
        home, kin.home = kin.home, q  # the restarts spread about home, as in the cell
        try:
            for n, T in enumerate(probes):
                if kin.reach(T, q, r) is None:
                    return n
            return len(probes)
        finally:
            kin.home = home

    found = 0
    poses = [
        (deg, rho, frac, turn)
        for deg in (0, -30, 30, -60, 60, -90, 90)
        for rho in (x_near, band[0])
        for frac in (0.2, 0.4, 0.55)
        for turn in (180, 0)
    ]
    for deg, rho, frac, turn in poses:
        a = math.radians(deg)
        R = rot_z(a + math.radians(turn)) @ R_WORLD_TCP_DOWN
        T = make_T(R, [rho * math.cos(a), rho * math.sin(a), table_z + frac * height])
        valid: list[np.ndarray] = []
        for q0 in kin.starts(mid, 12):
            q, dp, dr = kin._descend(T, q0, r.ik_tolerance_m, tol_rad, r.ik_max_iterations)
            if dp > r.ik_tolerance_m or dr > tol_rad:
                continue
            q = kin.nearest_turn(q, mid)
            if (q - kin.lower < LIMIT_MARGIN_RAD).any() or (kin.upper - q < LIMIT_MARGIN_RAD).any():
                continue
            if kin.clearance.problem(q) is not None or seen_links(kin, q, wide):
                continue
            if not any(np.allclose(q, v, atol=1e-3) for v in valid):
                valid.append(q)
        for q in sorted(valid, key=lambda v: float(np.linalg.norm(v - mid)))[:HOME_TRIES_PER_POSE]:
            if reached(q) == len(probes):  # the least turned first
                yield q, (deg, rho, table_z + frac * height)
                found += 1
                if found >= limit:
                    return
                break


__all__ = ["HOME_TRIES_PER_POSE", "LIMIT_MARGIN_RAD", "VIEW_MARGIN", "home_candidates", "view_corners"]
