<?xml version="1.0"?>
<!-- A lying steel rod, 12 mm x 150 mm, written as a user would: a URDF <cylinder> (axis along the
     link's x), no rolling or spinning friction given. -->
<robot name="rod_12mm">
  <link name="rod">
    <inertial>
      <mass value="0.133"/>
      <inertia ixx="2.39e-6" iyy="2.50e-4" izz="2.50e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.006" length="0.15"/></geometry>
      <material name="steel"><color rgba="0.55 0.57 0.6 1"/></material>
    </visual>
    <collision>
      <origin rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.006" length="0.15"/></geometry>
    </collision>
  </link>
</robot>
