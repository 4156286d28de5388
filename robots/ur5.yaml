# A Universal Robots UR5 (example-robot-data's URDF) with the project's generated two-finger
# gripper of 85 mm stroke (gripper: kind: parallel; docs/robots.md).
name: ur5
arm:
  distribution: example-robot-data
  share_dir: cmeel.prefix/share/example-robot-data
  urdf: robots/ur_description/urdf/ur5_robot.urdf
  base_link: base_link
  flange_link: tool0                                     # ISO flange, z out of the wrist
  joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
  # Home: the hand above the table's near edge, pointing down, out of the camera's view (the Panda's home TCP pose).
  home_deg: [-20.8, -110.1, 79.7, -59.6, -90.0, -110.8]
  # Velocity: UR5 datasheet, 180 deg/s on every joint (the URDF allows 3.15-3.2 rad/s). UR publishes
  # no joint acceleration or jerk limits: these are the project's, the base joints the gentlest.
  max_velocity_rad_s: [3.14, 3.14, 3.14, 3.14, 3.14, 3.14]
  max_acceleration_rad_s2: [8.0, 8.0, 10.0, 15.0, 15.0, 15.0]
  max_jerk_rad_s3: [4000.0, 4000.0, 5000.0, 7500.0, 7500.0, 7500.0]
gripper:
  kind: parallel           # the generated gripper's defaults: 85 mm stroke, 50 mm fingers, 20 N, 0.1 m/s
mount:
  xyz_m: [0.0, 0.0, 0.0]
  rpy_deg: [0.0, 0.0, 0.0]
