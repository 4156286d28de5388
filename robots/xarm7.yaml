# A UFactory xArm7 (example-robot-data's URDF) with the project's generated two-finger gripper of
# 85 mm stroke (gripper: kind: parallel; docs/robots.md).
name: xarm7
arm:
  distribution: example-robot-data
  share_dir: cmeel.prefix/share/example-robot-data
  urdf: robots/xarm_description/urdf/xarm7.urdf
  base_link: link_base
  flange_link: link_eef                                  # the tool flange, z out of the wrist
  joints: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
  # Home: the hand above the table's near edge, pointing down, out of the camera's view (the Panda's home TCP pose).
  home_deg: [0.0, -27.1, 0.0, 75.4, 0.0, 102.5, 0.0]
  # Velocity: UFactory's 180 deg/s on every joint (the URDF's 3.14 rad/s). Acceleration and jerk:
  # the project's (UFactory publishes none per joint), the base joints the gentlest.
  max_velocity_rad_s: [3.14, 3.14, 3.14, 3.14, 3.14, 3.14, 3.14]
  max_acceleration_rad_s2: [8.0, 8.0, 10.0, 10.0, 15.0, 15.0, 15.0]
  max_jerk_rad_s3: [4000.0, 4000.0, 5000.0, 5000.0, 7500.0, 7500.0, 7500.0]
gripper:
  kind: parallel           # the generated gripper's defaults: 85 mm stroke, 50 mm fingers, 20 N, 0.1 m/s
