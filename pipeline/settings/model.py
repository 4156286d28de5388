""":class:`Settings`, every section of one run, and the checks that span sections."""

from __future__ import annotations

from pydantic import model_validator

from .base import Section
from .calibration import CalibrationSettings
from .episodes import RecordSettings
from .objects import ObjectsSettings
from .perception import DetectorSettings, GraspChoiceSettings, PerceptionSettings
from .report import ReportSettings, VideoSettings
from .robot import LocateSettings, MotionSettings, RobotSettings
from .sensing import CameraSettings, SceneSettings, camera_sees_table
from .task import ClearSettings, DatasetSettings, FaultSettings, TaskSettings


class Settings(Section):
    """All settings of one run. Sections mirror the pipeline's modules."""

    detector: DetectorSettings
    scene: SceneSettings
    camera: CameraSettings
    robot: RobotSettings
    perception: PerceptionSettings
    grasp_choice: GraspChoiceSettings
    locate: LocateSettings
    calibration: CalibrationSettings
    objects: ObjectsSettings
    motion: MotionSettings
    task: TaskSettings
    video: VideoSettings
    record: RecordSettings
    faults: FaultSettings
    clear: ClearSettings
    dataset: DatasetSettings
    report: ReportSettings

    @model_validator(mode="after")
    def _check_camera_model(self) -> Settings:
        """The trusted camera model may be off (to rehearse a bad calibration) but must still be a
        camera above the table looking at it, or nothing can be deprojected onto it."""
        c, rig = self.camera, self.scene.camera
        if c.position_m is not None or c.rpy_deg is not None:
            position = c.position_m if c.position_m is not None else rig.position_m
            rpy = c.rpy_deg if c.rpy_deg is not None else rig.rpy_deg
            try:
                camera_sees_table(self.scene, "camera", position, rpy, rig.near_m, rig.far_m)
            except ValueError as exc:
                raise ValueError(f"(the trusted model) {exc}") from None
        if c.intrinsics is not None:
            size = self.scene.rendered_size(1)
            if (c.intrinsics.width, c.intrinsics.height) != size:
                raise ValueError(
                    f"camera.intrinsics are for a {c.intrinsics.width} x {c.intrinsics.height} image; the camera "
                    f"(scene.camera) gives {size[0]} x {size[1]}: calibrate this camera, or set its size"
                )
        if self.clear.hand_clearance_m >= self.locate.hand_clearance_m:
            raise ValueError(
                f"clear.hand_clearance_m = {self.clear.hand_clearance_m:g} must be below locate.hand_clearance_m "
                f"({self.locate.hand_clearance_m:g}): the hand passes that far above the grasped object's own top, "
                "so every grasp would count as too close"
            )
        return self
