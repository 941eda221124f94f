<?xml version="1.0"?>
<!--
  hex_arm6.urdf - a synthetic test robot (not from the thesis): a 600 mm-class hexarotor with a
  6-DOF arm (yaw, pitch, pitch, roll, pitch, roll) hung below its centre. With Scenario II the
  end-effector rows leave the arm redundant: L_v of (7.12) is wide, so the minimum-norm
  pseudo-inverse, its null space and d(L_v^+)/dt run.

  Where the numbers come from (all chosen, of a 3 kg class aircraft)
  - base_link 1.90 kg (frame, 6S battery, electronics), inertia diag(0.021, 0.022, 0.040) kg m^2
    about a centre of mass 15 mm below B0.
  - Rotors at radius 0.30 m, azimuths 30 + 60 k deg, 40 mm above B0, alternating ccw/cw:
    0.035 kg (13-inch prop + bell), kT = 1.4e-5 N s^2, kQ = 2.3e-7 N m s^2 (kQ/kT = 0.0164 m),
    max 950 rad/s, time constants 0.02 / 0.035 s.
  - Arm 0.64 kg: yaw servo 0.14 kg; upper arm 0.18 m, 0.16 kg; forearm 0.16 m, 0.13 kg; wrist
    roll 0.08 kg, wrist pitch 0.07 kg, tool roll 0.06 kg; the tool tip 70 mm below the last axis.
    Inertias of slender tubes and servo boxes of those masses.
  - Joint limits as labelled, effort 4 N m, velocity 3 rad/s.
  Total 1.90 + 6 x 0.035 + 0.64 = 2.75 kg; hover 4.50 N per rotor, 567 rad/s.
-->
<robot name="hex_arm6">
  <link name="base_link">
    <inertial>
      <origin xyz="0.003 0.001 -0.015" rpy="0 0 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.021" ixy="0" ixz="0" iyy="0.022" iyz="0" izz="0.04"/>
    </inertial>
  </link>
  <link name="rotor_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="9.5e-05" iyz="0" izz="9.7e-05"/>
    </inertial>
  </link>
  <link name="rotor_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="9.5e-05" iyz="0" izz="9.7e-05"/>
    </inertial>
  </link>
  <link name="rotor_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="9.5e-05" iyz="0" izz="9.7e-05"/>
    </inertial>
  </link>
  <link name="rotor_4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="9.5e-05" iyz="0" izz="9.7e-05"/>
    </inertial>
  </link>
  <link name="rotor_5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="9.5e-05" iyz="0" izz="9.7e-05"/>
    </inertial>
  </link>
  <link name="rotor_6">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="9.5e-05" iyz="0" izz="9.7e-05"/>
    </inertial>
  </link>
  <link name="arm_1">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.14"/>
      <inertia ixx="6e-05" ixy="0" ixz="0" iyy="6e-05" iyz="0" izz="4e-05"/>
    </inertial>
  </link>
  <link name="arm_2">
    <inertial>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <mass value="0.16"/>
      <inertia ixx="1.5e-05" ixy="0" ixz="0" iyy="0.00046" iyz="0" izz="0.00046"/>
    </inertial>
  </link>
  <link name="arm_3">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="0.13"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="1.2e-05"/>
    </inertial>
  </link>
  <link name="arm_4">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1.7e-05" ixy="0" ixz="0" iyy="1.7e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="arm_5">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.2e-05" ixy="0" ixz="0" iyy="1.2e-05" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <link name="arm_6">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="5e-06"/>
    </inertial>
  </link>
  <link name="tool_tip"/>
  <joint name="rotor_1_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_1"/>
    <origin xyz="0.259808 0.150000 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_2_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_2"/>
    <origin xyz="0.000000 0.300000 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_3_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_3"/>
    <origin xyz="-0.259808 0.150000 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_4_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_4"/>
    <origin xyz="-0.259808 -0.150000 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_5_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_5"/>
    <origin xyz="-0.000000 -0.300000 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_6_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_6"/>
    <origin xyz="0.259808 -0.150000 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="arm_1"/>
    <origin xyz="0 0 -0.07" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="4" velocity="3"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="arm_1"/>
    <child link="arm_2"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="1.9" effort="4" velocity="3"/>
  </joint>
  <joint name="elbow_pitch" type="revolute">
    <parent link="arm_2"/>
    <child link="arm_3"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="4" velocity="3"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <parent link="arm_3"/>
    <child link="arm_4"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="4" velocity="3"/>
  </joint>
  <joint name="wrist_pitch" type="revolute">
    <parent link="arm_4"/>
    <child link="arm_5"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.8" upper="1.8" effort="4" velocity="3"/>
  </joint>
  <joint name="tool_roll" type="revolute">
    <parent link="arm_5"/>
    <child link="arm_6"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="4" velocity="3"/>
  </joint>
  <joint name="tool_tip_joint" type="fixed">
    <parent link="arm_6"/>
    <child link="tool_tip"/>
    <origin xyz="0 0 -0.07" rpy="0 0 0"/>
  </joint>
  <aerovdc>
    <end_effector link="tool_tip"/>
    <rotor joint="rotor_1_joint" kT="1.4e-5" kQ="2.3e-7" direction="ccw" max_speed="950" time_constant_up="0.02" time_constant_down="0.035"/>
    <rotor joint="rotor_2_joint" kT="1.4e-5" kQ="2.3e-7" direction="cw" max_speed="950" time_constant_up="0.02" time_constant_down="0.035"/>
    <rotor joint="rotor_3_joint" kT="1.4e-5" kQ="2.3e-7" direction="ccw" max_speed="950" time_constant_up="0.02" time_constant_down="0.035"/>
    <rotor joint="rotor_4_joint" kT="1.4e-5" kQ="2.3e-7" direction="cw" max_speed="950" time_constant_up="0.02" time_constant_down="0.035"/>
    <rotor joint="rotor_5_joint" kT="1.4e-5" kQ="2.3e-7" direction="ccw" max_speed="950" time_constant_up="0.02" time_constant_down="0.035"/>
    <rotor joint="rotor_6_joint" kT="1.4e-5" kQ="2.3e-7" direction="cw" max_speed="950" time_constant_up="0.02" time_constant_down="0.035"/>
  </aerovdc>
</robot>
