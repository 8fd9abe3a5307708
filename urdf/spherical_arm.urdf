<?xml version="1.0"?>
<!--
  The 3-DoF spherical articulated manipulator of Saraf & Ponnalagu,
  "Modeling and Simulation of a Point to Point Spherical Articulated
  Manipulator using Optimal Control" (shared/paper/).

  Kinematics (Table I, Table II): a1 = 0.25 m, a2 = a3 = 0.15 m.
    DH row 0-1: a = 0,  alpha = 90 deg, d = a1, theta1
    DH row 1-2: a = a2, alpha = 0,      d = 0,  theta2
    DH row 2-3: a = a3, alpha = 0,      d = 0,  theta3
  Each URDF link frame i is the DH frame i-1 turned by theta_i: joint 1 turns
  about the vertical z0; joint 2 sits at height a1 with its axis horizontal
  (DH alpha1 = 90 deg, the rpy="1.5708 0 0" below); link 2 and link 3 point
  along their own x axes. So the joint angles mean exactly what they mean in
  the paper (theta2 is the elevation of link 2 above the horizontal, theta3
  the elbow angle relative to link 2), and Table IV holds.

  Masses: the paper gives one symbol, m = 2.5 kg. Its V11 coefficient
  (4/3) m2 a2^2 only matches the Lagrange-Euler derivation when m2 = m3, so
  every link is 2.5 kg.

  Inertias (about each link's centre of mass, in the link frame):
  * Links 2 and 3 are the paper's uniform slender rods: m L^2 / 12 = 0.0046875
    kg m^2 across the rod (iyy, izz), and no inertia about the rod's own axis.
    A URDF inertia must be positive definite, so that polar moment (ixx) is
    1e-9 kg m^2: it enters M11 as at most 2e-9 kg m^2 against M11 >= 0.106,
    a relative effect below 2e-8. The audit's tolerances rest on this choice.
  * Link 1 turns only about its vertical axis, so only izz matters. The paper
    leaves it free inside M11 as the constant 1/2 m1 a1^2 + 1/2 m1 a2^2; izz is
    set to exactly that value, 0.10625 kg m^2, so that our M11 is the paper's.
    It is the inertia of a solid cylinder of radius sqrt(a1^2 + a2^2) =
    0.29155 m and height a1 = 0.25 m (ixx = iyy = m (3 r^2 + h^2) / 12 =
    0.0661458 kg m^2, which satisfies the triangle inequality).

  Limits: a bench-top arm of this size; the paper applies none. Effort limits
  are above the 7.4 N m that holding link 2 and 3 horizontal takes. They are
  constraints only where the user asks for them (torque saturation, engine
  joint limits); the paper's experiment runs without them.
-->
<robot name="spherical_arm">
  <link name="base_link"/>

  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.06614583333333333" ixy="0" ixz="0"
               iyy="0.06614583333333333" iyz="0" izz="0.10625"/>
    </inertial>
  </link>

  <link name="link2">
    <!-- lint: inertia.ill-conditioned link2 (warning, kept): the paper's slender rod has
         no polar moment; ixx = 1e-9 gives kappa = 4.7e6 and a kappa^2 eps bound of 5e-3 on
         Rapier's M (measured: 9e-6). The analytic models are unaffected; see above. -->
    <inertial>
      <origin xyz="0.075 0 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="0.0046875" iyz="0" izz="0.0046875"/>
    </inertial>
  </link>

  <link name="link3">
    <!-- lint: inertia.ill-conditioned link3 (warning, kept): the paper's slender rod has
         no polar moment; ixx = 1e-9 gives kappa = 4.7e6 and a kappa^2 eps bound of 5e-3 on
         Rapier's M (measured: 9e-6). The analytic models are unaffected; see above. -->
    <inertial>
      <origin xyz="0.075 0 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="0.0046875" iyz="0" izz="0.0046875"/>
    </inertial>
  </link>

  <!-- The tool frame: the end of link 3 (DH frame 3). -->
  <link name="tool"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" velocity="4.0" effort="20.0"/>
  </joint>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.25" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" velocity="4.0" effort="30.0"/>
  </joint>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="4.0" effort="15.0"/>
  </joint>

  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
  </joint>
</robot>
