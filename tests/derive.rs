//! `symbolic`: the derived closed forms agree with the recursive model and
//! the chain's forward kinematics on every shipped arm up to 6 joints.

mod common;

use armcheck::ArmModel;
use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::kinematics::tool_pose;
use armcheck::symbolic::chain::Parameterisation;
use armcheck::symbolic::derive::{TermSet, Terms};
use armcheck::symbolic::params::{ParameterTable, SymbolChoice};
use armcheck::symbolic::poly::Poly;
use armcheck::symbolic::report::derive_terms;
use common::{MIXED_ARM_URDF, load_urdf, random_states};
use nalgebra::{DMatrix, DVector};

const EVERYTHING: TermSet = TermSet {
    mass: true,
    coriolis: true,
    gravity: true,
    bias: true,
    fk: true,
};

/// The shipped arms with at most 6 joints (all but the 7-joint panda), and the inline arm with a prismatic joint.
fn arms() -> Vec<ArmModel> {
    let mut arms: Vec<ArmModel> = [
        "planar_2link.urdf",
        "spherical_arm.urdf",
        "puma560.urdf",
        "ur5.urdf",
        "test_rotated_inertials.urdf",
    ]
    .iter()
    .map(|n| load_urdf(n))
    .filter(|a| a.dof() <= 6)
    .collect();
    arms.push(
        ArmModel::from_urdf_str(MIXED_ARM_URDF, "<mixed arm>", &Default::default())
            .expect("inline arm"),
    );
    arms
}

fn relative(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(f64::MIN_POSITIVE)
}

/// Largest relative gap (to each term's matrix/vector scale) between the derived terms and `recursive`.
fn worst_gap(arm: &ArmModel, table: &ParameterTable, terms: &Terms) -> f64 {
    let n = arm.dof();
    let mut reference = Recursive::new(arm);
    let (mut m, mut v) = (DMatrix::zeros(n, n), DVector::zeros(n));
    let mut worst: f64 = 0.0;
    let eval = |p: &Poly, q: &DVector<f64>, qd: &DVector<f64>| {
        p.eval(&table.evaluator(q.as_slice(), qd.as_slice(), &[]))
    };
    for s in random_states(15, arm, 50) {
        reference.mass_matrix(&s.q, &mut m).unwrap();
        let scale = m.amax();
        for i in 0..n {
            for j in 0..n {
                worst = worst.max(relative(
                    eval(&terms.mass[i][j], &s.q, &s.qd),
                    m[(i, j)],
                    scale,
                ));
            }
        }
        reference.bias(&s.q, &s.qd, &mut v).unwrap();
        let scale = v.amax();
        for i in 0..n {
            worst = worst.max(relative(eval(&terms.bias[i], &s.q, &s.qd), v[i], scale));
            // b = C q̇ entry by entry.
            let cq: f64 = (0..n)
                .map(|j| eval(&terms.coriolis[i][j], &s.q, &s.qd) * s.qd[j])
                .sum();
            worst = worst.max(relative(cq, v[i], scale));
        }
        reference.gravity(&s.q, &mut v).unwrap();
        let scale = v.amax();
        for i in 0..n {
            worst = worst.max(relative(eval(&terms.gravity[i], &s.q, &s.qd), v[i], scale));
        }
        let pose = tool_pose(arm, &s.q);
        let p = pose.translation.vector;
        for a in 0..3 {
            worst = worst.max(relative(
                eval(&terms.position[a], &s.q, &s.qd),
                p[a],
                p.amax().max(1.0),
            ));
        }
        let r = pose.rotation.to_rotation_matrix();
        for a in 0..3 {
            for b in 0..3 {
                worst = worst.max(relative(
                    eval(&terms.rotation[a][b], &s.q, &s.qd),
                    r.matrix()[(a, b)],
                    1.0,
                ));
            }
        }
    }
    worst
}

#[test]
fn derived_terms_agree_with_recursive_on_every_arm() {
    for arm in arms() {
        for symbols in [SymbolChoice::all(), SymbolChoice(Vec::new())] {
            let rule = Parameterisation::Symbols(symbols.clone());
            let (chain, terms) =
                derive_terms(&arm, &rule, ParameterTable::default(), EVERYTHING).unwrap();
            let gap = worst_gap(&arm, &chain.table, &terms);
            // Exact polynomials evaluated in f64 against a recursive f64 model: both
            // round at every operation, a few hundred ulps at most for 6 joints.
            assert!(
                gap < 1e-12,
                "{} with symbols {:?}: relative gap {gap:e}",
                arm.source,
                symbols.0
            );
        }
    }
}
