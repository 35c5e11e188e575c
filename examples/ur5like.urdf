<?xml version="1.0"?>
<!--
  A UR5-like 6-DOF arm written from Universal Robots' published DH parameters of the UR5
  ("DH parameters for calculations of kinematics and dynamics", universal-robots.com):
    d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 [m],
    alpha = (pi/2, 0, 0, pi/2, -pi/2, 0),
    masses 3.7, 8.393, 2.33, 1.219, 1.219, 0.1879 kg,
    centres of mass in the DH frames: [0, -0.02561, 0.00193], [0.2125, 0, 0.11336],
    [0.15, 0, 0.0265], [0, -0.0018, 0.01634], [0, 0.0018, 0.01634], [0, 0, -0.001159] m.
  Frames: link k's URDF frame is DH frame k-1 turned by theta_k about z_(k-1), so joint k+1's
  origin is Tz(d_k) Tx(a_k) Rx(alpha_k): xyz = (a_k, 0, d_k), rpy = (alpha_k, 0, 0); all axes z.
  Each <inertial> origin is DH frame k's orientation (rpy = (alpha_k, 0, 0)) at the published com.
  Inertia tensors: an APPROXIMATION (UR does not publish them in the DH table): each link is a
  solid cylinder of its mass about its com, I_axial = m r^2/2, I_perp = m (3 r^2 + h^2)/12:
  links 2, 3 along x_k (r = 0.06, 0.05 m; h = |a2|, |a3|), links 1, 4, 5, 6 along z_k
  (r = 0.06, 0.045, 0.045, 0.0375 m; h = 0.15, 0.12, 0.12, 0.05 m).
  Limits as published for the UR5: +-2 pi rad, 150/150/150/28/28/28 N.m, 3.15 rad/s.
  tool0 is a massless flange frame on a fixed joint at d6 (merged into wrist_3_link).
  Generated with a short script from the numbers above; the DH table is the only source.
-->
<robot name="ur5like">
  <link name="base_link"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="shoulder_link">
    <!-- DH frame 1: centre of mass [0, -0.02561, 0.00193]; solid cylinder along z_1, r = 0.06 m, length 0.15 m -->
    <inertial>
      <origin xyz="0 -0.0019300000000000016 0.063549" rpy="1.5707963267948966 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267499999999999" ixy="0" ixz="0" iyy="0.010267499999999999" iyz="0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="upper_arm_link">
    <!-- DH frame 2: centre of mass [0.2125, 0, 0.11336]; solid cylinder along x_2, r = 0.06 m, length 0.425 m -->
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.13388583541666668" iyz="0" izz="0.13388583541666668"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <!-- DH frame 3: centre of mass [0.15, 0, 0.0265]; solid cylinder along x_3, r = 0.05 m, length 0.39225 m -->
    <inertial>
      <origin xyz="-0.24225 0 0.0265" rpy="0 0 0"/>
      <mass value="2.33"/>
      <inertia ixx="0.0029125" ixy="0" ixz="0" iyy="0.03133074546875" iyz="0" izz="0.03133074546875"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>
  <link name="wrist_1_link">
    <!-- DH frame 4: centre of mass [0, -0.0018, 0.01634]; solid cylinder along z_4, r = 0.045 m, length 0.12 m -->
    <inertial>
      <origin xyz="0 -0.01634 0.10735" rpy="1.5707963267948966 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207991875" ixy="0" ixz="0" iyy="0.00207991875" iyz="0" izz="0.0012342375"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>
  <link name="wrist_2_link">
    <!-- DH frame 5: centre of mass [0, 0.0018, 0.01634]; solid cylinder along z_5, r = 0.045 m, length 0.12 m -->
    <inertial>
      <origin xyz="0 0.01634 0.09285" rpy="-1.5707963267948966 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207991875" ixy="0" ixz="0" iyy="0.00207991875" iyz="0" izz="0.0012342375"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>
  <link name="wrist_3_link">
    <!-- DH frame 6: centre of mass [0, 0, -0.001159]; solid cylinder along z_6, r = 0.0375 m, length 0.05 m -->
    <inertial>
      <origin xyz="0 0 0.081141" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="0.00010520442708333334" ixy="0" ixz="0" iyy="0.00010520442708333334" iyz="0" izz="0.0001321171875"/>
    </inertial>
  </link>
  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
