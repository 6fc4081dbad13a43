<?xml version="1.0"?>
<robot name="chest">
  <material name="wood"><color rgba="0.6 0.45 0.3 1"/></material>
  <material name="steel"><color rgba="0.7 0.7 0.72 1"/></material>
  <link name="carcass">
    <inertial><mass value="0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
    <visual><origin xyz="0.27 0 0.52"/><geometry><box size="0.5 0.6 1.04"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0.27 0 0.52"/><geometry><box size="0.5 0.6 1.04"/></geometry></collision>
  </link>
  <link name="drawer">
    <inertial><mass value="2"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
    <visual><origin xyz="0.01 0 0"/><geometry><box size="0.02 0.56 0.16"/></geometry><material name="wood"/></visual>
    <collision><origin xyz="0.01 0 0"/><geometry><box size="0.02 0.56 0.16"/></geometry></collision>
  </link>
  <link name="pull">
    <inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.16"/></geometry><material name="steel"/></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.006" length="0.16"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="carcass"/><child link="drawer"/><origin xyz="0 0 0.95"/><axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.35" effort="1000" velocity="2"/>
  </joint>
  <joint name="pull_mount" type="fixed">
    <parent link="drawer"/><child link="pull"/><origin xyz="-0.036 0 0" rpy="0 0 3.14159"/>
  </joint>
</robot>
