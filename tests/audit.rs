//! The audit of the shipped paper file gives, item by item, the verdict that
//! the derivation (src/dynamics/closed_form.rs, the IK geometry) predicts; a
//! deliberately wrong user file is caught; malformed files are refused with
//! the culprit named.

use std::path::Path;

use armcheck::audit::equations::{Equations, EquationsError};
use armcheck::audit::{AuditOptions, AuditReport, Verdict, audit};
use armcheck::{ArmModel, LoadOptions};

fn paper_arm() -> ArmModel {
    ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &LoadOptions::default()).unwrap()
}

fn run(text: Option<&str>, reference: &str) -> AuditReport {
    let model = paper_arm();
    let eq = match text {
        Some(t) => Equations::from_str(t, "user.toml", 3).unwrap(),
        None => Equations::from_file(Path::new("equations/paper.toml"), 3).unwrap(),
    };
    let options = AuditOptions {
        reference: armcheck::models::by_name(reference).unwrap(),
        states: 300,
        ..AuditOptions::default()
    };
    audit(&model, &eq, &options).unwrap()
}

/// What the derivation predicts for every printed item.
const PREDICTED: &[(&str, Verdict, Option<&str>)] = &[
    // Eq. (2) and Table III are the DH chain, except Table III's C12 misprint.
    ("eq2.x", Verdict::Holds, None),
    ("eq2.y", Verdict::Holds, None),
    ("eq2.z", Verdict::Holds, None),
    // (2)'s rotation block is the URDF tool frame's, which is DH frame 3.
    ("eq2.rotation.R11", Verdict::Holds, None),
    ("eq2.rotation.R12", Verdict::Holds, None),
    ("eq2.rotation.R13", Verdict::Holds, None),
    ("eq2.rotation.R21", Verdict::Holds, None),
    ("eq2.rotation.R22", Verdict::Holds, None),
    ("eq2.rotation.R23", Verdict::Holds, None),
    ("eq2.rotation.R31", Verdict::Holds, None),
    ("eq2.rotation.R32", Verdict::Holds, None),
    ("eq2.rotation.R33", Verdict::Holds, None),
    ("table3.x1", Verdict::Holds, None),
    ("table3.y1", Verdict::Holds, None),
    ("table3.z1", Verdict::Holds, None),
    ("table3.x2", Verdict::Holds, None),
    ("table3.y2", Verdict::Holds, None),
    ("table3.z2", Verdict::Holds, None),
    ("table3.x3", Verdict::Wrong, None),
    ("table3.y3", Verdict::Wrong, None),
    ("table3.z3", Verdict::Holds, None),
    // atan(Y/X) loses the quadrant once |θ1| > π/2; atan2 does not.
    ("eq3.literal", Verdict::Wrong, None),
    ("eq3.intended", Verdict::Holds, None),
    // Literally, (8) is acos(a3² − a2² + r3/(2 a2)); with a2 = a3 that is
    // acos(r3/(2 a2)), which is the law of cosines' φ1 for a2 = a3 only.
    ("eq8.literal", Verdict::HoldsIf, Some("a2 = a3")),
    ("eq8.intended", Verdict::Holds, None),
    // (10) with φ2 is not the law of cosines; with φ3 = π − θ3 it is.
    ("eq10", Verdict::Wrong, None),
    ("eq10.intended", Verdict::Holds, None),
    ("eq11.literal", Verdict::Wrong, None),
    ("eq11.intended", Verdict::Holds, None),
    // (17) with (cos θ2)²: the link-1 constant ½ m1 (a1² + a2²) is the URDF's
    // choice of link 1's inertia, true of this arm only, and no equality of
    // two parameters makes it true in general.
    ("eq17.intended", Verdict::HoldsIf, Some("no equality")),
    ("eq17.literal", Verdict::Wrong, None),
    ("eq18.M12", Verdict::Holds, None),
    ("eq18.M21", Verdict::Holds, None),
    ("eq19.M13", Verdict::Holds, None),
    ("eq19.M31", Verdict::Holds, None),
    ("eq20", Verdict::Holds, None),
    // (21): a spurious a2² m3 and ⅓ for ½ (see closed_form.rs).
    ("eq21.M23", Verdict::Wrong, None),
    ("eq21.M32", Verdict::Wrong, None),
    ("eq22", Verdict::Holds, None),
    // (24): −(4/3) m2 a2² for −(⅓ m2 + m3) a2².
    ("eq24", Verdict::HoldsIf, Some("m2 = m3")),
    ("eq25", Verdict::Holds, None),
    ("eq26", Verdict::Holds, None),
    ("eq28", Verdict::Holds, None),
    ("eq29", Verdict::Holds, None),
    ("eq30", Verdict::Holds, None),
];

fn assert_predicted(report: &AuditReport) {
    assert_eq!(
        report.items.len(),
        PREDICTED.len(),
        "one prediction per item"
    );
    for (item, (id, verdict, condition)) in report.items.iter().zip(PREDICTED) {
        assert_eq!(item.id, *id);
        assert_eq!(item.verdict, *verdict, "{id}: {item:?}");
        if let Some(c) = condition {
            let found = item.condition.as_deref().unwrap_or("");
            assert!(
                found.contains(c),
                "{id}: condition '{found}' should mention '{c}'"
            );
        }
        if item.verdict == Verdict::Wrong {
            // A wrong item is wrong by far more than rounding: at least 1 % of its scale.
            assert!(item.max_rel_error > 1e-2, "{id}: {}", item.max_rel_error);
            assert!(item.worst.is_some(), "{id}: the worst state is reported");
        }
    }
}

#[test]
fn paper_file_verdicts_against_the_closed_form() {
    assert_predicted(&run(None, "closed-form"));
}

#[test]
fn paper_file_verdicts_against_the_recursive_model() {
    assert_predicted(&run(None, "recursive"));
}

#[test]
fn a_wrong_user_file_is_caught() {
    let user = r#"
        [parameters]
        m2 = "mass(link2)"
        m3 = "mass(link3)"
        a2 = "length(link2)"
        a3 = "length(link3)"
        g = "gravity"

        [[item]]
        id = "my_M33"
        term = "M[3,3]"
        expr = "1/3*m3*a3^2"

        [[item]]
        id = "my_G3_sign_slip"
        term = "G[3]"
        expr = "-1/2*m3*g*a3*cos(q2 + q3)"
    "#;
    let report = run(Some(user), "closed-form");
    assert_eq!(report.items[0].verdict, Verdict::Holds);
    let g3 = &report.items[1];
    assert_eq!(g3.verdict, Verdict::Wrong);
    // A flipped sign errs by twice the term: the relative error is 2 at the worst state.
    assert!(
        (g3.max_rel_error - 2.0).abs() < 1e-9,
        "{}",
        g3.max_rel_error
    );
    let worst = g3.worst.as_ref().unwrap();
    assert!(
        (worst.claimed + worst.expected).abs() < 1e-12,
        "claimed = −expected there"
    );
}

#[test]
fn malformed_files_name_the_culprit() {
    let cases = [
        (
            "[[item]]\nid = \"x\"\nterm = \"M[1,1]\"\nexpr = \"m9*2\"\n",
            "m9",
        ),
        (
            "[[item]]\nid = \"bad\"\nterm = \"M[1,1]\"\nexpr = \"(1 + 2\"\n",
            "item 'bad'",
        ),
        (
            "[[item]]\nid = \"big\"\nterm = \"M[4,1]\"\nexpr = \"1\"\n",
            "M has 3 rows",
        ),
        (
            "[[item]]\nid = \"t\"\nterm = \"Q[1]\"\nexpr = \"1\"\n",
            "is not a term",
        ),
        ("[parameters]\nm = \"weight(link2)\"\n", "parameter 'm'"),
        (
            "[[item]]\nid = \"ik\"\nterm = \"ik[1]\"\nexpr = \"1\"\n",
            "[ik] section",
        ),
        ("nonsense = [", "user.toml"),
    ];
    for (text, culprit) in cases {
        let err = Equations::from_str(text, "user.toml", 3).unwrap_err();
        let message = err.to_string();
        assert!(
            message.contains(culprit),
            "'{message}' should name '{culprit}'"
        );
        assert!(
            message.contains("user.toml"),
            "'{message}' should name the file"
        );
    }
    assert!(matches!(
        Equations::from_file(Path::new("no/such.toml"), 3),
        Err(EquationsError::Io { .. })
    ));
}

#[test]
fn unknown_links_are_refused() {
    let model = paper_arm();
    let eq = Equations::from_str("[parameters]\nm = \"mass(link9)\"\n", "user.toml", 3).unwrap();
    let err = audit(&model, &eq, &AuditOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("link9") && err.contains("'m'"), "{err}");
}

/// The paper's file audited (300 states) on a URDF written from `text` to a
/// temporary file, as a user's file would be read.
fn audit_urdf_text(text: &str) -> AuditReport {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("arm.urdf");
    std::fs::write(&path, text).unwrap();
    let model = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
    let eq = Equations::from_file(Path::new("equations/paper.toml"), 3).unwrap();
    let options = AuditOptions {
        states: 300,
        ..AuditOptions::default()
    };
    audit(&model, &eq, &options).unwrap()
}

/// The paper's arm with links 2 and 3 as solid 1 mm-radius cylinders instead
/// of ideal rods: polar moment m r²/2 = 1.25e-6 kg m², transverse
/// m (3r² + L²)/12 = 0.004688125 kg m². The terms whose derivation assumes
/// slender rods miss by about m r² (1e-6 of their scale and more), so they
/// fail at the URDF's parameters and hold once links 2 and 3 are idealised.
#[test]
fn thin_cylinders_make_rod_terms_hold_if_links_are_slender_rods() {
    let shipped = std::fs::read_to_string("urdf/spherical_arm.urdf").unwrap();
    let rods = r#"<inertia ixx="1e-9" ixy="0" ixz="0" iyy="0.0046875" iyz="0" izz="0.0046875"/>"#;
    assert_eq!(shipped.matches(rods).count(), 2);
    let cylinders = shipped.replace(
        rods,
        r#"<inertia ixx="1.25e-6" ixy="0" ixz="0" iyy="0.004688125" iyz="0" izz="0.004688125"/>"#,
    );
    let report = audit_urdf_text(&cylinders);
    let options = AuditOptions::default();
    for id in ["eq20", "eq22", "eq25", "eq26"] {
        let item = report.items.iter().find(|i| i.id == id).unwrap();
        assert!(
            item.max_rel_error > options.tolerance,
            "{id} fails as given: {item:?}"
        );
        assert_eq!(item.verdict, Verdict::HoldsIf, "{id}: {item:?}");
        let condition = item.condition.as_deref().unwrap();
        assert!(condition.contains("slender rod"), "{id}: {condition}");
        assert!(condition.contains("link3"), "{id}: {condition}");
    }
    // A misprint stays wrong: no idealisation turns C12 into C23.
    let x3 = report.items.iter().find(|i| i.id == "table3.x3").unwrap();
    assert_eq!(x3.verdict, Verdict::Wrong);
}

/// The paper's file binds its parameters and frames by chain position, so a
/// URDF of the same arm with other link names gets the same verdicts.
#[test]
fn chain_positions_make_the_file_independent_of_link_names() {
    let shipped = std::fs::read_to_string("urdf/spherical_arm.urdf").unwrap();
    let renamed = shipped
        .replace("link1", "upper_base")
        .replace("link2", "humerus")
        .replace("link3", "forearm")
        .replace("\"tool\"", "\"flange\"");
    assert!(!renamed.contains("link2"));
    assert_predicted(&audit_urdf_text(&renamed));
}

/// An item of `verdict` named `id`, every other field empty.
fn item(id: &str, verdict: armcheck::audit::Verdict) -> armcheck::audit::ItemReport {
    armcheck::audit::ItemReport {
        id: id.to_string(),
        term: "M[1,1]".into(),
        expr: "0".into(),
        verdict,
        max_abs_error: 0.0,
        max_rel_error: 0.0,
        scale: 1.0,
        condition: None,
        family_rel_error: None,
        worst: None,
        note: None,
        difference: None,
        correct: None,
    }
}

#[test]
fn wrong_items_split_into_misprints_and_alternative_readings() {
    use armcheck::audit::{AuditReport, Verdict::*};
    let report = AuditReport {
        equations: "e.toml".into(),
        title: None,
        urdf: "a.urdf".into(),
        reference: "recursive".into(),
        tolerance: 1e-6,
        states: 1,
        families: 0,
        parameters: vec![],
        items: vec![
            item("a.literal", Wrong),
            item("a.intended", Holds),
            item("b.literal", Wrong),
            item("b.intended", Wrong),
            item("c", Wrong),
            item("c.intended", Holds),
            item("d.intended", Wrong),
            item("d.literal", HoldsIf),
            item("e.literal", Wrong),
        ],
    };
    let split = report.wrong_split();
    // b: both readings wrong; c: no suffix, so the print itself; e: no other reading.
    assert_eq!(
        split.misprints,
        ["b.literal", "b.intended", "c", "e.literal"]
    );
    let readings: Vec<(&str, &str)> = split
        .alternative_readings
        .iter()
        .map(|r| (r.item.as_str(), r.other_reading.as_str()))
        .collect();
    assert_eq!(
        readings,
        [("a.literal", "a.intended"), ("d.intended", "d.literal")]
    );
}
