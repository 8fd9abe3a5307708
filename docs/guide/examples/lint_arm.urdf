<?xml version="1.0"?>
<!-- A two-link arm with three slips, for docs/guide/lint.md: the upper
     arm's mass typed in grams, the forearm's inertia taken about its joint
     instead of its centre of mass, and the shoulder's limits never filled
     in. Links are boxes of aluminium (2700 kg/m³). -->
<robot name="lint_arm">
  <link name="base"/>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="4320"/>
      <inertia ixx="0.05990" ixy="0" ixz="0" iyy="0.05990" iyz="0" izz="0.004608"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.2"/>
      <geometry><box size="0.08 0.08 0.4"/></geometry>
    </collision>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="5.184"/>
      <inertia ixx="0.278035" ixy="0" ixz="0" iyy="0.279245" iyz="0" izz="0.00432"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.2"/>
      <geometry><box size="0.08 0.06 0.4"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0" effort="100" velocity="2"/>
    <dynamics damping="0.5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="2"/>
    <dynamics damping="0.5"/>
  </joint>
</robot>
