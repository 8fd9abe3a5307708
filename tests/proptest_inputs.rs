//! Property tests on stable Rust of the invariants the fuzz targets check
//! (fuzz/): mutated URDFs and random expressions give a value or an error,
//! never a panic, and what loads holds only finite numbers. The case counts
//! keep the whole file to a few seconds.

use armcheck::audit::expr::Expr;
use armcheck::{ArmModel, LoadOptions};
use proptest::prelude::*;

/// The shipped URDFs that mutations start from.
const URDFS: [&str; 3] = [
    include_str!("../urdf/planar_2link.urdf"),
    include_str!("../urdf/spherical_arm.urdf"),
    include_str!("../urdf/ur5.urdf"),
];

/// Text that tends to break readers: non-finite numbers, xacro, stray
/// markup, duplicated and nested elements.
const TOKENS: [&str; 16] = [
    "NaN",
    "inf",
    "-1e309",
    "1e300",
    "1 abc 2",
    "${m}",
    "<xacro:macro name=\"m\"/>",
    "<origin xyz=\"0 0 0\"/>",
    "<inertial><mass value=\"1\"/></inertial>",
    "<link name=\"base_link\"/>",
    "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>",
    "<a><a><a></a></a></a>",
    "\"",
    "<",
    "0",
    "",
];

/// One edit of a text: a byte range replaced by a token, or repeated.
#[derive(Debug, Clone)]
enum Edit {
    Replace { at: usize, len: usize, token: usize },
    Repeat { at: usize, len: usize, times: usize },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..40, 0..TOKENS.len()).prop_map(|(at, len, token)| Edit::Replace {
            at,
            len,
            token
        }),
        (any::<usize>(), 1usize..200, 2usize..20).prop_map(|(at, len, times)| Edit::Repeat {
            at,
            len,
            times
        }),
    ]
}

/// The byte index at or below `i` that starts a character.
fn boundary(text: &str, i: usize) -> usize {
    let mut i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(text: &str, edit: &Edit) -> String {
    let span = |at: usize, len: usize| {
        let start = boundary(text, at % (text.len() + 1));
        (start, boundary(text, start.saturating_add(len)))
    };
    match *edit {
        Edit::Replace { at, len, token } => {
            let (a, b) = span(at, len);
            format!("{}{}{}", &text[..a], TOKENS[token], &text[b..])
        }
        Edit::Repeat { at, len, times } => {
            let (a, b) = span(at, len);
            format!("{}{}{}", &text[..a], text[a..b].repeat(times), &text[b..])
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn mutated_urdfs_load_or_fail_cleanly(
        which in 0..URDFS.len(),
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let text = edits.iter().fold(URDFS[which].to_string(), |t, e| apply(&t, e));
        match ArmModel::from_urdf_str(&text, "mutated.urdf", &LoadOptions::default()) {
            Ok(model) => {
                for j in model.joints() {
                    prop_assert!(j.origin.translation.vector.iter().all(|v| v.is_finite()));
                    prop_assert!(j.origin.rotation.coords.iter().all(|v| v.is_finite()));
                    prop_assert!(j.axis.iter().all(|v| v.is_finite()));
                    prop_assert!(!j.limits.lower.is_nan() && !j.limits.upper.is_nan());
                }
                for b in model.bodies() {
                    let i = &b.inertial;
                    prop_assert!(i.mass.is_finite() && i.com.iter().all(|v| v.is_finite()));
                    prop_assert!(i.inertia.iter().all(|v| v.is_finite()));
                }
            }
            // Every error names the source (URDF errors also name the culprit).
            Err(e) => prop_assert!(e.to_string().contains("mutated.urdf"), "{e}"),
        }
    }
}

/// Pieces of expressions, valid and not.
const PIECES: [&str; 24] = [
    "a", "b", "q1", "2.5", "1e-9", "pi", "+", "-", "*", "/", "^", "(", ")", "sin(", "atan2(", ",",
    "abs(", "sqrt(", " ", "1e999", "x", "..", "e", "E",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 5000, ..ProptestConfig::default() })]

    #[test]
    fn random_expressions_parse_or_fail_cleanly(
        pieces in proptest::collection::vec(0..PIECES.len(), 0..60),
        nest in 0usize..400,
        minus in 0usize..400,
    ) {
        let body: String = pieces.iter().map(|&i| PIECES[i]).collect();
        // Nesting on both sides of the limit, and long sign runs.
        let text = format!("{}{}{body}{}", "-".repeat(minus), "(".repeat(nest), ")".repeat(nest));
        let names = ["a", "b", "q1"];
        if let Ok(e) = Expr::parse(&text, &|n| names.iter().position(|m| *m == n)) {
            // Evaluation of any parsed expression is total (NaN is a value here).
            let _ = e.eval(&[0.5, -2.0, 3.0]);
        }
    }
}
