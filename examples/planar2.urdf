<?xml version="1.0"?>
<!--
  A 2-link planar arm in the vertical x-z plane (gravity -z, both joints revolute about y).
  Each link is a uniform slender rod of length l = 1 m and mass m = 1 kg along its x axis:
  com at l/2, Iyy = Izz = m l^2/12 about the com (Ixx, about the rod, 1e-4 kg.m2 keeps the tensor
  positive definite and does not enter the planar dynamics). At q = 0 the arm lies along +x.
  A positive angle turns x towards -z (right-hand rule about +y), so the com heights are
  -l/2 sin q1 and -(l sin q1 + l/2 sin(q1 + q2)).
  Textbook form (lc = l/2, I = m l^2/12):
    M11 = 2 I + m lc^2 + m (l^2 + lc^2 + 2 l lc cos q2), M12 = I + m (lc^2 + l lc cos q2),
    M22 = I + m lc^2,
    g1 = -g m (lc cos q1 + l cos q1 + lc cos(q1 + q2)), g2 = -g m lc cos(q1 + q2).
  Joint 2 has a little viscous damping (0.05 N.m.s/rad).
-->
<robot name="planar2">
  <link name="base_link"/>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="50" velocity="5"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.083333333333333333" iyz="0" izz="0.083333333333333333"/>
    </inertial>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="30" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="lower">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.083333333333333333" iyz="0" izz="0.083333333333333333"/>
    </inertial>
  </link>
</robot>
