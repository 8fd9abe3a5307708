//! The audit says what is wrong: planted mistakes in the planar 2-link arm
//! come back as their exact difference, the paper's M23 and V11 as computed
//! corrections, and `derive --format toml` is an equations file on which
//! every item of every shipped arm up to 6 joints holds.

mod common;

use std::path::Path;

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, AuditReport, Verdict, audit};
use armcheck::symbolic::report::{DeriveOptions, derive_arm};
use common::load_urdf;

const PLANAR_PARAMETERS: &str = r#"
[parameters]
m1 = "mass(link1)"
m2 = "mass(link2)"
a1 = "length(link1)"
a2 = "length(link2)"
g = "gravity"
"#;

fn quick() -> AuditOptions {
    AuditOptions {
        states: 200,
        family_states: 40,
        ..AuditOptions::default()
    }
}

fn planar(items: &str) -> AuditReport {
    let model = load_urdf("planar_2link.urdf");
    let text = format!("{PLANAR_PARAMETERS}\n{items}");
    let eq = Equations::from_str(&text, "planted.toml", 2).unwrap();
    audit(&model, &eq, &quick()).unwrap()
}

fn item(id: &str, term: &str, expr: &str) -> String {
    format!("[[item]]\nid = \"{id}\"\nterm = \"{term}\"\nexpr = \"{expr}\"\n")
}

#[test]
fn planted_mistakes_come_back_as_their_exact_difference() {
    // The textbook terms with lc = l/2 and I = m l²/12 about the centre:
    // M12 = m2 (l2²/3 + l1 l2 cos q2 / 2), G2 = m2 g l2 cos(q1 + q2) / 2.
    let cases = [
        // A factor of two on one monomial.
        (
            "twice",
            "M[1,2]",
            "1/3*m2*a2^2 + a1*a2*m2*cos(q2)",
            "1/2*a1*a2*m2*cos(q2)",
        ),
        // A missing term.
        ("missing", "M[1,2]", "1/3*m2*a2^2", "-1/2*a1*a2*m2*cos(q2)"),
        // sin for cos.
        (
            "sin",
            "G[2]",
            "1/2*m2*a2*g*sin(q1 + q2)",
            "-1/2*a2*g*m2*cos(q1 + q2) + 1/2*a2*g*m2*sin(q1 + q2)",
        ),
    ];
    let items: String = cases
        .iter()
        .map(|(id, term, expr, _)| item(id, term, expr))
        .collect();
    let right = item("right", "M[1,2]", "1/3*m2*a2^2 + 1/2*a1*a2*m2*cos(q2)");
    let report = planar(&(items + &right));
    for (k, (id, _, _, difference)) in cases.iter().enumerate() {
        let i = &report.items[k];
        assert_eq!(i.verdict, Verdict::Wrong, "{id}");
        assert_eq!(i.difference.as_deref(), Some(*difference), "{id}");
    }
    assert_eq!(
        report.items[0].correct.as_deref(),
        Some("1/3*a2^2*m2 + 1/2*a1*a2*m2*cos(q2)")
    );
    // A right item holds and carries no diagnosis.
    let right = &report.items[3];
    assert_eq!(right.verdict, Verdict::Holds);
    assert_eq!(right.difference, None);
}

#[test]
fn the_paper_m23_and_v11_are_diagnosed() {
    let model = load_urdf("spherical_arm.urdf");
    let path: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "equations", "paper.toml"]
        .iter()
        .collect();
    let eq = Equations::from_file(Path::new(&path), 3).unwrap();
    let report = audit(&model, &eq, &quick()).unwrap();
    let find = |id: &str| report.items.iter().find(|i| i.id == id).unwrap();
    for id in ["eq21.M23", "eq21.M32"] {
        let i = find(id);
        assert_eq!(i.verdict, Verdict::Wrong);
        // (21) prints a2² m3 too much and 1/3 a2 a3 m3 cos q3 where 1/2 is right.
        assert_eq!(
            i.difference.as_deref(),
            Some("a2^2*m3 - 1/6*a2*a3*m3*cos(q3)")
        );
        assert_eq!(
            i.correct.as_deref(),
            Some("1/3*a3^2*m3 + 1/2*a2*a3*m3*cos(q3)")
        );
    }
    // (24), V11: −4/3 m2 a2² where −1/3 m2 a2² − m3 a2² is right; the rest is
    // the URDF's polar moment of the rods (1e-9 kg·m², i.e. m a²/56250000),
    // which the paper neglects.
    let v11 = find("eq24");
    assert_eq!(
        v11.difference.as_deref(),
        Some(
            "(-56250001/56250000*qd1*qd2*a2^2*m2 + qd1*qd2*a2^2*m3)*sin(2*q2) + (-1/56250000*qd1*qd2*a3^2*m3 - 1/56250000*qd1*qd3*a3^2*m3)*sin(2*(q2 + q3))"
        )
    );
}

#[test]
fn derived_toml_holds_on_every_item_of_every_arm() {
    for name in [
        "planar_2link.urdf",
        "spherical_arm.urdf",
        "puma560.urdf",
        "ur5.urdf",
        "test_rotated_inertials.urdf",
    ] {
        let model = load_urdf(name);
        let d = derive_arm(&model, &DeriveOptions::default()).unwrap();
        let eq = Equations::from_str(&d.toml(), "derived.toml", model.dof()).unwrap();
        let options = AuditOptions {
            states: 30,
            family_states: 10,
            ..AuditOptions::default()
        };
        let report = audit(&model, &eq, &options).unwrap();
        assert_eq!(report.items.len(), d.terms.len());
        for i in &report.items {
            assert_eq!(
                i.verdict,
                Verdict::Holds,
                "{name} {}: {:e}",
                i.id,
                i.max_rel_error
            );
        }
    }
}
