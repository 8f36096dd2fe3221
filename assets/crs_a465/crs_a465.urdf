<?xml version="1.0"?>
<!--
  CRS A465, simplified 3-DOF model (waist, shoulder, elbow), after docs/model.md.

  * Frames: all link frames are parallel at the zero pose, z up; the zero pose is the arm
    pointing straight up. Each joint origin is given in its parent link's frame.
  * Inertials: uniform-density CAD estimates of the real links (no rotor inertia, no friction
    in them). The wrist links (forearm, wrist_roll, wrist_pitch, flange) are attached by fixed
    joints locked at zero, so that a loader that merges fixed joints (as Pinocchio does) gets
    the spec's lumped forearm: 3.43187 kg, COM (0, 0, 0.176243) m in the elbow frame.
  * Viscous joint friction 0.5 N m s/rad on every moving joint: a modelling assumption of this
    project (no public figure exists).
  * Limits: range, rated speed (velocity, rad/s), rated effort (N m) and rated acceleration
    (rad/s^2, the ROS 2 `acceleration` attribute) of the real arm.
  * Geometry: primitives sized like the real arm, for viewing only; they play no part in the
    dynamics.
-->
<robot name="crs_a465" version="1.2">
  <material name="crs_white"><color rgba="0.92 0.92 0.90 1.0"/></material>
  <material name="crs_grey"><color rgba="0.35 0.37 0.40 1.0"/></material>
  <material name="crs_blue"><color rgba="0.15 0.35 0.70 1.0"/></material>

  <link name="base">
    <inertial>
      <origin xyz="0 0 0.08"/>
      <mass value="10.0"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01"/>
      <geometry><box size="0.26 0.26 0.02"/></geometry>
      <material name="crs_grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.095"/>
      <geometry><cylinder radius="0.095" length="0.15"/></geometry>
      <material name="crs_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.085"/>
      <geometry><cylinder radius="0.095" length="0.17"/></geometry>
    </collision>
  </link>

  <joint name="waist" type="revolute">
    <parent link="base"/>
    <child link="waist_link"/>
    <origin xyz="0 0 0.17" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" velocity="3.141592653589793" effort="39.5" acceleration="12.566"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>

  <link name="waist_link">
    <inertial>
      <origin xyz="0 0 0.12206"/>
      <mass value="7.6604"/>
      <inertia ixx="0.17917" ixy="0" ixz="0" iyy="0.033062" iyz="0" izz="0.16191"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06"/>
      <geometry><cylinder radius="0.085" length="0.12"/></geometry>
      <material name="crs_white"/>
    </visual>
    <visual>
      <!-- shoulder housing, axis along y -->
      <origin xyz="0 0 0.16" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.20"/></geometry>
      <material name="crs_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09"/>
      <geometry><cylinder radius="0.085" length="0.18"/></geometry>
    </collision>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="waist_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0.00008 0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" velocity="3.141592653589793" effort="66.08" acceleration="12.566"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0.0026097 0.092888"/>
      <mass value="4.9089"/>
      <inertia ixx="0.062922" ixy="0" ixz="0" iyy="0.065705" iyz="-0.0027173" izz="0.014194"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1525"/>
      <geometry><box size="0.09 0.07 0.305"/></geometry>
      <material name="crs_white"/>
    </visual>
    <visual>
      <!-- elbow housing, axis along y -->
      <origin xyz="0 0 0.305" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.15"/></geometry>
      <material name="crs_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1525"/>
      <geometry><box size="0.09 0.07 0.305"/></geometry>
    </collision>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 -0.0001 0.305" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.9198621771937625" upper="1.9198621771937625" velocity="3.141592653589793" effort="39.5" acceleration="12.566"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.0085436"/>
      <mass value="0.84552"/>
      <inertia ixx="0.0011491" ixy="0" ixz="0" iyy="0.0013629" iyz="0" izz="0.0011924"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.058"/>
      <geometry><cylinder radius="0.045" length="0.116"/></geometry>
      <material name="crs_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.058"/>
      <geometry><cylinder radius="0.045" length="0.116"/></geometry>
    </collision>
  </link>

  <!-- Wrist joints j4..j6 of the real arm, locked at zero in the 3-DOF model. -->
  <joint name="wrist_roll_locked" type="fixed">
    <parent link="forearm"/>
    <child link="wrist_roll"/>
    <origin xyz="0 0 0.116" rpy="0 0 0"/>
  </joint>

  <link name="wrist_roll">
    <inertial>
      <origin xyz="0 0 0.093313"/>
      <mass value="2.1712"/>
      <inertia ixx="0.011152" ixy="0" ixz="0" iyy="0.010864" iyz="0" izz="0.0040383"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.107"/>
      <geometry><cylinder radius="0.035" length="0.214"/></geometry>
      <material name="crs_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.107"/>
      <geometry><cylinder radius="0.035" length="0.214"/></geometry>
    </collision>
  </link>

  <joint name="wrist_pitch_locked" type="fixed">
    <parent link="wrist_roll"/>
    <child link="wrist_pitch"/>
    <origin xyz="0 0 0.214" rpy="0 0 0"/>
  </joint>

  <link name="wrist_pitch">
    <inertial>
      <origin xyz="0 0 0.0094718"/>
      <mass value="0.37918"/>
      <inertia ixx="0.00037262" ixy="0" ixz="0" iyy="0.00044766" iyz="0" izz="0.00025382"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.08"/></geometry>
      <material name="crs_blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.032"/>
      <geometry><cylinder radius="0.025" length="0.064"/></geometry>
      <material name="crs_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.032"/>
      <geometry><cylinder radius="0.025" length="0.064"/></geometry>
    </collision>
  </link>

  <joint name="tool_roll_locked" type="fixed">
    <parent link="wrist_pitch"/>
    <child link="flange"/>
    <origin xyz="0 0 0.0635" rpy="0 0 0"/>
  </joint>

  <link name="flange">
    <inertial>
      <origin xyz="0 0 0.007846"/>
      <mass value="0.035974"/>
      <inertia ixx="7.4902e-6" ixy="0" ixz="0" iyy="7.4902e-6" iyz="0" izz="1.356e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0065"/>
      <geometry><cylinder radius="0.022" length="0.013"/></geometry>
      <material name="crs_grey"/>
    </visual>
  </link>

  <!-- Tool centre point, 76 mm past the wrist centre (DH d6). Massless frame. -->
  <joint name="tcp_fixed" type="fixed">
    <parent link="flange"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.0125" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>
</robot>
