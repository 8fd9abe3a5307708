<?xml version="1.0"?>
<!-- A random serial chain of 48 revolute joints: ../shared/bench-anchors/scripts/make_chains.py, seed 1048 (axes among x/y/z, box inertias turned by random rotations, limits ±π, no damping). The crosscheck convergence study of a long chain (tests/crosscheck_chain.rs). -->
<robot name="chain48">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.033572 -0.086962 -0.131483" rpy="-1.271447 -0.678142 -2.640684"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="-0.057653 0.050297 -0.080866" rpy="0 0 0"/>
      <mass value="1.502288"/>
      <inertia ixx="0.000681360" ixy="0.000011033" ixz="0.000099069" iyy="0.000658950" iyz="0.000157271" izz="0.000756289"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.171817 -0.010895 -0.119103" rpy="-0.028283 -1.508879 -2.945467"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="-0.051392 0.059865 0.059982" rpy="0 0 0"/>
      <mass value="1.411586"/>
      <inertia ixx="0.007439470" ixy="0.000239195" ixz="0.000692575" iyy="0.005925110" iyz="-0.000726436" izz="0.010130809"/>
    </inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="-0.018256 -0.043723 0.064013" rpy="-1.279351 1.919140 -3.079570"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="-0.020824 0.006204 0.098978" rpy="0 0 0"/>
      <mass value="2.415281"/>
      <inertia ixx="0.018505703" ixy="-0.002676961" ixz="-0.003200222" iyy="0.019577333" iyz="0.003519666" izz="0.023384875"/>
    </inertial>
  </link>
  <joint name="j4" type="revolute">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="-0.023366 -0.131432 0.067501" rpy="-1.888317 2.717729 0.664398"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l4">
    <inertial>
      <origin xyz="-0.012921 -0.030686 -0.049035" rpy="0 0 0"/>
      <mass value="2.324097"/>
      <inertia ixx="0.016185278" ixy="-0.002257449" ixz="-0.001364113" iyy="0.011264320" iyz="0.000322568" izz="0.011749269"/>
    </inertial>
  </link>
  <joint name="j5" type="revolute">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0.040934 -0.040465 0.049435" rpy="-2.925774 0.299704 -0.401466"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l5">
    <inertial>
      <origin xyz="-0.041297 -0.061853 -0.031451" rpy="0 0 0"/>
      <mass value="1.420840"/>
      <inertia ixx="0.009883863" ixy="-0.001517408" ixz="0.001312500" iyy="0.009357684" iyz="-0.001385091" izz="0.005461429"/>
    </inertial>
  </link>
  <joint name="j6" type="revolute">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0.114996 0.043570 0.060501" rpy="-0.370906 0.354458 2.501171"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l6">
    <inertial>
      <origin xyz="-0.023681 -0.069553 -0.058618" rpy="0 0 0"/>
      <mass value="2.160593"/>
      <inertia ixx="0.013589271" ixy="0.000014537" ixz="0.002471314" iyy="0.014787348" iyz="-0.001866344" izz="0.024097468"/>
    </inertial>
  </link>
  <joint name="j7" type="revolute">
    <parent link="l6"/><child link="l7"/>
    <origin xyz="-0.121063 0.058888 -0.107063" rpy="1.876336 2.476157 1.553201"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l7">
    <inertial>
      <origin xyz="-0.022318 -0.014861 0.073630" rpy="0 0 0"/>
      <mass value="0.558225"/>
      <inertia ixx="0.003529367" ixy="-0.001231240" ixz="-0.000569392" iyy="0.002482298" iyz="0.000402000" izz="0.004129220"/>
    </inertial>
  </link>
  <joint name="j8" type="revolute">
    <parent link="l7"/><child link="l8"/>
    <origin xyz="0.111831 -0.069683 0.210019" rpy="1.714966 -1.281390 0.173312"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l8">
    <inertial>
      <origin xyz="-0.003237 0.003476 0.072680" rpy="0 0 0"/>
      <mass value="1.753662"/>
      <inertia ixx="0.003763898" ixy="0.000196394" ixz="0.000212564" iyy="0.006288573" iyz="0.001353377" izz="0.004171008"/>
    </inertial>
  </link>
  <joint name="j9" type="revolute">
    <parent link="l8"/><child link="l9"/>
    <origin xyz="-0.092533 0.068514 0.163962" rpy="1.444833 0.250628 -1.401143"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l9">
    <inertial>
      <origin xyz="-0.015765 -0.041744 -0.056938" rpy="0 0 0"/>
      <mass value="2.616612"/>
      <inertia ixx="0.024726053" ixy="-0.003555003" ixz="0.000100687" iyy="0.022714748" iyz="0.000027033" izz="0.026387691"/>
    </inertial>
  </link>
  <joint name="j10" type="revolute">
    <parent link="l9"/><child link="l10"/>
    <origin xyz="0.031985 0.131022 0.068996" rpy="-1.617881 1.089113 -2.993760"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l10">
    <inertial>
      <origin xyz="0.043133 -0.006597 0.023318" rpy="0 0 0"/>
      <mass value="1.310317"/>
      <inertia ixx="0.000906354" ixy="0.000075021" ixz="0.000278001" iyy="0.000961404" iyz="0.000011419" izz="0.001091562"/>
    </inertial>
  </link>
  <joint name="j11" type="revolute">
    <parent link="l10"/><child link="l11"/>
    <origin xyz="0.036970 -0.092655 -0.112767" rpy="-1.958498 1.926747 0.219450"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l11">
    <inertial>
      <origin xyz="-0.092691 -0.070479 -0.097516" rpy="0 0 0"/>
      <mass value="1.758828"/>
      <inertia ixx="0.009949086" ixy="-0.002577279" ixz="-0.000797380" iyy="0.015977337" iyz="0.000025745" izz="0.011049712"/>
    </inertial>
  </link>
  <joint name="j12" type="revolute">
    <parent link="l11"/><child link="l12"/>
    <origin xyz="0.092281 -0.107662 0.149199" rpy="0.213746 2.340200 -1.365293"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l12">
    <inertial>
      <origin xyz="-0.023247 0.095653 0.017200" rpy="0 0 0"/>
      <mass value="2.924383"/>
      <inertia ixx="0.029104391" ixy="0.003352860" ixz="-0.001984595" iyy="0.019003250" iyz="-0.003409110" izz="0.014757749"/>
    </inertial>
  </link>
  <joint name="j13" type="revolute">
    <parent link="l12"/><child link="l13"/>
    <origin xyz="0.120867 0.119698 0.048531" rpy="-2.725937 2.909575 -2.646917"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l13">
    <inertial>
      <origin xyz="0.048620 -0.099284 -0.069314" rpy="0 0 0"/>
      <mass value="0.801851"/>
      <inertia ixx="0.002331330" ixy="0.001177203" ixz="-0.000565850" iyy="0.005288505" iyz="0.000227378" izz="0.004928386"/>
    </inertial>
  </link>
  <joint name="j14" type="revolute">
    <parent link="l13"/><child link="l14"/>
    <origin xyz="0.113798 0.009211 0.137618" rpy="-0.703372 -1.020528 0.737682"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l14">
    <inertial>
      <origin xyz="0.082685 0.065102 -0.069265" rpy="0 0 0"/>
      <mass value="1.951066"/>
      <inertia ixx="0.013920158" ixy="0.002456771" ixz="-0.001380696" iyy="0.013177634" iyz="-0.003657267" izz="0.014637163"/>
    </inertial>
  </link>
  <joint name="j15" type="revolute">
    <parent link="l14"/><child link="l15"/>
    <origin xyz="0.091687 -0.036233 -0.142496" rpy="-2.540412 1.885196 2.411548"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l15">
    <inertial>
      <origin xyz="0.041844 -0.083260 -0.026555" rpy="0 0 0"/>
      <mass value="1.156785"/>
      <inertia ixx="0.012783991" ixy="0.000391856" ixz="0.002244838" iyy="0.008461409" iyz="-0.000009737" izz="0.006170144"/>
    </inertial>
  </link>
  <joint name="j16" type="revolute">
    <parent link="l15"/><child link="l16"/>
    <origin xyz="0.028412 0.133105 0.056310" rpy="-0.015721 -0.431437 -0.821315"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l16">
    <inertial>
      <origin xyz="-0.024077 -0.000577 0.031803" rpy="0 0 0"/>
      <mass value="2.943427"/>
      <inertia ixx="0.025713249" ixy="0.000828695" ixz="-0.001235840" iyy="0.025926732" iyz="-0.001708103" izz="0.010895710"/>
    </inertial>
  </link>
  <joint name="j17" type="revolute">
    <parent link="l16"/><child link="l17"/>
    <origin xyz="-0.076665 -0.010085 0.030002" rpy="1.431570 -2.059962 -2.370473"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l17">
    <inertial>
      <origin xyz="-0.099275 0.090919 0.023541" rpy="0 0 0"/>
      <mass value="2.206198"/>
      <inertia ixx="0.012886795" ixy="0.003222274" ixz="0.000197927" iyy="0.003342456" iyz="-0.000665227" izz="0.014033414"/>
    </inertial>
  </link>
  <joint name="j18" type="revolute">
    <parent link="l17"/><child link="l18"/>
    <origin xyz="0.092752 0.119094 -0.096776" rpy="-0.885695 2.902910 -1.812815"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l18">
    <inertial>
      <origin xyz="0.051694 -0.098454 -0.038015" rpy="0 0 0"/>
      <mass value="2.014672"/>
      <inertia ixx="0.017740941" ixy="-0.001842976" ixz="0.000019585" iyy="0.013699327" iyz="0.001905583" izz="0.016951897"/>
    </inertial>
  </link>
  <joint name="j19" type="revolute">
    <parent link="l18"/><child link="l19"/>
    <origin xyz="0.013421 0.013669 0.104201" rpy="2.617132 -2.221181 0.720009"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l19">
    <inertial>
      <origin xyz="0.030874 -0.050091 0.058963" rpy="0 0 0"/>
      <mass value="1.725932"/>
      <inertia ixx="0.009059356" ixy="-0.000593599" ixz="-0.000510437" iyy="0.006522408" iyz="0.000066761" izz="0.008091045"/>
    </inertial>
  </link>
  <joint name="j20" type="revolute">
    <parent link="l19"/><child link="l20"/>
    <origin xyz="0.095167 0.032775 0.025098" rpy="0.837098 0.793000 -0.812698"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l20">
    <inertial>
      <origin xyz="0.050311 -0.018664 0.045263" rpy="0 0 0"/>
      <mass value="2.704757"/>
      <inertia ixx="0.005244470" ixy="0.002777187" ixz="-0.003210429" iyy="0.011500889" iyz="0.000965430" izz="0.011550426"/>
    </inertial>
  </link>
  <joint name="j21" type="revolute">
    <parent link="l20"/><child link="l21"/>
    <origin xyz="-0.120087 0.190549 -0.060338" rpy="-0.053272 0.348299 -3.032010"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l21">
    <inertial>
      <origin xyz="-0.086585 -0.037620 -0.018976" rpy="0 0 0"/>
      <mass value="1.193285"/>
      <inertia ixx="0.011418090" ixy="0.000096509" ixz="-0.000055597" iyy="0.011278917" iyz="0.000189717" izz="0.007810673"/>
    </inertial>
  </link>
  <joint name="j22" type="revolute">
    <parent link="l21"/><child link="l22"/>
    <origin xyz="-0.047769 0.129624 -0.012424" rpy="1.654774 2.490445 -0.425626"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l22">
    <inertial>
      <origin xyz="0.041094 0.062658 -0.055990" rpy="0 0 0"/>
      <mass value="1.825637"/>
      <inertia ixx="0.008497167" ixy="-0.000420909" ixz="0.001816843" iyy="0.007519410" iyz="-0.001306259" izz="0.012351842"/>
    </inertial>
  </link>
  <joint name="j23" type="revolute">
    <parent link="l22"/><child link="l23"/>
    <origin xyz="-0.032664 0.082395 0.021684" rpy="-2.557244 -0.040357 -1.153140"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l23">
    <inertial>
      <origin xyz="0.067298 -0.031506 -0.079046" rpy="0 0 0"/>
      <mass value="2.143818"/>
      <inertia ixx="0.012843282" ixy="-0.002034317" ixz="0.004863060" iyy="0.015934155" iyz="0.000822963" izz="0.012337060"/>
    </inertial>
  </link>
  <joint name="j24" type="revolute">
    <parent link="l23"/><child link="l24"/>
    <origin xyz="-0.014546 0.095858 0.052317" rpy="0.525342 3.130306 0.240235"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l24">
    <inertial>
      <origin xyz="-0.042708 -0.044214 -0.076297" rpy="0 0 0"/>
      <mass value="0.719166"/>
      <inertia ixx="0.003833338" ixy="-0.000414093" ixz="0.000349782" iyy="0.002420761" iyz="-0.000047478" izz="0.002831089"/>
    </inertial>
  </link>
  <joint name="j25" type="revolute">
    <parent link="l24"/><child link="l25"/>
    <origin xyz="0.026100 -0.081860 -0.007449" rpy="2.036441 1.863858 -2.337992"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l25">
    <inertial>
      <origin xyz="-0.092896 0.097287 0.056811" rpy="0 0 0"/>
      <mass value="1.306335"/>
      <inertia ixx="0.005041593" ixy="-0.000369712" ixz="-0.000075437" iyy="0.004988514" iyz="-0.000484934" izz="0.001764542"/>
    </inertial>
  </link>
  <joint name="j26" type="revolute">
    <parent link="l25"/><child link="l26"/>
    <origin xyz="0.091955 0.168203 0.144673" rpy="1.518275 -2.653567 2.430546"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l26">
    <inertial>
      <origin xyz="-0.027924 -0.031428 -0.095573" rpy="0 0 0"/>
      <mass value="1.541559"/>
      <inertia ixx="0.012354949" ixy="0.003834373" ixz="-0.002735290" iyy="0.010427194" iyz="-0.001651193" izz="0.012682523"/>
    </inertial>
  </link>
  <joint name="j27" type="revolute">
    <parent link="l26"/><child link="l27"/>
    <origin xyz="-0.007756 -0.003005 -0.106065" rpy="2.356205 -2.250558 -2.500252"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l27">
    <inertial>
      <origin xyz="0.009447 0.061195 -0.084945" rpy="0 0 0"/>
      <mass value="2.050355"/>
      <inertia ixx="0.012773385" ixy="-0.002019711" ixz="-0.006128983" iyy="0.016552578" iyz="0.001257764" izz="0.010143707"/>
    </inertial>
  </link>
  <joint name="j28" type="revolute">
    <parent link="l27"/><child link="l28"/>
    <origin xyz="-0.049824 0.179047 0.017934" rpy="-1.644791 -1.794127 -2.957949"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l28">
    <inertial>
      <origin xyz="0.080389 0.033432 0.081336" rpy="0 0 0"/>
      <mass value="1.156032"/>
      <inertia ixx="0.003535544" ixy="-0.000043399" ixz="0.001187362" iyy="0.004251468" iyz="0.000301472" izz="0.001641436"/>
    </inertial>
  </link>
  <joint name="j29" type="revolute">
    <parent link="l28"/><child link="l29"/>
    <origin xyz="0.038663 -0.091828 0.062475" rpy="0.304892 2.951657 0.625890"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l29">
    <inertial>
      <origin xyz="0.021712 -0.053293 -0.080176" rpy="0 0 0"/>
      <mass value="1.829375"/>
      <inertia ixx="0.002492236" ixy="-0.000547037" ixz="-0.000849543" iyy="0.003337844" iyz="-0.000352872" izz="0.003882752"/>
    </inertial>
  </link>
  <joint name="j30" type="revolute">
    <parent link="l29"/><child link="l30"/>
    <origin xyz="0.134743 0.137680 0.030198" rpy="-1.908679 2.810681 2.605718"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l30">
    <inertial>
      <origin xyz="0.000901 -0.095662 0.043281" rpy="0 0 0"/>
      <mass value="0.789942"/>
      <inertia ixx="0.003466343" ixy="0.000795898" ixz="0.000183043" iyy="0.002025336" iyz="-0.000010207" izz="0.004623831"/>
    </inertial>
  </link>
  <joint name="j31" type="revolute">
    <parent link="l30"/><child link="l31"/>
    <origin xyz="-0.048889 -0.049665 0.062677" rpy="2.415128 0.200450 -1.378941"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l31">
    <inertial>
      <origin xyz="0.066080 -0.054334 -0.030300" rpy="0 0 0"/>
      <mass value="1.136465"/>
      <inertia ixx="0.011300143" ixy="-0.003448218" ixz="0.000715318" iyy="0.011234091" iyz="-0.000966448" izz="0.008360051"/>
    </inertial>
  </link>
  <joint name="j32" type="revolute">
    <parent link="l31"/><child link="l32"/>
    <origin xyz="-0.052563 0.236975 -0.148696" rpy="-2.600909 -2.508847 0.386602"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l32">
    <inertial>
      <origin xyz="0.033449 0.054054 0.024746" rpy="0 0 0"/>
      <mass value="2.892393"/>
      <inertia ixx="0.024761695" ixy="-0.000627981" ixz="0.002147816" iyy="0.022327648" iyz="-0.000721160" izz="0.021088825"/>
    </inertial>
  </link>
  <joint name="j33" type="revolute">
    <parent link="l32"/><child link="l33"/>
    <origin xyz="0.066473 0.087867 -0.080529" rpy="-1.218293 2.430980 -1.465825"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l33">
    <inertial>
      <origin xyz="-0.040898 0.053201 -0.043001" rpy="0 0 0"/>
      <mass value="1.777273"/>
      <inertia ixx="0.005364751" ixy="-0.001411842" ixz="-0.001960302" iyy="0.010584115" iyz="-0.001445953" izz="0.013643143"/>
    </inertial>
  </link>
  <joint name="j34" type="revolute">
    <parent link="l33"/><child link="l34"/>
    <origin xyz="-0.072270 -0.019723 0.194893" rpy="2.188225 -0.563609 -0.612025"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l34">
    <inertial>
      <origin xyz="0.019590 -0.055369 -0.068843" rpy="0 0 0"/>
      <mass value="0.964551"/>
      <inertia ixx="0.003426035" ixy="0.001033982" ixz="-0.000208500" iyy="0.000723484" iyz="0.000400919" izz="0.003744954"/>
    </inertial>
  </link>
  <joint name="j35" type="revolute">
    <parent link="l34"/><child link="l35"/>
    <origin xyz="0.009881 0.106105 -0.088391" rpy="-1.076469 2.446193 -1.277233"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l35">
    <inertial>
      <origin xyz="-0.007804 -0.016118 0.088422" rpy="0 0 0"/>
      <mass value="2.121982"/>
      <inertia ixx="0.005020814" ixy="-0.001676382" ixz="-0.001314119" iyy="0.004286721" iyz="-0.002072047" izz="0.004731875"/>
    </inertial>
  </link>
  <joint name="j36" type="revolute">
    <parent link="l35"/><child link="l36"/>
    <origin xyz="-0.043769 0.212557 -0.041595" rpy="-1.876853 -2.345485 -1.719737"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l36">
    <inertial>
      <origin xyz="-0.041997 0.090889 0.048727" rpy="0 0 0"/>
      <mass value="1.665470"/>
      <inertia ixx="0.004596654" ixy="0.000273966" ixz="-0.000001562" iyy="0.004085435" iyz="-0.000174445" izz="0.004583143"/>
    </inertial>
  </link>
  <joint name="j37" type="revolute">
    <parent link="l36"/><child link="l37"/>
    <origin xyz="-0.121127 0.088492 -0.118529" rpy="-2.901790 0.175929 -1.737155"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l37">
    <inertial>
      <origin xyz="0.087981 0.094140 0.071264" rpy="0 0 0"/>
      <mass value="2.004026"/>
      <inertia ixx="0.005930133" ixy="-0.000291161" ixz="0.000803300" iyy="0.006018498" iyz="0.000062171" izz="0.009403491"/>
    </inertial>
  </link>
  <joint name="j38" type="revolute">
    <parent link="l37"/><child link="l38"/>
    <origin xyz="-0.078473 0.004299 0.187237" rpy="-1.054462 -0.121101 0.109076"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l38">
    <inertial>
      <origin xyz="0.046470 -0.082290 -0.076107" rpy="0 0 0"/>
      <mass value="2.489595"/>
      <inertia ixx="0.009674419" ixy="-0.001299953" ixz="-0.000617530" iyy="0.009587221" iyz="-0.000914566" izz="0.010594108"/>
    </inertial>
  </link>
  <joint name="j39" type="revolute">
    <parent link="l38"/><child link="l39"/>
    <origin xyz="0.036989 -0.108583 0.000121" rpy="2.271245 1.822888 -1.061569"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l39">
    <inertial>
      <origin xyz="-0.002080 0.097157 -0.076785" rpy="0 0 0"/>
      <mass value="0.761256"/>
      <inertia ixx="0.004845166" ixy="-0.000121430" ixz="0.001752438" iyy="0.006761321" iyz="-0.000389975" izz="0.002445762"/>
    </inertial>
  </link>
  <joint name="j40" type="revolute">
    <parent link="l39"/><child link="l40"/>
    <origin xyz="-0.034236 -0.027710 0.236378" rpy="0.725206 0.078184 -0.388531"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l40">
    <inertial>
      <origin xyz="0.030912 -0.099693 0.062514" rpy="0 0 0"/>
      <mass value="1.199404"/>
      <inertia ixx="0.003654515" ixy="0.000041406" ixz="-0.000344079" iyy="0.004883799" iyz="-0.001342358" izz="0.004917512"/>
    </inertial>
  </link>
  <joint name="j41" type="revolute">
    <parent link="l40"/><child link="l41"/>
    <origin xyz="0.074694 -0.110050 0.179696" rpy="2.837359 1.877260 -0.142056"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l41">
    <inertial>
      <origin xyz="-0.020975 0.062765 0.030325" rpy="0 0 0"/>
      <mass value="0.626284"/>
      <inertia ixx="0.002386547" ixy="-0.000034444" ixz="-0.000302767" iyy="0.003636575" iyz="0.000549290" izz="0.004488699"/>
    </inertial>
  </link>
  <joint name="j42" type="revolute">
    <parent link="l41"/><child link="l42"/>
    <origin xyz="-0.026154 0.000532 0.131272" rpy="1.327162 -1.614819 2.133457"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l42">
    <inertial>
      <origin xyz="0.036541 -0.060328 0.094904" rpy="0 0 0"/>
      <mass value="1.939311"/>
      <inertia ixx="0.013826891" ixy="-0.000410024" ixz="-0.001846680" iyy="0.013924886" iyz="0.000246863" izz="0.018114446"/>
    </inertial>
  </link>
  <joint name="j43" type="revolute">
    <parent link="l42"/><child link="l43"/>
    <origin xyz="-0.097630 0.136814 0.011705" rpy="-2.870167 -1.351285 0.242808"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l43">
    <inertial>
      <origin xyz="0.097197 -0.020295 0.016335" rpy="0 0 0"/>
      <mass value="2.590542"/>
      <inertia ixx="0.024193989" ixy="0.000160839" ixz="0.000091619" iyy="0.023088837" iyz="-0.000533767" izz="0.023596530"/>
    </inertial>
  </link>
  <joint name="j44" type="revolute">
    <parent link="l43"/><child link="l44"/>
    <origin xyz="0.248910 -0.107724 -0.031101" rpy="-2.268236 2.708453 0.027177"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l44">
    <inertial>
      <origin xyz="0.096530 -0.059023 0.080921" rpy="0 0 0"/>
      <mass value="0.641597"/>
      <inertia ixx="0.003191163" ixy="-0.000758602" ixz="-0.000204427" iyy="0.002997971" iyz="0.000365954" izz="0.001863772"/>
    </inertial>
  </link>
  <joint name="j45" type="revolute">
    <parent link="l44"/><child link="l45"/>
    <origin xyz="0.147402 0.082864 0.140493" rpy="-0.973413 -2.978588 2.619816"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l45">
    <inertial>
      <origin xyz="-0.053559 -0.037328 -0.006739" rpy="0 0 0"/>
      <mass value="2.216044"/>
      <inertia ixx="0.017613808" ixy="0.000204576" ixz="-0.005783909" iyy="0.016553594" iyz="0.001383562" izz="0.008504666"/>
    </inertial>
  </link>
  <joint name="j46" type="revolute">
    <parent link="l45"/><child link="l46"/>
    <origin xyz="0.109004 -0.064119 -0.004318" rpy="0.222046 -2.840608 -2.971868"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l46">
    <inertial>
      <origin xyz="0.044012 0.010016 -0.070634" rpy="0 0 0"/>
      <mass value="0.882076"/>
      <inertia ixx="0.006115563" ixy="0.000935863" ixz="-0.001464230" iyy="0.007372209" iyz="-0.000299964" izz="0.005634734"/>
    </inertial>
  </link>
  <joint name="j47" type="revolute">
    <parent link="l46"/><child link="l47"/>
    <origin xyz="-0.091840 -0.056910 0.085296" rpy="-0.633242 3.008602 1.264593"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l47">
    <inertial>
      <origin xyz="0.068374 -0.079336 -0.028916" rpy="0 0 0"/>
      <mass value="1.960668"/>
      <inertia ixx="0.010230013" ixy="0.000512508" ixz="0.000368873" iyy="0.006671876" iyz="0.000057302" izz="0.007021574"/>
    </inertial>
  </link>
  <joint name="j48" type="revolute">
    <parent link="l47"/><child link="l48"/>
    <origin xyz="-0.141565 0.080705 -0.145989" rpy="-0.654729 1.650221 0.686434"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>
  </joint>
  <link name="l48">
    <inertial>
      <origin xyz="0.030317 -0.002482 -0.037141" rpy="0 0 0"/>
      <mass value="1.858673"/>
      <inertia ixx="0.006468530" ixy="-0.000395647" ixz="0.000217158" iyy="0.008903609" iyz="0.002854198" izz="0.007016735"/>
    </inertial>
  </link>
</robot>
