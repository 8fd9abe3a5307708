<?xml version="1.0"?>
<!--
  Unimation PUMA 560, written for armcheck from the parameters of
  B. Armstrong, O. Khatib and J. Burdick, "The explicit dynamic model and
  inertial parameters of the PUMA 560 arm", ICRA 1986, as collected in
  P. Corke's Robotics Toolbox for MATLAB, mdl_puma560.m (standard DH).

  Standard DH table (Corke, mdl_puma560), lengths in m:
      joint  a        d        alpha
      1      0        0        pi/2
      2      0.4318   0        0
      3      0.0203   0.15005  -pi/2
      4      0        0.4318   pi/2
      5      0        0        -pi/2
      6      0        0        0
  Masses [kg]: 0, 17.4, 4.8, 0.82, 0.34, 0.09.
  Centres of mass r_i [m] in DH frame i:
      1 (0, 0, 0)   2 (-0.3638, 0.006, 0.2275)   3 (-0.0203, -0.0141, 0.070)
      4 (0, 0.019, 0)   5 (0, 0, 0)   6 (0, 0, 0.032)
  Inertias about the centre of mass, axes of DH frame i,
  [Ixx Iyy Izz] [kg m^2], products zero:
      1 [0 0.35 0]   2 [0.13 0.524 0.539]   3 [0.066 0.086 0.0125]
      4 [1.8e-3 1.3e-3 1.8e-3]   5 [0.3e-3 0.4e-3 0.3e-3]
      6 [0.15e-3 0.15e-3 0.04e-3]

  APPROXIMATED / CHANGED (everything else is the toolbox's value):
  * Link 1: the toolbox has mass 0 and inertia diag(0, 0.35, 0). Our loader
    needs a positive mass and a positive definite inertia on a moving link.
    Link 1 turns only about joint 1's axis (DH frame 1's y axis) and its
    centre of mass (0, 0, 0) lies on that axis at the fixed shoulder point,
    so neither its mass nor its other two moments enter the dynamics: the
    mass is set to 0.001 kg and Ixx = Izz = 0.18 kg m^2 (so that the triangle
    inequality holds); Iyy = 0.35 kg m^2 is the toolbox's.
  * Link 3: the toolbox's moments break the triangle inequality
    (Ixx + Izz = 0.0785 < Iyy = 0.086), which no rigid body can have and our
    loader rejects. Ixx is raised from 0.066 to 0.074 kg m^2 (Ixx + Izz =
    0.0865), the smallest round change of the largest free moment.
  * Not modelled: the motor rotor inertias Jm and gear ratios, viscous and
    Coulomb friction of the toolbox's links (armcheck has rigid links only).
  * Joint position limits are the toolbox's qlim, in degrees
    [-160 160], [-45 225], [-225 45], [-110 170], [-100 100], [-266 266];
    velocity (3 rad/s) and effort (joints 1-3: 100 N m, 4-6: 20 N m) limits
    are round placeholders, not part of the toolbox's model.
  * The base is DH frame 0 at the shoulder (the pedestal, 0.672 m high in
    some versions of the model, is not included); gravity is -z.

  Frames (as in ur5.urdf): URDF link i is DH frame i-1 turned by theta_i about
  z_(i-1), so the joint angles are the toolbox's angles (qz = all zeros);
  joint i+1 sits at xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0) in link i.
  A centre of mass r_i becomes c_i = (a_i, 0, d_i) + Rx(alpha_i) r_i, and the
  inertia keeps the toolbox's diagonal in a frame turned by rpy = (alpha_i, 0, 0).
  The flange link is DH frame 6.
-->
<robot name="puma560">
  <link name="base_link"/>

  <!-- r1 = 0 on the joint-1 axis; mass and Ixx, Izz not in the toolbox (see above) -->
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="0.18" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.18"/>
    </inertial>
  </link>

  <!-- c2 = (0.4318, 0, 0) + (-0.3638, 0.006, 0.2275) -->
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
  </link>

  <!-- c3 = (0.0203, 0, 0.15005) + Rx(-pi/2) (-0.0203, -0.0141, 0.070); Ixx 0.066 -> 0.074 (see above) -->
  <link name="link3">
    <inertial>
      <origin xyz="0 0.070 0.16415" rpy="-1.5707963267948966 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.074" ixy="0" ixz="0" iyy="0.086" iyz="0" izz="0.0125"/>
    </inertial>
  </link>

  <!-- c4 = (0, 0, 0.4318) + Rx(pi/2) (0, 0.019, 0) -->
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.4508" rpy="1.5707963267948966 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="1.8e-3" ixy="0" ixz="0" iyy="1.3e-3" iyz="0" izz="1.8e-3"/>
    </inertial>
  </link>

  <!-- c5 = 0 -->
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.3e-3" ixy="0" ixz="0" iyy="0.4e-3" iyz="0" izz="0.3e-3"/>
    </inertial>
  </link>

  <!-- c6 = (0, 0, 0.032) -->
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.15e-3" ixy="0" ixz="0" iyy="0.15e-3" iyz="0" izz="0.04e-3"/>
    </inertial>
  </link>

  <!-- DH frame 6 (a6 = d6 = 0). -->
  <link name="flange"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" velocity="3" effort="100"/>
  </joint>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414" velocity="3" effort="100"/>
  </joint>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" velocity="3" effort="100"/>
  </joint>

  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604" velocity="3" effort="20"/>
  </joint>

  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" velocity="3" effort="20"/>
  </joint>

  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" velocity="3" effort="20"/>
  </joint>

  <joint name="flange_joint" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
