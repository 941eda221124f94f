<?xml version="1.0"?>
<!--
  rotors_hex_arm2.urdf - a RotorS-style hexacopter with a 2-link arm, written the way the public
  ETH RotorS model "firefly" (github.com/ethz-asl/rotors_simulator, rotors_description/urdf/
  firefly.xacro + multirotor_base.xacro + component_snippets.xacro, Apache-2.0) looks after xacro
  expansion. Only the numbers and the structure are reproduced. Rotors are described ONLY by
  <gazebo><plugin ... filename="librotors_gazebo_motor_model.so"> blocks (no aerovdc extension).

  Where every number comes from
  ==============================
  From firefly.xacro / multirotor_base.xacro (current upstream values):
  - base_link (empty) + fixed base_joint + base_link_inertia: mass 1.5 kg, ixx 0.0347563,
    iyy 0.0458929 kg m^2, body box 0.1 x 0.1 x 0.16 m.
  - DEVIATION: upstream izz is 0.0977 kg m^2, which breaks the triangle inequality
    (0.0347563 + 0.0458929 = 0.0806492 < 0.0977): no rigid body has that inertia, and the aerovdc
    front-end rejects it. Here izz = 0.0800 (just inside the bound; a hexacopter's mass is mostly in
    the rotor plane, so izz ~ ixx + iyy). Roll and pitch inertia are upstream-exact.
  - rotor_0..rotor_5: continuous joints rotor_N_joint, axis 0 0 1, on a 0.215 m arm at azimuths
    30, 90, 150, 210, 270, 330 deg (x = cos30*0.215 = 0.186195, y = sin30*0.215 = 0.1075),
    rotor_offset_top 0.037 m. Directions ccw, cw, ccw, cw, ccw, cw (front_left, left, back_left,
    back_right, right, front_right).
  - Rotor mass 0.005 kg; inertia is box_inertia(x = radius_rotor = 0.1, y = 0.015, z = 0.003) with
    mass mass_rotor*rotor_velocity_slowdown_sim = 0.05 kg, as RotorS does:
    ixx = 9.75e-7, iyy = 4.17041e-5, izz = 4.26041e-5.
  - Motor model: motorConstant 8.54858e-06 kg m/s^2 (= kT, N s^2), momentConstant 0.016 m
    (= kQ/kT), timeConstantUp 0.0125 s, timeConstantDown 0.025 s, maxRotVelocity 838 rad/s,
    rotorDragCoefficient 8.06428e-05, rollingMomentCoefficient 0.000001,
    rotorVelocitySlowdownSim 10.
  From component_snippets.xacro (firefly_base.xacro mounts default_imu and, with
  enable_ground_truth, ground_truth_imu_and_odometry):
  - firefly/imu_link (ADIS16448): 0.015 kg, cube_inertia(l = 0.02) = 1e-6 each, on a revolute
    joint with limit lower = upper = 0 (effort 0, velocity 0): the RotorS way to attach a sensor.
    The aerovdc front-end treats a revolute joint with equal given limits as fixed.
  - firefly/imugt_link: 1e-5 kg, inertia 1e-5 each; firefly/odometry_sensorgt_link: 1e-5 kg,
    cube_inertia(l = 0.001) = 1.66667e-12 each. Same revolute-with-zero-limits joints.
    Sensor links keep the "firefly/" namespace prefix of component_snippets; base and rotor links
    are unprefixed, as in older multirotor_base.xacro (current upstream prefixes every name).
  Chosen here (not in RotorS), the arm:
  - arm_mount, 0.03 kg, fixed at the body underside (0, 0, -0.08); box 0.05 x 0.05 x 0.02 m.
  - arm_joint_1 pitch (axis 0 1 0) at (0, 0, -0.02) below the mount -> arm_link_1, 0.12 kg rod
    0.15 m along -z (box 0.03 x 0.03 x 0.15 m): c = (0,0,-0.075), I = diag(2.34e-4, 2.34e-4, 1.8e-5).
  - arm_joint_2 pitch (axis 0 1 0) at (0, 0, -0.15) -> arm_link_2, 0.08 kg rod 0.12 m
    (box 0.025 x 0.025 x 0.12 m): c = (0,0,-0.06), I = diag(1.0e-4, 1.0e-4, 8e-6).
  - ee fixed at (0, 0, -0.12) on arm_link_2. q = 0: arm hanging straight down.
  - Limits [-2.0, 2.0] rad, effort 2 N m, velocity 3 rad/s.
  Totals: 1.5 + 6*0.005 + 0.015 + 2e-5 + 0.03 + 0.12 + 0.08 = 1.77502 kg;
  hover thrust 2.902 N per rotor, 583 rad/s (maxRotVelocity 838).
-->
<robot name="firefly_arm2">
  <link name="base_link"></link>
  <joint name="base_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="base_link_inertia">
    <inertial>
      <mass value="1.5"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.0347563" ixy="0.0" ixz="0.0" iyy="0.0458929" iyz="0.0" izz="0.0800"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://rotors_description/meshes/firefly.dae" scale="1 1 1"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.16"/>
      </geometry>
    </collision>
  </link>
  <gazebo>
    <plugin filename="librotors_gazebo_multirotor_base_plugin.so" name="multirotor_base_plugin">
      <robotNamespace>firefly</robotNamespace>
      <linkName>base_link</linkName>
      <rotorVelocitySlowdownSim>10</rotorVelocitySlowdownSim>
    </plugin>
  </gazebo>
  <joint name="rotor_0_joint" type="continuous">
    <origin xyz="0.186195 0.1075 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <parent link="base_link"/>
    <child link="rotor_0"/>
  </joint>
  <link name="rotor_0">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="4.17041e-05" iyz="0.0" izz="4.26041e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://rotors_description/meshes/propeller_ccw.dae" scale="0.1 0.1 0.1"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <cylinder length="0.005" radius="0.1"/>
      </geometry>
    </collision>
  </link>
  <gazebo>
    <plugin name="front_left_motor_model" filename="librotors_gazebo_motor_model.so">
      <robotNamespace>firefly</robotNamespace>
      <jointName>rotor_0_joint</jointName>
      <linkName>rotor_0</linkName>
      <turningDirection>ccw</turningDirection>
      <timeConstantUp>0.0125</timeConstantUp>
      <timeConstantDown>0.025</timeConstantDown>
      <maxRotVelocity>838</maxRotVelocity>
      <motorConstant>8.54858e-06</motorConstant>
      <momentConstant>0.016</momentConstant>
      <commandSubTopic>gazebo/command/motor_speed</commandSubTopic>
      <motorNumber>0</motorNumber>
      <rotorDragCoefficient>8.06428e-05</rotorDragCoefficient>
      <rollingMomentCoefficient>0.000001</rollingMomentCoefficient>
      <motorSpeedPubTopic>motor_speed/0</motorSpeedPubTopic>
      <rotorVelocitySlowdownSim>10</rotorVelocitySlowdownSim>
    </plugin>
  </gazebo>
  <gazebo reference="rotor_0">
    <material>Gazebo/Red</material>
  </gazebo>
  <joint name="rotor_1_joint" type="continuous">
    <origin xyz="0 0.215 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <parent link="base_link"/>
    <child link="rotor_1"/>
  </joint>
  <link name="rotor_1">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="4.17041e-05" iyz="0.0" izz="4.26041e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://rotors_description/meshes/propeller_cw.dae" scale="0.1 0.1 0.1"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <cylinder length="0.005" radius="0.1"/>
      </geometry>
    </collision>
  </link>
  <gazebo>
    <plugin name="left_motor_model" filename="librotors_gazebo_motor_model.so">
      <robotNamespace>firefly</robotNamespace>
      <jointName>rotor_1_joint</jointName>
      <linkName>rotor_1</linkName>
      <turningDirection>cw</turningDirection>
      <timeConstantUp>0.0125</timeConstantUp>
      <timeConstantDown>0.025</timeConstantDown>
      <maxRotVelocity>838</maxRotVelocity>
      <motorConstant>8.54858e-06</motorConstant>
      <momentConstant>0.016</momentConstant>
      <commandSubTopic>gazebo/command/motor_speed</commandSubTopic>
      <motorNumber>1</motorNumber>
      <rotorDragCoefficient>8.06428e-05</rotorDragCoefficient>
      <rollingMomentCoefficient>0.000001</rollingMomentCoefficient>
      <motorSpeedPubTopic>motor_speed/1</motorSpeedPubTopic>
      <rotorVelocitySlowdownSim>10</rotorVelocitySlowdownSim>
    </plugin>
  </gazebo>
  <gazebo reference="rotor_1">
    <material>Gazebo/Blue</material>
  </gazebo>
  <joint name="rotor_2_joint" type="continuous">
    <origin xyz="-0.186195 0.1075 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <parent link="base_link"/>
    <child link="rotor_2"/>
  </joint>
  <link name="rotor_2">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="4.17041e-05" iyz="0.0" izz="4.26041e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://rotors_description/meshes/propeller_ccw.dae" scale="0.1 0.1 0.1"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <cylinder length="0.005" radius="0.1"/>
      </geometry>
    </collision>
  </link>
  <gazebo>
    <plugin name="back_left_motor_model" filename="librotors_gazebo_motor_model.so">
      <robotNamespace>firefly</robotNamespace>
      <jointName>rotor_2_joint</jointName>
      <linkName>rotor_2</linkName>
      <turningDirection>ccw</turningDirection>
      <timeConstantUp>0.0125</timeConstantUp>
      <timeConstantDown>0.025</timeConstantDown>
      <maxRotVelocity>838</maxRotVelocity>
      <motorConstant>8.54858e-06</motorConstant>
      <momentConstant>0.016</momentConstant>
      <commandSubTopic>gazebo/command/motor_speed</commandSubTopic>
      <motorNumber>2</motorNumber>
      <rotorDragCoefficient>8.06428e-05</rotorDragCoefficient>
      <rollingMomentCoefficient>0.000001</rollingMomentCoefficient>
      <motorSpeedPubTopic>motor_speed/2</motorSpeedPubTopic>
      <rotorVelocitySlowdownSim>10</rotorVelocitySlowdownSim>
    </plugin>
  </gazebo>
  <gazebo reference="rotor_2">
    <material>Gazebo/Blue</material>
  </gazebo>
  <joint name="rotor_3_joint" type="continuous">
    <origin xyz="-0.186195 -0.1075 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <parent link="base_link"/>
    <child link="rotor_3"/>
  </joint>
  <link name="rotor_3">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="4.17041e-05" iyz="0.0" izz="4.26041e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://rotors_description/meshes/propeller_cw.dae" scale="0.1 0.1 0.1"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <cylinder length="0.005" radius="0.1"/>
      </geometry>
    </collision>
  </link>
  <gazebo>
    <plugin name="back_right_motor_model" filename="librotors_gazebo_motor_model.so">
      <robotNamespace>firefly</robotNamespace>
      <jointName>rotor_3_joint</jointName>
      <linkName>rotor_3</linkName>
      <turningDirection>cw</turningDirection>
      <timeConstantUp>0.0125</timeConstantUp>
      <timeConstantDown>0.025</timeConstantDown>
      <maxRotVelocity>838</maxRotVelocity>
      <motorConstant>8.54858e-06</motorConstant>
      <momentConstant>0.016</momentConstant>
      <commandSubTopic>gazebo/command/motor_speed</commandSubTopic>
      <motorNumber>3</motorNumber>
      <rotorDragCoefficient>8.06428e-05</rotorDragCoefficient>
      <rollingMomentCoefficient>0.000001</rollingMomentCoefficient>
      <motorSpeedPubTopic>motor_speed/3</motorSpeedPubTopic>
      <rotorVelocitySlowdownSim>10</rotorVelocitySlowdownSim>
    </plugin>
  </gazebo>
  <gazebo reference="rotor_3">
    <material>Gazebo/Blue</material>
  </gazebo>
  <joint name="rotor_4_joint" type="continuous">
    <origin xyz="0 -0.215 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <parent link="base_link"/>
    <child link="rotor_4"/>
  </joint>
  <link name="rotor_4">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="4.17041e-05" iyz="0.0" izz="4.26041e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://rotors_description/meshes/propeller_ccw.dae" scale="0.1 0.1 0.1"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <cylinder length="0.005" radius="0.1"/>
      </geometry>
    </collision>
  </link>
  <gazebo>
    <plugin name="right_motor_model" filename="librotors_gazebo_motor_model.so">
      <robotNamespace>firefly</robotNamespace>
      <jointName>rotor_4_joint</jointName>
      <linkName>rotor_4</linkName>
      <turningDirection>ccw</turningDirection>
      <timeConstantUp>0.0125</timeConstantUp>
      <timeConstantDown>0.025</timeConstantDown>
      <maxRotVelocity>838</maxRotVelocity>
      <motorConstant>8.54858e-06</motorConstant>
      <momentConstant>0.016</momentConstant>
      <commandSubTopic>gazebo/command/motor_speed</commandSubTopic>
      <motorNumber>4</motorNumber>
      <rotorDragCoefficient>8.06428e-05</rotorDragCoefficient>
      <rollingMomentCoefficient>0.000001</rollingMomentCoefficient>
      <motorSpeedPubTopic>motor_speed/4</motorSpeedPubTopic>
      <rotorVelocitySlowdownSim>10</rotorVelocitySlowdownSim>
    </plugin>
  </gazebo>
  <gazebo reference="rotor_4">
    <material>Gazebo/Blue</material>
  </gazebo>
  <joint name="rotor_5_joint" type="continuous">
    <origin xyz="0.186195 -0.1075 0.037" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <parent link="base_link"/>
    <child link="rotor_5"/>
  </joint>
  <link name="rotor_5">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="4.17041e-05" iyz="0.0" izz="4.26041e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://rotors_description/meshes/propeller_cw.dae" scale="0.1 0.1 0.1"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <cylinder length="0.005" radius="0.1"/>
      </geometry>
    </collision>
  </link>
  <gazebo>
    <plugin name="front_right_motor_model" filename="librotors_gazebo_motor_model.so">
      <robotNamespace>firefly</robotNamespace>
      <jointName>rotor_5_joint</jointName>
      <linkName>rotor_5</linkName>
      <turningDirection>cw</turningDirection>
      <timeConstantUp>0.0125</timeConstantUp>
      <timeConstantDown>0.025</timeConstantDown>
      <maxRotVelocity>838</maxRotVelocity>
      <motorConstant>8.54858e-06</motorConstant>
      <momentConstant>0.016</momentConstant>
      <commandSubTopic>gazebo/command/motor_speed</commandSubTopic>
      <motorNumber>5</motorNumber>
      <rotorDragCoefficient>8.06428e-05</rotorDragCoefficient>
      <rollingMomentCoefficient>0.000001</rollingMomentCoefficient>
      <motorSpeedPubTopic>motor_speed/5</motorSpeedPubTopic>
      <rotorVelocitySlowdownSim>10</rotorVelocitySlowdownSim>
    </plugin>
  </gazebo>
  <gazebo reference="rotor_5">
    <material>Gazebo/Red</material>
  </gazebo>
  <gazebo>
    <plugin name="controller_interface" filename="librotors_gazebo_controller_interface.so">
      <robotNamespace>firefly</robotNamespace>
      <commandAttitudeThrustSubTopic>command/attitude</commandAttitudeThrustSubTopic>
      <commandRateThrustSubTopic>command/rate</commandRateThrustSubTopic>
      <commandMotorSpeedSubTopic>command/motor_speed</commandMotorSpeedSubTopic>
      <imuSubTopic>imu</imuSubTopic>
      <motorSpeedCommandPubTopic>gazebo/command/motor_speed</motorSpeedCommandPubTopic>
    </plugin>
  </gazebo>
  <link name="firefly/imu_link">
    <inertial>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
      <mass value="0.015"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </inertial>
  </link>
  <joint name="firefly/imu_joint" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="firefly/imu_link"/>
    <limit upper="0" lower="0" effort="0" velocity="0"/>
  </joint>
  <gazebo>
    <plugin filename="librotors_gazebo_imu_plugin.so" name="rotors_gazebo_imu_plugin">
      <robotNamespace>firefly</robotNamespace>
      <linkName>firefly/imu_link</linkName>
      <imuTopic>imu</imuTopic>
      <gyroscopeNoiseDensity>0.0003394</gyroscopeNoiseDensity>
      <gyroscopeRandomWalk>0.000038785</gyroscopeRandomWalk>
      <gyroscopeBiasCorrelationTime>1000.0</gyroscopeBiasCorrelationTime>
      <gyroscopeTurnOnBiasSigma>0.0087</gyroscopeTurnOnBiasSigma>
      <accelerometerNoiseDensity>0.004</accelerometerNoiseDensity>
      <accelerometerRandomWalk>0.006</accelerometerRandomWalk>
      <accelerometerBiasCorrelationTime>300.0</accelerometerBiasCorrelationTime>
      <accelerometerTurnOnBiasSigma>0.1960</accelerometerTurnOnBiasSigma>
    </plugin>
  </gazebo>
  <link name="firefly/imugt_link">
    <inertial>
      <inertia ixx="0.00001" ixy="0.0" ixz="0.0" iyy="0.00001" iyz="0.0" izz="0.00001"/>
      <mass value="0.00001"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </inertial>
  </link>
  <joint name="firefly/imugt_joint" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="firefly/imugt_link"/>
    <limit upper="0" lower="0" effort="0" velocity="0"/>
  </joint>
  <gazebo>
    <plugin filename="librotors_gazebo_imu_plugin.so" name="rotors_gazebo_imugt_plugin">
      <robotNamespace>firefly</robotNamespace>
      <linkName>firefly/imugt_link</linkName>
      <imuTopic>ground_truth/imu</imuTopic>
      <gyroscopeNoiseDensity>0.0</gyroscopeNoiseDensity>
      <gyroscopeRandomWalk>0.0</gyroscopeRandomWalk>
      <gyroscopeBiasCorrelationTime>1000.0</gyroscopeBiasCorrelationTime>
      <gyroscopeTurnOnBiasSigma>0.0</gyroscopeTurnOnBiasSigma>
      <accelerometerNoiseDensity>0.0</accelerometerNoiseDensity>
      <accelerometerRandomWalk>0.0</accelerometerRandomWalk>
      <accelerometerBiasCorrelationTime>300.0</accelerometerBiasCorrelationTime>
      <accelerometerTurnOnBiasSigma>0.0</accelerometerTurnOnBiasSigma>
    </plugin>
  </gazebo>
  <link name="firefly/odometry_sensorgt_link">
    <inertial>
      <inertia ixx="1.66667e-12" ixy="0.0" ixz="0.0" iyy="1.66667e-12" iyz="0.0" izz="1.66667e-12"/>
      <mass value="0.00001"/>
    </inertial>
  </link>
  <joint name="firefly/odometry_sensorgt_joint" type="revolute">
    <parent link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <child link="firefly/odometry_sensorgt_link"/>
    <limit upper="0" lower="0" effort="0" velocity="0"/>
  </joint>
  <gazebo>
    <plugin filename="librotors_gazebo_odometry_plugin.so" name="odometry_sensorgt">
      <linkName>firefly/odometry_sensorgt_link</linkName>
      <robotNamespace>firefly</robotNamespace>
      <poseTopic>ground_truth/pose</poseTopic>
      <odometryTopic>ground_truth/odometry</odometryTopic>
      <parentFrameId>world</parentFrameId>
      <childFrameId>base_link</childFrameId>
      <measurementDivisor>1</measurementDivisor>
      <measurementDelay>0</measurementDelay>
    </plugin>
  </gazebo>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="arm_mount"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
  </joint>
  <link name="arm_mount">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="7e-06" ixy="0" ixz="0" iyy="7e-06" iyz="0" izz="1.2e-05"/>
    </inertial>
  </link>
  <joint name="arm_joint_1" type="revolute">
    <parent link="arm_mount"/>
    <child link="arm_link_1"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="2" velocity="3"/>
  </joint>
  <link name="arm_link_1">
    <inertial>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.000234" ixy="0" ixz="0" iyy="0.000234" iyz="0" izz="1.8e-05"/>
    </inertial>
  </link>
  <joint name="arm_joint_2" type="revolute">
    <parent link="arm_link_1"/>
    <child link="arm_link_2"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="2" velocity="3"/>
  </joint>
  <link name="arm_link_2">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="8e-06"/>
    </inertial>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="arm_link_2"/>
    <child link="ee"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="ee"/>
</robot>
