<?xml version="1.0"?>
<!-- A test excavator laid out as ROS excavator descriptions are (after xacro): a fixed base
     joint, a swing joint, a dummy tilt joint above the boom, boom, arm and bucket about ±y with a
     pitch in every origin, and a dummy revolute tip joint about x, as MoveIt configurations add.
     Its numbers are exmo's own, of the size of a 20 t machine. -->
<robot name="zx200_like">
  <link name="base_link"/>
  <link name="track_link"/>
  <link name="body_link"/>
  <link name="cab_link"/>
  <link name="boom_link"/>
  <link name="arm_link"/>
  <link name="bucket_link"/>
  <link name="bucket_end_link"/>
  <joint name="base_joint" type="fixed">
    <parent link="base_link"/>
    <child link="track_link"/>
    <origin xyz="0.02 0 0.05" rpy="0 0 0.1"/>
  </joint>
  <joint name="swing_joint" type="continuous">
    <parent link="track_link"/>
    <child link="body_link"/>
    <origin xyz="0.1 -0.03 1.12" rpy="0 0 0.05"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="cab_tilt_joint" type="revolute">
    <parent link="body_link"/>
    <child link="cab_link"/>
    <origin xyz="0.05 0 0.02" rpy="0 0.02 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="1" velocity="0.1"/>
  </joint>
  <joint name="boom_joint" type="revolute">
    <parent link="cab_link"/>
    <child link="boom_link"/>
    <origin xyz="0.23 -0.04 0.84" rpy="0 0.56 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.137" upper="-0.1" effort="500" velocity="6.16"/>
  </joint>
  <joint name="arm_joint" type="revolute">
    <parent link="boom_link"/>
    <child link="arm_link"/>
    <origin xyz="4.79 0.011 3.0" rpy="0 0.296 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.687" upper="-0.594" effort="500" velocity="6.16"/>
  </joint>
  <joint name="bucket_joint" type="revolute">
    <parent link="arm_link"/>
    <child link="bucket_link"/>
    <origin xyz="1.9 -0.024 2.18" rpy="0 -0.16 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.622" upper="2.372" effort="500" velocity="6.16"/>
  </joint>
  <joint name="bucket_end_joint" type="revolute">
    <parent link="bucket_link"/>
    <child link="bucket_end_link"/>
    <origin xyz="1.2 0 1" rpy="0.1 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="0.5"/>
  </joint>
</robot>
