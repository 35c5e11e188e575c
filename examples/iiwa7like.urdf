<?xml version="1.0"?>
<!--
  iiwa7like: a 7-DOF arm with the LBR iiwa 7's published kinematics and joint limits; masses and
  inertias are uniform-cylinder approximations, not the manufacturer's data. Written for faultpid
  from the published numbers of the KUKA LBR iiwa 7 R800 (no existing URDF was copied).
  Kinematics (zero configuration: the arm stretched straight up along +z, every link frame
  parallel to base_link):
    base to joint 2 axis 0.34 m (joint_a1 at z = 0.15, joint_a2 0.19 above it),
    joint 2 to joint 4 0.40 m (joint_a3 half-way: 0.20 + 0.20),
    joint 4 to joint 6 0.40 m (joint_a5 half-way: 0.20 + 0.20),
    joint 6 (the wrist point, where the a6 and a7 axes meet) to the flange 0.126 m
    (the d7 of the DH table; joint_a7 0.081 above joint 6, the flange 0.045 above joint 7,
    i.e. the top of link_7's cylinder; no separate flange frame, so link_7 is the only leaf).
    Axes: a1 z, a2 y, a3 z, a4 -y, a5 z, a6 y, a7 z (all joint origins on the z axis).
  Limits: position +-170, +-120, +-170, +-120, +-170, +-120, +-175 deg;
    velocity 1.71, 1.71, 1.75, 2.27, 2.44, 3.14, 3.14 rad/s; effort 176, 176, 110, 110, 110, 40, 40 N.m.
  Joints a1-a4 have viscous damping 0.1 N.m.s/rad, the wrist joints a5-a7 0.01 (with the wrist's
  small inertias, M77 = 2.4e-4 kg.m2, 0.1 would make the loop stiff: D/M77 = 420 1/s).
  Masses and inertias: each link is a uniform solid cylinder along its own frame's z axis, from
  its joint (z = 0) to the next joint (z = h); centre of mass at z = h/2, on the axis;
  Ixx = Iyy = m (3 r^2 + h^2)/12, Izz = m r^2/2 about the centre of mass (cylinder axis = link z,
  so no rotation of the tensor is needed: inertial rpy = 0):
    link_1   4.0 kg  r = 0.070 m  h = 0.1900 m  com z = 0.09500 m  Ixx = Iyy = 0.016933  Izz = 0.009800 kg.m2
    link_2   4.0 kg  r = 0.070 m  h = 0.2000 m  com z = 0.10000 m  Ixx = Iyy = 0.018233  Izz = 0.009800 kg.m2
    link_3   3.0 kg  r = 0.065 m  h = 0.2000 m  com z = 0.10000 m  Ixx = Iyy = 0.013169  Izz = 0.006338 kg.m2
    link_4   2.7 kg  r = 0.060 m  h = 0.2000 m  com z = 0.10000 m  Ixx = Iyy = 0.011430  Izz = 0.004860 kg.m2
    link_5   1.7 kg  r = 0.055 m  h = 0.2000 m  com z = 0.10000 m  Ixx = Iyy = 0.006952  Izz = 0.002571 kg.m2
    link_6   1.8 kg  r = 0.055 m  h = 0.0810 m  com z = 0.04050 m  Ixx = Iyy = 0.002345  Izz = 0.002723 kg.m2
    link_7   0.3 kg  r = 0.040 m  h = 0.0450 m  com z = 0.02250 m  Ixx = Iyy = 0.000171  Izz = 0.000240 kg.m2
  base_link is a massless frame (fixed to the world).
  Generated with a short script from the numbers above.
-->
<robot name="iiwa7like">
  <link name="base_link"/>
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.71"/>
    <dynamics damping="0.1"/>
  </joint>
  <link name="link_1">
    <!-- solid cylinder along z, r = 0.07 m, length 0.19 m, 4.0 kg -->
    <inertial>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.016933333333333335" ixy="0" ixz="0" iyy="0.016933333333333335" iyz="0" izz="0.009800000000000001"/>
    </inertial>
  </link>
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.71"/>
    <dynamics damping="0.1"/>
  </joint>
  <link name="link_2">
    <!-- solid cylinder along z, r = 0.07 m, length 0.2 m, 4.0 kg -->
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.018233333333333338" ixy="0" ixz="0" iyy="0.018233333333333338" iyz="0" izz="0.009800000000000001"/>
    </inertial>
  </link>
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="1.75"/>
    <dynamics damping="0.1"/>
  </joint>
  <link name="link_3">
    <!-- solid cylinder along z, r = 0.065 m, length 0.2 m, 3.0 kg -->
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.013168750000000002" ixy="0" ixz="0" iyy="0.013168750000000002" iyz="0" izz="0.0063375"/>
    </inertial>
  </link>
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="110" velocity="2.27"/>
    <dynamics damping="0.1"/>
  </joint>
  <link name="link_4">
    <!-- solid cylinder along z, r = 0.06 m, length 0.2 m, 2.7 kg -->
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.011430000000000003" ixy="0" ixz="0" iyy="0.011430000000000003" iyz="0" izz="0.00486"/>
    </inertial>
  </link>
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.44"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="link_5">
    <!-- solid cylinder along z, r = 0.055 m, length 0.2 m, 1.7 kg -->
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.006952291666666668" ixy="0" ixz="0" iyy="0.006952291666666668" iyz="0" izz="0.00257125"/>
    </inertial>
  </link>
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="3.14"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="link_6">
    <!-- solid cylinder along z, r = 0.055 m, length 0.081 m, 1.8 kg -->
    <inertial>
      <origin xyz="0 0 0.0405" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0023454" ixy="0" ixz="0" iyy="0.0023454" iyz="0" izz="0.0027225"/>
    </inertial>
  </link>
  <joint name="joint_a7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="3.14"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="link_7">
    <!-- solid cylinder along z, r = 0.04 m, length 0.045 m, 0.3 kg -->
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000170625" ixy="0" ixz="0" iyy="0.000170625" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
</robot>
