<?xml version="1.0"?>
<!--
  Universal Robots UR5 (CB3), written for armcheck from UR's published data.

  Sources:
  * Kinematics and masses: Universal Robots, "DH parameters for calculations
    of kinematics and dynamics" (universal-robots.com, support article
    "Parameters for calculations of kinematics and dynamics"), UR5 table:
      joint  a [m]      d [m]      alpha [rad]  mass [kg]  centre of mass [m] (DH frame i)
      1      0          0.089159   pi/2         3.7        (0, -0.02561, 0.00193)
      2     -0.425      0          0            8.393      (0.2125, 0, 0.11336)
      3     -0.39225    0          0            2.275      (0.15, 0, 0.0265)
      4      0          0.10915    pi/2         1.219      (0, -0.0018, 0.01634)
      5      0          0.09465   -pi/2         1.219      (0, 0.0018, 0.01634)
      6      0          0.0823     0            0.1879     (0, 0, -0.001159)
    The same masses are used by ROS-Industrial's ur_description (ur5.urdf.xacro).
  * Inertias: UR does not publish inertia tensors for the CB3 UR5.
    ur_description approximates every link by a solid cylinder
    (its cylinder_inertial macro: ixx = iyy = m (3 r^2 + h^2) / 12,
    izz = m r^2 / 2 about the centre of mass); this file does the same.
    APPROXIMATED: the inertias only. Cylinder sizes (chosen here, rounded
    from the link geometry): shoulder r 0.06 h 0.15; upper arm r 0.06
    h 0.425; forearm r 0.06 h 0.39225; wrists 1 and 2 r 0.06 h 0.12;
    wrist 3 r 0.0375 h 0.0345. Each cylinder is centred on UR's published
    centre of mass with its axis along the link (rpy of <inertial><origin>).

  Frames: URDF link i is DH frame i-1 turned by theta_i about z_(i-1), so
  the joint angles are UR's DH angles (all zero: arm stretched along -x),
  every joint axis is the link frame's z, and joint i+1 sits at DH row i:
  xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0). The published centres of mass
  (in DH frame i) are expressed here in link frame i: c_link = (a_i, 0, d_i)
  + Rx(alpha_i) c_DH.

  Limits: +-2 pi, pi rad/s, 150 N m (joints 1-3) and 28 N m (joints 4-6),
  UR5 CB3 specifications.
-->
<robot name="ur5">
  <link name="base_link"/>

  <!-- centre of mass (0, -0.02561, 0.00193) in DH frame; cylinder r 0.06, h 0.15, axis z -->
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 0.063549" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/>
    </inertial>
  </link>

  <!-- centre of mass (0.2125, 0, 0.11336) in DH frame; cylinder r 0.06, h 0.425 = |a2|, axis along the arm (x) -->
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 1.5707963267948966 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.133886" ixy="0" ixz="0" iyy="0.133886" iyz="0" izz="0.0151074"/>
    </inertial>
  </link>

  <!-- centre of mass (0.15, 0, 0.0265) in DH frame; cylinder r 0.06, h 0.39225 = |a3|, axis along the arm (x) -->
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.24225 0 0.0265" rpy="0 1.5707963267948966 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.0312168" ixy="0" ixz="0" iyy="0.0312168" iyz="0" izz="0.004095"/>
    </inertial>
  </link>

  <!-- centre of mass (0, -0.0018, 0.01634) in DH frame; cylinder r 0.06, h 0.12, axis along joint 5 -->
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 0.10735" rpy="1.5707963267948966 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>

  <!-- centre of mass (0, 0.0018, 0.01634) in DH frame; cylinder r 0.06, h 0.12, axis along joint 6 -->
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 0.09285" rpy="-1.5707963267948966 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>

  <!-- centre of mass (0, 0, -0.001159) in DH frame; cylinder r 0.0375, h 0.0345, axis z -->
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.081141" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.46959e-05" ixy="0" ixz="0" iyy="8.46959e-05" iyz="0" izz="0.000132117"/>
    </inertial>
  </link>

  <!-- The flange (DH frame 6). -->
  <link name="tool0"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <joint name="tool0_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
</robot>
