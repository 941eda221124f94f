<?xml version="1.0"?>
<!--
  x8_arm3.urdf - a synthetic test robot (not from the thesis): a coaxial X8 octocopter (four
  arms, two counter-rotating rotors on each, one above and one below the arm) carrying a 3-joint
  arm: shoulder and elbow pitch and a prismatic telescope (0-12 cm) to the gripper.

  Where the numbers come from (all chosen, of a 3.5 kg class aircraft)
  - base_link 2.40 kg, inertia diag(0.030, 0.031, 0.055) kg m^2, centre of mass 10 mm below B0.
  - Rotor pairs at radius 0.32 m, azimuths 45 + 90 k deg; upper rotors 50 mm above B0, lower
    30 mm below; on each arm the two spin opposite ways, and neighbouring arms alternate, so the
    drag torques cancel in hover. 0.04 kg each, kT = 1.5e-5 N s^2, kQ = 2.6e-7 N m s^2, max
    900 rad/s. (The lower rotor's loss in the upper one's wake is not modelled.)
  - Arm 0.47 kg: upper arm 0.22 m, 0.22 kg; forearm 0.18 m, 0.16 kg; telescope 0.09 kg, its
    slide along -z of the forearm, effort 20 N; gripper 90 mm beyond the slide.
  Total 2.40 + 8 x 0.04 + 0.47 = 3.19 kg; hover 3.91 N per rotor, 510 rad/s.
-->
<robot name="x8_arm3">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.031" iyz="0" izz="0.055"/>
    </inertial>
  </link>
  <link name="rotor_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000124"/>
    </inertial>
  </link>
  <link name="rotor_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000124"/>
    </inertial>
  </link>
  <link name="rotor_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000124"/>
    </inertial>
  </link>
  <link name="rotor_4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000124"/>
    </inertial>
  </link>
  <link name="rotor_5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000124"/>
    </inertial>
  </link>
  <link name="rotor_6">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000124"/>
    </inertial>
  </link>
  <link name="rotor_7">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000124"/>
    </inertial>
  </link>
  <link name="rotor_8">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000124"/>
    </inertial>
  </link>
  <link name="arm_1">
    <inertial>
      <origin xyz="0 0 -0.10" rpy="0 0 0"/>
      <mass value="0.22"/>
      <inertia ixx="0.00075" ixy="0" ixz="0" iyy="0.00075" iyz="0" izz="3e-05"/>
    </inertial>
  </link>
  <link name="arm_2">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="0.16"/>
      <inertia ixx="0.00035" ixy="0" ixz="0" iyy="0.00035" iyz="0" izz="2e-05"/>
    </inertial>
  </link>
  <link name="arm_3">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="5e-05" ixy="0" ixz="0" iyy="5e-05" iyz="0" izz="4e-06"/>
    </inertial>
  </link>
  <link name="gripper"/>
  <joint name="rotor_1_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_1"/>
    <origin xyz="0.226274 0.226274 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_2_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_2"/>
    <origin xyz="0.226274 0.226274 -0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_3_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_3"/>
    <origin xyz="-0.226274 0.226274 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_4_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_4"/>
    <origin xyz="-0.226274 0.226274 -0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_5_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_5"/>
    <origin xyz="-0.226274 -0.226274 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_6_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_6"/>
    <origin xyz="-0.226274 -0.226274 -0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_7_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_7"/>
    <origin xyz="0.226274 -0.226274 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rotor_8_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rotor_8"/>
    <origin xyz="0.226274 -0.226274 -0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="arm_1"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.6" effort="6" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="arm_1"/>
    <child link="arm_2"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="5" velocity="2"/>
  </joint>
  <joint name="telescope" type="prismatic">
    <parent link="arm_2"/>
    <child link="arm_3"/>
    <origin xyz="0 0 -0.18" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.12" effort="20" velocity="0.3"/>
  </joint>
  <joint name="gripper_joint" type="fixed">
    <parent link="arm_3"/>
    <child link="gripper"/>
    <origin xyz="0 0 -0.09" rpy="0 0 0"/>
  </joint>
  <aerovdc>
    <end_effector link="gripper"/>
    <rotor joint="rotor_1_joint" kT="1.5e-5" kQ="2.6e-7" direction="ccw" max_speed="900" time_constant_up="0.025" time_constant_down="0.04"/>
    <rotor joint="rotor_2_joint" kT="1.5e-5" kQ="2.6e-7" direction="cw" max_speed="900" time_constant_up="0.025" time_constant_down="0.04"/>
    <rotor joint="rotor_3_joint" kT="1.5e-5" kQ="2.6e-7" direction="cw" max_speed="900" time_constant_up="0.025" time_constant_down="0.04"/>
    <rotor joint="rotor_4_joint" kT="1.5e-5" kQ="2.6e-7" direction="ccw" max_speed="900" time_constant_up="0.025" time_constant_down="0.04"/>
    <rotor joint="rotor_5_joint" kT="1.5e-5" kQ="2.6e-7" direction="ccw" max_speed="900" time_constant_up="0.025" time_constant_down="0.04"/>
    <rotor joint="rotor_6_joint" kT="1.5e-5" kQ="2.6e-7" direction="cw" max_speed="900" time_constant_up="0.025" time_constant_down="0.04"/>
    <rotor joint="rotor_7_joint" kT="1.5e-5" kQ="2.6e-7" direction="cw" max_speed="900" time_constant_up="0.025" time_constant_down="0.04"/>
    <rotor joint="rotor_8_joint" kT="1.5e-5" kQ="2.6e-7" direction="ccw" max_speed="900" time_constant_up="0.025" time_constant_down="0.04"/>
  </aerovdc>
</robot>
