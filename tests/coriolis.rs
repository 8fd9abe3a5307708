//! `C[i,j]` items: a Coriolis matrix judged as a matrix, on the paper's arm.

mod common;

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, AuditReport, Verdict, audit};
use armcheck::symbolic::derive::TermSet;
use armcheck::symbolic::report::{Derivation, DeriveOptions, derive_arm};
use common::load_urdf;

fn christoffel() -> Derivation {
    let model = load_urdf("spherical_arm.urdf");
    let options = DeriveOptions {
        terms: TermSet {
            coriolis: true,
            ..TermSet::default()
        },
        ..DeriveOptions::default()
    };
    derive_arm(&model, &options).unwrap()
}

/// An equations file of the derived parameters and C entries rewritten by `edit(i, j, expr)`.
fn file(d: &Derivation, edit: impl Fn(usize, usize, &str) -> String) -> String {
    let mut t = String::from("[parameters]\n");
    for (name, p) in &d.parameters {
        t += &format!("{name} = \"{}\"\n", p.binding.as_deref().unwrap());
    }
    for (k, term) in d.terms.iter().enumerate() {
        let (i, j) = (k / 3, k % 3);
        assert_eq!(term.term, format!("C[{},{}]", i + 1, j + 1));
        t += &format!(
            "[[item]]\nid = \"{}\"\nterm = \"{}\"\nexpr = \"{}\"\n",
            term.id,
            term.term,
            edit(i, j, &term.expr)
        );
    }
    t
}

fn run(text: &str) -> AuditReport {
    let model = load_urdf("spherical_arm.urdf");
    let eq = Equations::from_str(text, "c.toml", 3).unwrap();
    let options = AuditOptions {
        states: 200,
        family_states: 40,
        ..AuditOptions::default()
    };
    audit(&model, &eq, &options).unwrap()
}

#[test]
fn christoffel_holds_without_a_note() {
    let d = christoffel();
    let report = run(&file(&d, |_, _, e| e.to_string()));
    for i in &report.items {
        assert_eq!(i.verdict, Verdict::Holds, "{}", i.id);
        assert_eq!(i.note, None);
    }
}

/// N = k [q̇]×: skew-symmetric, and N q̇ = q̇ × q̇ = 0.
fn plus_skew(i: usize, j: usize, e: &str) -> String {
    let n = match (i, j) {
        (0, 1) => "- m3*a2^2*qd3",
        (0, 2) => "+ m3*a2^2*qd2",
        (1, 0) => "+ m3*a2^2*qd3",
        (1, 2) => "- m3*a2^2*qd1",
        (2, 0) => "- m3*a2^2*qd2",
        (2, 1) => "+ m3*a2^2*qd1",
        _ => "",
    };
    format!("{e} {n}")
}

#[test]
fn a_valid_factorisation_holds_with_a_note() {
    let d = christoffel();
    let report = run(&file(&d, plus_skew));
    for i in &report.items {
        assert_eq!(i.verdict, Verdict::Holds, "{}", i.id);
        let note = i.note.as_deref().unwrap();
        assert!(
            note.starts_with("a valid factorisation, not Christoffel's"),
            "{note}"
        );
    }
}

#[test]
fn an_invalid_matrix_is_wrong_and_says_why() {
    let d = christoffel();
    // Cᵀ: Ṁ − 2Cᵀ = −(Ṁ − 2C)ᵀ is still skew, but Cᵀ q̇ ≠ b.
    let transposed: Vec<String> = (0..9)
        .map(|k| d.terms[(k % 3) * 3 + k / 3].expr.clone())
        .collect();
    let report = run(&file(&d, |i, j, _| transposed[i * 3 + j].clone()));
    for i in &report.items {
        assert_eq!(i.verdict, Verdict::Wrong, "{}", i.id);
        let note = i.note.as_deref().unwrap();
        assert!(
            note.starts_with("C q̇ ≠ b") && note.ends_with("Ṁ − 2C is skew-symmetric"),
            "{note}"
        );
    }
    // The valid factorisation with one entry's skew part doubled: N no longer skew, N q̇ ≠ 0.
    let report = run(&file(&d, |i, j, e| {
        if (i, j) == (0, 1) {
            format!("{} - m3*a2^2*qd3", plus_skew(i, j, e))
        } else {
            plus_skew(i, j, e)
        }
    }));
    for i in &report.items {
        assert_eq!(i.verdict, Verdict::Wrong, "{}", i.id);
        assert!(
            i.note
                .as_deref()
                .unwrap()
                .contains("Ṁ − 2C is not skew-symmetric"),
            "{:?}",
            i.note
        );
    }
}
