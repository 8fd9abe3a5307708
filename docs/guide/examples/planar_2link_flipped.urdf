<?xml version="1.0"?>
<!-- urdf/planar_2link.urdf with the elbow axis flipped, for docs/guide/diff.md. -->
<!--
  A 2-link planar arm of uniform rods, the textbook example of Spong,
  Hutchinson & Vidyasagar, "Robot Modeling and Control", section 7.3
  (also Craig, "Introduction to Robotics", section 6.8), whose M(q),
  C(q, q')q' and G(q) have a short closed form (written out in tests/arms.rs).

  Parameters: l1 = 0.5 m, l2 = 0.4 m, m1 = 2.0 kg, m2 = 1.5 kg, centres of
  mass at the rods' midpoints (lc_i = l_i / 2), moments about the joint-axis
  direction through the centre of mass I_i = m_i l_i^2 / 12.

  The arm moves in the vertical x-z plane: both joints turn about the
  horizontal axis -y, so q1 is the elevation of link 1 above the horizontal
  (+x at q = 0) and q2 the elbow angle relative to link 1, counter-clockwise
  seen from -y, exactly as in the textbook with its y axis up; gravity is the
  default -9.81 m/s^2 along z, in the plane of motion.

  APPROXIMATED: a real rod has a polar moment. Here iyy (across the rod, out
  of the plane) and izz (across the rod, in the plane) are m l^2 / 12 and the
  polar moment ixx is 1e-2 m l^2 / 12: the motion is planar, so only the
  moment about y enters the dynamics; the small but well-conditioned polar
  moment keeps the inertia positive definite (and Rapier's inverse inertia
  accurate).
-->
<robot name="planar_2link">
  <link name="base_link"/>

  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="4.1666666666666664e-04" ixy="0" ixz="0" iyy="0.041666666666666664" iyz="0" izz="0.041666666666666664"/>
    </inertial>
  </link>

  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="2.0e-04" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>

  <!-- The end of link 2. -->
  <link name="tip"/>

  <joint name="shoulder" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit velocity="10" effort="50"/>
  </joint>

  <joint name="elbow" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit velocity="10" effort="50"/>
  </joint>

  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
</robot>
