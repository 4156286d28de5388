"""Locate, plan and move: the robot and its IK, the grasp pixel made a TCP pose, and the motion of the cycle."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from .base import Section
from .perception import Inclination

DetectorBox = Literal["derived", "config"]
"""Where the detector's box A x B comes from (``robot.detector_box``)."""


class RobotSettings(Section):
    """Which robot, how its IK is solved, and where the detector's box size comes from."""

    description: str = Field(..., description="robot description YAML, relative to the repo")
    ik_tolerance_m: float = Field(..., gt=0.0, le=1e-3, description="IK position tolerance (path and endpoints), m")
    ik_tolerance_deg: float = Field(
        ..., gt=0.0, le=1.0, description="IK orientation tolerance (path and endpoints), deg"
    )
    ik_max_iterations: int = Field(..., ge=1, le=10000, description="IK damped-least-squares steps per start")
    ik_restarts: int = Field(
        ..., ge=0, le=64, description="isolated IK targets: cold restarts (home, seed, fixed offsets)"
    )
    ik_restart_spread: float = Field(
        ..., gt=0.0, le=1.0, description="cold restarts: offset by up to this share of each joint's half range"
    )
    ik_max_step: float = Field(
        ..., gt=0.0, le=10.0, description="largest task-space correction per IK step (norm of the 6-vector, m and rad)"
    )
    ik_damping_min: float = Field(..., gt=0.0, le=1.0, description="least damping lambda of an IK step")
    ik_damping_gain: float = Field(
        ..., ge=0.0, le=100.0, description="lambda^2 = ik_damping_min^2 + ik_damping_gain * |error|^2 (m, rad)"
    )
    ik_branch_starts: int = Field(
        ..., ge=1, le=256, description="an endpoint whose solution runs an arm link into the table: further starts"
    )
    ik_move_samples: int = Field(
        ..., ge=1, le=100, description="... the joint move to it checked at this many points, the end included"
    )
    ik_table_clearance_m: float = Field(
        ..., ge=-0.05, le=0.1, description="... arm links (not the gripper) at least this far above the table top, m"
    )
    ik_camera_clearance_m: float = Field(
        ..., ge=0.0, le=1.0, description="... and every link at least this far from the camera's optical centre, m"
    )
    settle_steps: int = Field(..., ge=1, description="max physics steps for a position-controlled move")
    settle_tolerance_rad: float = Field(
        ..., gt=0.0, le=0.1, description="a position-controlled move ends with every joint this close, rad"
    )
    settle_rest_speed_per_s: float = Field(
        ..., gt=0.0, le=1000.0, description="... and slower than this many tolerances per second"
    )
    settle_solver_residual: float = Field(
        ..., gt=0.0, le=1.0, description="... with the solver run to this residual (N s), not the scene's early stop"
    )
    detector_box: DetectorBox = Field(
        ...,
        description="detector A/B: derived from the gripper and camera, or detector.A/B",
    )
    min_section_m: float = Field(
        ..., gt=0.0, le=0.05, description="derived box: thinnest graspable section, m (sets Pmin)"
    )
    grasp_openings_m: tuple[float, ...] = Field(
        ..., min_length=1, max_length=6, description="jaw openings tried in turn (A follows); clipped to the maximum"
    )
    inclination: Inclination = Field(
        ...,
        description="derived box: step 10 from the ellipse (paper) or the section's edges",
    )
    box_stride_m: float = Field(..., gt=0.0, le=0.1, description="derived box: displacement between cuts, m")
    finer_retries: int = Field(
        ..., ge=0, le=6, description="no grip zone: search again with half the stride, this often"
    )


class LocateSettings(Section):
    """Pixel grasp -> TCP pose: where the jaws close and how deep the pads go.

    The pads' centre goes to ``pad_centre_fraction`` of the object's height under the grasp (the
    highest point between the jaws), but the pad ends stay at least ``table_clearance_m`` above the
    table and the hand at least ``hand_clearance_m`` above the object's top.
    """

    pad_centre_fraction: float = Field(..., ge=0.0, le=1.0, description="pad centre height as a share of the object's")
    min_grip_depth_m: float = Field(..., ge=0.0, le=0.05, description="pad ends at least this far below the top, m")
    hand_clearance_m: float = Field(
        ..., ge=0.0, le=0.05, description="gap kept between the hand and the object's top, m"
    )
    table_clearance_m: float = Field(..., ge=0.0, le=0.05, description="lowest pad end above the table, m")
    depth_window_px: int = Field(
        ..., ge=0, le=50, description="half window (camera px) searched for the highest surface"
    )
    height_sample_m: float = Field(
        ..., gt=0.0, le=0.02, description="spacing of the height samples between the jaws, m"
    )
    preshape_clearance_m: float | None = Field(
        ...,
        ge=0.0,
        le=0.05,
        description="free gap each side of the object's width the jaws descend with, m (None: the approach opening)",
    )


class MotionSettings(Section):
    """Planning and execution of the pick-and-place cycle (ruckig limits, heights, durations).

    Joint limits come from the robot description, scaled by ``speed_factor`` (velocity x f,
    acceleration x f^2, jerk x f^3). Straight TCP lines use the Cartesian limits below.
    """

    speed_factor: float = Field(..., gt=0.0, le=1.0, description="share of the robot's joint limits used")
    cartesian_speed_m_s: float = Field(..., gt=0.0, le=2.0)
    cartesian_accel_m_s2: float = Field(..., gt=0.0, le=20.0)
    cartesian_jerk_m_s3: float = Field(..., gt=0.0, le=1000.0)
    yaw_speed_deg_s: float = Field(..., gt=0.0, le=720.0)
    yaw_accel_deg_s2: float = Field(..., gt=0.0, le=5000.0)
    yaw_jerk_deg_s3: float = Field(..., gt=0.0, le=100000.0)
    replan_speed_scale: float = Field(
        ..., gt=0.0, lt=1.0, description="a line over the joint limits is re-planned with its limits scaled by this"
    )
    max_replans: int = Field(..., ge=0, le=100, description="slower re-plans before a straight line is infeasible")
    pregrasp_height_m: float = Field(..., gt=0.0, le=0.5, description="TCP height above the grasp to descend from")
    lift_height_m: float = Field(..., gt=0.0, le=0.5, description="straight lift after closing")
    approach_drop_m: float = Field(
        ..., ge=0.0, le=0.5, description="among other objects the pre-grasp is reached straight down from this high, m"
    )
    obstacle_clearance_m: float = Field(
        ..., ge=0.0, le=0.5, description="pads and a lifted object pass this far above other objects, m"
    )
    retreat_height_m: float = Field(..., gt=0.0, le=0.5, description="straight retreat after releasing")
    settle_max_s: float = Field(
        ..., gt=0.0, le=5.0, description="longest wait for the dropped object to come to rest before the capture, s"
    )
    close_max_s: float = Field(
        ..., gt=0.0, le=5.0, description="longest wait for the fingers to stop on the object at full force, s"
    )
    grip_force_fraction: float = Field(
        ..., gt=0.0, le=1.0, description="gripped: both finger forces at least this share of robot grip_force_n ..."
    )
    grip_stall_m: float = Field(..., gt=0.0, le=0.01, description="... and the pad gap changing by less than this ...")
    grip_settle_steps: int = Field(..., ge=1, le=1000, description="... over this many physics steps")
    hold_s: float = Field(..., ge=0.0, le=10.0, description="hold after lifting, before the grasp check, s")
    turn_at_lift: bool = Field(..., description="make the place turn right after the lift and check it by the pad gap")
    turn_check_min_deg: float = Field(
        ..., ge=0.0, le=90.0, description="a smaller place turn goes in the transport, deg"
    )
    turn_settle_s: float = Field(..., ge=0.0, le=10.0, description="shortest hold after the turn, s")
    contact_refresh_steps: int = Field(
        ..., ge=0, le=10000, description="steps between looks at the held object's contacts (0: never)"
    )
    contact_refresh_deg: float = Field(
        ..., ge=0.0, le=180.0, description="hand turn after which the pads' contacts are found afresh, deg"
    )
    bump_gap_m: float = Field(
        ...,
        gt=0.0,
        le=0.05,
        description="open fingers pushed this far off their opening on the way down hit the object, m",
    )
    drop_gap_m: float = Field(
        ..., gt=0.0, le=0.05, description="pads closing this much over the transport dropped it, m"
    )
    empty_gap_m: float = Field(
        ..., ge=0.0, le=0.05, description="pads nearer than this after the transport hold nothing, m"
    )
    turn_slip_gap_m: float = Field(
        ...,
        gt=0.0,
        le=0.05,
        description="pad gap change over the turn and hold that says the object turned in the pads, m",
    )
    release_max_s: float = Field(..., gt=0.0, le=5.0, description="longest wait for the fingers to open, s ...")
    release_check_m: float = Field(
        ..., gt=0.0, le=0.1, description="the rise after the release before the load is read, m"
    )
    release_load_fraction: float = Field(
        ..., gt=0.0, le=1.0, description="a load above this share of the weight held: still in the hand"
    )
    release_load_min_n: float = Field(
        ..., gt=0.0, le=100.0, description="... or above this, whatever was held: still in the hand, N"
    )
    release_retries: int = Field(..., ge=0, le=10, description="times the hand goes back down, opens wide and shakes")
    release_shake_deg: float = Field(
        ..., ge=0.0, le=90.0, description="the shake's turn each way about the tool axis, deg"
    )
    open_tolerance_m: float = Field(
        ..., gt=0.0, le=0.01, description="... open: the pad gap this close to its target, m"
    )
    place_approach_m: float = Field(
        ..., gt=0.0, le=0.1, description="the place line stops this far above the expected touch-down, m ..."
    )
    place_overtravel_m: float = Field(
        ..., gt=0.0, le=0.1, description="... then a guarded line goes on at most this far below it, m ..."
    )
    set_down_speed_m_s: float = Field(..., gt=0.0, le=0.5, description="... at this speed, m/s ...")
    contact_load_fraction: float = Field(
        ...,
        gt=0.0,
        lt=1.0,
        description="... until the fingers' vertical load drops by this share of the held weight (touch-down)",
    )
    release_speed_m_s: float = Field(
        ..., gt=0.0, le=1.0, description="each finger opens at most this fast at the release, m/s"
    )
    release_clearance_m: float = Field(
        ..., gt=0.0, le=0.04, description="the release opens to the held gap plus this on each side, m"
    )
    path_ik_max_error_m: float = Field(
        ..., gt=0.0, le=0.01, description="a path sample farther than this is out of reach, m"
    )
    path_ik_max_error_deg: float = Field(
        ..., gt=0.0, le=5.0, description="... or turned more than this (1e-3 rad), deg"
    )
    path_knot_spacing_m: float = Field(
        ..., gt=0.0, le=0.5, description="straight lines: IK knots at most this far apart, m"
    )
    path_knot_spacing_deg: float = Field(..., gt=0.0, le=90.0, description="... and this far apart in yaw, deg")
    path_max_deviation_m: float = Field(
        ..., gt=0.0, le=0.01, description="every control sample's TCP within this of the line, m"
    )
    path_max_deviation_deg: float = Field(..., gt=0.0, le=5.0, description="... and turned at most this, deg")
    path_max_refinements: int = Field(
        ..., ge=0, le=10, description="a spline off the line is redone with half the knot spacing, at most this often"
    )

    @model_validator(mode="after")
    def _check_release(self) -> MotionSettings:
        if self.release_check_m >= self.retreat_height_m:
            raise ValueError(
                f"release_check_m = {self.release_check_m:g}: must be less than retreat_height_m ({self.retreat_height_m:g})"
            )
        return self
