<?xml version="1.0"?>
<!--
  quad_arm6.urdf - a synthetic test robot (not from the thesis): an X quadrotor with a 6-DOF arm
  (yaw-pitch-pitch-roll-pitch-roll), so that Scenario II (thesis Ch. 7) can control the full
  end-effector pose. It deliberately exercises the URDF front-end:
  - links and joints appear in a scrambled, non-topological order;
  - B0 is NOT at the base centre of mass: the base inertial origin is offset and rotated
    (rpy 0.02 -0.03 0.15), and the forearm arm_3 has an inertial origin with rpy (0, pi/2, 0);
  - non-z joint axes: 0 1 0 (pitch), 0 -1 0 (joint 3), 0 0 -1 (joint 4), 1 0 0 (joint 6);
  - fixed links to merge: four motor mounts (rotated about z) between the base and the rotor
    joints, a camera on the forearm, and the ee frame (with rpy) at the tool tip;
  - arm_joint_6 is "continuous" (unlimited wrist roll); rotor time constants are given.

  Where every number comes from (all chosen)
  ==========================================
  - Base: base_link 1.24 kg (frame, 4S battery, flight controller), inertia diag(0.0103, 0.0112,
    0.0207) kg m^2 about its centre of mass, estimated as four 0.07 kg arm tubes/ESCs at
    r = 0.25 m plus a 0.96 kg 0.16 x 0.12 x 0.07 m centre box; principal axes rotated by rpy
    (0.02, -0.03, 0.15) as a CAD export would give them; centre of mass at (0.004, -0.002, -0.012)
    m from B0 (B0 = centre of the frame plate).
  - Motor mounts mount_1..4: 0.04 kg motor stators, box 0.03 x 0.03 x 0.02 m, on fixed joints at
    radius 0.25 m (about a 500 mm-class X frame), azimuths 45, 135, 225, 315 deg, each frame
    yawed by its azimuth. Rotor joints sit 0.025 m above the mounts, origin rpy 0, axis 0 0 1, so
    all thrusts are +z of B0.
  - Rotors rotor_1..4: 10-inch props. 0.025 kg each = 0.012 kg prop (thin blade along x,
    Iyy = Izz = m D^2/12 with D = 0.254 m) + 0.013 kg motor bell (hollow cylinder r = 0.014 m,
    5 mm below the prop): I = diag(2.0e-6, 6.6e-5, 6.7e-5), centre of mass 3 mm below the joint.
  - kT = 1.0e-5 N s^2: a static thrust coefficient CT = kT*4 pi^2/(rho D^4) = 0.077 for a 10 x 4.5
    prop (rho = 1.225, D = 0.254 m), within the usual 0.07-0.11 range. kQ = 1.6e-7 N m s^2, so
    kQ/kT = 0.016 m (the RotorS momentConstant). max_speed 1100 rad/s (about a 900 KV motor on 4S,
    loaded). time_constant_up 0.02 s, time_constant_down 0.04 s (typical small-ESC figures,
    RotorS uses 0.0125/0.025 s).
  - Directions: rotor_1 (45 deg) ccw, rotor_2 (135 deg) cw, rotor_3 (225 deg) ccw, rotor_4 (315 deg)
    cw: alternating around the ring, diagonal pairs alike, so drag torques cancel in hover.
  - Arm, 0.60 kg in total (hobby-servo class), hung from B0 at (0.03, 0, -0.05):
    * arm_joint_1 yaw (axis 0 0 1) -> arm_1, 0.12 kg servo box 0.04 x 0.03 x 0.04 m, c = (0,0,-0.02).
    * arm_joint_2 pitch (axis 0 1 0) at (0,0,-0.04) -> arm_2, upper arm along +x, 0.16 m:
      0.05 kg tube + 0.08 kg elbow servo at the tip; c = (0.1292,0,0), I = diag(1.9e-5,3.17e-4,3.22e-4).
    * arm_joint_3 pitch (axis 0 -1 0) at (0.16,0,0) -> arm_3, forearm along -z, 0.14 m: 0.04 kg
      tube + 0.08 kg roll servo near the tip; c = (0,0,-0.11). Its inertia is written in a frame
      with rpy (0, pi/2, 0), whose x axis is the forearm axis (-z of arm_3): ixx = 1.4e-5 (axial),
      iyy = izz = 1.79e-4. In the arm_3 frame this is diag(1.79e-4, 1.79e-4, 1.4e-5).
    * camera_mount, 0.03 kg camera (box 0.02 x 0.04 x 0.03 m), fixed on arm_3 at (0.02,0,-0.07).
    * arm_joint_4 roll (axis 0 0 -1, the forearm axis) at (0,0,-0.14) -> arm_4, 0.08 kg wrist servo,
      c = (0,0,-0.02).
    * arm_joint_5 pitch (axis 0 1 0) at (0,0,-0.04) -> arm_5, 0.07 kg, extends along +x,
      c = (0.025,0,0).
    * arm_joint_6 roll (axis 1 0 0, continuous) at (0.05,0,0) -> arm_6, 0.05 kg gripper,
      c = (0.03,0,0).
    * ee at (0.07,0,0) in arm_6 with rpy (0, pi/2, 0): its z axis is the approach direction (+x of
      arm_6).
    At q = 0 the elbow is bent 90 deg and the wrist axes 4, 5, 6 are mutually orthogonal and meet
    at one point, so the home pose is not singular for 6-DOF end-effector control.
  - Joint limits: arm_joint_1 [-pi, pi], _2 [-0.6, 1.8], _3 [-1.6, 1.6], _4 [-pi, pi],
    _5 [-1.8, 1.8]; effort 3 N m, velocity 4 rad/s (servo class).
  Totals: 1.24 + 4*0.04 + 4*0.025 + 0.60 = 2.10 kg; hover thrust 5.15 N per rotor, 718 rad/s.
-->
<robot name="quad_arm6">
  <link name="ee"/>
  <joint name="arm_joint_5" type="revolute">
    <parent link="arm_4"/>
    <child link="arm_5"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="3" velocity="4"/>
  </joint>
  <link name="arm_6">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="1.7e-05" iyz="0" izz="2.2e-05"/>
    </inertial>
  </link>
  <joint name="rotor_2_joint" type="continuous">
    <parent link="mount_2"/>
    <child link="rotor_2"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.3" velocity="1100"/>
  </joint>
  <link name="rotor_2">
    <inertial>
      <origin xyz="0 0 -0.003" rpy="0 0 0"/>
      <mass value="0.025"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="6.6e-05" iyz="0" izz="6.7e-05"/>
    </inertial>
  </link>
  <joint name="arm_joint_3" type="revolute">
    <parent link="arm_2"/>
    <child link="arm_3"/>
    <origin xyz="0.16 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="3" velocity="4"/>
  </joint>
  <link name="arm_4">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1.7e-05" ixy="0" ixz="0" iyy="1.2e-05" iyz="0" izz="1.7e-05"/>
    </inertial>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="arm_6"/>
    <child link="ee"/>
    <origin xyz="0.07 0 0" rpy="0 1.570796327 0"/>
  </joint>
  <joint name="rotor_1_joint" type="continuous">
    <parent link="mount_1"/>
    <child link="rotor_1"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.3" velocity="1100"/>
  </joint>
  <link name="arm_2">
    <inertial>
      <origin xyz="0.1292 0 0" rpy="0 0 0"/>
      <mass value="0.13"/>
      <inertia ixx="1.9e-05" ixy="0" ixz="0" iyy="0.000317" iyz="0" izz="0.000322"/>
    </inertial>
  </link>
  <link name="base_link">
    <inertial>
      <origin xyz="0.004 -0.002 -0.012" rpy="0.02 -0.03 0.15"/>
      <mass value="1.24"/>
      <inertia ixx="0.0103" ixy="0" ixz="0" iyy="0.0112" iyz="0" izz="0.0207"/>
    </inertial>
  </link>
  <joint name="arm_joint_6" type="continuous">
    <parent link="arm_5"/>
    <child link="arm_6"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="3" velocity="4"/>
  </joint>
  <link name="camera_mount">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="6e-06" ixy="0" ixz="0" iyy="3e-06" iyz="0" izz="5e-06"/>
    </inertial>
  </link>
  <joint name="mount_1_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mount_1"/>
    <origin xyz="0.176777 0.176777 0" rpy="0 0 0.7853981634"/>
  </joint>
  <link name="mount_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="4e-06" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <link name="rotor_1">
    <inertial>
      <origin xyz="0 0 -0.003" rpy="0 0 0"/>
      <mass value="0.025"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="6.6e-05" iyz="0" izz="6.7e-05"/>
    </inertial>
  </link>
  <joint name="arm_joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="arm_1"/>
    <origin xyz="0.03 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592654" upper="3.141592654" effort="3" velocity="4"/>
  </joint>
  <link name="arm_5">
    <inertial>
      <origin xyz="0.025 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="2e-05" iyz="0" izz="2e-05"/>
    </inertial>
  </link>
  <joint name="mount_2_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mount_2"/>
    <origin xyz="-0.176777 0.176777 0" rpy="0 0 2.35619449"/>
  </joint>
  <link name="mount_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="4e-06" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <link name="mount_4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="4e-06" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <joint name="mount_4_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mount_4"/>
    <origin xyz="0.176777 -0.176777 0" rpy="0 0 5.497787144"/>
  </joint>
  <joint name="camera_mount_joint" type="fixed">
    <parent link="arm_3"/>
    <child link="camera_mount"/>
    <origin xyz="0.02 0 -0.07" rpy="0 0 0"/>
  </joint>
  <link name="arm_3">
    <inertial>
      <origin xyz="0 0 -0.11" rpy="0 1.570796327 0"/>
      <mass value="0.12"/>
      <inertia ixx="1.4e-05" ixy="0" ixz="0" iyy="0.000179" iyz="0" izz="0.000179"/>
    </inertial>
  </link>
  <joint name="arm_joint_2" type="revolute">
    <parent link="arm_1"/>
    <child link="arm_2"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="1.8" effort="3" velocity="4"/>
  </joint>
  <joint name="rotor_4_joint" type="continuous">
    <parent link="mount_4"/>
    <child link="rotor_4"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.3" velocity="1100"/>
  </joint>
  <link name="rotor_4">
    <inertial>
      <origin xyz="0 0 -0.003" rpy="0 0 0"/>
      <mass value="0.025"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="6.6e-05" iyz="0" izz="6.7e-05"/>
    </inertial>
  </link>
  <joint name="mount_3_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mount_3"/>
    <origin xyz="-0.176777 -0.176777 0" rpy="0 0 3.926990817"/>
  </joint>
  <link name="mount_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="4e-06" iyz="0" izz="6e-06"/>
    </inertial>
  </link>
  <joint name="rotor_3_joint" type="continuous">
    <parent link="mount_3"/>
    <child link="rotor_3"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.3" velocity="1100"/>
  </joint>
  <link name="rotor_3">
    <inertial>
      <origin xyz="0 0 -0.003" rpy="0 0 0"/>
      <mass value="0.025"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="6.6e-05" iyz="0" izz="6.7e-05"/>
    </inertial>
  </link>
  <joint name="arm_joint_4" type="revolute">
    <parent link="arm_3"/>
    <child link="arm_4"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.141592654" upper="3.141592654" effort="3" velocity="4"/>
  </joint>
  <link name="arm_1">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="3.2e-05" iyz="0" izz="2.5e-05"/>
    </inertial>
  </link>
  <aerovdc>
    <end_effector link="ee"/>
    <rotor joint="rotor_1_joint" kT="1.0e-5" kQ="1.6e-7" direction="ccw" max_speed="1100" time_constant_up="0.02" time_constant_down="0.04"/>
    <rotor joint="rotor_2_joint" kT="1.0e-5" kQ="1.6e-7" direction="cw" max_speed="1100" time_constant_up="0.02" time_constant_down="0.04"/>
    <rotor joint="rotor_3_joint" kT="1.0e-5" kQ="1.6e-7" direction="ccw" max_speed="1100" time_constant_up="0.02" time_constant_down="0.04"/>
    <rotor joint="rotor_4_joint" kT="1.0e-5" kQ="1.6e-7" direction="cw" max_speed="1100" time_constant_up="0.02" time_constant_down="0.04"/>
  </aerovdc>
</robot>
