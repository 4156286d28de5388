# The Franka Emika Panda with its hand, as shipped by the pip package example-robot-data.
# Nothing of the robot is copied into this repo: the URDF and meshes are read from the installed
# package (package:// paths resolve to <distribution>/<share_dir>/...). docs/robots.md: the keys.
name: panda
arm:
  distribution: example-robot-data                       # pip distribution holding the description
  share_dir: cmeel.prefix/share/example-robot-data        # package://example-robot-data/ resolves here
  urdf: robots/panda_description/urdf/panda.urdf          # relative to share_dir
  srdf: robots/panda_description/srdf/panda.srdf          # its disable_collisions pairs are not self-checked
  base_link: panda_link0
  flange_link: panda_link8
  joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  # Home: the SRDF "default" (ready) pose; it keeps the arm out of the camera's view (tested).
  home_deg: [0.0, -45.0, 0.0, -135.0, 0.0, 90.0, 45.0]
  # Velocity: the URDF's (checked at load); acceleration and jerk: Franka's published joint-space
  # limits (Franka Control Interface documentation, "Limits for Panda").
  max_velocity_rad_s: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
  max_acceleration_rad_s2: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
  max_jerk_rad_s3: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]
  max_force_scale: 1.0                                   # share of the URDF joint effort the motors may use

gripper:
  kind: urdf                                             # the Panda hand is in the arm's URDF
  hand_link: panda_hand
  tcp_link: panda_hand_tcp                               # between the finger pads, z out of the hand
  finger_joints: [panda_finger_joint1, panda_finger_joint2]   # PyBullet ignores <mimic>: both are commanded
  # Contact settings that keep pinch grasps of thin objects from tilting and rolling.
  lateral_friction: 1.0
  rolling_friction: 0.05     # enough that an off-centre grasp on a thin plate does not turn it
  spinning_friction: 0.05    # out of the pads
  speed_m_s: 0.1             # closing speed of each finger (velocity control)
  # Force each finger pushes with when blocked (Franka: 70 N continuous). At 240 Hz the velocity motor
  # reaches at most about speed_m_s x 536 kg/s, so a larger force needs a larger finger speed
  # (tests/robot/test_robot.py checks the force reached). Not more than 20 N: a harder squeeze tilts
  # thin plates out of the pads.
  force_n: 20.0
