# WORK IN PROGRESS (issue 21): not a shipped robot (`--robot so101` does not find it; use the path).
# The paper's five x 20 from seed 14000: 75 of 100 (the pliers and the three scissors 90-100 %, the
# scalpel's thin handle never); 100 primitives at half size from 14000: 81 of 100. The target is
# 90 % each. calibrate passes (touch max 0.05 mm).
# docs/robots.md, "The SO-101", says where it stands.
#
# The LeRobot SO-101 arm (example-robot-data's URDF) with its own jaw: one moving jaw on a revolute
# joint against a fixed one (gripper: kind: jaw). A small arm: its cell (the camera, the place spot)
# is set to its workspace; it reaches top-down from 0.12 to 0.28 m out and only up to about 9 cm up.
name: so101
arm:
  distribution: example-robot-data
  share_dir: cmeel.prefix/share/example-robot-data
  urdf: robots/so_arm_description/urdf/so101.urdf
  base_link: base_link
  joints: [shoulder_pan, shoulder_lift, elbow_flex, wrist_flex, wrist_roll]
  home_deg: [90.0, -20.0, -5.0, 94.0, 0.0]       # turned to the place side, the hand up and pointing down: out of view
  # Feetech STS3215 servos: about 0.22 s per 60 deg at 7.4 V (4.7 rad/s); acceleration and jerk
  # are the project's.
  max_velocity_rad_s: [3.0, 3.0, 3.0, 3.0, 3.0]
  max_acceleration_rad_s2: [10.0, 10.0, 10.0, 15.0, 15.0]
  max_jerk_rad_s3: [5000.0, 5000.0, 5000.0, 7500.0, 7500.0]
gripper:
  kind: jaw
  hand_link: gripper_link
  jaw_joint: gripper
  # Pads measured from the jaws' meshes: the fixed jaw's inner face and the moving jaw's at 0.1 rad,
  # where the two are parallel; 14 mm wide, 8 mm thick, the last 40 mm of each jaw. (Closed, the
  # pads then stop 5.9 mm apart: thinner sections, the scalpel's, are not held.)
  fixed_pad: {xyz_m: [-0.0139, -0.0002, -0.0781], rpy_deg: [180.0, 0.0, 90.0], size_m: [0.014, 0.008, 0.04]}
  moving_pad: {xyz_m: [-0.00556, -0.05444, 0.01902], rpy_deg: [0.0, -90.0, 84.27], size_m: [0.014, 0.008, 0.04]}
  body:   # the servo and the fixed jaw's root, in place of the hand's meshes
    - {xyz_m: [-0.0024, -0.0022, -0.0171], size_m: [0.065, 0.052, 0.038]}
    - {xyz_m: [-0.0234, -0.0002, -0.0471], size_m: [0.019, 0.022, 0.022]}
  approach_opening_m: 0.04
  force_n: 10.0
  speed_m_s: 0.05
cell:
  scene.camera.position_m: [0.21, 0.0, 0.5]     # 0.27 m of table seen, from 8 cm in front of the base
  objects.reach_min_m: 0.15                    # objects' centroids where the arm reaches them top-down
  objects.reach_max_m: 0.25
  task.place_pose: {x_m: 0.08, y_m: -0.2, yaw_deg: null}   # beside the view, set down as grasped
  robot.grasp_openings_m: [0.04]
  robot.ik_max_iterations: 300                 # five joints: the damped steps converge more slowly
  robot.ik_tolerance_deg: 0.001                # ... and stop 1e-3 deg short (the Panda's 1e-4 deg takes them 2-3x the steps)
  motion.pregrasp_height_m: 0.04               # it reaches top-down only up to about 9 cm above the table
  motion.lift_height_m: 0.05
  task.lift_min_m: 0.03
  calibration.board_square_m: 0.016            # calibrate: a checkerboard and touched markers sized to the view and the reach
  calibration.max_offset_m: 0.03
  calibration.marker_fov_fraction: 0.4
  objects.primitive_scale: 0.5                 # generated primitives at half size: sections of 4-30 mm for its 4 cm jaw
