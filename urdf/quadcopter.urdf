<?xml version="1.0"?>
<!-- Quadcopter of the UAV-UGV docking study (paper Sec. 7.1, eq. (60)).
     Frames follow the paper: body frame FRD (x forward, y right, z DOWN), world NED (z down).
     One rigid body; mass 1.0 kg (hover thrust 9.81 N < 12 N bound), CoM at the body origin,
     principal inertia diag(0.0123, 0.0123, 0.0224) kg m^2 (a 450 mm class frame).
     Rotor discs are visual only. The landing-gear bottom (touch point) is 0 m below the origin:
     the body origin is the docking reference point. Frames "skid_fr/fl/rl/rr": the four feet of
     the landing gear at x, y = +-0.10 m in the plane z = 0 (they touch the platform). -->
<robot name="quadcopter">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0123" ixy="0" ixz="0" iyy="0.0123" iyz="0" izz="0.0224"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 -0.04" rpy="0 0 0.7853981634"/>
      <geometry><box size="0.45 0.02 0.01"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 -0.04" rpy="0 0 -0.7853981634"/>
      <geometry><box size="0.45 0.02 0.01"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.45 0.45 0.06"/></geometry>
    </collision>
  </link>
  <link name="skid_fr"/>
  <link name="skid_fl"/>
  <link name="skid_rl"/>
  <link name="skid_rr"/>
  <link name="rotor_fr"/>
  <link name="rotor_fl"/>
  <link name="rotor_rl"/>
  <link name="rotor_rr"/>
  <joint name="rotor_fr_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_fr"/>
    <origin xyz="0.159 0.159 -0.05" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_fl_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_fl"/>
    <origin xyz="0.159 -0.159 -0.05" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_rl_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_rl"/>
    <origin xyz="-0.159 -0.159 -0.05" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_rr_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_rr"/>
    <origin xyz="-0.159 0.159 -0.05" rpy="0 0 0"/>
  </joint>
  <joint name="skid_fr_joint" type="fixed">
    <parent link="base_link"/><child link="skid_fr"/>
    <origin xyz="0.10 0.10 0" rpy="0 0 0"/>
  </joint>
  <joint name="skid_fl_joint" type="fixed">
    <parent link="base_link"/><child link="skid_fl"/>
    <origin xyz="0.10 -0.10 0" rpy="0 0 0"/>
  </joint>
  <joint name="skid_rl_joint" type="fixed">
    <parent link="base_link"/><child link="skid_rl"/>
    <origin xyz="-0.10 -0.10 0" rpy="0 0 0"/>
  </joint>
  <joint name="skid_rr_joint" type="fixed">
    <parent link="base_link"/><child link="skid_rr"/>
    <origin xyz="-0.10 0.10 0" rpy="0 0 0"/>
  </joint>
</robot>
