<?xml version="1.0"?>
<!-- Rover (UGV) of the UAV-UGV docking study (paper Sec. 7.2, eq. (61)).
     Body frame FRD (x forward, y right, z DOWN), world NED; the rover moves on the plane z = 0.
     m_r = 1 kg, J_r = 0.1 kg m^2 about the vertical axis (paper), CoM at the origin.
     Track width 0.30 m: right wheels' contact frame at y = +0.15 m, left at y = -0.15 m.
     The docking platform surface is 0.10 m above the rover origin (frame "dock", z = -0.10).
     Link "platform": the landing pad, a 0.50 x 0.40 m plate whose top surface is the "dock"
     frame (massless here: the rover's planar dynamics keep m_r, J_r of the paper).
     Frames "track_fr/fl/rr/rl": the ends of the tracks (x = +-0.20 m, y = +-0.15 m) that rest on
     the terrain (suspension-free contact). -->
<robot name="rover">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.1"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.50 0.34 0.10"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.50 0.34 0.10"/></geometry>
    </collision>
  </link>
  <link name="right_contact"/>
  <link name="left_contact"/>
  <link name="dock"/>
  <link name="platform">
    <visual>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.50 0.40 0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.50 0.40 0.01"/></geometry>
    </collision>
  </link>
  <link name="track_fr"/>
  <link name="track_fl"/>
  <link name="track_rr"/>
  <link name="track_rl"/>
  <joint name="right_contact_joint" type="fixed">
    <parent link="base_link"/><child link="right_contact"/>
    <origin xyz="0 0.15 0" rpy="0 0 0"/>
  </joint>
  <joint name="left_contact_joint" type="fixed">
    <parent link="base_link"/><child link="left_contact"/>
    <origin xyz="0 -0.15 0" rpy="0 0 0"/>
  </joint>
  <joint name="dock_joint" type="fixed">
    <parent link="base_link"/><child link="dock"/>
    <origin xyz="0 0 -0.10" rpy="0 0 0"/>
  </joint>
  <joint name="platform_joint" type="fixed">
    <parent link="base_link"/><child link="platform"/>
    <origin xyz="0 0 -0.10" rpy="0 0 0"/>
  </joint>
  <joint name="track_fr_joint" type="fixed">
    <parent link="base_link"/><child link="track_fr"/>
    <origin xyz="0.20 0.15 0" rpy="0 0 0"/>
  </joint>
  <joint name="track_fl_joint" type="fixed">
    <parent link="base_link"/><child link="track_fl"/>
    <origin xyz="0.20 -0.15 0" rpy="0 0 0"/>
  </joint>
  <joint name="track_rr_joint" type="fixed">
    <parent link="base_link"/><child link="track_rr"/>
    <origin xyz="-0.20 0.15 0" rpy="0 0 0"/>
  </joint>
  <joint name="track_rl_joint" type="fixed">
    <parent link="base_link"/><child link="track_rl"/>
    <origin xyz="-0.20 -0.15 0" rpy="0 0 0"/>
  </joint>
</robot>
