<?xml version="1.0"?>
<robot name="massless_finger">
  <link name="pelvis"><inertial><origin xyz="0 0 0" rpy="0.1 -0.2 0.3"/><mass value="4.0"/><inertia ixx="0.0333333" ixy="0.00167" ixz="0.0" iyy="0.0166667" iyz="-0.00167" izz="0.0433333"/></inertial></link>
  <link name="left_hip"><inertial><origin xyz="0.0 0.01 0.0" rpy="0.1 -0.2 0.3"/><mass value="0.5"/><inertia ixx="0.000208333" ixy="2.08e-05" ixz="0.0" iyy="0.000208333" iyz="-2.08e-05" izz="0.000208333"/></inertial></link>
  <link name="left_thigh"><inertial><origin xyz="0.0 0.0 -0.15" rpy="0.1 -0.2 0.3"/><mass value="1.0"/><inertia ixx="0.00770833" ixy="4.17e-05" ixz="0.0" iyy="0.00770833" iyz="-4.17e-05" izz="0.000416667"/></inertial></link>
  <link name="left_shank"><inertial><origin xyz="0.01 0.0 -0.15" rpy="0.1 -0.2 0.3"/><mass value="0.8"/><inertia ixx="0.00610667" ixy="2.13e-05" ixz="0.0" iyy="0.00610667" iyz="-2.13e-05" izz="0.000213333"/></inertial></link>
  <link name="left_foot"><inertial><origin xyz="0 0 0" rpy="0.1 -0.2 0.3"/><mass value="0.2"/><inertia ixx="4.83333e-05" ixy="4.83e-06" ixz="0.0" iyy="0.000173333" iyz="-4.83e-06" izz="0.000208333"/></inertial></link>
  <joint name="left_hip_roll" type="revolute"><parent link="pelvis"/><child link="left_hip"/><origin xyz="0 0.1 -0.05" rpy="0.05 0 0"/><axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" effort="20" velocity="10"/></joint>
  <joint name="left_hip_pitch" type="revolute"><parent link="left_hip"/><child link="left_thigh"/><origin xyz="0 0 -0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="20" velocity="10"/></joint>
  <joint name="left_knee" type="revolute"><parent link="left_thigh"/><child link="left_shank"/><origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="20" velocity="10"/></joint>
  <joint name="left_ankle" type="fixed"><parent link="left_shank"/><child link="left_foot"/><origin xyz="0 0 -0.3" rpy="0 0 0"/></joint>
  <link name="right_hip"><inertial><origin xyz="0.0 0.01 0.0" rpy="0.1 -0.2 0.3"/><mass value="0.5"/><inertia ixx="0.000208333" ixy="2.08e-05" ixz="0.0" iyy="0.000208333" iyz="-2.08e-05" izz="0.000208333"/></inertial></link>
  <link name="right_thigh"><inertial><origin xyz="0.0 0.0 -0.15" rpy="0.1 -0.2 0.3"/><mass value="1.0"/><inertia ixx="0.00770833" ixy="4.17e-05" ixz="0.0" iyy="0.00770833" iyz="-4.17e-05" izz="0.000416667"/></inertial></link>
  <link name="right_shank"><inertial><origin xyz="0.01 0.0 -0.15" rpy="0.1 -0.2 0.3"/><mass value="0.8"/><inertia ixx="0.00610667" ixy="2.13e-05" ixz="0.0" iyy="0.00610667" iyz="-2.13e-05" izz="0.000213333"/></inertial></link>
  <link name="right_foot"><inertial><origin xyz="0 0 0" rpy="0.1 -0.2 0.3"/><mass value="0.2"/><inertia ixx="4.83333e-05" ixy="4.83e-06" ixz="0.0" iyy="0.000173333" iyz="-4.83e-06" izz="0.000208333"/></inertial></link>
  <joint name="right_hip_roll" type="revolute"><parent link="pelvis"/><child link="right_hip"/><origin xyz="0 -0.1 -0.05" rpy="0.05 0 0"/><axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" effort="20" velocity="10"/></joint>
  <joint name="right_hip_pitch" type="revolute"><parent link="right_hip"/><child link="right_thigh"/><origin xyz="0 0 -0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="20" velocity="10"/></joint>
  <joint name="right_knee" type="revolute"><parent link="right_thigh"/><child link="right_shank"/><origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="20" velocity="10"/></joint>
  <joint name="right_ankle" type="fixed"><parent link="right_shank"/><child link="right_foot"/><origin xyz="0 0 -0.3" rpy="0 0 0"/></joint>
  <link name="finger"/>
  <joint name="finger_joint" type="revolute"><parent link="left_foot"/><child link="finger"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
