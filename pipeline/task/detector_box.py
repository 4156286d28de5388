"""The detector box (A, B) and the shares of it the paper sets by hand, from the gripper and the camera.

The paper asks the user for the box size A x B in pixels; here it is computed from the gripper's
geometry (:func:`pipeline.robot.gripper.gripper_geometry`) and the camera's scale at the table,
unless ``robot.detector_box = config`` keeps ``detector.A`` / ``detector.B`` as given. Also the jaw
openings a grasp may approach with (``robot.grasp_openings_m``).
"""

from __future__ import annotations

import math

from ..camera import PinholeCamera, work_pixel_size_m
from ..errors import ConfigError
from ..robot.gripper import GripperGeometry
from ..settings import DetectorSettings, Settings, validate_settings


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


def derive_box_px(
    gripper: GripperGeometry, camera: PinholeCamera, work_size: int, table_z: float, opening_m: float | None = None
) -> tuple[int, int]:
    """The detector's A and B, work-frame pixels, from the gripper and the camera's scale at the table.

    A (rows along the closing axis) = the opening (default: the maximum) plus both tips'
    thickness; B (columns) = the finger width. Each is rounded to the nearest pixel, at least 1.
    """
    opening = gripper.max_opening_m if opening_m is None else opening_m
    return _box_px(gripper, opening, work_pixel_size_m(camera, work_size, table_z))


def detector_settings(
    settings: Settings, gripper: GripperGeometry, camera: PinholeCamera, opening_m: float | None = None
) -> DetectorSettings:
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
    opening = (
        grasp_openings_m(gripper, settings)[0] if opening_m is None else min(float(opening_m), gripper.max_opening_m)
    )
    m_per_px = work_pixel_size_m(camera, p.work_size, settings.scene.table_height_m)
    A, B = _box_px(gripper, opening, m_per_px)
    data = settings.model_dump()
    # With A measured from the gripper, the shares of A the paper sets by hand are measured too:
    # Pg (Eq. 6) is each tip's share, Pmin (Eq. 4) the thinnest graspable section's share.
    box_m = opening + 2.0 * gripper.tip_thickness_m
    pg_pct = 100.0 * gripper.tip_thickness_m / box_m
    pmin_pct = 100.0 * settings.robot.min_section_m / box_m
    stride = _to_px(settings.robot.box_stride_m, m_per_px)
    data["detector"].update(
        A=A,
        B=B,
        pg_pct=round(pg_pct, 3),
        pmin_pct=round(pmin_pct, 3),
        stride=stride,
        inclination=settings.robot.inclination,
    )
    try:
        return validate_settings(data).detector
    except ConfigError as exc:
        raise ConfigError(f"derived detector box A={A}, B={B}: {exc}") from None
