"""Robot specs: ``robots/<name>.yaml``, a robot as data (arm + gripper + the mount between them).

A spec composes

- ``arm``: a URDF (from an installed pip distribution such as ``example-robot-data``, or a file),
  the joints that move it, its home pose and its limits;
- ``gripper``: one of

  - ``kind: urdf`` -- a hand already in the arm's URDF (the Panda's), named by its links and
    finger joints;
  - ``kind: parallel`` -- a two-finger parallel gripper the project generates from a few numbers
    (:mod:`pipeline.robot.parallel_gripper`; default: 85 mm stroke, the common industrial size);
- ``mount``: the fixed transform from the arm's flange link to the generated gripper's base;
- ``cell``: optional config overrides that fit the cell to the arm (a small arm's table, camera
  and place spot), applied under the user's own ``--set`` values.

Nothing in the code names a particular robot: the cell derives the detector's box, the reach
checks and the touch test from the spec (:mod:`pipeline.robot.checks`).

Units: SI, angles in degrees at this edge (``*_deg``), radians inside.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..errors import ConfigError
from ..resources import ROBOTS_DIR, locate, shipped_robots, split_installed
from ..settings import parse_yaml, read_text_file, yaml_problem
from . import parallel_gripper

Vec3 = tuple[float, float, float]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ArmSpec(_Spec):
    """The arm: where its URDF is, which joints move it, its home pose and limits."""

    distribution: str | None = Field(
        None, description="pip distribution holding the URDF and meshes (absent: urdf is a file path)"
    )
    share_dir: str | None = Field(
        None, description="folder inside the distribution that package://<name>/ maps to (absent: found)"
    )
    urdf: str = Field(
        description="URDF: relative to share_dir; or (no distribution) package://<pkg>/<path>, "
        "<distribution>:<path>, or a file relative to the spec's folder"
    )
    package_dir: str | None = Field(
        None, description="a file URDF: the folder package://<name>/ maps to (default: the URDF's folder's parent)"
    )
    srdf: str | None = Field(None, description="SRDF (as urdf): link pairs never checked for self-collision")
    base_link: str = Field(description="the URDF's root link: the world frame")
    flange_link: str | None = Field(None, description="the link a generated gripper is mounted on")
    joints: tuple[str, ...] = Field(min_length=1, description="the arm's joints, base to flange")
    home_deg: tuple[float, ...]
    max_velocity_rad_s: tuple[float, ...]
    max_acceleration_rad_s2: tuple[float, ...]
    max_jerk_rad_s3: tuple[float, ...]
    max_force_scale: float = Field(1.0, gt=0.0, le=1.0, description="share of the URDF joint effort the motors use")

    @model_validator(mode="after")
    def _check(self) -> ArmSpec:
        n = len(self.joints)
        for key in ("home_deg", "max_velocity_rad_s", "max_acceleration_rad_s2", "max_jerk_rad_s3"):
            if len(getattr(self, key)) != n:
                raise ValueError(f"{key}: needs {n} values, one per arm joint")
        for key in ("max_velocity_rad_s", "max_acceleration_rad_s2", "max_jerk_rad_s3"):
            if min(getattr(self, key)) <= 0.0:
                raise ValueError(f"{key}: every limit must be positive")
        if self.share_dir is not None and self.distribution is None:
            raise ValueError("share_dir: only with distribution (the pip distribution it is a folder of)")
        return self


class _GripperCommon(_Spec):
    """What every gripper kind sets: how its pads touch and how hard and fast it closes."""

    lateral_friction: float = Field(1.0, ge=0.0, description="lateral friction of the pads")
    rolling_friction: float = Field(0.05, ge=0.0, description="rolling friction of the pads")
    spinning_friction: float = Field(0.05, ge=0.0, description="spinning friction of the pads")
    speed_m_s: float = Field(0.1, gt=0.0, le=1.0, description="closing speed of each finger, m/s")
    force_n: float = Field(20.0, gt=0.0, le=500.0, description="force each finger pushes with when blocked, N")


class UrdfGripperSpec(_GripperCommon):
    """A hand that is part of the arm's URDF (its links and two prismatic finger joints)."""

    kind: Literal["urdf"]
    hand_link: str = Field(description="the hand's body (the fingers' parent)")
    tcp_link: str = Field(description="between the finger pads, z out of the hand, fingers closing along y")
    finger_joints: tuple[str, str]


class ParallelGripperSpec(_GripperCommon):
    """A two-finger parallel gripper generated from its numbers (:mod:`pipeline.robot.parallel_gripper`).

    Frame: the gripper's base frame has z along the approach (out of the flange), the fingers
    closing along y; its origin is the mounting face's centre.
    """

    kind: Literal["parallel"]
    stroke_m: float = Field(0.085, gt=0.005, le=0.3, description="largest gap between the pads, m")
    finger_length_m: float = Field(0.05, gt=0.005, le=0.3, description="from the body's face to the fingertip, m")
    finger_width_m: float = Field(0.022, gt=0.002, le=0.1, description="finger size across the closing axis, m")
    finger_thickness_m: float = Field(0.008, gt=0.001, le=0.05, description="finger size along the closing axis, m")
    pad_length_m: float = Field(0.025, gt=0.002, le=0.3, description="the pad, at the fingertip, along the approach, m")
    body_size_m: Vec3 = Field((0.06, 0.13, 0.08), description="the body box: across, along the closing axis, deep, m")
    body_mass_kg: float = Field(0.9, gt=0.0, le=20.0)
    finger_mass_kg: float = Field(0.05, gt=0.0, le=2.0)

    @model_validator(mode="after")
    def _check(self) -> ParallelGripperSpec:
        if self.pad_length_m > self.finger_length_m:
            raise ValueError(
                f"pad_length_m = {self.pad_length_m:g}: longer than the finger ({self.finger_length_m:g} m)"
            )
        needed = self.stroke_m + 2.0 * self.finger_thickness_m
        if self.body_size_m[1] < needed:
            raise ValueError(
                f"body_size_m: {self.body_size_m[1]:g} m along the closing axis cannot hold the fingers "
                f"open ({needed:g} m: the stroke plus both fingers)"
            )
        return self


class BoxSpec(_Spec):
    """A box in a link's frame: its centre (m), roll-pitch-yaw (deg, URDF order) and size (m)."""

    xyz_m: Vec3
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)
    size_m: Vec3

    @model_validator(mode="after")
    def _check(self) -> BoxSpec:
        if min(self.size_m) <= 0.0:
            raise ValueError(f"size_m {list(self.size_m)}: every side must be positive")
        return self


class JawGripperSpec(_GripperCommon):
    """One moving jaw on a revolute joint against a fixed one, both in the arm's URDF
    (:mod:`pipeline.robot.jaw_gripper`). Pads: +y towards the other pad, +z towards the tip."""

    kind: Literal["jaw"]
    hand_link: str = Field(description="the hand, which carries the fixed jaw")
    jaw_joint: str = Field(description="the moving jaw's revolute joint")
    fixed_pad: BoxSpec = Field(description="the fixed jaw's pad, in the hand link's frame")
    moving_pad: BoxSpec = Field(description="the moving jaw's pad, in the jaw link's frame")
    body: tuple[BoxSpec, ...] = Field((), description="the hand's collision boxes besides the pad (hand frame)")
    approach_opening_m: float = Field(gt=0.002, le=0.3, description="the gap a grasp opens to; the TCP is its middle")


GripperSpec = Annotated[UrdfGripperSpec | ParallelGripperSpec | JawGripperSpec, Field(discriminator="kind")]
GRIPPER_KINDS = ("urdf", "parallel", "jaw")
"""``gripper.kind`` values."""


class MountSpec(_Spec):
    """Flange link -> gripper base, a fixed transform (translation m, roll-pitch-yaw deg, URDF order)."""

    xyz_m: Vec3 = (0.0, 0.0, 0.0)
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)


class RobotSpec(_Spec):
    """The contents of ``robots/<name>.yaml`` (module notes); the flat names below are what the
    rest of the pipeline reads."""

    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    arm: ArmSpec
    gripper: GripperSpec
    mount: MountSpec = MountSpec()
    cell: dict[str, Any] = Field(
        default_factory=dict, description="config overrides for this arm's cell (dotted keys), under --set"
    )

    @model_validator(mode="after")
    def _check(self) -> RobotSpec:
        if self.gripper.kind == "parallel" and self.arm.flange_link is None:
            raise ValueError("arm.flange_link: a generated gripper needs the link it is mounted on")
        return self

    # --- the flat view the pipeline reads ----------------------------------------------------------

    @property
    def base_link(self) -> str:
        return self.arm.base_link

    @property
    def arm_joints(self) -> tuple[str, ...]:
        return self.arm.joints

    @property
    def home_deg(self) -> tuple[float, ...]:
        return self.arm.home_deg

    @property
    def home_rad(self) -> np.ndarray:
        """(n_arm,) home pose, radians."""
        return np.radians(np.asarray(self.arm.home_deg, dtype=float))

    @property
    def max_velocity_rad_s(self) -> tuple[float, ...]:
        return self.arm.max_velocity_rad_s

    @property
    def max_acceleration_rad_s2(self) -> tuple[float, ...]:
        return self.arm.max_acceleration_rad_s2

    @property
    def max_jerk_rad_s3(self) -> tuple[float, ...]:
        return self.arm.max_jerk_rad_s3

    @property
    def max_arm_force_scale(self) -> float:
        return self.arm.max_force_scale

    @property
    def srdf(self) -> str | None:
        return self.arm.srdf

    @property
    def hand_link(self) -> str:
        g = self.gripper
        return g.hand_link if isinstance(g, UrdfGripperSpec | JawGripperSpec) else parallel_gripper.BASE_LINK

    @property
    def tcp_link(self) -> str:
        g = self.gripper
        return g.tcp_link if isinstance(g, UrdfGripperSpec) else parallel_gripper.TCP_LINK

    @property
    def finger_joints(self) -> tuple[str, ...]:
        """The gripper's moving joints: two fingers, or (``kind: jaw``) the one jaw."""
        g = self.gripper
        if isinstance(g, JawGripperSpec):
            return (g.jaw_joint,)
        return g.finger_joints if isinstance(g, UrdfGripperSpec) else parallel_gripper.FINGER_JOINTS

    @property
    def finger_lateral_friction(self) -> float:
        return self.gripper.lateral_friction

    @property
    def finger_rolling_friction(self) -> float:
        return self.gripper.rolling_friction

    @property
    def finger_spinning_friction(self) -> float:
        return self.gripper.spinning_friction

    @property
    def finger_speed_m_s(self) -> float:
        return self.gripper.speed_m_s

    @property
    def grip_force_n(self) -> float:
        return self.gripper.force_n


def robot_path(name_or_path: str) -> str:
    """``--robot`` value -> the spec file: a shipped name (``ur5``) or a path (``my_arm.yaml``).

    Raises:
        ConfigError: a bare name that is no shipped robot.
    """
    value = str(name_or_path)
    if value.endswith((".yaml", ".yml")) or "/" in value or "\\" in value:
        return value
    if value in shipped_robots():
        return f"{ROBOTS_DIR}/{value}.yaml"
    raise ConfigError(f"unknown robot {value!r}: one of {', '.join(shipped_robots())}, or a path to a robot YAML")


def load_spec(path: str | Path) -> RobotSpec:
    """Read and validate a robot YAML (a shipped name's file, ``robots/ur5.yaml``, or a user's file:
    :func:`pipeline.resources.locate`). A file-path URDF is made absolute from the spec's folder."""
    path = locate(path)
    if not path.is_file():
        raise ConfigError(f"robot description not found: {path}")
    try:
        raw = parse_yaml(read_text_file(path, "robot description")) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"robot description {path} {yaml_problem(exc)}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{path.name}: a robot description is a mapping (name, arm, gripper, ...)")
    if "arm" not in raw and "arm_joints" in raw:
        raise ConfigError(
            f"{path.name}: the flat robot format was replaced by arm/gripper/mount sections (docs/robots.md)"
        )
    arm = raw.get("arm")
    if isinstance(arm, dict) and arm.get("distribution") is None:
        for key in ("urdf", "srdf", "package_dir"):
            value = arm.get(key)
            if isinstance(value, str) and not Path(value).expanduser().is_absolute() and split_installed(value) is None:
                arm[key] = str(path.parent / Path(arm[key]).expanduser())
    try:
        return RobotSpec.model_validate(raw)
    except ValidationError as err:
        first = err.errors()[0]
        parts = [str(p) for p in first["loc"]]
        if len(parts) > 1 and parts[0] == "gripper" and parts[1] in GRIPPER_KINDS:
            del parts[1]  # the discriminator's tag
        loc = ".".join(parts)
        raise ConfigError(f"{path.name}: {loc}: {first['msg'].removeprefix('Value error, ')}") from None


__all__ = [
    "ArmSpec",
    "BoxSpec",
    "GripperSpec",
    "JawGripperSpec",
    "MountSpec",
    "ParallelGripperSpec",
    "RobotSpec",
    "UrdfGripperSpec",
    "load_spec",
    "robot_path",
    "shipped_robots",
]
