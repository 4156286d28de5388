<?xml version="1.0"?>
<!-- A lying plastic bottle, 60 mm body, 26 mm neck, 200 mm long, written as a user would: two URDF
     <cylinder> shapes on one link (axis along the link's x), no rolling or spinning friction. The
     origin is the body's centre; PyBullet takes the centre of mass from <inertial>. -->
<robot name="bottle_lying">
  <link name="bottle">
    <inertial>
      <origin xyz="0.01 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1.35e-4" iyy="7.9e-4" izz="7.9e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.03" length="0.15"/></geometry>
      <material name="pet"><color rgba="0.2 0.55 0.3 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.013" length="0.05"/></geometry>
      <material name="cap"><color rgba="0.9 0.9 0.9 1"/></material>
    </visual>
    <collision>
      <origin rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.03" length="0.15"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.013" length="0.05"/></geometry>
    </collision>
  </link>
</robot>
