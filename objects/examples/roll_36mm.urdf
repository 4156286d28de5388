<?xml version="1.0"?>
<!-- A lying cardboard roll (a kitchen-towel core with some paper on it), 36 mm x 110 mm, written as
     a user would: a URDF <cylinder> (axis along the link's x), no rolling or spinning friction. -->
<robot name="roll_36mm">
  <link name="roll">
    <inertial>
      <mass value="0.06"/>
      <inertia ixx="9.72e-6" iyy="6.54e-5" izz="6.54e-5" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.018" length="0.11"/></geometry>
      <material name="card"><color rgba="0.72 0.55 0.35 1"/></material>
    </visual>
    <collision>
      <origin rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.018" length="0.11"/></geometry>
    </collision>
  </link>
</robot>
