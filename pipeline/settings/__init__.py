"""Run settings: the config schema, its loading and its overrides.

One package, by concept:

- :mod:`.yaml_io` reads YAML within limits (size, values, depth) and names the problem in one line;
- :mod:`.loading` merges the shipped defaults, a user's file and ``--set`` overrides, and validates;
- :mod:`.base` is the base of every section and the value types several sections share;
- the sections, grouped by the stage that reads them: :mod:`.sensing` (scene, camera, sensor),
  :mod:`.perception` (perception, detector, grasp choice), :mod:`.robot` (robot, locate, motion),
  :mod:`.calibration`, :mod:`.objects`, :mod:`.task` (task, faults, clearing, dataset),
  :mod:`.report` (video, report);
- :mod:`.model` is :class:`Settings`, every section of one run and the checks that span sections.

Importing this package loads pydantic and PyYAML only: nothing of the simulator or the plots.
"""

from __future__ import annotations

from .base import BoardCount, GridCount, Rgba, Section, Vec3
from .calibration import CalibrationSettings
from .episodes import RecordSettings
from .loading import DEFAULT_CONFIG_PARTS, MAX_MESSAGE_CHARS, default_config, load_settings, shown, validate_settings
from .model import Settings
from .objects import ObjectPose, ObjectsSettings
from .perception import (
    BINARIZATIONS,
    MIN_GRADE_DEG,
    Binarization,
    DetectorSettings,
    GraspChoiceSettings,
    GraspRule,
    Inclination,
    MaskSource,
    PerceptionSettings,
    TablePlane,
)
from .report import ReportSettings, VideoSettings
from .robot import DetectorBox, LocateSettings, MotionSettings, RobotSettings
from .sensing import (
    SENSORS,
    TABLE_TEXTURES,
    CameraRigSettings,
    CameraSettings,
    Matrix4,
    SceneSettings,
    Sensor,
    StereoSettings,
    TableTexture,
    camera_sees_table,
    optical_axis,
    render_problem,
    rigid_problem,
)
from .task import (
    ASSET_SOURCES,
    FAULT_NEUTRAL,
    LAYOUTS,
    AssetSource,
    ClearSettings,
    DatasetSettings,
    FaultSettings,
    Layout,
    PickRule,
    PlacePose,
    TaskSettings,
    check_scene_count,
)
from .yaml_io import (
    MAX_YAML_BYTES,
    MAX_YAML_DEPTH,
    MAX_YAML_VALUES,
    YamlLimitError,
    parse_yaml,
    read_text_file,
    yaml_problem,
)

__all__ = [
    "Matrix4",
    "rigid_problem",
    "ASSET_SOURCES",
    "BINARIZATIONS",
    "DEFAULT_CONFIG_PARTS",
    "FAULT_NEUTRAL",
    "LAYOUTS",
    "MAX_MESSAGE_CHARS",
    "MAX_YAML_BYTES",
    "MAX_YAML_DEPTH",
    "MAX_YAML_VALUES",
    "MIN_GRADE_DEG",
    "SENSORS",
    "TABLE_TEXTURES",
    "AssetSource",
    "Binarization",
    "BoardCount",
    "CalibrationSettings",
    "CameraRigSettings",
    "CameraSettings",
    "ClearSettings",
    "DatasetSettings",
    "DetectorBox",
    "DetectorSettings",
    "FaultSettings",
    "GraspChoiceSettings",
    "GraspRule",
    "GridCount",
    "Inclination",
    "Layout",
    "LocateSettings",
    "MaskSource",
    "MotionSettings",
    "ObjectPose",
    "ObjectsSettings",
    "PerceptionSettings",
    "PickRule",
    "PlacePose",
    "ReportSettings",
    "Rgba",
    "RobotSettings",
    "SceneSettings",
    "Section",
    "Sensor",
    "Settings",
    "StereoSettings",
    "TablePlane",
    "TableTexture",
    "TaskSettings",
    "Vec3",
    "VideoSettings",
    "RecordSettings",
    "YamlLimitError",
    "camera_sees_table",
    "check_scene_count",
    "default_config",
    "load_settings",
    "optical_axis",
    "render_problem",
    "parse_yaml",
    "read_text_file",
    "shown",
    "validate_settings",
    "yaml_problem",
]
