//! Every way `ArmModel` rejects a URDF, each with its own malformed input, and
//! the inputs it accepts with warnings. Each test checks the error variant and
//! that the message names the culprit (file, joint or link, value).

use armcheck::model::{DEFAULT_MISSING_MASS, Inertial};
use armcheck::{ArmModel, LoadOptions, ModelError};
use nalgebra::{Matrix3, Vector3};

mod urdf_text;

use urdf_text::*;

#[test]
fn the_reference_arm_loads() {
    let model = load(&robot(&good_parts())).unwrap();
    assert_eq!(model.dof(), 2);
    assert_eq!(model.tip(), "b");
    assert!(model.warnings().is_empty(), "{:?}", model.warnings());
}

#[test]
fn nonexistent_file() {
    let err =
        ArmModel::from_urdf_file("/nonexistent/arm.urdf", &LoadOptions::default()).unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("/nonexistent/arm.urdf"), "{err}");
}

#[test]
fn malformed_xml_names_the_line() {
    let text = "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n  <link name=\"a\">\n</robot>\n";
    let err = rejected(text, &LoadOptions::default(), &["bad.urdf:4:"]);
    assert!(matches!(err, ModelError::Xml { line: 4, .. }), "{err:?}");
}

#[test]
fn top_element_other_than_robot() {
    let err = rejected("<arm name=\"t\"/>", &LoadOptions::default(), &["<arm>"]);
    assert!(matches!(err, ModelError::Urdf { .. }), "{err:?}");
}

#[test]
fn duplicate_link() {
    let mut parts = good_parts();
    parts.push(link("b"));
    let err = rejected(&robot(&parts), &LoadOptions::default(), &["'b'"]);
    assert!(matches!(err, ModelError::DuplicateLink { .. }), "{err:?}");
}

#[test]
fn missing_referenced_link() {
    let mut parts = good_parts();
    parts.push(joint("j3", "revolute", "b", "ghost"));
    let err = rejected(
        &robot(&parts),
        &LoadOptions::default(),
        &["'j3'", "'ghost'", "child"],
    );
    assert!(matches!(err, ModelError::MissingLink { .. }), "{err:?}");
}

#[test]
fn cycle() {
    let mut parts = good_parts();
    parts.extend([
        link("c"),
        link("d"),
        joint("jc", "revolute", "c", "d"),
        joint("jd", "revolute", "d", "c"),
    ]);
    let err = load(&robot(&parts)).unwrap_err();
    match &err {
        ModelError::Cycle { link, .. } => assert!(link == "c" || link == "d", "{err}"),
        other => panic!("expected Cycle, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains(FILE) && msg.contains("cycle"), "{msg}");
}

#[test]
fn several_roots() {
    let mut parts = good_parts();
    parts.push(link("loose"));
    let err = rejected(
        &robot(&parts),
        &LoadOptions::default(),
        &["\"base\"", "\"loose\""],
    );
    assert!(matches!(err, ModelError::SeveralRoots { .. }), "{err:?}");
}

#[test]
fn link_with_two_parents() {
    let mut parts = good_parts();
    parts.push(joint("j3", "revolute", "base", "b"));
    let err = rejected(
        &robot(&parts),
        &LoadOptions::default(),
        &["'b'", "\"j2\"", "\"j3\""],
    );
    assert!(matches!(err, ModelError::SeveralParents { .. }), "{err:?}");
}

#[test]
fn zero_length_axis() {
    let text = robot(&good_parts()).replace(
        r#"<joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
           <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>"#,
        r#"<joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
           <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 0"/>"#,
    );
    let err = rejected(&text, &LoadOptions::default(), &["'j2'", "[0.0, 0.0, 0.0]"]);
    assert!(matches!(err, ModelError::ZeroAxis { .. }), "{err:?}");
}

fn with_b_inertial(inertial: &str) -> String {
    let mut parts = good_parts();
    parts[2] = link_with("b", inertial);
    robot(&parts)
}

#[test]
fn zero_mass_on_a_moving_link() {
    let text = with_b_inertial(
        r#"<mass value="0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#,
    );
    let err = rejected(&text, &LoadOptions::default(), &["'b'", "mass 0 kg"]);
    assert!(
        matches!(err, ModelError::BadMass { mass: 0.0, .. }),
        "{err:?}"
    );
}

#[test]
fn negative_mass_on_a_moving_link() {
    let text = with_b_inertial(
        r#"<mass value="-2.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#,
    );
    let err = rejected(&text, &LoadOptions::default(), &["'b'", "-2.5"]);
    assert!(matches!(err, ModelError::BadMass { .. }), "{err:?}");
}

#[test]
fn inertia_not_positive_definite() {
    let text = with_b_inertial(
        r#"<mass value="1"/><inertia ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#,
    );
    // Eigenvalues of [[0.01, 0.02], [0.02, 0.01]]: −0.01 and 0.03.
    let err = rejected(
        &text,
        &LoadOptions::default(),
        &["'b'", "positive definite", "-1.0"],
    );
    assert!(matches!(err, ModelError::BadInertia { .. }), "{err:?}");
}

#[test]
fn inertia_breaking_the_triangle_inequality() {
    let text = with_b_inertial(
        r#"<mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.03"/>"#,
    );
    let err = rejected(&text, &LoadOptions::default(), &["'b'", "triangle", "3.0"]);
    assert!(matches!(err, ModelError::BadInertia { .. }), "{err:?}");
}

#[test]
fn floating_joint_on_the_chain() {
    let mut parts = good_parts();
    parts[4] = joint("j2", "floating", "a", "b");
    let err = rejected(
        &robot(&parts),
        &LoadOptions::default(),
        &["'j2'", "floating"],
    );
    assert!(
        matches!(err, ModelError::UnsupportedJoint { .. }),
        "{err:?}"
    );
}

#[test]
fn planar_joint_on_the_chain() {
    let mut parts = good_parts();
    parts[3] = joint("j1", "planar", "base", "a");
    let err = rejected(&robot(&parts), &LoadOptions::default(), &["'j1'", "planar"]);
    assert!(
        matches!(err, ModelError::UnsupportedJoint { .. }),
        "{err:?}"
    );
}

#[test]
fn moving_link_without_inertial_fails_by_default_and_loads_when_allowed() {
    let mut parts = good_parts();
    parts[2] = r#"<link name="b"/>"#.to_string();
    let text = robot(&parts);
    let err = rejected(&text, &LoadOptions::default(), &["'b'", "<inertial>"]);
    assert!(matches!(err, ModelError::MissingInertial { .. }), "{err:?}");
    let options = LoadOptions {
        allow_missing_inertial: true,
        ..LoadOptions::default()
    };
    let model = load_with(&text, &options).unwrap();
    assert_eq!(model.bodies()[2].inertial.mass, DEFAULT_MISSING_MASS);
}

#[test]
fn unknown_tip() {
    let options = LoadOptions {
        tip: Some("hand".to_string()),
        ..LoadOptions::default()
    };
    let err = rejected(&robot(&good_parts()), &options, &["'hand'", "--tip"]);
    assert!(matches!(err, ModelError::UnknownTip { .. }), "{err:?}");
}

#[test]
fn ambiguous_default_tip_lists_the_leaves() {
    let mut parts = good_parts();
    parts.extend([link("c"), joint("j3", "revolute", "a", "c")]);
    let text = robot(&parts);
    let err = rejected(&text, &LoadOptions::default(), &["\"b\"", "\"c\"", "--tip"]);
    assert!(matches!(err, ModelError::AmbiguousTip { .. }), "{err:?}");
    // Naming one resolves it; the other branch is locked and merged.
    let options = LoadOptions {
        tip: Some("c".to_string()),
        ..LoadOptions::default()
    };
    let model = load_with(&text, &options).unwrap();
    assert_eq!(model.dof(), 2);
    assert_eq!(model.bodies()[1].merged, ["b"]);
    assert!(
        model
            .warnings()
            .iter()
            .any(|w| w.contains("'j2' is off the chain"))
    );
}

#[test]
fn unknown_lock() {
    let options = LoadOptions {
        locks: vec![("j9".to_string(), 0.5)],
        ..LoadOptions::default()
    };
    let err = rejected(&robot(&good_parts()), &options, &["'j9'", "--lock"]);
    assert!(matches!(err, ModelError::UnknownJoint { .. }), "{err:?}");
}

#[test]
fn no_moving_joint_to_the_tip() {
    let parts = [
        r#"<link name="base"/>"#.to_string(),
        link("a"),
        joint("j1", "fixed", "base", "a"),
    ];
    let err = rejected(
        &robot(&parts),
        &LoadOptions::default(),
        &["no moving joint"],
    );
    assert!(matches!(err, ModelError::NoMovingJoint { .. }), "{err:?}");
}

#[test]
fn lower_limit_above_upper() {
    let text = robot(&good_parts()).replacen(
        r#"<limit lower="-1" upper="1""#,
        r#"<limit lower="0.5" upper="-0.25""#,
        1,
    );
    let err = rejected(&text, &LoadOptions::default(), &["'j1'", "0.5", "-0.25"]);
    assert!(
        matches!(
            err,
            ModelError::BadLimits {
                lower: 0.5,
                upper: -0.25,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn negative_damping() {
    let mut parts = good_parts();
    parts[4] = joint_with("j2", "revolute", "a", "b", r#"<dynamics damping="-0.1"/>"#);
    let err = rejected(
        &robot(&parts),
        &LoadOptions::default(),
        &["'j2'", "damping", "-0.1"],
    );
    assert!(matches!(err, ModelError::BadDynamics { .. }), "{err:?}");
}

#[test]
fn wrong_joint_vector_length() {
    let model = load(&robot(&good_parts())).unwrap();
    let err = model.check_len("--q", 3).unwrap_err();
    assert!(matches!(
        err,
        armcheck::model::WrongLength {
            expected: 2,
            got: 3,
            ..
        }
    ));
    assert!(err.to_string().contains("--q has 3 values"), "{err}");
}

#[test]
fn meshes_transmissions_gazebo_mimic_and_massless_fixed_links_load_with_warnings() {
    let mut parts = good_parts();
    parts[2] = format!(
        r#"<link name="b">{INERTIAL}<visual><geometry><mesh filename="package://arm/meshes/b.stl"/></geometry></visual></link>"#
    );
    parts[4] = joint_with(
        "j2",
        "revolute",
        "a",
        "b",
        r#"<mimic joint="j1" multiplier="1"/>"#,
    );
    parts.extend([
        r#"<link name="flange"/>"#.to_string(),
        joint("jf", "fixed", "b", "flange"),
        r#"<transmission name="t1"><type>transmission_interface/SimpleTransmission</type></transmission>"#.to_string(),
        r#"<gazebo reference="b"><material>Gazebo/Red</material></gazebo>"#.to_string(),
    ]);
    let model = load(&robot(&parts)).unwrap();
    assert_eq!(model.tip(), "flange");
    assert_eq!(model.dof(), 2);
    let warned = |needle: &str| model.warnings().iter().any(|w| w.contains(needle));
    assert!(
        warned("package://arm/meshes/b.stl"),
        "{:?}",
        model.warnings()
    );
    assert!(warned("<transmission>"), "{:?}", model.warnings());
    assert!(warned("<gazebo>"), "{:?}", model.warnings());
    assert!(
        warned("<mimic> ignored on 1 joint: 'j2'"),
        "{:?}",
        model.warnings()
    );
    // The massless flange adds nothing to link b.
    assert_eq!(model.bodies()[2].inertial.mass, 1.0);
}

/// A rod of mass 2 and length 0.4 along x from its frame origin.
const ROD_MASS: f64 = 2.0;
const ROD_LENGTH: f64 = 0.4;
const ROD_AXIAL: f64 = 1e-4;

fn rod_inertial(mass: f64, length: f64, offset: f64, axial: f64) -> String {
    let across = mass * length * length / 12.0;
    format!(
        r#"<origin xyz="{offset} 0 0"/><mass value="{mass}"/><inertia ixx="{axial}" ixy="0" ixz="0" iyy="{across}" iyz="0" izz="{across}"/>"#
    )
}

#[test]
fn fixed_joint_merging_transports_inertia() {
    let whole = robot(&[
        r#"<link name="base"/>"#.to_string(),
        link_with("rod", &rod_inertial(ROD_MASS, ROD_LENGTH, 0.2, ROD_AXIAL)),
        joint("j1", "revolute", "base", "rod"),
    ]);
    // The same rod as two halves; the outer half's frame is turned half a turn
    // about the rod axis, which leaves a rod's inertia unchanged.
    let halves = robot(&[
        r#"<link name="base"/>"#.to_string(),
        link_with("rod", &rod_inertial(1.0, 0.2, 0.1, ROD_AXIAL / 2.0)),
        link_with("outer", &rod_inertial(1.0, 0.2, 0.1, ROD_AXIAL / 2.0)),
        joint("j1", "revolute", "base", "rod"),
        r#"<joint name="split" type="fixed"><parent link="rod"/><child link="outer"/><origin xyz="0.2 0 0" rpy="3.141592653589793 0 0"/></joint>"#.to_string(),
    ]);
    let expected = Inertial {
        mass: ROD_MASS,
        com: Vector3::new(0.2, 0.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(
            ROD_AXIAL,
            ROD_MASS * ROD_LENGTH * ROD_LENGTH / 12.0,
            ROD_MASS * ROD_LENGTH * ROD_LENGTH / 12.0,
        )),
    };
    for text in [whole, halves] {
        let model = load(&text).unwrap();
        let got = model.bodies()[1].inertial;
        assert_eq!(
            model.tip(),
            if text.contains("outer") {
                "outer"
            } else {
                "rod"
            }
        );
        assert_eq!(got.mass, expected.mass);
        // Sums of a few products of numbers ~0.1: a few ulps of 0.027 kg m².
        assert!((got.com - expected.com).amax() <= 1e-15, "{:?}", got.com);
        assert!(
            (got.inertia - expected.inertia).amax() <= 1e-15,
            "{}",
            got.inertia
        );
    }
}

#[test]
fn inertial_origin_rpy_rotates_the_principal_inertia() {
    let (a, b, c, roll) = (0.01, 0.02, 0.025, 0.4_f64);
    let text = with_b_inertial(&format!(
        r#"<origin xyz="0.1 0.2 0.3" rpy="{roll} 0 0"/><mass value="1"/><inertia ixx="{a}" ixy="0" ixz="0" iyy="{b}" iyz="0" izz="{c}"/>"#
    ));
    let got = load(&text).unwrap().bodies()[2].inertial;
    // Rx(roll) diag(a, b, c) Rx(roll)ᵀ.
    let (s, co) = roll.sin_cos();
    let yz = (b - c) * s * co;
    let expected = Matrix3::new(
        a,
        0.0,
        0.0, //
        0.0,
        b * co * co + c * s * s,
        yz, //
        0.0,
        yz,
        b * s * s + c * co * co,
    );
    assert!((got.inertia - expected).amax() <= 1e-16, "{}", got.inertia);
    assert!(
        (got.com - Vector3::new(0.1, 0.2, 0.3)).amax() <= 1e-16,
        "{:?}",
        got.com
    );
}

#[test]
fn a_lock_on_the_chain_is_refused() {
    let options = LoadOptions {
        locks: vec![("joint2".to_string(), 0.3)],
        ..LoadOptions::default()
    };
    let err = ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &options).unwrap_err();
    assert!(matches!(err, ModelError::LockOnChain { .. }), "{err:?}");
    let message = err.to_string();
    assert!(
        message.contains("joint2") && message.contains("spherical_arm.urdf"),
        "{message}"
    );
}

/// `FILE:line:column` of the first character of `needle`'s last occurrence.
fn place_of(text: &str, needle: &str) -> String {
    let at = text
        .rfind(needle)
        .unwrap_or_else(|| panic!("{needle} not in the text"));
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    format!("{FILE}:{line}:{column}: ")
}

#[test]
fn errors_after_the_xml_check_point_at_the_line_and_column_of_the_element() {
    let mut dup = good_parts();
    dup.push(link("b"));
    let mut ghost = good_parts();
    ghost.push(joint("j3", "revolute", "b", "ghost"));
    let mut two_parents = good_parts();
    two_parents.push(joint("j3", "revolute", "base", "b"));
    let mut floating = good_parts();
    floating[4] = joint("j2", "floating", "a", "b");
    let mut no_inertial = good_parts();
    no_inertial[2] = r#"<link name="b"/>"#.to_string();
    let mut damping = good_parts();
    damping[4] = joint_with("j2", "revolute", "a", "b", r#"<dynamics damping="-0.1"/>"#);
    let good = robot(&good_parts());
    let cases: Vec<(String, &str)> = vec![
        (robot(&dup), r#"<link name="b""#),
        (robot(&ghost), r#"<child link="ghost""#),
        (robot(&two_parents), r#"<child link="b""#),
        (robot(&floating), r#"<joint name="j2""#),
        (robot(&no_inertial), r#"<link name="b"/>"#),
        (robot(&damping), r#"<dynamics damping="-0.1""#),
        (
            good.replacen(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#, 1),
            r#"<axis xyz="0 0 0"/>"#,
        ),
        (
            good.replacen(
                r#"<limit lower="-1" upper="1""#,
                r#"<limit lower="0.5" upper="-0.25""#,
                1,
            ),
            r#"<limit lower="0.5""#,
        ),
        (
            with_b_inertial(
                r#"<mass value="0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#,
            ),
            r#"<mass value="0""#,
        ),
        (
            with_b_inertial(
                r#"<mass value="1"/><inertia ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#,
            ),
            r#"<inertia ixx="0.01" ixy="0.02""#,
        ),
    ];
    for (text, needle) in &cases {
        let err = load(text).unwrap_err().to_string();
        let expected = place_of(text, needle);
        assert!(
            err.starts_with(&expected),
            "{err}\nexpected it to start with {expected}"
        );
    }
}
