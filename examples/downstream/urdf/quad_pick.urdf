<?xml version="1.0"?>
<!--
  quad_pick.urdf - the downstream example's own robot (not one of aerovdc's robots/): an X
  quadrotor (0.22 m arms, 10-inch props) with a 3-joint arm below it: shoulder pitch, elbow
  pitch and a prismatic slide (0-8 cm) carrying a gripper tip. All numbers chosen, of a
  2.3 kg class aircraft; kT = 1.2e-5 N s^2, kQ/kT = 0.0167 m.
-->
<robot name="quad_pick">
  <link name="frame">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="1.60"/>
      <inertia ixx="0.014" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.026"/>
    </inertial>
  </link>
  <link name="prop_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="8.2e-05"/>
    </inertial>
  </link>
  <link name="prop_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="8.2e-05"/>
    </inertial>
  </link>
  <link name="prop_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="8.2e-05"/>
    </inertial>
  </link>
  <link name="prop_4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="8.2e-05"/>
    </inertial>
  </link>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="4e-04" ixy="0" ixz="0" iyy="4e-04" iyz="0" izz="3e-05"/>
    </inertial>
  </link>
  <link name="elbow_link">
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="2.5e-04" ixy="0" ixz="0" iyy="2.5e-04" iyz="0" izz="2e-05"/>
    </inertial>
  </link>
  <link name="slide_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="4e-05" ixy="0" ixz="0" iyy="4e-05" iyz="0" izz="5e-06"/>
    </inertial>
  </link>
  <link name="gripper_tip"/>
  <joint name="prop_1_joint" type="continuous">
    <parent link="frame"/>
    <child link="prop_1"/>
    <origin xyz="0.155563 0.155563 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="prop_2_joint" type="continuous">
    <parent link="frame"/>
    <child link="prop_2"/>
    <origin xyz="-0.155563 0.155563 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="prop_3_joint" type="continuous">
    <parent link="frame"/>
    <child link="prop_3"/>
    <origin xyz="-0.155563 -0.155563 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="prop_4_joint" type="continuous">
    <parent link="frame"/>
    <child link="prop_4"/>
    <origin xyz="0.155563 -0.155563 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="frame"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="4" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="shoulder_link"/>
    <child link="elbow_link"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="4" velocity="2"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="elbow_link"/>
    <child link="slide_link"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.08" effort="4" velocity="2"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="slide_link"/>
    <child link="gripper_tip"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
  </joint>
  <aerovdc>
    <end_effector link="gripper_tip"/>
    <rotor joint="prop_1_joint" kT="1.2e-5" kQ="2.0e-7" direction="ccw" max_speed="1000" time_constant_up="0.02" time_constant_down="0.04"/>
    <rotor joint="prop_2_joint" kT="1.2e-5" kQ="2.0e-7" direction="cw" max_speed="1000" time_constant_up="0.02" time_constant_down="0.04"/>
    <rotor joint="prop_3_joint" kT="1.2e-5" kQ="2.0e-7" direction="ccw" max_speed="1000" time_constant_up="0.02" time_constant_down="0.04"/>
    <rotor joint="prop_4_joint" kT="1.2e-5" kQ="2.0e-7" direction="cw" max_speed="1000" time_constant_up="0.02" time_constant_down="0.04"/>
  </aerovdc>
</robot>
