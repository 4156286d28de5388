# The LeRobot SO-101 arm (example-robot-data's URDF) with its own jaw: one moving jaw on a revolute
# joint against a fixed one (gripper: kind: jaw). A small arm: its cell (the camera, the place spot,
# the primitives' size) is set to its workspace; it reaches top-down from 0.12 to 0.28 m out and only
# up to about 10 cm up. docs/robots.md, "The SO-101", has how its jaw is modelled and its figures.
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
  # Pads: the jaws' grip ridges, measured from the meshes (each jaw's inner face is 2 mm proud over
  # its last 10 mm), as boxes from the tip 40 mm up the jaw (the jaw's faces above lie behind them),
  # 10 mm wide (the ridges taper from 12 to 4 mm) and 8 mm thick; the moving pad at jaw angle 0,
  # where its ridge is parallel to the fixed one. Shut, they stop 1.7 mm apart (the meshes: 2.3 mm).
  fixed_pad: {xyz_m: [-0.0119, -0.0002, -0.0844], rpy_deg: [180.0, 0.0, 90.0], size_m: [0.010, 0.008, 0.04]}
  moving_pad: {xyz_m: [-0.0083, -0.062, 0.019], rpy_deg: [0.0, -90.0, 90.0], size_m: [0.010, 0.008, 0.04]}
  body:   # the servo and the fixed jaw's root, in place of the hand's meshes
    - {xyz_m: [-0.0024, -0.0022, -0.0171], size_m: [0.065, 0.052, 0.038]}
    - {xyz_m: [-0.0234, -0.0002, -0.0471], size_m: [0.019, 0.022, 0.022]}
  approach_opening_m: 0.035                    # it opens to 36.5 mm with its pads within 0.5 rad of parallel
  force_n: 10.0
  speed_m_s: 0.05
cell:
  scene.camera.position_m: [0.21, 0.0, 0.5]     # 0.27 m of table seen, from 8 cm in front of the base
  objects.reach_min_m: 0.15                    # objects' centroids where the arm reaches them top-down
  objects.reach_max_m: 0.25
  task.place_pose: {x_m: 0.08, y_m: -0.2, yaw_deg: null}   # beside the view, set down as grasped
  robot.grasp_openings_m: [0.035]
  locate.preshape_clearance_m: 0.001           # the jaws descend 1 mm clear of the object: the moving pad's tip rises 0.2 mm per mm it closes
  robot.ik_max_iterations: 300                 # five joints: the damped steps converge more slowly
  robot.ik_tolerance_deg: 0.001                # ... and stop 1e-3 deg short (the Panda's 1e-4 deg takes them 2-3x the steps)
  motion.pregrasp_height_m: 0.04               # it reaches top-down only up to about 10 cm above the table
  motion.lift_height_m: 0.05
  task.lift_min_m: 0.03
  calibration.board_square_m: 0.016            # calibrate: a checkerboard and touched markers sized to the view and the reach
  calibration.max_offset_m: 0.03
  calibration.marker_fov_fraction: 0.4
  objects.primitive_scale: 0.5                 # generated primitives at half size: sections of 4-30 mm for its 36 mm jaw ...
  objects.primitive_height_max_m: 0.05         # ... and none taller than 5 cm (it lifts them 5 cm; top-down it reaches 10 cm up)
