<?xml version="1.0"?>
<robot name="seed">
  <link name="base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <visual><geometry><box size="0.4 0.2 0.1"/></geometry><material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>
    <collision><geometry><cylinder radius="0.1" length="0.2"/></geometry></collision>
  </link>
  <link name="left">
    <inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <link name="right">
    <inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="right.stl" scale="1 1 1"/></geometry></visual>
  </link>
  <link name="slider">
    <inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="left_joint" type="revolute">
    <origin xyz="0 0.15 0" rpy="0 0 3.14159"/><parent link="base"/><child link="left"/>
    <axis xyz="0 1 0"/><limit lower="-0.3" upper="0.3" effort="10" velocity="5"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <joint name="right_joint" type="continuous">
    <origin xyz="0 -0.15 0" rpy="0 0 0"/><parent link="base"/><child link="right"/>
    <axis xyz="0 1 0"/><mimic joint="left_joint" multiplier="-1.5" offset="0.1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <origin xyz="0.2 0 0"/><parent link="base"/><child link="slider"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/>
    <mimic joint="left_joint"/>
  </joint>
</robot>
