//! `symbolic`: the derived closed forms agree with the recursive model and
//! the chain's forward kinematics on every shipped arm up to 6 joints; Y π
//! equals the recursive inverse dynamics, and the base parameters reproduce
//! τ with a full-rank regressor, in the counts the literature gives.

mod common;

use armcheck::ArmModel;
use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::kinematics::tool_pose;
use armcheck::registry::RECURSIVE;
use armcheck::symbolic::base::{
    BaseParameters, DEFAULT_SEED, DEFAULT_STATES, base_parameters, stacked,
};
use armcheck::symbolic::chain::{ChainPoly, Parameterisation};
use armcheck::symbolic::derive::{DerivedTerms, TermSet};
use armcheck::symbolic::params::{ParameterTable, SymbolChoice};
use armcheck::symbolic::poly::Poly;
use armcheck::symbolic::regressor::{regressor, standard_parameters};
use armcheck::symbolic::report::derive_terms;
use common::{MIXED_ARM_URDF, load_urdf, random_states};
use nalgebra::{DMatrix, DVector, Vector3};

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
fn worst_gap(arm: &ArmModel, table: &ParameterTable, terms: &DerivedTerms) -> f64 {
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
                arm.source(),
                symbols.0
            );
        }
    }
}

#[test]
fn y_times_pi_is_rnea() {
    for arm in arms() {
        for symbols in [SymbolChoice::all(), SymbolChoice(Vec::new())] {
            let rule = Parameterisation::Symbols(symbols.clone());
            let chain = ChainPoly::build(&arm, &rule, ParameterTable::default()).unwrap();
            let y = regressor(&chain).unwrap();
            let pi: Vec<f64> = standard_parameters(&arm).iter().map(|p| p.value).collect();
            let mut rnea = RECURSIVE.build(&arm).unwrap();
            let n = arm.dof();
            let mut tau = DVector::zeros(n);
            let mut worst: f64 = 0.0;
            for s in random_states(7, &arm, 50) {
                rnea.inverse_dynamics(&s.q, &s.qd, &s.qdd, &mut tau)
                    .unwrap();
                let eval = chain
                    .table
                    .evaluator(s.q.as_slice(), s.qd.as_slice(), s.qdd.as_slice());
                for i in 0..n {
                    let t: f64 = y[i].iter().zip(&pi).map(|(p, v)| p.eval(&eval) * v).sum();
                    worst = worst.max((t - tau[i]).abs() / tau.amax());
                }
            }
            // Exact polynomials evaluated in f64 against recursive f64 Newton–Euler:
            // both round at every operation (measured ≤ 2.5e-15; 1e-12 is a few
            // thousand ulps, far below any wrong term, which is of order 1).
            assert!(worst < 1e-12, "{} {:?}: {worst:e}", arm.source(), symbols.0);
        }
    }
}

/// Y with the URDF's geometry, its variables' table, π and the base parameters.
fn numeric(arm: &ArmModel) -> (Vec<Vec<Poly>>, ParameterTable, BaseParameters) {
    let rule = Parameterisation::Symbols(SymbolChoice(Vec::new()));
    let chain = ChainPoly::build(arm, &rule, ParameterTable::default()).unwrap();
    let y = regressor(&chain).unwrap();
    let pi = standard_parameters(arm);
    let base = base_parameters(arm, &y, &chain.table, &pi, DEFAULT_STATES, DEFAULT_SEED).unwrap();
    (y, chain.table, base)
}

#[test]
fn base_parameters_reproduce_tau_with_a_full_rank_regressor() {
    for arm in arms() {
        let (y, table, base) = numeric(&arm);
        let columns: Vec<usize> = base.combinations.iter().map(|c| c.column - 1).collect();
        assert_eq!(columns.len(), base.count);
        // Y_B stacked over states other than those the rank was found on.
        let states = random_states(99, &arm, 60);
        let yb: DMatrix<f64> = stacked(&y, &table, &states).select_columns(&columns);
        let sv = yb.singular_values();
        let (max, min) = (sv.max(), sv.min());
        // Full column rank: a rank-deficient Y_B would have σ_min at rounding
        // level (≈ 1e-16 σ_max); the measured gaps at the rank are ≥ 1e14.
        assert!(
            min > 1e-10 * max,
            "{}: σ_min/σ_max = {:e}",
            arm.source(),
            min / max
        );
        let pib = DVector::from_iterator(base.count, base.combinations.iter().map(|c| c.value));
        let tau_b = &yb * pib;
        let mut rnea = RECURSIVE.build(&arm).unwrap();
        let n = arm.dof();
        let mut tau = DVector::zeros(n);
        for (k, s) in states.iter().enumerate() {
            rnea.inverse_dynamics(&s.q, &s.qd, &s.qdd, &mut tau)
                .unwrap();
            for i in 0..n {
                let gap = (tau_b[k * n + i] - tau[i]).abs() / tau.amax();
                // Exact K: rounding only. Least-squares K (arms with rotation
                // constants): its residual is at the rank threshold, ~1e-13.
                assert!(gap < 1e-12, "{} state {k} joint {i}: {gap:e}", arm.source());
            }
        }
    }
}

#[test]
fn base_parameter_counts_are_the_literatures() {
    // Planar 2R, axes horizontal, gravity in the plane: per link the planar
    // parameters MX, MZ, YY (about the joint axis y) and m; m1 acts on nothing
    // (link 1's origin stays on the fixed axis) and m2 regroups into MX1, YY1:
    // 3 + 3 = 6. Without gravity MX1, MZ1 act on nothing either: 4, the
    // classical count of the horizontal 2R arm.
    // Revolute arms whose first axis is vertical and the second not parallel
    // to it (Mayeda, Yoshida & Osuka 1990): link 1 gives ZZ1R only, every
    // other link 7 (m, MZ, YY regroup): 7n − 6, so 15 for 3 joints and 36 for
    // the PUMA 560 (the classical figure) and the UR5.
    let planar = load_urdf("planar_2link.urdf");
    let flat = planar.edit().gravity(Vector3::zeros()).build().unwrap();
    for (arm, expected) in [
        (planar, 6),
        (flat, 4),
        (load_urdf("spherical_arm.urdf"), 15),
        (load_urdf("test_rotated_inertials.urdf"), 15),
        (load_urdf("puma560.urdf"), 36),
        (load_urdf("ur5.urdf"), 36),
    ] {
        let (_, _, base) = numeric(&arm);
        assert_eq!(base.count, expected, "{}", arm.source());
        assert_eq!(base.standard, 10 * arm.dof());
        // The rank stands out by many orders of magnitude.
        assert!(
            base.gap.unwrap() > 1e10,
            "{}: gap {:?}",
            arm.source(),
            base.gap
        );
    }
}

#[test]
fn base_combinations_are_exact_rationals_of_the_geometry() {
    let expr = |base: &BaseParameters, name: &str| {
        base.combinations
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.expr.clone())
            .unwrap_or_else(|| panic!("no {name} in {:?}", base.combinations))
    };
    // Planar 2R, a1 = 0.5 along x of link 1: m2 sits at the elbow, so it adds
    // a1·m2 to MX1 and a1²·m2 to YY1.
    let (_, _, planar) = numeric(&load_urdf("planar_2link.urdf"));
    assert!(planar.exact);
    assert_eq!(expr(&planar, "MX1R"), "MX1 + 1/2*m2");
    assert_eq!(expr(&planar, "YY1R"), "YY1 + 1/4*m2");
    assert_eq!(planar.regrouped, ["m2"]);
    // PUMA 560: the classical MX2R = MX2 + a2 (m3 + m4 + m5 + m6), a2 = 0.4318 m.
    let (_, _, puma) = numeric(&load_urdf("puma560.urdf"));
    assert!(puma.exact, "{:?}", puma.note);
    assert_eq!(
        expr(&puma, "MX2R"),
        "MX2 + 0.4318*m3 + 0.4318*m4 + 0.4318*m5 + 0.4318*m6"
    );
    // Rotations that are not multiples of π/2 enter as float coefficients:
    // K is least squares then, and the note says why.
    let (_, _, rotated) = numeric(&load_urdf("test_rotated_inertials.urdf"));
    assert!(!rotated.exact);
    assert!(
        rotated
            .note
            .as_deref()
            .unwrap()
            .contains("float coefficients"),
        "{:?}",
        rotated.note
    );
}

/// A chain of `n` revolute joints about z, 0.1 m apart.
fn chain_urdf(n: usize) -> String {
    let mut t = String::from("<robot name=\"chain\"><link name=\"l0\"/>");
    for k in 1..=n {
        t += &format!(
            "<link name=\"l{k}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\
             <joint name=\"j{k}\" type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{k}\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"0 0 1\"/></joint>",
            k - 1
        );
    }
    t + "</robot>"
}

#[test]
fn sizes_are_bounded_before_anything_is_allocated() {
    use armcheck::symbolic::SymbolicError;
    use armcheck::symbolic::regressor::MAX_DOF;
    let big =
        ArmModel::from_urdf_str(&chain_urdf(MAX_DOF + 1), "<chain>", &Default::default()).unwrap();
    let rule = Parameterisation::Symbols(SymbolChoice(Vec::new()));
    let chain = ChainPoly::build(&big, &rule, ParameterTable::default()).unwrap();
    assert!(matches!(regressor(&chain), Err(SymbolicError::Usage(m)) if m.contains("at most 64")));
    let small = ArmModel::from_urdf_str(&chain_urdf(2), "<chain>", &Default::default()).unwrap();
    let chain = ChainPoly::build(&small, &rule, ParameterTable::default()).unwrap();
    let y = regressor(&chain).unwrap();
    let pi = standard_parameters(&small);
    for states in [0, 1_000_000] {
        assert!(matches!(
            base_parameters(&small, &y, &chain.table, &pi, states, 1),
            Err(SymbolicError::Usage(_))
        ));
    }
    // Planar chain about z, no gravity along the plane: ZZ1R, MX2, MY2, ZZ2 (the horizontal 2R arm).
    let base = base_parameters(&small, &y, &chain.table, &pi, 20, 1).unwrap();
    assert_eq!(base.count, 4);
}

#[test]
fn one_vertical_joint_has_one_base_parameter_and_no_finite_gap() {
    // A single joint about z with gravity along z: τ = ZZ1 q̈ exactly, every
    // other column of Y is 0, so nothing is left to measure a gap against.
    let arm = ArmModel::from_urdf_str(&chain_urdf(1), "<chain>", &Default::default()).unwrap();
    let (_, _, base) = numeric(&arm);
    assert_eq!(base.count, 1);
    assert_eq!(base.combinations[0].expr, "ZZ1");
    assert_eq!(base.gap, None);
    assert_eq!(base.no_effect.len(), 9);
}

/// SO-100 (example-robot-data, reduced in tests/fixtures/erd): origins with
/// rpy 1.57079, −1.8, −1 and 3.14158, none a multiple of π/2. Without
/// symbols its rotation entries enter as float coefficients, not named
/// constants: the terms are those of the recursive model (issue 22 item 4:
/// with constants k1…k12 they outgrew every bound).
#[test]
fn angles_off_the_right_angles_become_float_coefficients_without_symbols() {
    let path: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "tests/fixtures/erd/so100.urdf"]
        .iter()
        .collect();
    let arm = ArmModel::from_urdf_file(&path, &Default::default()).unwrap();
    let rule = Parameterisation::Symbols(SymbolChoice(Vec::new()));
    let (chain, terms) = derive_terms(&arm, &rule, ParameterTable::default(), EVERYTHING).unwrap();
    assert!(
        chain.table.list.is_empty(),
        "no named constant: {:?}",
        chain.table.list.iter().map(|p| &p.name).collect::<Vec<_>>()
    );
    assert!(terms.mass[0][0].has_floats() && terms.gravity[1].has_floats());
    let gap = worst_gap(&arm, &chain.table, &terms);
    // Float coefficients carry their rounding (bounded, and a coefficient
    // within its bound of 0 is dropped); against the recursive f64 model the
    // gap stays at rounding level, as for the exact terms above.
    assert!(gap < 1e-12, "relative gap {gap:e}");
}

fn erd(name: &str) -> ArmModel {
    let path: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "tests/fixtures/erd", name]
        .iter()
        .collect();
    ArmModel::from_urdf_file(&path, &Default::default()).unwrap()
}

/// SO-100 with every quantity a symbol (issue 22 item 4): its rotation
/// entries off multiples of π/2 are float coefficients under every
/// `--symbols` choice, not named constants (with constants k1…k12 the first
/// composite inertia passed the 50,000-monomial bound under any choice but
/// `none`), so the masses, centres of mass, inertias, lengths and gravity
/// are symbols and M, C, b, G and the tool's pose are those of the
/// recursive model.
#[test]
fn rotations_off_the_right_angles_are_floats_whatever_the_symbols() {
    let arm = erd("so100.urdf");
    let rule = Parameterisation::Symbols(SymbolChoice::parse("all").unwrap());
    let (chain, terms) = derive_terms(&arm, &rule, ParameterTable::default(), EVERYTHING).unwrap();
    let unbound: Vec<_> = chain
        .table
        .list
        .iter()
        .filter(|p| p.binding.is_none())
        .map(|p| &p.name)
        .collect();
    assert!(unbound.is_empty(), "named constants: {unbound:?}");
    assert!(chain.table.list.iter().any(|p| p.name == "m1"));
    assert!(terms.mass[0][0].has_floats());
    let gap = worst_gap(&arm, &chain.table, &terms);
    // Float coefficients within their running bounds, as under `none` above.
    assert!(gap < 1e-12, "relative gap {gap:e}");
}

/// Why the xArm7's C is past the bound where its M is not (issue 22 item 4):
/// C₁₁ = ½ Σₖ ∂M₁₁/∂qₖ q̇ₖ (the other two Christoffel parts are ±∂M₁ₖ/∂q₁,
/// 0 as M does not depend on q₁), and the monomials of different k hold different q̇ₖ, so
/// C₁₁'s canonical form has exactly Σₖ |∂M₁₁/∂qₖ| monomials: nothing
/// cancels and no intermediate outgrows the result. That sum is past
/// `MAX_MONOMIALS` while M₁₁ is below it, so C[1,1] is refused by its own
/// size, not by the way it is summed.
#[test]
fn xarm7_christoffel_is_past_the_bound_by_its_own_size() {
    use armcheck::symbolic::SymbolicError;
    use armcheck::symbolic::poly::MAX_MONOMIALS;
    let arm = erd("xarm7.urdf");
    let rule = Parameterisation::Symbols(SymbolChoice(Vec::new()));
    let mass_only = TermSet {
        mass: true,
        ..TermSet::default()
    };
    let (_, terms) = derive_terms(&arm, &rule, ParameterTable::default(), mass_only).unwrap();
    let m11 = &terms.mass[0][0];
    let parts: Vec<usize> = (0..arm.dof())
        .map(|k| m11.derivative(k, false).unwrap().len())
        .collect();
    let c11: usize = parts.iter().sum();
    eprintln!(
        "xArm7 M[1,1] {} monomials; dM11/dqk {parts:?}; C[1,1] {c11}",
        m11.len()
    );
    assert!(m11.len() < MAX_MONOMIALS && c11 > MAX_MONOMIALS);
    let coriolis = TermSet {
        coriolis: true,
        ..TermSet::default()
    };
    let err = derive_terms(&arm, &rule, ParameterTable::default(), coriolis).unwrap_err();
    assert!(
        matches!(&err, SymbolicError::TooLarge { term, .. } if term == "C[1,1]"),
        "{err}"
    );
}
