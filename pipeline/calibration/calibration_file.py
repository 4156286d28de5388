"""``calibration.yaml``: what a hand-eye calibration hands to the pipeline, written and read back.

Layout (every length in metres, every angle of the residuals in degrees)::

    format: pickdemo-calibration/1
    date: 2026-12-25T10:00:00Z          # UTC, when it was solved
    tool: pickdemo 0.1.0                # pipeline.__version__
    robot: panda
    camera:                             # the colour stream's intrinsics, RealSense names
      width: 499                        #   (rs2_intrinsics: width, height, ppx, ppy, fx, fy, model, coeffs)
      height: 499
      fx: 931.2                         # px
      fy: 931.2
      ppx: 249.0                        # px; (0, 0) is the centre of the top-left pixel, as librealsense's
      ppy: 249.0
      model: brown_conrady              # none | brown_conrady | modified_brown_conrady | inverse_brown_conrady | ...
      coeffs: [0, 0, 0, 0, 0]           # k1, k2, p1, p2, k3 (OpenCV's order)
    depth_scale: 0.001                  # metres per unit of a 16-bit depth image
    T_base_cam: [[...], [...], [...], [0, 0, 0, 1]]   # the camera (OpenCV frame) in the robot base
    board:                              # the ChArUco board and where it sat on the flange
      squares: [6, 5]
      square_m: 0.024
      marker_m: 0.018
      dictionary: DICT_5X5_100
      T_flange_board: [[...], ...]
    residuals:
      reprojection_rms_px: 0.3          # every corner through the solved chain
      intrinsics_rms_px: 0.1            # calibrateCamera's own
      poses: [{translation_mm: .., rotation_deg: .., reprojection_rms_px: ..}, ...]

Writing is atomic (:mod:`pipeline.atomic`). Reading treats the file as hostile: it must be a regular
file of at most :data:`MAX_FILE_MB` (checked before it is opened, :func:`pipeline.input_files.read_bytes`),
UTF-8 YAML within the settings' limits (:func:`pipeline.settings.parse_yaml`; YAML is a superset of
JSON, so a RealSense intrinsics JSON reads the same way), and then a strict pydantic model: unknown
keys refused, numbers finite, transforms rigid, the principal point inside the image. Any problem is
one :class:`~pipeline.errors.InputError` line naming the file and the key.
"""

from __future__ import annotations

import datetime
import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .. import __version__, atomic
from ..camera import PinholeCamera
from ..errors import InputError
from ..input_files import read_bytes
from ..settings import Matrix4, parse_yaml, rigid_problem, yaml_problem
from ..settings.handeye import ArucoDictionary

FORMAT = "pickdemo-calibration/1"
"""The layout's name and version, the file's first key."""

MAX_FILE_MB = 1.0
"""Largest calibration or intrinsics file read: a real one is a few kB (a cap, not a tuning)."""

MAX_IMAGE_SIDE_PX = 16384
"""Largest width or height accepted (the largest RealSense stream is 1920 px: a sanity bound)."""


DistortionModel = Literal[
    "none", "brown_conrady", "modified_brown_conrady", "inverse_brown_conrady", "ftheta", "kannala_brandt4"
]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Intrinsics(_Strict):
    """A colour stream's intrinsics with librealsense's names (``rs2_intrinsics``); pixels."""

    width: int = Field(ge=1, le=MAX_IMAGE_SIDE_PX)
    height: int = Field(ge=1, le=MAX_IMAGE_SIDE_PX)
    fx: float = Field(gt=0.0)
    fy: float = Field(gt=0.0)
    ppx: float
    ppy: float
    model: DistortionModel = "none"
    coeffs: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    @field_validator("model", mode="before")
    @classmethod
    def _realsense_name(cls, v: Any) -> Any:
        """pyrealsense2 prints the model as ``distortion.brown_conrady``; either spelling."""
        return v.removeprefix("distortion.").lower() if isinstance(v, str) else v

    @model_validator(mode="after")
    def _inside(self) -> Intrinsics:
        if not (-0.5 <= self.ppx <= self.width - 0.5 and -0.5 <= self.ppy <= self.height - 0.5):
            raise ValueError(f"principal point ({self.ppx}, {self.ppy}) outside the {self.width} x {self.height} image")
        return self

    @property
    def K(self) -> np.ndarray:
        """(3, 3) OpenCV camera matrix (librealsense's pixel convention is OpenCV's: centres at integers)."""
        return np.array([[self.fx, 0.0, self.ppx], [0.0, self.fy, self.ppy], [0.0, 0.0, 1.0]])

    @classmethod
    def from_K(cls, K: np.ndarray, width: int, height: int, dist: np.ndarray | None = None) -> Intrinsics:
        coeffs = tuple(float(x) for x in (np.zeros(5) if dist is None else np.asarray(dist, float).reshape(-1)[:5]))
        return cls(
            width=int(width),
            height=int(height),
            fx=float(K[0, 0]),
            fy=float(K[1, 1]),
            ppx=float(K[0, 2]),
            ppy=float(K[1, 2]),
            model="brown_conrady" if any(coeffs) else "none",
            coeffs=coeffs,
        )


def _rigid(T: Matrix4, name: str) -> Matrix4:
    problem = rigid_problem(T)
    if problem is not None:
        raise ValueError(f"{name}: {problem}")
    return T


class BoardRecord(_Strict):
    squares: tuple[int, int]
    square_m: float = Field(gt=0.0, le=1.0)
    marker_m: float = Field(gt=0.0, le=1.0)
    dictionary: ArucoDictionary
    T_flange_board: Matrix4

    @field_validator("T_flange_board")
    @classmethod
    def _rigid_mount(cls, v: Matrix4) -> Matrix4:
        return _rigid(v, "T_flange_board")


class PoseResidualRecord(_Strict):
    translation_mm: float = Field(ge=0.0)
    rotation_deg: float = Field(ge=0.0)
    reprojection_rms_px: float = Field(ge=0.0)


class Residuals(_Strict):
    reprojection_rms_px: float = Field(ge=0.0)
    intrinsics_rms_px: float = Field(ge=0.0)
    poses: tuple[PoseResidualRecord, ...] = Field(max_length=10000)


class CalibrationFile(_Strict):
    """The whole file (module notes)."""

    format: Literal["pickdemo-calibration/1"]
    date: str = Field(max_length=64)
    tool: str = Field(max_length=200)
    robot: str = Field(max_length=200)
    camera: Intrinsics
    depth_scale: float = Field(gt=0.0, le=1.0)
    T_base_cam: Matrix4
    board: BoardRecord
    residuals: Residuals

    @field_validator("T_base_cam")
    @classmethod
    def _rigid_camera(cls, v: Matrix4) -> Matrix4:
        return _rigid(v, "T_base_cam")

    @property
    def T_base_cam_array(self) -> np.ndarray:
        return np.asarray(self.T_base_cam, dtype=float)

    def camera_model(self, near_m: float, far_m: float) -> PinholeCamera:
        """The pinhole model the pipeline trusts (distortion ignored: the pipeline's model has none)."""
        c = self.camera
        return PinholeCamera(c.width, c.height, c.K, self.T_base_cam_array, near_m, far_m)


def _rows(T: np.ndarray) -> list[list[float]]:
    return [[float(x) for x in row] for row in np.asarray(T, dtype=float)]


def build(
    result: Any, robot: str, depth_scale: float, board: Any, date: datetime.datetime | None = None
) -> CalibrationFile:
    """The file's content from a :class:`~pipeline.calibration.handeye.HandEyeResult` and its
    :class:`~pipeline.calibration.charuco.CharucoSpec` (validated as it would be read)."""
    when = (date or datetime.datetime.now(datetime.timezone.utc)).strftime("%Y-%m-%dT%H:%M:%SZ")
    return CalibrationFile.model_validate(
        {
            "format": FORMAT,
            "date": when,
            "tool": f"pickdemo {__version__}",
            "robot": robot,
            "camera": Intrinsics.from_K(result.K, result.width, result.height, result.dist).model_dump(),
            "depth_scale": depth_scale,
            "T_base_cam": _rows(result.T_base_cam),
            "board": {
                "squares": list(board.squares),
                "square_m": board.square_m,
                "marker_m": board.marker_m,
                "dictionary": board.dictionary,
                "T_flange_board": _rows(result.T_flange_board),
            },
            "residuals": {
                "reprojection_rms_px": result.reprojection_rms_px,
                "intrinsics_rms_px": result.intrinsics_rms_px,
                "poses": [r.to_json() for r in result.residuals],
            },
        }
    )


def stating(camera: PinholeCamera, robot: str, tool: str, depth_scale: float = 0.001) -> CalibrationFile:
    """A calibration file that states ``camera`` (its K and pose, the base frame being the world's)
    as solved exactly: no distortion, the board on the flange's origin, zero residuals. For a
    capture written from the cell, and for tests that need a known calibration."""
    return CalibrationFile.model_validate(
        {
            "format": FORMAT,
            "date": "2026-12-25T00:00:00Z",
            "tool": tool,
            "robot": robot,
            "camera": Intrinsics.from_K(camera.K, camera.width, camera.height).model_dump(),
            "depth_scale": depth_scale,
            "T_base_cam": _rows(camera.T_world_cam),
            "board": {
                "squares": [6, 5],
                "square_m": 0.024,
                "marker_m": 0.018,
                "dictionary": "DICT_5X5_100",
                "T_flange_board": _rows(np.eye(4)),
            },
            "residuals": {"reprojection_rms_px": 0.0, "intrinsics_rms_px": 0.0, "poses": []},
        }
    )


def trusted_camera(calibration: CalibrationFile) -> list[tuple[str, Any]]:
    """The settings that make ``calibration`` the camera model the pipeline trusts: (dotted key,
    value) pairs of ``camera.intrinsics`` (pinhole: width, height, fx, fy, ppx, ppy) and
    ``camera.T_base_cam`` ((4, 4) rows, the base frame being the world's)."""
    c = calibration.camera
    intrinsics = {"width": c.width, "height": c.height, "fx": c.fx, "fy": c.fy, "ppx": c.ppx, "ppy": c.ppy}
    T = [[float(x) for x in row] for row in calibration.T_base_cam]
    return [("camera.intrinsics", intrinsics), ("camera.T_base_cam", T)]


def write_calibration(path: str | Path, calibration: CalibrationFile) -> Path:
    """Write ``calibration`` atomically as YAML (17 significant digits: it reads back to the bit)."""
    data = calibration.model_dump(mode="json")
    text = "# pickdemo hand-eye calibration (docs/calibration.md)\n" + yaml.safe_dump(
        data, sort_keys=False, default_flow_style=None, width=200
    )
    return atomic.write_text(path, text)


def _problem(exc: ValidationError) -> str:
    e = exc.errors()[0]
    where = ".".join(str(p) for p in e["loc"]) or "(top level)"
    more = f" (and {len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
    return f"{where}: {e['msg']}{more}"


def _read_mapping(path: Path, what: str) -> dict[str, Any]:
    data = read_bytes(path, MAX_FILE_MB, what)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{what} {path}: not UTF-8 text (byte {exc.start})") from None
    try:
        value = parse_yaml(text)
    except yaml.YAMLError as exc:
        raise InputError(f"{what} {path} {yaml_problem(exc)}") from None
    except RecursionError:
        raise InputError(f"{what} {path}: nested too deeply") from None
    if not isinstance(value, dict):
        raise InputError(f"{what} {path}: not a mapping of keys (a {type(value).__name__})")
    return value


def read_calibration(path: str | Path) -> CalibrationFile:
    """The validated calibration file (module notes).

    Raises:
        InputError: one line naming the file and the problem.
    """
    path = Path(path)
    value = _read_mapping(path, "calibration file")
    try:
        return CalibrationFile.model_validate(value)
    except ValidationError as exc:
        raise InputError(f"calibration file {path}: {_problem(exc)}") from None


def read_intrinsics(path: str | Path) -> Intrinsics:
    """Intrinsics from a JSON (or YAML) file with the RealSense names at the top level, or under
    ``camera`` / ``intrinsics``, or from a calibration file (its ``camera``).

    Raises:
        InputError: one line naming the file and the problem.
    """
    path = Path(path)
    value = _read_mapping(path, "intrinsics file")
    if value.get("format") == FORMAT:
        return read_calibration(path).camera
    for key in ("camera", "intrinsics"):
        if isinstance(value.get(key), dict) and len(value) == 1:
            value = value[key]
    try:
        return Intrinsics.model_validate(value)
    except ValidationError as exc:
        raise InputError(f"intrinsics file {path}: {_problem(exc)}") from None


def max_abs_difference(a: CalibrationFile, b: CalibrationFile) -> float:
    """Largest absolute difference between the numbers of two calibrations (a round-trip check)."""

    def numbers(x: Any) -> list[float]:
        if isinstance(x, dict):
            return [n for k in sorted(x) for n in numbers(x[k])]
        if isinstance(x, list | tuple):
            return [n for v in x for n in numbers(v)]
        return [float(x)] if isinstance(x, int | float) and not isinstance(x, bool) else []

    na, nb = numbers(a.model_dump(mode="json")), numbers(b.model_dump(mode="json"))
    if len(na) != len(nb):
        return math.inf
    return max((abs(x - y) for x, y in zip(na, nb, strict=True)), default=0.0)


__all__ = [
    "FORMAT",
    "CalibrationFile",
    "Intrinsics",
    "build",
    "max_abs_difference",
    "read_calibration",
    "read_intrinsics",
    "trusted_camera",
    "write_calibration",
]
