<?xml version="1.0"?>
<!--
  The paper's 3-DOF cylindrical robot (Milić, Kasać & Lukas 2023, Table 2; SPEC §1) with the
  parameters of faultpid's CylindricalParams::default(): L2 = 0.5 m, L3 = 0.3 m, LA = 0.4 m,
  m2 = 2.5 kg, m3 = 1.0 kg, I1 = 0.1 kg.m2 (g = 9.81 m/s2 is the model's default gravity along -z).

  joint1: revolute about the vertical z axis (rad); link1 is the column, Izz = I1. Its mass is
          not in the closed form and does not enter it: its centre of mass lies on the axis and
          nothing else moves it.
  joint2: prismatic along z (m); link2 is the carriage with the horizontal arm, a thin rod of
          mass m2 along x from the axis to LA: com (LA/2, 0, 0), Iyy = Izz = m2 LA^2/12 about the
          com (so m2 LA^2/3 about the axis). Ixx (about the rod) only needs to be positive: joint1
          turns about z, so only Izz enters M.
  joint3: prismatic along x (m); link3 is a rod of mass m3 and length L3 whose com lies at
          L2 + L3/2 + q3 from the axis: com (L2 + L3/2, 0, 0), Iyy = Izz = m3 L3^2/12.

  Then M = diag(p + c q3 + m3 q3^2, m2 + m3, m3) with p = I1 + L2 L3 m3 + L2^2 m3 + (LA^2 m2 +
  L3^2 m3)/3, c = L3 m3 + 2 L2 m3, and g(q) = (0, g (m2 + m3), 0): the closed form of
  src/robot/cylindrical.rs (checked by tests/robot_chain.rs).
-->
<robot name="cylindrical">
  <link name="base_link"/>

  <joint name="joint1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>

  <joint name="joint2" type="prismatic">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="200" velocity="1.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.033333333333333333" iyz="0" izz="0.033333333333333333"/>
    </inertial>
  </link>

  <joint name="joint3" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="50" velocity="1.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.65 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0075" iyz="0" izz="0.0075"/>
    </inertial>
  </link>
</robot>
