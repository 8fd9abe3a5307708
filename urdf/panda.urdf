<?xml version="1.0"?>
<!--
  Franka Emika Panda (7 DoF) with hand, written for armcheck.

  Sources:
  * Kinematics: Franka Control Interface documentation, "Robot and interface
    specifications", modified (Craig) DH table, lengths in m:
      joint  a_(i-1)   d_i     alpha_(i-1)
      1      0         0.333   0
      2      0         0       -pi/2
      3      0         0.316   pi/2
      4      0.0825    0       pi/2
      5      -0.0825   0.384   -pi/2
      6      0         0       pi/2
      7      0.088     0       pi/2
      flange 0         0.107   0
    URDF link i is modified-DH frame i (the frames of franka_description):
    joint i sits at xyz = (a_(i-1), -d_i sin alpha_(i-1), d_i cos alpha_(i-1)),
    rpy = (alpha_(i-1), 0, 0) in link i-1 and turns about its z axis.
    Limits (same documentation): q_min = (-2.8973, -1.7628, -2.8973, -3.0718,
    -2.8973, -0.0175, -2.8973), q_max = (2.8973, 1.7628, 2.8973, -0.0698,
    2.8973, 3.7525, 2.8973) rad, velocity 2.175 (joints 1-4) and 2.61 rad/s,
    torque 87 (joints 1-4) and 12 N m.
  * Link inertial parameters (links 1-7): C. Gaz, M. Cognetti, A. Oliva,
    P. Robuffo Giordano and A. De Luca, "Dynamic identification of the Franka
    Emika Panda robot with retrieval of feasible parameters using
    penalty-based optimization", IEEE RA-L 4(4), 2019: masses 4.970684,
    0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522 kg, centres of
    mass and inertia tensors (about the centre of mass, axes of link frame i).
    APPROXIMATE: the masses are the paper's; the centres of mass and inertia
    tensors below were written from memory of the paper's table (the values
    also used by franka_ros' inertial.yaml) and not checked against the
    paper here: treat their digits as approximate. Gaz et al. could not
    identify the parameters that do not enter the dynamics (e.g. link 1's
    centre-of-mass height and its moments about horizontal axes, link 1 only
    turning about the vertical axis), which is why link 1's Ixx, Iyy are
    large; they do not change M, C or G.
  * Hand and fingers (fixed to the flange): frame poses of franka_description
    (hand turned -pi/4 about the flange z, fingers 0.0584 m above the hand,
    TCP 0.1034 m above the hand, finger travel 0 to 0.04 m each).
    APPROXIMATE: hand mass 0.73 kg, centre of mass (-0.01, 0, 0.03) m, inertia
    diag(0.001, 0.0025, 0.0017) kg m^2; fingers 0.015 kg each, inertia
    diag(2.375e-6, 2.375e-6, 7.5e-7) kg m^2 (round values of the kind used by
    franka_description; Franka publishes the hand's mass, 0.73 kg, only).
  * Not modelled: joint friction and motor inertia (Gaz et al. identify
    friction separately).

  The file is a tree: two finger branches and the TCP. The default tip is
  ambiguous (each finger ends a chain of 8 moving joints), so load it with
  tip = "panda_hand_tcp" (or "panda_link8"); the finger joints then lie off
  the chain and are locked (0 m unless LoadOptions::locks says otherwise),
  their links counted as mass rigidly attached to link 7. The second finger
  mimics the first, as in franka_description (the mimic is ignored with a
  warning).
-->
<robot name="panda">
  <link name="panda_link0"/>

  <link name="panda_link1">
    <inertial>
      <origin xyz="3.875e-03 2.081e-03 0" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="7.0337e-01" ixy="-1.3900e-04" ixz="6.7720e-03" iyy="7.0661e-01" iyz="1.9169e-02" izz="9.1170e-03"/>
    </inertial>
  </link>

  <link name="panda_link2">
    <inertial>
      <origin xyz="-3.141e-03 -2.872e-02 3.495e-03" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="7.9620e-03" ixy="-3.9250e-03" ixz="1.0254e-02" iyy="2.8110e-02" iyz="7.0400e-04" izz="2.5995e-02"/>
    </inertial>
  </link>

  <link name="panda_link3">
    <inertial>
      <origin xyz="2.7518e-02 3.9252e-02 -6.6502e-02" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="3.7242e-02" ixy="-4.7610e-03" ixz="-1.1396e-02" iyy="3.6155e-02" iyz="-1.2805e-02" izz="1.0830e-02"/>
    </inertial>
  </link>

  <link name="panda_link4">
    <inertial>
      <origin xyz="-5.317e-02 1.04419e-01 2.7454e-02" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="2.5853e-02" ixy="7.7960e-03" ixz="-1.3320e-03" iyy="1.9552e-02" iyz="8.6410e-03" izz="2.8323e-02"/>
    </inertial>
  </link>

  <link name="panda_link5">
    <inertial>
      <origin xyz="-1.1953e-02 4.1065e-02 -3.8437e-02" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="3.5549e-02" ixy="-2.1170e-03" ixz="-4.0370e-03" iyy="2.9474e-02" iyz="2.2900e-04" izz="8.6270e-03"/>
    </inertial>
  </link>

  <link name="panda_link6">
    <inertial>
      <origin xyz="6.0149e-02 -1.4117e-02 -1.0517e-02" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="1.9640e-03" ixy="1.0900e-04" ixz="-1.1580e-03" iyy="4.3540e-03" iyz="3.4100e-04" izz="5.4330e-03"/>
    </inertial>
  </link>

  <link name="panda_link7">
    <inertial>
      <origin xyz="1.0517e-02 -4.252e-03 6.1597e-02" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="1.2516e-02" ixy="-4.2800e-04" ixz="-1.1960e-03" iyy="1.0027e-02" iyz="-7.4100e-04" izz="4.8150e-03"/>
    </inertial>
  </link>

  <!-- The flange (d = 0.107 m above link 7). -->
  <link name="panda_link8"/>

  <link name="panda_hand">
    <inertial>
      <origin xyz="-0.01 0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0017"/>
    </inertial>
  </link>

  <link name="panda_hand_tcp"/>

  <link name="panda_leftfinger">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="2.375e-06" ixy="0" ixz="0" iyy="2.375e-06" iyz="0" izz="7.5e-07"/>
    </inertial>
  </link>

  <link name="panda_rightfinger">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="2.375e-06" ixy="0" ixz="0" iyy="2.375e-06" iyz="0" izz="7.5e-07"/>
    </inertial>
  </link>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>

  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>

  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>

  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>

  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>

  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12"/>
  </joint>

  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>

  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>

  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>

  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>

  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="20"/>
  </joint>

  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="20"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>
</robot>
