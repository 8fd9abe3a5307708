<?xml version="1.0"?>
<!--
  A 3-DoF test arm for the engine and the dynamics models, with what the
  paper's arm lacks:
  * inertial frames turned against the link frames (<inertial><origin rpy>),
    with full (non-diagonal after the turn) inertia tensors;
  * continuous joints (joint_a, joint_c) next to a revolute one (joint_b);
  * joint axes that are not a frame axis (joint_c: along (1, 0, 1));
  * fixed joints: a pedestal between the base and the first moving joint, and
    a payload fixed to link_b that must be merged into link_b's body;
  * viscous damping on joint_b.
  Values are arbitrary but physical (positive definite, triangle inequality).
-->
<robot name="test_rotated_inertials">
  <link name="world_base"/>

  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>

  <link name="link_a">
    <inertial>
      <origin xyz="0.02 -0.01 0.08" rpy="0.3 -0.2 0.5"/>
      <mass value="1.7"/>
      <inertia ixx="0.011" ixy="0.001" ixz="-0.0005" iyy="0.009" iyz="0.0007" izz="0.006"/>
    </inertial>
  </link>

  <link name="link_b">
    <inertial>
      <origin xyz="0.14 0.015 -0.01" rpy="-0.4 0.25 1.1"/>
      <mass value="1.2"/>
      <inertia ixx="0.0021" ixy="-0.0002" ixz="0.0001" iyy="0.0095" iyz="0.0003" izz="0.0102"/>
    </inertial>
  </link>

  <link name="payload">
    <inertial>
      <origin xyz="0.01 0.02 0" rpy="0.7 0.1 -0.3"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0005"/>
    </inertial>
  </link>

  <link name="link_c">
    <inertial>
      <origin xyz="0.09 0 0.01" rpy="0.2 0.6 -0.8"/>
      <mass value="0.8"/>
      <inertia ixx="0.0008" ixy="0.0001" ixz="0" iyy="0.0041" iyz="-0.0001" izz="0.0043"/>
    </inertial>
  </link>

  <link name="tool"/>

  <joint name="pedestal_mount" type="fixed">
    <parent link="world_base"/>
    <child link="pedestal"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.2"/>
  </joint>

  <joint name="joint_a" type="continuous">
    <parent link="pedestal"/>
    <child link="link_a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="joint_b" type="revolute">
    <parent link="link_a"/>
    <child link="link_b"/>
    <origin xyz="0.03 0 0.16" rpy="1.5707963267948966 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" velocity="5.0" effort="40.0"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>

  <joint name="payload_mount" type="fixed">
    <parent link="link_b"/>
    <child link="payload"/>
    <origin xyz="0.2 0 0.02" rpy="0.1 0 0"/>
  </joint>

  <joint name="joint_c" type="continuous">
    <parent link="link_b"/>
    <child link="link_c"/>
    <origin xyz="0.25 0.01 0" rpy="0 0.2 0"/>
    <axis xyz="1 0 1"/>
  </joint>

  <joint name="tool_mount" type="fixed">
    <parent link="link_c"/>
    <child link="tool"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
</robot>
