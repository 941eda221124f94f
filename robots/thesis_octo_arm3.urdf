<?xml version="1.0"?>
<!--
  thesis_octo_arm3.urdf - the experimental UAV-Manipulator of thesis Chapter 10 / Sec. 11.2:
  a DJI S1000 octo-copter carrying a 3-DOF revolute arm (a yaw joint, then two pitch joints).

  Where every number comes from
  ==============================
  From the thesis:
  - UAV 6 kg including the six-cell battery (Chapter 10 intro). The 6 kg includes the eight
    propellers, so base_link is 6 - 8*0.031 = 5.752 kg.
  - Arm 2.75 kg in total, 3 revolute DOFs, driven by three Maxon DC motors with encoders, a SAM3X8E
    board, Pololu drivers and its own LiPo (Chapter 10 intro, Sec. 10.2.3). Joint 1 turns the arm
    about the vertical (Fig. 11.9(e): "first joint orienting towards the target"; Scenario IV locks
    it and controls X-Z, Sec. 11.2.3), joints 2 and 3 are pitch joints.
  - Propellers: the thesis gives no separate numbers for the real S1000, so the Table 11.1 values
    are reused: 0.031 kg, inertia diag(0.00001, 0.00024, 0.00024), spinning about z.
  - kT = 2.9e-5 N s^2, kQ = 1.1e-6 N m s^2: Sec. 11.1 ("obtained through real thrust/torque
    experiments", the same rig as Sec. 11.2.1 with the DJI 4114 PRO 400 KV motor of the S1000).
    The thesis gives no other kT/kQ; the real system is commanded through the PWM map (11.1).
  Not in the thesis, and chosen here (DJI S1000 geometry, motors dominate the arm mass):
  - B0 (base_link) at the UAV centre of mass; base inertia diag(0.329, 0.336, 0.642) kg m^2,
    estimated as 8 arm assemblies (motor stator + ESC + arm tube, 0.28 kg each) at r = 0.5225 m
    plus a 3.512 kg centre body (battery, frame, landing gear) as a 0.25 x 0.20 x 0.20 m box.
  - Rotors as in thesis_sim_octo_arm2: circle of radius 0.5225 m (S1000 wheelbase 1045 mm),
    azimuths 22.5 + 45k deg, z = +0.05 m, alternating ccw/cw, max_speed 900 rad/s (400 KV x 22.2 V).
    The thesis pairs the propellers to run the octo-copter as a quad (Sec. 11.2); the model keeps
    all 8 rotors.
  - Arm mass split (sums to 2.75 kg), link frames with joint origin rpy 0, arm along -z at q = 0
    (home: arm hanging straight down), pitch axis 0 1 0 (positive q swings the tip towards -x_B0):
    * arm_mount, 0.85 kg, fixed 0.12 m below the centre of mass: mounting plate, SAM3X8E board,
      Pololu drivers, arm LiPo and the joint-1 motor stator; box 0.15 x 0.12 x 0.06 m, centre of
      mass 0.03 m below the mount frame. Fixed joint: merged into the base.
    * link_1 (yaw turret), 0.70 kg: 0.15 kg bracket (box 0.06 x 0.06 x 0.08 m at z = -0.04) plus the
      0.55 kg joint-2 Maxon motor + gearhead (cylinder r = 0.025 m, 0.12 m long along y, at the
      joint-2 axis z = -0.08). Composite: c = (0, 0, -0.0714), I = diag(0.00106, 0.000485, 0.000836).
    * link_2 (upper arm), 0.75 kg, 0.30 m: 0.15 kg tube (r = 0.015 m) plus the 0.60 kg joint-3 motor
      + gearhead (cylinder r = 0.025 m, 0.11 m along y) at its distal end. Composite:
      c = (0, 0, -0.27), I = diag(0.004532, 0.004021, 0.000716).
    * link_3 (forearm + tool), 0.45 kg, 0.30 m: 0.20 kg tube plus a 0.25 kg tool (0.05 m cube at
      z = -0.28). Composite: c = (0, 0, -0.2222), I = diag(0.003493, 0.003493, 0.000127).
    * ee: massless frame at the tip of link_3, (0, 0, -0.30).
  - Joint limits (chosen): q1 in [-pi, pi], q2 in [-2.0, 2.0], q3 in [-2.4, 2.4]; effort 20 N m,
    velocity 2 rad/s.
  Totals: 5.752 + 8*0.031 + 2.75 = 8.75 kg; hover thrust 10.73 N per rotor, 608 rad/s.
-->
<robot name="thesis_octo_arm3">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="5.752"/>
      <inertia ixx="0.329" ixy="0" ixz="0" iyy="0.336" iyz="0" izz="0.642"/>
    </inertial>
  </link>
  <joint name="rotor_1_joint" type="continuous">
    <parent link="base_link"/>
    <child link="prop_1"/>
    <origin xyz="0.482727 0.199952 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" velocity="900"/>
  </joint>
  <link name="prop_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.031"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="rotor_2_joint" type="continuous">
    <parent link="base_link"/>
    <child link="prop_2"/>
    <origin xyz="0.199952 0.482727 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" velocity="900"/>
  </joint>
  <link name="prop_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.031"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="rotor_3_joint" type="continuous">
    <parent link="base_link"/>
    <child link="prop_3"/>
    <origin xyz="-0.199952 0.482727 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" velocity="900"/>
  </joint>
  <link name="prop_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.031"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="rotor_4_joint" type="continuous">
    <parent link="base_link"/>
    <child link="prop_4"/>
    <origin xyz="-0.482727 0.199952 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" velocity="900"/>
  </joint>
  <link name="prop_4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.031"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="rotor_5_joint" type="continuous">
    <parent link="base_link"/>
    <child link="prop_5"/>
    <origin xyz="-0.482727 -0.199952 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" velocity="900"/>
  </joint>
  <link name="prop_5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.031"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="rotor_6_joint" type="continuous">
    <parent link="base_link"/>
    <child link="prop_6"/>
    <origin xyz="-0.199952 -0.482727 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" velocity="900"/>
  </joint>
  <link name="prop_6">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.031"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="rotor_7_joint" type="continuous">
    <parent link="base_link"/>
    <child link="prop_7"/>
    <origin xyz="0.199952 -0.482727 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" velocity="900"/>
  </joint>
  <link name="prop_7">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.031"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="rotor_8_joint" type="continuous">
    <parent link="base_link"/>
    <child link="prop_8"/>
    <origin xyz="0.482727 -0.199952 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.5" velocity="900"/>
  </joint>
  <link name="prop_8">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.031"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="arm_mount"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="arm_mount">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.85"/>
      <inertia ixx="0.001275" ixy="0" ixz="0" iyy="0.001849" iyz="0" izz="0.002614"/>
    </inertial>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="arm_mount"/>
    <child link="link_1"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592654" upper="3.141592654" effort="20" velocity="2"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 0 -0.0714" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.00106" ixy="0" ixz="0" iyy="0.000485" iyz="0" izz="0.000836"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="20" velocity="2"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 -0.27" rpy="0 0 0"/>
      <mass value="0.75"/>
      <inertia ixx="0.004532" ixy="0" ixz="0" iyy="0.004021" iyz="0" izz="0.000716"/>
    </inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="2.4" effort="20" velocity="2"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0 -0.2222" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.003493" ixy="0" ixz="0" iyy="0.003493" iyz="0" izz="0.000127"/>
    </inertial>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="link_3"/>
    <child link="ee"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="ee"/>
  <aerovdc>
    <end_effector link="ee"/>
    <rotor joint="rotor_1_joint" kT="2.9e-5" kQ="1.1e-6" direction="ccw" max_speed="900"/>
    <rotor joint="rotor_2_joint" kT="2.9e-5" kQ="1.1e-6" direction="cw" max_speed="900"/>
    <rotor joint="rotor_3_joint" kT="2.9e-5" kQ="1.1e-6" direction="ccw" max_speed="900"/>
    <rotor joint="rotor_4_joint" kT="2.9e-5" kQ="1.1e-6" direction="cw" max_speed="900"/>
    <rotor joint="rotor_5_joint" kT="2.9e-5" kQ="1.1e-6" direction="ccw" max_speed="900"/>
    <rotor joint="rotor_6_joint" kT="2.9e-5" kQ="1.1e-6" direction="cw" max_speed="900"/>
    <rotor joint="rotor_7_joint" kT="2.9e-5" kQ="1.1e-6" direction="ccw" max_speed="900"/>
    <rotor joint="rotor_8_joint" kT="2.9e-5" kQ="1.1e-6" direction="cw" max_speed="900"/>
  </aerovdc>
</robot>
