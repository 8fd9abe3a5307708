//! Regression tests of issue 11 (library side): inputs that crashed, hung or
//! passed unchecked. Each asserts the error variant and that the message
//! names the culprit (file, element, link or joint, line:column, value), or
//! that the legal input now gives the right result. Large inputs are
//! generated; all of them together run in a few seconds.

use armcheck::audit::equations::Equations;
use armcheck::audit::expr::{Expr, ExprError, MAX_DEPTH, MAX_LENGTH};
use armcheck::control::{CareError, ControlError, Lqr, LqrWeights, linearize_analytic};
use armcheck::dynamics::recursive::Recursive;
use armcheck::model::{MAX_DOF, MAX_FILE_BYTES, MAX_XML_DEPTH};
use armcheck::{ArmModel, LoadOptions, ModelError};
use nalgebra::{DMatrix, DVector, Vector3, dvector};

mod urdf_text;

use urdf_text::*;

/// The good arm with the first `from` replaced by `to`.
fn edited(from: &str, to: &str) -> String {
    let text = robot(&good_parts());
    assert!(text.contains(from), "the fixture holds {from:?}");
    text.replacen(from, to, 1)
}

// ---------------------------------------------------------------- URDF errors

#[test]
fn a_malformed_number_names_link_element_line_and_text() {
    // Line 4 holds link "a".
    let text = edited(r#"<mass value="1"/>"#, r#"<mass value="1.0kg"/>"#);
    let err = rejected(
        &text,
        &LoadOptions::default(),
        &[
            "bad.urdf:4:",
            "link 'a'",
            "<mass>",
            "'1.0kg' is not a number",
        ],
    );
    assert!(
        matches!(err, ModelError::Element { line: 4, .. }),
        "{err:?}"
    );
}

#[test]
fn a_vector_with_a_word_inside_is_not_read_as_three_numbers() {
    // urdf-rs read "1 abc 2 3" as [1, 2, 3].
    let text = edited(r#"<origin xyz="0 0 0.1""#, r#"<origin xyz="1 abc 2 3""#);
    let err = rejected(
        &text,
        &LoadOptions::default(),
        &[
            "joint 'j1'",
            "<origin>",
            "'abc' is not a number",
            "1 abc 2 3",
        ],
    );
    assert!(
        matches!(err, ModelError::Element { line: 7, .. }),
        "{err:?}"
    );
    // And four numbers are not three.
    let text = edited(r#"<origin xyz="0 0 0.1""#, r#"<origin xyz="1 2 3 4""#);
    rejected(
        &text,
        &LoadOptions::default(),
        &["joint 'j1'", "has 4 number(s); it needs 3 numbers"],
    );
}

#[test]
fn a_missing_mass_or_inertia_is_named() {
    let text = edited(r#"<mass value="1"/>"#, "");
    let err = rejected(
        &text,
        &LoadOptions::default(),
        &[
            "bad.urdf:4:",
            "link 'a'",
            "<inertial>",
            "needs a <mass> element",
        ],
    );
    assert!(matches!(err, ModelError::Element { .. }), "{err:?}");
    let text = edited(r#" izz="0.01"/>"#, r#"/>"#);
    rejected(
        &text,
        &LoadOptions::default(),
        &["link 'a'", "<inertia>", "needs the attribute izz"],
    );
}

#[test]
fn a_texture_without_filename_is_no_image_as_urdfdom_reads_it() {
    // icub, icub_reduced and romeo_laas_small of example-robot-data write
    // `<material name="…"><texture /></material>`, in a link's visual and at
    // the top; urdf-rs needs the filename, urdfdom (and so Pinocchio) take
    // it as no image. Both places load, with one warning naming the count.
    let visual = r#"<link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
      <visual><geometry><box size="0.1 0.1 0.1"/></geometry><material name="skin"><texture /></material></visual></link>"#;
    let mut parts = good_parts();
    let a = parts
        .iter()
        .position(|p| p.starts_with(r#"<link name="a">"#))
        .unwrap();
    parts[a] = visual.to_string();
    parts.push(r#"<material name="top"><texture/></material>"#.to_string());
    let text = robot(&parts);
    let bare = load(&text).unwrap();
    let plain = load(&robot(&good_parts())).unwrap();
    assert_eq!(bare.dof(), 2);
    assert_eq!(bare.bodies()[1].inertial, plain.bodies()[1].inertial);
    let said: Vec<&String> = bare
        .warnings()
        .iter()
        .filter(|w| w.contains("<texture>"))
        .collect();
    assert_eq!(
        said,
        ["2 <texture> element(s) without a filename: read as no image, as urdfdom reads them"]
    );
    // A texture with its filename is read as before, and says nothing.
    let named = text.replace("<texture />", r#"<texture filename="skin.png"/>"#);
    let named = named.replace("<texture/>", r#"<texture filename="top.png"/>"#);
    assert!(
        load(&named)
            .unwrap()
            .warnings()
            .iter()
            .all(|w| !w.contains("<texture>"))
    );
}

#[test]
fn a_duplicate_element_is_named_with_both_places() {
    let text = edited(
        r#"<origin xyz="0 0 0.1" rpy="0 0 0"/>"#,
        r#"<origin xyz="0 0 0.1"/><origin xyz="0 0 0.2"/>"#,
    );
    rejected(
        &text,
        &LoadOptions::default(),
        &["bad.urdf:6:", "joint 'j1'", "has two <origin> elements"],
    );
}

#[test]
fn a_missing_attribute_or_unknown_joint_type_is_named() {
    let text = edited(r#"<child link="a"/>"#, r#"<child/>"#);
    rejected(
        &text,
        &LoadOptions::default(),
        &["joint 'j1'", "<child>", "needs the attribute link"],
    );
    let text = edited(r#"type="revolute""#, r#"type="ball""#);
    rejected(
        &text,
        &LoadOptions::default(),
        &["joint 'j1'", "type=\"ball\" is not a joint type"],
    );
}

#[test]
fn every_non_finite_number_is_rejected_with_its_element() {
    let cases = [
        (
            r#"<origin xyz="0 0 0.1""#,
            r#"<origin xyz="0 NaN 0.1""#,
            "<origin>",
        ),
        (r#"rpy="0 0 0"/>"#, r#"rpy="0 inf 0"/>"#, "<origin>"),
        (
            r#"<axis xyz="0 0 1"/>"#,
            r#"<axis xyz="0 0 nan"/>"#,
            "<axis>",
        ),
        (r#"lower="-1""#, r#"lower="NaN""#, "<limit>"),
        (r#"effort="1""#, r#"effort="inf""#, "<limit>"),
        (r#"<mass value="1"/>"#, r#"<mass value="NaN"/>"#, "<mass>"),
        (r#"ixy="0""#, r#"ixy="-inf""#, "<inertia>"),
    ];
    for (from, to, element) in cases {
        let text = edited(from, to);
        let err = rejected(
            &text,
            &LoadOptions::default(),
            &[element, "is not a finite number"],
        );
        assert!(matches!(err, ModelError::Element { .. }), "{to}: {err:?}");
    }
    let text = robot(&good_parts()).replacen("</joint>", r#"<dynamics damping="inf"/></joint>"#, 1);
    rejected(
        &text,
        &LoadOptions::default(),
        &["joint 'j1'", "<dynamics>", "damping=\"inf\""],
    );
}

#[test]
fn an_unexpanded_xacro_file_gets_the_hint() {
    let hint = "this is a xacro file; expand it with `xacro bad.urdf > bad.urdf` first";
    // Declared namespace, a macro element.
    let text = robot(&good_parts()).replacen(
        "<robot name=\"t\">",
        "<robot name=\"t\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:property name=\"m\" value=\"1\"/>",
        1,
    );
    let err = rejected(
        &text,
        &LoadOptions::default(),
        &[hint, "bad.urdf:3:", "xacro:property"],
    );
    assert!(matches!(err, ModelError::Xacro { .. }), "{err:?}");
    // A substitution alone (urdf-rs said "invalid float literal").
    let text = edited(r#"<mass value="1"/>"#, r#"<mass value="${m}"/>"#);
    let err = rejected(
        &text,
        &LoadOptions::default(),
        &[hint, "bad.urdf:4:", "${m}"],
    );
    assert!(matches!(err, ModelError::Xacro { .. }), "{err:?}");
    // An undeclared prefix is an XML error, still with the hint.
    let text = robot(&good_parts()).replacen(
        "<link name=\"base\"/>",
        "<xacro:include filename=\"x\"/>",
        1,
    );
    let err = ArmModel::from_urdf_str(&text, "arm.urdf.xacro", &LoadOptions::default())
        .expect_err("rejected");
    assert!(
        err.to_string()
            .contains("expand it with `xacro arm.urdf.xacro > arm.urdf` first"),
        "{err}"
    );
}

#[test]
fn nesting_deeper_than_the_limit_is_refused_before_urdf_rs() {
    // 20,000 nested elements overflowed urdf-rs's stack.
    let depth = 20_000;
    let text = format!(
        "<robot name=\"t\">{}{}</robot>",
        "<gazebo>".repeat(depth),
        "</gazebo>".repeat(depth)
    );
    let err = rejected(
        &text,
        &LoadOptions::default(),
        &[
            &format!("nested more than {MAX_XML_DEPTH} deep"),
            "bad.urdf:1:",
        ],
    );
    assert!(matches!(err, ModelError::TooDeep { .. }), "{err:?}");
}

#[test]
fn an_axis_of_huge_components_is_a_direction_not_zero_length() {
    let text = edited(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 1e300 1e300"/>"#);
    let model = load(&text).unwrap();
    let axis = model.joints()[0].axis.into_inner();
    // (0, 1, 1)/√2 to the last bit or two.
    let expected = Vector3::new(0.0, 1.0, 1.0) / 2f64.sqrt();
    assert!((axis - expected).amax() < 4.0 * f64::EPSILON, "{axis}");
    // Tiny components whose squares underflow are a direction too.
    let text = edited(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="1e-200 0 0"/>"#);
    assert_eq!(
        load(&text).unwrap().joints()[0].axis.into_inner(),
        Vector3::x()
    );
    // Only all-zero is zero-length.
    let text = edited(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    let err = rejected(&text, &LoadOptions::default(), &["'j1'", "zero-length"]);
    assert!(matches!(err, ModelError::ZeroAxis { .. }), "{err:?}");
}

#[test]
fn locks_and_gravity_must_be_finite() {
    let mut parts = good_parts();
    parts.extend([link("c"), joint("jc", "revolute", "a", "c")]);
    let text = robot(&parts);
    let options = LoadOptions {
        tip: Some("b".to_string()),
        locks: vec![("jc".to_string(), f64::NAN)],
        ..LoadOptions::default()
    };
    let err = rejected(&text, &options, &["--lock jc=NaN", "finite"]);
    assert!(matches!(err, ModelError::BadLock { .. }), "{err:?}");
    let options = LoadOptions {
        gravity: Vector3::new(0.0, 0.0, f64::INFINITY),
        ..LoadOptions::default()
    };
    let err = rejected(&robot(&good_parts()), &options, &["gravity", "inf"]);
    assert!(matches!(err, ModelError::BadGravity { .. }), "{err:?}");
}

#[test]
fn finite_numbers_whose_sum_overflows_are_an_error() {
    // Two links of 1e308 kg on one body: the merged mass is infinite.
    let heavy = r#"<inertial><mass value="1e308"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let mut parts = good_parts();
    parts[2] = format!(r#"<link name="b">{heavy}</link>"#);
    parts.extend([
        format!(r#"<link name="c">{heavy}</link>"#),
        r#"<joint name="jc" type="fixed"><parent link="b"/><child link="c"/></joint>"#.to_string(),
    ]);
    let err = rejected(
        &robot(&parts),
        &LoadOptions::default(),
        &["link 'b'", "not finite"],
    );
    assert!(matches!(err, ModelError::Overflow { .. }), "{err:?}");
}

// ------------------------------------------------------- large trees and files

/// A chain of `n` links l0 … l{n−1} joined by joints of `kind`.
fn chain(n: usize, kind: &str) -> String {
    let mut parts = Vec::with_capacity(2 * n);
    for i in 0..n {
        parts.push(link(&format!("l{i}")));
        if i > 0 {
            parts.push(joint(
                &format!("j{i}"),
                kind,
                &format!("l{}", i - 1),
                &format!("l{i}"),
            ));
        }
    }
    robot(&parts)
}

#[test]
fn a_branch_of_eight_thousand_fixed_links_is_merged_without_recursion() {
    // One moving joint, then 8,000 fixed links: the recursion overflowed the stack.
    let n = 8_000;
    let mut parts = vec![
        r#"<link name="base"/>"#.to_string(),
        link("l0"),
        joint("j0", "revolute", "base", "l0"),
    ];
    for i in 1..=n {
        parts.push(link(&format!("l{i}")));
        parts.push(joint(
            &format!("f{i}"),
            "fixed",
            &format!("l{}", i - 1),
            &format!("l{i}"),
        ));
    }
    let model = load(&robot(&parts)).unwrap();
    assert_eq!(model.dof(), 1);
    assert_eq!(model.tip(), format!("l{n}"));
    // The body of j0 is l0 plus the 8,000 links; each is 1 kg.
    assert_eq!(model.bodies()[1].merged.len(), n);
    assert_eq!(model.bodies()[1].inertial.mass, (n + 1) as f64);
    // The COM is at the middle of the tower: links 0 … n at 0.1 m steps, so at
    // 0.1·n/2 = 400 m above the joint frame. Tolerance: 8,000 running
    // averages and pose products, each rounding by ε of 400 m, give at most
    // 8000·2.2e-16·400 ≈ 7e-10 m; 1e-8 m leaves room.
    assert!((model.bodies()[1].inertial.com.z - 0.05 * n as f64).abs() < 1e-8);
}

#[test]
fn a_tip_deep_in_a_ten_thousand_link_chain_merges_the_rest() {
    let text = chain(10_000, "revolute");
    // The default tip would need 9,999 moving joints: over the cap, named.
    let err = rejected(
        &text,
        &LoadOptions::default(),
        &[
            "'l9999'",
            "9999 moving joints",
            &format!("at most {MAX_DOF}"),
        ],
    );
    assert!(
        matches!(err, ModelError::TooManyJoints { count: 9999, .. }),
        "{err:?}"
    );
    // A tip at link 600: 600 joints, the other 9,399 links locked and merged.
    let options = LoadOptions {
        tip: Some("l600".to_string()),
        ..LoadOptions::default()
    };
    let model = load_with(&text, &options).unwrap();
    assert_eq!(model.dof(), 600);
    assert_eq!(model.bodies()[600].merged.len(), 9_399);
    assert_eq!(model.bodies()[600].inertial.mass, 9_400.0);
}

#[test]
fn leaves_that_differ_only_by_fixed_joints_are_one_default_tip() {
    // Like ur5's ee_link and tool0: two fixed frames on the last body.
    let mut parts = good_parts();
    parts.extend([
        r#"<link name="ee_link"/>"#.to_string(),
        r#"<link name="flange"/>"#.to_string(),
        r#"<link name="tool0"/>"#.to_string(),
        r#"<joint name="fe" type="fixed"><parent link="b"/><child link="ee_link"/></joint>"#.to_string(),
        r#"<joint name="ff" type="fixed"><parent link="b"/><child link="flange"/></joint>"#.to_string(),
        r#"<joint name="ft" type="fixed"><parent link="flange"/><child link="tool0"/><origin xyz="0 0 0.05"/></joint>"#.to_string(),
    ]);
    let model = load(&robot(&parts)).unwrap();
    assert_eq!(model.tip(), "tool0", "the deepest of the two");
    assert_eq!(model.dof(), 2);
    assert_eq!(
        model.tool().translation.vector,
        Vector3::new(0.0, 0.0, 0.05)
    );
    assert!(
        model
            .warnings()
            .iter()
            .any(|w| w.contains("default tip 'tool0'") && w.contains("\"ee_link\"")),
        "{:?}",
        model.warnings()
    );
}

/// A path in the temporary folder that is removed when dropped.
struct Scratch(std::path::PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

#[test]
fn only_regular_files_of_bounded_size_are_read() {
    // `info /dev/zero` hung reading an endless file.
    let err = ArmModel::from_urdf_file("/dev/zero", &LoadOptions::default()).unwrap_err();
    assert!(matches!(err, ModelError::NotAFile { .. }), "{err:?}");
    assert!(
        err.to_string().starts_with("/dev/zero: not a regular file"),
        "{err}"
    );
    let dir = std::env::temp_dir();
    let err = ArmModel::from_urdf_file(&dir, &LoadOptions::default()).unwrap_err();
    assert!(err.to_string().contains("a directory"), "{err}");
    // A sparse file one byte over the cap (nothing is written to disk).
    let big = Scratch(dir.join(format!("armcheck-bad-input-{}.urdf", std::process::id())));
    std::fs::File::create(&big.0)
        .and_then(|f| f.set_len(MAX_FILE_BYTES + 1))
        .unwrap();
    let err = ArmModel::from_urdf_file(&big.0, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(err, ModelError::TooLarge { size, limit, .. } if size == MAX_FILE_BYTES + 1 && limit == MAX_FILE_BYTES),
        "{err:?}"
    );
    assert!(
        err.to_string().contains(&big.0.display().to_string()),
        "{err}"
    );
}

// ---------------------------------------------------------------- expressions

fn parse(text: &str) -> Result<Expr, ExprError> {
    let names = ["a", "b"];
    Expr::parse(text, &|n| names.iter().position(|m| *m == n))
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let n = 10_000;
    let cases = [
        format!("{}a{}", "(".repeat(n), ")".repeat(n)),
        format!("{}a{}", "abs(".repeat(n), ")".repeat(n)),
        // A 50,000-level tower a^a^…^a.
        vec!["a"; 50_000].join("^"),
    ];
    for text in &cases {
        let err = parse(text).unwrap_err();
        assert!(
            matches!(
                err,
                ExprError::TooDeep {
                    limit: MAX_DEPTH,
                    ..
                }
            ),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains(&format!("nested more than {MAX_DEPTH} levels")),
            "{msg}"
        );
        // The message quotes a bounded excerpt, not 50,000 characters.
        assert!(msg.len() < 400, "{} characters", msg.len());
    }
    // Nesting up to the limit still parses and evaluates.
    let ok = format!("{}a{}", "(".repeat(MAX_DEPTH), ")".repeat(MAX_DEPTH));
    assert_eq!(parse(&ok).unwrap().eval(&[2.5, 0.0]), 2.5);
}

#[test]
fn many_signs_and_terms_parse_flat() {
    // 100,000 leading minus signs: an even count, so +a.
    let text = format!("{}a", "-".repeat(100_000));
    assert_eq!(parse(&text).unwrap().eval(&[3.0, 0.0]), 3.0);
    let text = format!("{}a", "-".repeat(99_999));
    assert_eq!(parse(&text).unwrap().eval(&[3.0, 0.0]), -3.0);
    // A 200,000-term sum of 1s and a 200,000-factor product: exact in f64.
    let sum = vec!["1"; 200_000].join("+");
    assert_eq!(parse(&sum).unwrap().eval(&[0.0, 0.0]), 200_000.0);
    let product = vec!["b"; 200_000].join("*");
    assert_eq!(parse(&product).unwrap().eval(&[0.0, 1.0]), 1.0);
    // Left to right as before: 1 − 2 − 3 = −4, 12/2/3 = 2.
    assert_eq!(parse("1 - 2 - 3").unwrap().eval(&[0.0, 0.0]), -4.0);
    assert_eq!(parse("12/2/3").unwrap().eval(&[0.0, 0.0]), 2.0);
}

#[test]
fn an_exponent_marker_at_the_end_is_not_an_index_panic() {
    // Found by the equations fuzz target: ".E" indexed one past the text.
    let err = parse(".E").unwrap_err();
    assert_eq!(
        err.to_string(),
        "at character 1 of '.E': '.' is not a number"
    );
    // "1e": the number 1, then text the grammar does not continue with.
    let err = parse("1e").unwrap_err();
    assert_eq!(
        err.to_string(),
        "at character 2 of '1e': unexpected text after the expression"
    );
}

#[test]
fn an_overlong_expression_is_refused_before_parsing() {
    let text = "a".repeat(MAX_LENGTH + 1);
    let err = parse(&text).unwrap_err();
    assert!(
        matches!(err, ExprError::TooLong { length, .. } if length == MAX_LENGTH + 1),
        "{err:?}"
    );
}

#[test]
fn a_rotation_index_beyond_three_names_the_item() {
    // fk[tool].R[4,4] panicked with a matrix index out of bounds in the audit.
    let toml = r#"
title = "t"
source = "s"
[parameters]
[[item]]
id = "rot"
term = "fk[tool].R[4,4]"
expr = "1"
"#;
    let err = Equations::from_str(toml, "eq.toml", 3).unwrap_err();
    let msg = err.to_string();
    for c in ["eq.toml", "item 'rot'", "fk[tool].R[4,4]", "from 1 to 3"] {
        assert!(msg.contains(c), "{msg:?} does not name {c:?}");
    }
}

// ------------------------------------------------------------------ the CARE

const PLANAR: &str = include_str!("../urdf/planar_2link.urdf");

/// The LQR of the planar arm at its paper-like goal with the default weights.
fn lqr_of(
    text: &str,
    weights: &LqrWeights,
    gravity: Option<[f64; 3]>,
) -> Result<Lqr, ControlError> {
    let mut options = LoadOptions::default();
    if let Some(g) = gravity {
        options.gravity = Vector3::from(g);
    }
    let model = ArmModel::from_urdf_str(text, "planar_2link.urdf", &options).unwrap();
    let mut dynamics = Recursive::new(&model);
    let lin = linearize_analytic(&model, &mut dynamics, &dvector![1.8, -2.8])?;
    Lqr::design(&lin, weights)
}

/// Stabilising and a small relative residual (1e-9: the sign iteration and
/// Newton–Kleinman polish reach ~1e-14 on well-scaled problems; the scaled
/// problems here lose a few digits to their conditioning).
fn assert_stabilising(lqr: &Lqr) {
    assert!(
        lqr.care().poles.iter().all(|p| p.re < 0.0),
        "{:?}",
        lqr.care().poles
    );
    assert!(
        lqr.care().relative_residual < 1e-9,
        "{}",
        lqr.care().relative_residual
    );
}

/// The structural tests (PBH, definiteness) passed: whatever else happens,
/// the error is not one of theirs.
fn assert_not_structural(result: &Result<Lqr, ControlError>, what: &str) {
    if let Err(ControlError::Care(e)) = result {
        assert!(
            !matches!(
                e,
                CareError::NotStabilisable { .. }
                    | CareError::NotDetectable { .. }
                    | CareError::RNotPositiveDefinite { .. }
                    | CareError::QNotPositiveSemidefinite { .. }
            ),
            "{what}: {e}"
        );
    }
}

/// The planar arm with the first `from` of its URDF replaced by `to`.
fn planar_with(from: &str, to: &str) -> String {
    assert!(PLANAR.contains(from), "{from}");
    PLANAR.replacen(from, to, 1)
}

#[test]
fn extreme_masses_are_controllable_and_solved() {
    // An arm whose M is positive definite is always controllable; these gave
    // "(A, B) is not stabilisable".
    let weights = LqrWeights::default_for(2);
    for mass in ["1e-12", "1e9"] {
        let text = planar_with(
            r#"<mass value="2.0"/>"#,
            &format!(r#"<mass value="{mass}"/>"#),
        );
        let lqr = lqr_of(&text, &weights, None).unwrap_or_else(|e| panic!("{mass} kg: {e}"));
        assert_stabilising(&lqr);
    }
}

#[test]
fn a_far_centre_of_mass_is_not_called_uncontrollable() {
    // A centre of mass at 1e6 m makes M nearly rank one; B = M⁻¹ then has
    // nearly parallel columns, which the PBH test judged rank-deficient.
    // The sign iteration does not converge on it yet: only the structural
    // verdict is asserted.
    let text = planar_with(
        r#"<origin xyz="0.2 0 0" rpy="0 0 0"/>"#,
        r#"<origin xyz="1e6 0 0" rpy="0 0 0"/>"#,
    );
    let result = lqr_of(&text, &LqrWeights::default_for(2), None);
    assert_not_structural(&result, "COM at 1e6 m");
}

#[test]
fn huge_weights_are_not_called_undetectable_or_indefinite() {
    let default = LqrWeights::default_for(2);
    // R = 1e300·I: ‖R‖_F overflowed and R was "not positive definite:
    // smallest eigenvalue 1e300".
    let r_huge = LqrWeights {
        q: default.q.clone(),
        r: DMatrix::identity(2, 2) * 1e300,
    };
    // Q/R = 1e-296 puts the arm's oscillating modes on the Hamiltonian's
    // imaginary axis to f64 precision, where the sign iteration cannot
    // converge: only the structural verdict is asserted.
    assert_not_structural(&lqr_of(PLANAR, &r_huge, None), "R = 1e300 I");
    // Q = 1e300·I was "not detectable"; its poles near 1e150 /s are beyond
    // the sign iteration, which may fail, but not structurally.
    let q_huge = LqrWeights {
        q: DMatrix::identity(4, 4) * 1e300,
        r: default.r.clone(),
    };
    assert_not_structural(&lqr_of(PLANAR, &q_huge, None), "Q = 1e300 I");
    // A weight that really is indefinite still is, with its true eigenvalue.
    let r_bad = LqrWeights {
        q: default.q,
        r: DMatrix::from_diagonal(&DVector::from_vec(vec![1e300, -1e300])),
    };
    let err = lqr_of(PLANAR, &r_bad, None).unwrap_err();
    assert!(
        matches!(err, ControlError::Care(CareError::RNotPositiveDefinite { min_eigenvalue }) if min_eigenvalue == -1e300),
        "{err:?}"
    );
}

#[test]
fn absurd_gravity_ends_with_an_error_naming_the_value() {
    // --gravity 0,0,1e300 spun forever in the SVD of the PBH test.
    let err = lqr_of(PLANAR, &LqrWeights::default_for(2), Some([0.0, 0.0, 1e300])).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            ControlError::Care(CareError::TooLarge { what: "A", .. })
        ),
        "{err:?}"
    );
    assert!(msg.contains("e299") || msg.contains("e300"), "{msg}");
}
