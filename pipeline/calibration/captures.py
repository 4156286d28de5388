"""The hand-eye calibration's captures on disk: the layout a real cell provides, and the cell writes.

Layout of a captures folder (``pickdemo calibrate handeye --save-captures DIR`` writes it,
``--images DIR --poses CSV`` reads it)::

    DIR/
      images/pose_000.png ...   the colour image of each pose, 8-bit (PNG: lossless)
      poses.csv                 one row per image (below)
      intrinsics.json           the camera's factory intrinsics, RealSense names (the refinement's start)

``poses.csv`` columns: ``image`` (a file name under the images folder), then either the flange
pose in the robot base, ``x_m, y_m, z_m, qx, qy, qz, qw`` (metres; unit quaternion xyzw), or the
joint readings ``q1_rad ... qN_rad`` (with ``--robot R``: the flange pose by forward kinematics of
the robot's ``arm.flange_link``). The cell writes both; the pose columns win when present. Numbers
are written with 17 significant digits, so a folder read back solves to the same result.

Every file is read as the user's (:mod:`pipeline.input_files`): regular files inside the folder,
size-capped, and any problem one :class:`~pipeline.errors.InputError` line.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from .. import atomic
from ..errors import InputError
from ..frames import T_from_pose, pose_from_T
from ..input_files import FolderFiles, read_bytes
from ..settings import Settings
from .calibration_file import Intrinsics, read_intrinsics
from .handeye import HandEyeResult

POSE_COLUMNS = ("x_m", "y_m", "z_m", "qx", "qy", "qz", "qw")
"""The flange pose columns of ``poses.csv``."""

MAX_CSV_MB = 16.0
"""Largest ``poses.csv`` read (a row is a few hundred bytes: a cap, not a tuning)."""

MAX_IMAGE_MB = 64.0
"""Largest board image read (a 4K colour PNG is about 25 MB: a cap)."""

MAX_ROWS = 10000
"""Most poses read (a calibration takes tens: a cap)."""

QUATERNION_TOLERANCE = 1e-6
"""How far a quaternion's norm may be from 1 (the file's rounding)."""


def joint_columns(n: int) -> list[str]:
    return [f"q{k + 1}_rad" for k in range(n)]


def write_captures(
    folder: Path,
    images_bgr: Sequence[np.ndarray],
    q_readings: Sequence[np.ndarray],
    T_base_flange: Sequence[np.ndarray],
    intrinsics: Intrinsics,
) -> Path:
    """Write the layout (module notes) into ``folder``; returns the CSV's path."""
    folder = Path(folder)
    n = len(q_readings[0]) if q_readings else 0
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["image", *POSE_COLUMNS, *joint_columns(n)])
    for k, (img, q, T) in enumerate(zip(images_bgr, q_readings, T_base_flange, strict=True)):
        name = f"pose_{k:03d}.png"
        atomic.write_image(folder / "images" / name, img)
        pos, quat = pose_from_T(T)
        writer.writerow([name, *(repr(float(x)) for x in (*pos, *quat, *q))])
    atomic.write_json(folder / "intrinsics.json", intrinsics.model_dump(mode="json"))
    return atomic.write_text(folder / "poses.csv", out.getvalue())


def _number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{where}: {text[:40]!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: {text[:40]!r} is not a finite number")
    return value


def read_poses(path: Path, n_joints: int | None) -> tuple[list[str], list[np.ndarray] | None, list[np.ndarray] | None]:
    """(image names, flange poses (4, 4) or None, joint readings (n,) or None) from ``poses.csv``.

    ``n_joints``: the robot's joint count (joint columns are read only then).

    Raises:
        InputError: the file or a cell is unusable, or it gives neither poses nor joints.
    """
    data = read_bytes(path, MAX_CSV_MB, "poses file")
    try:
        rows = list(csv.reader(io.StringIO(data.decode("utf-8"))))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"poses file {path}: not UTF-8 CSV ({str(exc)[:80]})") from None
    if not rows:
        raise InputError(f"poses file {path}: empty")
    header = [h.strip() for h in rows[0]]
    body = [r for r in rows[1:] if any(c.strip() for c in r)]
    if "image" not in header:
        raise InputError(f"poses file {path}: no 'image' column (columns: {', '.join(header)[:200]})")
    if len(body) > MAX_ROWS:
        raise InputError(f"poses file {path}: {len(body)} rows, at most {MAX_ROWS}")
    col = {h: i for i, h in enumerate(header)}
    has_pose = all(c in col for c in POSE_COLUMNS)
    joints = joint_columns(n_joints) if n_joints else []
    has_joints = bool(joints) and all(c in col for c in joints)
    if not has_pose and not has_joints:
        need = ", ".join(POSE_COLUMNS) + (
            f" (or {joints[0]} ... {joints[-1]})" if joints else " (or joints with --robot)"
        )
        raise InputError(f"poses file {path}: needs the columns {need}")
    names, poses, readings = [], [], []
    for k, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise InputError(f"poses file {path}, line {k}: {len(row)} cells, the header has {len(header)}")
        names.append(row[col["image"]].strip())
        if has_pose:
            v = [_number(row[col[c]], f"poses file {path}, line {k}, {c}") for c in POSE_COLUMNS]
            norm = math.sqrt(sum(x * x for x in v[3:]))
            if abs(norm - 1.0) > QUATERNION_TOLERANCE:
                raise InputError(f"poses file {path}, line {k}: quaternion of norm {norm:.6g}, 1 expected")
            poses.append(T_from_pose(v[:3], v[3:]))
        if has_joints:
            readings.append(np.array([_number(row[col[c]], f"poses file {path}, line {k}, {c}") for c in joints]))
    return names, (poses if has_pose else None), (readings if has_joints else None)


def read_image(files: FolderFiles, name: str) -> np.ndarray:
    """(H, W, 3) uint8 RGB of ``name`` inside the images folder."""
    if not name or Path(name).name != name:
        raise InputError(f"image {name!r}: a file name inside the images folder expected")
    real = files.require(name, "board image")
    data = read_bytes(real, MAX_IMAGE_MB, "board image")
    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if img is None:
        raise InputError(f"board image {real}: not an image OpenCV can read")
    return np.ascontiguousarray(img[..., ::-1])


def _flanges_from_joints(settings: Settings, readings: list[np.ndarray]) -> list[np.ndarray]:
    from ..robot.description import load_robot_description
    from ..robot.kinematics import Kinematics
    from .handeye_cell import link_pose

    description = load_robot_description(settings.robot.description)
    kin = Kinematics(description, settings.robot)
    if readings and len(readings[0]) != kin.n:
        raise InputError(f"poses file: {len(readings[0])} joints per row, the robot has {kin.n}")
    link = description.spec.arm.flange_link or description.spec.tcp_link
    return [link_pose(kin, link, q) for q in readings]


def solve_from_files(
    settings: Settings, images_dir: Path, poses_csv: Path, intrinsics_path: Path | None, joints: bool
) -> tuple[HandEyeResult, int]:
    """The calibration from a captures folder (module notes): (the result, images read).

    ``joints``: without pose columns, the flange poses may come from the joint columns (forward
    kinematics of ``robot.description``: the user named the robot). ``intrinsics_path`` (default
    ``images_dir/../intrinsics.json``): the factory intrinsics.

    Raises:
        InputError: a file is unusable, an image's size is not the intrinsics', too few boards found.
    """
    from .charuco import CharucoSpec, detect_board
    from .handeye import calibrate_eye_to_hand

    c = settings.calibration
    spec = CharucoSpec.from_settings(c)
    n_joints = None
    if joints:
        from ..robot.description import load_robot_description

        n_joints = len(load_robot_description(settings.robot.description).spec.arm_joints)
    names, poses, readings = read_poses(Path(poses_csv), n_joints)
    if poses is None and readings is not None:
        poses = _flanges_from_joints(settings, readings)
    if poses is None:
        raise InputError(
            f"poses file {poses_csv}: no pose columns ({', '.join(POSE_COLUMNS)}); give --robot for joints"
        )
    path = Path(intrinsics_path) if intrinsics_path is not None else Path(images_dir).parent / "intrinsics.json"
    intr = read_intrinsics(path)
    files = FolderFiles(Path(images_dir))
    flanges, detections = [], []
    for name, T in zip(names, poses, strict=True):
        rgb = read_image(files, name)
        if rgb.shape[:2] != (intr.height, intr.width):
            raise InputError(
                f"board image {name}: {rgb.shape[1]} x {rgb.shape[0]}, the intrinsics are {intr.width} x {intr.height}"
            )
        found = detect_board(rgb, spec, c.handeye_min_corners)
        if found is not None:
            flanges.append(T)
            detections.append(found)
    result = calibrate_eye_to_hand(
        flanges, detections, (intr.width, intr.height), intr.K, refine=c.handeye_intrinsics, method=c.handeye_method
    )
    return result, len(names)


__all__ = ["POSE_COLUMNS", "joint_columns", "read_image", "read_poses", "solve_from_files", "write_captures"]
