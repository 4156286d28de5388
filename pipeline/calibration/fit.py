"""Does calibrate's set-up fit the cell? The board, the marker grid and the touch test, checked up front.

``pickdemo calibrate`` measures; these checks say *why* a measurement cannot succeed, with the
numbers and the setting to change (:class:`~pipeline.robot.fit.Finding`):

- **board**: the flat checkerboard, and tilted poses of it, fit the view (:func:`board_poses`);
- **markers**: every flat marker's square lies wholly in the image, ``calibration.marker_blob_pad_px``
  + 1 px in from its edge (a marker cut by the edge is found off centre: its touch misses);
- **touch**: the touch test's hover pose (``calibration.touch_hover_m`` above the touch) and touch
  pose over every marker are reached top-down from home, off the table (the cell's IK).

``pickdemo robots check`` runs them, and calibrate adds the failing ones to its failures when its
figures fail. World frame: the robot base, metres.
"""

from __future__ import annotations

import numpy as np

from ..camera import PinholeCamera
from ..errors import ConfigError
from ..frames import make_T
from ..perception.locate import R_WORLD_TCP_DOWN
from ..robot.fit import Finding
from ..robot.kinematics import Kinematics
from ..settings import Settings
from .accuracy import board_poses
from .markers import marker_points
from .targets import Board


def board_finding(settings: Settings, camera: PinholeCamera) -> Finding:
    """The board's poses fit the view (:func:`~pipeline.calibration.accuracy.board_poses`)."""
    c = settings.calibration
    board = Board(body=-1, squares=tuple(c.board_squares), square_m=c.board_square_m, thickness_m=c.board_thickness_m)  # type: ignore[arg-type]
    size = 2.0 * board.half_extents_m[:2]
    fix = "calibration.board_square_m or calibration.board_squares (smaller), calibration.max_offset_m"
    try:
        board_poses(c, board, camera, settings.scene.table_height_m, np.random.default_rng(c.seed))
    except ConfigError as exc:
        return Finding("calibrate: board", False, f"{size[0]:.3f} x {size[1]:.3f} m board: {exc}", fix)
    return Finding("calibrate: board", True, f"{c.n_poses} poses of the {size[0]:.3f} x {size[1]:.3f} m board in view")


def marker_finding(settings: Settings, camera: PinholeCamera) -> Finding:
    """Every marker's square wholly in the image, a margin in from its edge."""
    c = settings.calibration
    table_z = settings.scene.table_height_m
    margin = c.marker_blob_pad_px + 1.0
    half = c.marker_size_m / 2.0
    worst, worst_k = np.inf, -1
    for k, p in enumerate(marker_points(c, camera, table_z)):
        square = np.array([p + [sx * half, sy * half, 0.0] for sx in (-1, 1) for sy in (-1, 1)])
        uv = camera.project(square)
        inside = min(uv[:, 0].min() + 0.5, camera.width - 0.5 - uv[:, 0].max())
        inside = min(inside, uv[:, 1].min() + 0.5, camera.height - 0.5 - uv[:, 1].max())
        if inside < worst:
            worst, worst_k = inside, k
    n = c.markers_grid[0] * c.markers_grid[1]
    if worst < margin:
        return Finding(
            "calibrate: markers",
            False,
            f"marker {worst_k} of {n} lies {worst:.1f} px from the image edge (at least {margin:g} px needed): "
            f"the grid spans {c.marker_fov_fraction:g} of the view",
            "calibration.marker_fov_fraction (smaller) or calibration.marker_size_m",
        )
    return Finding("calibrate: markers", True, f"{n} markers in the image, the nearest {worst:.1f} px from its edge")


def touch_finding(settings: Settings, kin: Kinematics, camera: PinholeCamera, pad_below_tcp_m: float) -> Finding:
    """The hover and touch poses over every marker reached from home, off the table."""
    c, r = settings.calibration, settings.robot
    table_z = settings.scene.table_height_m
    offset = np.array([0.0, 0.0, pad_below_tcp_m + c.touch_clearance_m])
    points = marker_points(c, camera, table_z)
    for k, p in enumerate(points):
        T_touch = make_T(R_WORLD_TCP_DOWN, p + offset)
        T_hover = make_T(R_WORLD_TCP_DOWN, p + offset + [0.0, 0.0, c.touch_hover_m])
        hover = kin.reach(T_hover, kin.home, r)
        down = None if hover is None else kin.reach(T_touch, hover, r)
        if down is None:
            which, T = ("hover pose", T_hover) if hover is None else ("touch pose", T_touch)
            x, y, z = T[:3, 3]
            cause = f"every IK solution runs {kin.refusal}" if kin.refusal else "out of reach"
            return Finding(
                "calibrate: touch",
                False,
                f"marker {k} of {len(points)}: the {which} at ({x:.3f}, {y:.3f}, {z:.3f}) m "
                f"({c.touch_hover_m * 100 if which == 'hover pose' else 0:g} cm above the touch) is {cause}",
                "calibration.marker_fov_fraction (smaller), calibration.touch_hover_m, or scene.camera.position_m",
            )
    return Finding("calibrate: touch", True, f"hover and touch poses over all {len(points)} markers reached")


def calibration_findings(
    settings: Settings, kin: Kinematics, camera: PinholeCamera, pad_below_tcp_m: float
) -> list[Finding]:
    """The board, markers and touch checks (module notes)."""
    return [
        board_finding(settings, camera),
        marker_finding(settings, camera),
        touch_finding(settings, kin, camera, pad_below_tcp_m),
    ]


__all__ = ["board_finding", "calibration_findings", "marker_finding", "touch_finding"]
