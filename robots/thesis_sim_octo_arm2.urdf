<?xml version="1.0"?>
<!--
  thesis_sim_octo_arm2.urdf - the simulated UAV-Manipulator of thesis Sec. 11.1
  (octo-copter with a 2-link arm; seed text 000_c5c9971eaa06d4f1.txt, Table 11.1 and Sec. 11.1).

  Where every number comes from
  ==============================
  From the thesis:
  - base_link mass 2.930 kg and inertia matrix [[0.2114, 0.0001, 0], [0.0001, 0.2024, -0.0001],
    [0, -0.0001, 0.3515]] kg m^2: Table 11.1, row "UAV". The off-diagonal entries are written as
    URDF ixy/iyz, i.e. as entries of the inertia matrix (conventions.md: Ic_12 = Ixy is a matrix
    entry). The inertia is taken about the UAV centre of mass, in B0 axes.
  - link_1 inertia diag(0.00003, 0.00205, 0.00205): Table 11.1, row "Link 1". Table 11.1 leaves the
    link-1 mass blank; 0.59 kg = 1.14 kg (arm mass, Sec. 11.1 text) - 0.550 kg (link 2).
  - link_2 mass 0.550 kg, inertia diag(0.00002, 0.00190, 0.00191): Table 11.1, row "Link 2".
  - prop_1..prop_8 mass 0.031 kg each, inertia diag(0.00001, 0.00024, 0.00024): Table 11.1,
    row "Propellers" (8 of them: the system is an octo-copter, Sec. 11.1). The small Ixx with
    Iyy = Izz is a blade along x, spinning about z (the rotor joint axis).
  - kT = kT*rho*D^4 = 2.9e-5 N s^2 and kQ = kQ*rho*D^5 = 1.1e-6 N m s^2: Sec. 11.1 text.
  - Home pose "arm fully stretched pointing vertically downwards": Sec. 11.1.1 task description.
    Here it is q = (0, 0).
  Not in the thesis, and chosen here:
  - B0 (base_link) is at the UAV centre of mass (the thesis convention, Sec. 3.1), so the base
    inertial origin is zero.
  - Rotor positions: DJI S1000-like. S1000 diagonal wheelbase 1045 mm, so the rotors lie on a
    circle of radius 0.5225 m at azimuths 22.5 + 45k deg (k = 0..7, "X" octo layout, no arm
    straight ahead), z = +0.05 m (15-inch props sit on the motors, slightly above the centre of
    mass, which the battery pulls down). Adjacent rotor spacing 2*0.5225*sin(22.5 deg) = 0.40 m
    clears a 15-inch (0.381 m) prop.
  - Rotor directions alternate ccw/cw around the ring (k even ccw, k odd cw), so the drag torques
    cancel in hover. Rotor joint origins have rpy 0 0 0 and axis 0 0 1: thrust is +z of B0.
  - max_speed 900 rad/s: the S1000's DJI 4114 PRO 400 KV motor (Sec. 11.2.1) on 6S (22.2 V,
    Sec. 10.2.2) has a no-load speed of about 400*22.2 rpm = 930 rad/s. Hover needs ~427 rad/s.
    No motor time constants: the thesis models propeller dynamics through the rotor inertia.
  - Link lengths 0.20 m: Table 11.1's link inertias are slender rods along x (Ixx tiny,
    Iyy = Izz = m L^2/12 gives L = 0.204 m for link 1 and 0.204 m for link 2). Each link's centre
    of mass is at the rod middle, x = 0.10 m; joint 2 and the end-effector are at x = 0.20 m.
  - Link frames follow the thesis (Sec. 3.1: z of B_i is the actuation axis): x along the link,
    z along the joint axis, joint axis 0 0 1. joint_1 sits 0.10 m below the centre of mass (the
    base underside) with rpy (pi/2, pi/2, 0), i.e. x_link1 = -z_B0 (down), y_link1 = +x_B0,
    z_link1 = -y_B0. Both joints are pitch joints; the arm moves in the x-z plane of B0, and
    positive q swings the arm tip towards +x_B0 (forward). joint_2 has the same axis direction.
  - Joint limits (chosen): q1 in [-pi/2, pi/2] (keeps the arm below the rotor plane), q2 in
    [-2.6, 2.6]; effort 10 N m (static need < 2.2 N m), velocity 3 rad/s.
  - ee: a massless frame at the tip of link 2 (the 0.5 kg ball of Sec. 11.1.1 is unknown to the
    model, so it has no inertial).
  Totals: 2.930 + 0.59 + 0.550 + 8*0.031 = 4.318 kg; hover thrust 5.295 N per rotor, 427 rad/s.
-->
<robot name="thesis_sim_octo_arm2">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.93"/>
      <inertia ixx="0.2114" ixy="0.0001" ixz="0" iyy="0.2024" iyz="-0.0001" izz="0.3515"/>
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
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 -0.1" rpy="1.570796327 1.570796327 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.570796327" upper="1.570796327" effort="10" velocity="3"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.59"/>
      <inertia ixx="3e-05" ixy="0" ixz="0" iyy="0.00205" iyz="0" izz="0.00205"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="10" velocity="3"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="2e-05" ixy="0" ixz="0" iyy="0.0019" iyz="0" izz="0.00191"/>
    </inertial>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="link_2"/>
    <child link="ee"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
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
