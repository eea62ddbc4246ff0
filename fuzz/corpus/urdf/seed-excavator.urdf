<?xml version="1.0"?>
<!-- A backhoe excavator for exmo's URDF import (docs/urdf.md). Its fixture has the eXact arm's
     link lengths; the link frames are turned against the links (non-zero rpy at every joint)
     and the joint axes are +y and -y, as real URDFs have them. Inertias and meshes are left out:
     the import reads only the kinematic chain and the limits. -->
<robot name="exmo_excavator">
  <link name="base_footprint"/>
  <link name="undercarriage"/>
  <link name="cab"/>
  <link name="boom"/>
  <link name="arm"/>
  <link name="bucket"/>
  <link name="bucket_tip"/>

  <joint name="undercarriage_mount" type="fixed">
    <parent link="base_footprint"/>
    <child link="undercarriage"/>
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
  </joint>
  <joint name="swing_joint" type="continuous">
    <parent link="undercarriage"/>
    <child link="cab"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="boom_joint" type="revolute">
    <parent link="cab"/>
    <child link="boom"/>
    <origin xyz="0.42 0.18 0.25" rpy="0 -0.3 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4952" upper="1.0708" effort="200000" velocity="0.45"/>
  </joint>
  <joint name="arm_joint" type="revolute">
    <parent link="boom"/>
    <child link="arm"/>
    <origin xyz="1.96 0 0.6" rpy="3.141592653589793 0.9 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.1474" upper="0.9271" effort="120000" velocity="0.6"/>
  </joint>
  <joint name="bucket_joint" type="revolute">
    <parent link="arm"/>
    <child link="bucket"/>
    <origin xyz="1.02 -0.04 0.25" rpy="0 0.4 3.141592653589793"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-5.2893" upper="-1.6395" effort="80000" velocity="0.9"/>
  </joint>
  <joint name="bucket_tip_joint" type="fixed">
    <parent link="bucket"/>
    <child link="bucket_tip"/>
    <origin xyz="0.48 0 -0.3" rpy="0 0.7 0"/>
  </joint>
</robot>
