//! URDFs as found in the wild (ROS description packages, exported CAD):
//! what the loader must accept, what it warns about, and what it makes of
//! trees, fixed chains and skew axes.

use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::kinematics::tool_pose;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3, dvector,
};

fn load(text: &str, options: &LoadOptions) -> ArmModel {
    ArmModel::from_urdf_str(text, "<inline>", options).unwrap()
}

fn tip(name: &str) -> LoadOptions {
    LoadOptions {
        tip: Some(name.to_string()),
        ..LoadOptions::default()
    }
}

/// A 2-joint arm; `extras` is spliced into the robot, `link1_extras` into link1.
fn two_joint_arm(extras: &str, link1_extras: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="wild">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.1 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
    {link1_extras}
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="40"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.3 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="20"/>
  </joint>
  {extras}
</robot>
"#
    )
}

/// M(q) and G(q) of `model` at a fixed state, through the recursive model.
fn mass_and_gravity(model: &ArmModel) -> (DMatrix<f64>, DVector<f64>) {
    let q = dvector![0.4, -0.7];
    let mut dynamics = Recursive::new(model);
    let (mut m, mut g) = (DMatrix::zeros(2, 2), DVector::zeros(2));
    dynamics.mass_matrix(&q, &mut m).unwrap();
    dynamics.gravity(&q, &mut g).unwrap();
    (m, g)
}

const MESHES: &str = r#"
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://wild_description/meshes/visual/link1.dae" scale="0.001 0.001 0.001"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/collision/link1.stl"/></geometry>
    </collision>"#;

const ROS_EXTRAS: &str = r#"
  <transmission name="j1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="j1_motor"><mechanicalReduction>100</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="link1"><material>Gazebo/Grey</material></gazebo>
  <gazebo><plugin name="gazebo_ros_control" filename="libgazebo_ros_control.so"/></gazebo>"#;

#[test]
fn meshes_transmissions_and_gazebo_tags_are_warned_about_and_change_nothing() {
    let plain = load(&two_joint_arm("", ""), &LoadOptions::default());
    let wild = load(&two_joint_arm(ROS_EXTRAS, MESHES), &LoadOptions::default());
    println!("warnings: {:#?}", wild.warnings());
    assert!(plain.warnings().is_empty(), "{:?}", plain.warnings());
    for expected in [
        "package://wild_description/meshes/visual/link1.dae",
        "../meshes/collision/link1.stl",
        "1 <transmission>",
        "2 <gazebo>",
    ] {
        assert!(
            wild.warnings().iter().any(|w| w.contains(expected)),
            "no warning mentions {expected}: {:?}",
            wild.warnings()
        );
    }
    // The same bodies and joints, so bit-identical dynamics.
    for (a, b) in plain.bodies().iter().zip(wild.bodies()) {
        assert_eq!(a.inertial, b.inertial);
    }
    for (a, b) in plain.joints().iter().zip(wild.joints()) {
        assert_eq!((a.origin, a.axis), (b.origin, b.axis));
    }
    assert_eq!(mass_and_gravity(&plain), mass_and_gravity(&wild));
}

#[test]
fn a_mimic_joint_moves_independently_with_a_warning() {
    let text = two_joint_arm("", "").replace(
        r#"<limit lower="-3" upper="3" velocity="2" effort="20"/>"#,
        r#"<limit lower="-3" upper="3" velocity="2" effort="20"/>
    <mimic joint="j1" multiplier="-1" offset="0"/>"#,
    );
    let model = load(&text, &LoadOptions::default());
    assert_eq!(model.dof(), 2);
    assert!(
        model
            .warnings()
            .iter()
            .any(|w| w.contains("'j2'") && w.contains("<mimic>")),
        "{:?}",
        model.warnings()
    );
}

/// A moving link with, fixed to it, a bare frame (no `<inertial>`, as
/// exported CAD often has) and a sensor with mass.
const FIXED_CHILDREN: &str = r#"
  <link name="imu_frame"/>
  <link name="sensor">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="imu_joint" type="fixed">
    <parent link="link1"/><child link="imu_frame"/>
    <origin xyz="0.05 0.02 0" rpy="0.3 0.2 0.1"/>
  </joint>
  <joint name="sensor_joint" type="fixed">
    <parent link="imu_frame"/><child link="sensor"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>"#;

#[test]
fn links_without_inertial_fixed_to_a_parent_add_nothing_and_their_children_are_merged() {
    // No allow_missing_inertial: a massless frame on a fixed joint is fine.
    let model = load(&two_joint_arm(FIXED_CHILDREN, ""), &tip("link2"));
    let body = &model.bodies()[1];
    assert_eq!(body.merged, vec!["imu_frame", "sensor"]);
    // The sensor's centre of mass in link1: imu origin + R(rpy) (0.1, 0, 0.01).
    let imu = Isometry3::from_parts(
        Translation3::new(0.05, 0.02, 0.0),
        UnitQuaternion::from_euler_angles(0.3, 0.2, 0.1),
    );
    let sensor = imu * nalgebra::Point3::new(0.1, 0.0, 0.01);
    let expected = (Vector3::new(0.1, 0.0, 0.05) * 2.0 + sensor.coords * 0.5) / 2.5;
    assert_eq!(body.inertial.mass, 2.5);
    // The same sums in the loader: rounding only.
    assert!(
        (body.inertial.com - expected).amax() < 1e-16,
        "{}",
        body.inertial.com
    );
}

/// A chain with rpy joint origins and non-unit, skew axes.
const SKEW_ARM: &str = r#"<?xml version="1.0"?>
<robot name="skew">
  <link name="base"/>
  <link name="a">
    <inertial>
      <origin xyz="0.1 0.05 0" rpy="0.2 0 0.1"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.005" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <link name="b">
    <inertial>
      <origin xyz="0.2 0 0.02" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="end"/>
  <joint name="ja" type="revolute">
    <parent link="base"/><child link="a"/>
    <origin xyz="0.01 -0.02 0.15" rpy="0.3 -0.4 0.5"/>
    <axis xyz="1 2 2"/>
    <limit lower="-3" upper="3" velocity="2" effort="40"/>
  </joint>
  <joint name="jb" type="revolute">
    <parent link="a"/><child link="b"/>
    <origin xyz="0.25 0.05 -0.03" rpy="-0.6 0.1 1.2"/>
    <axis xyz="0 -0.3 0.4"/>
    <limit lower="-3" upper="3" velocity="2" effort="20"/>
  </joint>
  <joint name="jend" type="fixed">
    <parent link="b"/><child link="end"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"#;

fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn turn(axis: [f64; 3], q: f64) -> Isometry3<f64> {
    let axis = Unit::new_normalize(Vector3::from(axis));
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&axis, q),
    )
}

#[test]
fn rpy_origins_and_skew_non_unit_axes_give_the_hand_composed_pose() {
    let model = load(SKEW_ARM, &LoadOptions::default());
    assert_eq!(model.tip(), "end");
    // (1, 2, 2) has norm 3; (0, −0.3, 0.4) norm 0.5.
    let a = model.joints()[0].axis.into_inner();
    let b = model.joints()[1].axis.into_inner();
    assert!(
        (a - Vector3::new(1.0, 2.0, 2.0) / 3.0).amax() < 1e-16,
        "{a}"
    );
    assert!((b - Vector3::new(0.0, -0.6, 0.8)).amax() < 1e-16, "{b}");
    let q = dvector![0.7, -1.1];
    let expected = pose([0.01, -0.02, 0.15], [0.3, -0.4, 0.5])
        * turn([1.0, 2.0, 2.0], q[0])
        * pose([0.25, 0.05, -0.03], [-0.6, 0.1, 1.2])
        * turn([0.0, -0.3, 0.4], q[1])
        * pose([0.3, 0.0, 0.0], [0.0; 3]);
    let got = tool_pose(&model, &q);
    // A product of five transforms of unit size: rounding only.
    let dp = (got.translation.vector - expected.translation.vector).amax();
    let dr = got.rotation.angle_to(&expected.rotation);
    assert!(dp < 1e-15 && dr < 1e-15, "{dp:e} m, {dr:e} rad");
}

#[test]
fn a_flange_and_tool_chain_of_fixed_joints_makes_the_tool_pose() {
    let flange = r#"
  <link name="flange"/>
  <link name="adapter">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>
  <link name="tool0"/>
  <link name="tcp"/>
  <joint name="flange_joint" type="fixed">
    <parent link="link2"/><child link="flange"/>
    <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="adapter_joint" type="fixed">
    <parent link="flange"/><child link="adapter"/>
    <origin xyz="0 0 0.02" rpy="0 0 0.7853981633974483"/>
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="adapter"/><child link="tool0"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="tool0"/><child link="tcp"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>"#;
    let model = load(&two_joint_arm(flange, ""), &LoadOptions::default());
    assert_eq!(model.tip(), "tcp");
    assert_eq!(model.dof(), 2);
    let body = &model.bodies()[2];
    assert_eq!(body.merged, vec!["flange", "adapter", "tool0", "tcp"]);
    let expected = pose([0.3, 0.0, 0.0], [0.0, std::f64::consts::FRAC_PI_2, 0.0])
        * pose([0.0, 0.0, 0.02], [0.0, 0.0, std::f64::consts::FRAC_PI_4])
        * pose([0.0, 0.0, 0.02], [0.0; 3])
        * pose([0.0, 0.0, 0.15], [0.0; 3]);
    assert!((model.tool().translation.vector - expected.translation.vector).amax() < 1e-15);
    assert!(model.tool().rotation.angle_to(&expected.rotation) < 1e-15);
    // The adapter's mass joins link2: its centre (0, 0, 0.03) in the flange
    // frame is (0.33, 0, 0) in link2 (the flange's z is link2's x).
    assert_eq!(body.inertial.mass, 1.25);
    let com = (Vector3::new(0.15, 0.0, 0.0) * 1.0 + Vector3::new(0.33, 0.0, 0.0) * 0.25) / 1.25;
    assert!(
        (body.inertial.com - com).amax() < 1e-15,
        "{}",
        body.inertial.com
    );
}

/// A tree: the chain base → link1 → link2, and on link1 a fixed camera and
/// a moving side branch (a revolute wrist carrying a prismatic slider).
const TREE: &str = r#"<?xml version="1.0"?>
<robot name="tree">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <link name="side">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="slider">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" velocity="2" effort="40"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" velocity="2" effort="20"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="link1"/><child link="camera"/>
    <origin xyz="0.25 0 0.125" rpy="0 0 0"/>
  </joint>
  <joint name="side_joint" type="revolute">
    <parent link="link1"/><child link="side"/>
    <origin xyz="0.5 0.25 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="5"/>
  </joint>
  <joint name="slide_joint" type="prismatic">
    <parent link="side"/><child link="slider"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" velocity="0.2" effort="5"/>
  </joint>
</robot>
"#;

/// Centre of mass and inertia (about it) of point-like parts with their own
/// central inertias, all in one frame with parallel axes: Σ m c / Σ m and
/// Σ (I_k + m_k (|d|² 1 − d dᵀ)), d = c_k − c.
fn union(parts: &[(f64, Vector3<f64>, Matrix3<f64>)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let com = parts.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / mass;
    let inertia = parts
        .iter()
        .map(|(m, c, i)| {
            let d = c - com;
            i + *m * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        })
        .sum();
    (mass, com, inertia)
}

/// link1's union with the camera, the side branch turned by `side` (rad) and
/// the slider pushed out by `slide` (m), written out here from the geometry.
fn expected_link1(side: f64, slide: f64) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let (c, s) = (side.cos(), side.sin());
    let rz = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
    let pivot = Vector3::new(0.5, 0.25, 0.0);
    let side_inertia = Matrix3::from_diagonal(&Vector3::new(0.0001, 0.001, 0.001));
    union(&[
        (
            1.0,
            Vector3::new(0.25, 0.0, 0.0),
            Matrix3::from_diagonal(&Vector3::new(0.001, 0.02, 0.02)),
        ),
        (
            0.25,
            Vector3::new(0.25, 0.0, 0.125),
            Matrix3::identity() * 0.0002,
        ),
        (
            0.5,
            pivot + rz * Vector3::new(0.125, 0.0, 0.0),
            rz * side_inertia * rz.transpose(),
        ),
        (
            0.25,
            pivot + rz * Vector3::new(0.25 + slide, 0.0, 0.0),
            Matrix3::identity() * 0.0001,
        ),
    ])
}

#[test]
fn a_tree_keeps_the_chain_to_the_tip_and_locks_the_other_branches() {
    // The default tip ends the longest chain of moving joints: the slider
    // (j1, side_joint, slide_joint), with j2 and link2 locked off it.
    let default = load(TREE, &LoadOptions::default());
    assert_eq!((default.tip(), default.dof()), ("slider", 3));
    assert!(
        default.warnings().iter().any(|w| w.contains("'j2'")),
        "{:?}",
        default.warnings()
    );
    let at_zero = load(TREE, &tip("link2"));
    assert_eq!(at_zero.dof(), 2);
    assert_eq!(
        at_zero
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .collect::<Vec<_>>(),
        ["j1", "j2"]
    );
    assert_eq!(at_zero.bodies()[1].merged, vec!["camera", "side", "slider"]);
    for joint in ["side_joint", "slide_joint"] {
        assert!(
            at_zero
                .warnings()
                .iter()
                .any(|w| w.contains(joint) && w.contains("locked at 0")),
            "{:?}",
            at_zero.warnings()
        );
    }
    let options = LoadOptions {
        locks: vec![
            ("side_joint".to_string(), 0.5),
            ("slide_joint".to_string(), 0.0625),
        ],
        ..tip("link2")
    };
    let locked = load(TREE, &options);
    assert!(
        locked
            .warnings()
            .iter()
            .any(|w| w.contains("side_joint") && w.contains("locked at 0.5")),
        "{:?}",
        locked.warnings()
    );
    assert!(
        locked
            .warnings()
            .iter()
            .any(|w| w.contains("slide_joint") && w.contains("locked at 0.0625")),
        "{:?}",
        locked.warnings()
    );
    for (model, side, slide) in [(&at_zero, 0.0, 0.0), (&locked, 0.5, 0.0625)] {
        let (mass, com, inertia) = expected_link1(side, slide);
        let body = &model.bodies()[1].inertial;
        println!(
            "lock ({side}, {slide}): link1 mass {}, com {:?}",
            body.mass, body.com
        );
        // 1 + 0.25 + 0.5 + 0.25, exact in binary.
        assert_eq!(body.mass, mass);
        assert_eq!(mass, 2.0);
        // The same sums in another order: rounding only (values of order 0.1–1).
        assert!((body.com - com).amax() < 1e-15, "{} vs {com}", body.com);
        assert!(
            (body.inertia - inertia).amax() < 1e-15,
            "{}",
            body.inertia - inertia
        );
        // link2 is untouched by the branch.
        assert_eq!(model.bodies()[2].inertial.mass, 0.5);
    }
    // The lock moves the attached mass: at 0 the side branch points along x,
    // at 0.5 rad it has swung towards +y.
    let (c0, c1) = (
        at_zero.bodies()[1].inertial.com,
        locked.bodies()[1].inertial.com,
    );
    assert!(c1.y - c0.y > 0.02, "{c0} → {c1}");
}

#[test]
fn a_link_whose_visual_and_collision_share_a_mesh_is_warned_about_once() {
    let same = r#"
    <visual><geometry><mesh filename="meshes/link1.stl"/></geometry></visual>
    <collision><geometry><mesh filename="meshes/link1.stl"/></geometry></collision>"#;
    let model = load(&two_joint_arm("", same), &LoadOptions::default());
    let lines: Vec<&String> = model
        .warnings()
        .iter()
        .filter(|w| w.contains("meshes/link1.stl"))
        .collect();
    assert_eq!(
        lines,
        ["link 'link1': mesh 'meshes/link1.stl' ignored (dynamics uses the inertials only)"],
        "{:?}",
        model.warnings()
    );
    // Two files on one link: one line naming both.
    let wild = load(&two_joint_arm("", MESHES), &LoadOptions::default());
    let mesh_lines = wild
        .warnings()
        .iter()
        .filter(|w| w.contains("ignored (dynamics"))
        .count();
    assert_eq!(mesh_lines, 1, "{:?}", wild.warnings());
}
