//! The cross-check's tolerance floors: bounded, and a torque term whose
//! reference is identically zero judged against its neighbours.

use armcheck::crosscheck::{MAX_RAPIER_FLOOR, TermOptions, compare_terms, rapier_floor};
use armcheck::{ArmModel, LoadOptions, models};

fn pendulum(ixx: f64) -> ArmModel {
    let urdf = format!(
        r#"<robot name="pendulum"><link name="base"/>
  <link name="bob"><inertial><origin xyz="0 0 -0.5"/><mass value="1"/>
    <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="swing" type="revolute"><parent link="base"/><child link="bob"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
</robot>"#
    );
    ArmModel::from_urdf_str(&urdf, "pendulum.urdf", &LoadOptions::default()).unwrap()
}

fn rapier_row(model: &ArmModel) -> armcheck::crosscheck::ModelAgreement {
    let options = TermOptions {
        states: 20,
        ..TermOptions::default()
    };
    compare_terms(model, &[models::RAPIER], &options)
        .unwrap()
        .into_iter()
        .find(|r| r.model == "rapier")
        .unwrap()
}

#[test]
fn a_bias_that_is_identically_zero_is_judged_against_its_neighbours() {
    // One joint: C(q, q̇) q̇ ≡ 0, so the reference has no scale of its own.
    // Rapier's bias is rounding noise (~1e-16 N·m); against G's scale (~5 N·m,
    // floored at 1e-6 of it) that is ~1e-10, not the 1e291 a bare ratio gives.
    let model = pendulum(0.02);
    let row = rapier_row(&model);
    let errors = row.errors.unwrap();
    assert!(errors.bias < 1e-9, "bias error {:e}", errors.bias);
    assert_eq!(row.agrees, Some(true));
}

#[test]
fn no_floor_makes_an_error_of_order_one_agree() {
    // ixx = 1e-15 about the swing axis against 0.02: κ = 2e13, κ²ε ≈ 9e10, which
    // unbounded would excuse any error; the floor stops at 1e-3.
    let model = pendulum(1e-15);
    assert_eq!(rapier_floor(&model), MAX_RAPIER_FLOOR);
    let row = rapier_row(&model);
    assert_eq!(row.tolerance, MAX_RAPIER_FLOOR);
    let worst = row.errors.unwrap();
    let largest = worst
        .mass
        .max(worst.bias)
        .max(worst.gravity)
        .max(worst.inverse_dynamics)
        .max(worst.forward_dynamics);
    assert_eq!(
        row.agrees,
        Some(largest <= MAX_RAPIER_FLOOR),
        "error {largest:e}"
    );
}

#[test]
fn lagrange_euler_is_skipped_with_a_reason_on_long_chains() {
    // 104 joints (72 above the bound of 32): crosscheck's 200 states would
    // take minutes in Lagrange–Euler (2.7 s at 48 joints, growing as n⁴·⁵);
    // `--model all` lists it as unavailable and gives the others.
    let n = armcheck::dynamics::LAGRANGE_EULER_MAX_DOF + 72;
    let mut urdf = String::from(r#"<robot name="chain"><link name="l0"/>"#);
    for i in 1..=n {
        urdf += &format!(
            r#"<link name="l{i}"><inertial><origin xyz="0.05 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
<joint name="j{i}" type="revolute"><parent link="l{}"/><child link="l{i}"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>"#,
            i - 1
        );
    }
    urdf += "</robot>";
    let arm = ArmModel::from_urdf_str(&urdf, "chain.urdf", &LoadOptions::default()).unwrap();
    let q = nalgebra::DVector::from_element(n, 0.1);
    let report = models::evaluate_terms(&arm, models::ALL, &q, &q, None, true).unwrap();
    let le = report
        .models
        .iter()
        .find(|(name, _)| name == "lagrange-euler")
        .unwrap();
    match &le.1 {
        models::ModelTerms::Unavailable { reason, .. } => {
            assert!(
                reason.contains("104 moving joints: skipped above 32"),
                "{reason}"
            )
        }
        models::ModelTerms::Terms(_) => panic!("Lagrange–Euler ran on {n} joints"),
    }
    assert!(
        report
            .models
            .iter()
            .any(|(name, t)| name == "recursive" && matches!(t, models::ModelTerms::Terms(_)))
    );
}

/// The figures `docs/guide/models.md` gives for the paper's arm: its ideal rods give κ ≈ 4.7e6,
/// so κ²ε = 4.9e-3, above the cap, and Rapier is held to the cap of 1e-3;
/// the errors it shows at 200 states (3.4e-6 on M, 2.9e-5 on q̈) sit far
/// below that, so the cap, not κ²ε, is the tolerance in use.
#[test]
fn the_paper_arms_rapier_floor_is_the_cap_not_kappa_squared_epsilon() {
    let model = ArmModel::from_urdf_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/spherical_arm.urdf"),
        &LoadOptions::default(),
    )
    .unwrap();
    let kappa = model.bodies()[1..]
        .iter()
        .map(|b| {
            let e = b.inertial.inertia.symmetric_eigen().eigenvalues;
            e.max() / e.min()
        })
        .fold(1.0, f64::max);
    // κ²ε printed to two digits in docs/guide/models.md.
    let bound = kappa * kappa * f64::EPSILON;
    assert_eq!(format!("{bound:.1e}"), "4.9e-3");
    assert_eq!(rapier_floor(&model), MAX_RAPIER_FLOOR);
    let row = rapier_row(&model);
    assert_eq!(row.tolerance, MAX_RAPIER_FLOOR);
    let e = row.errors.unwrap();
    // The guide quotes about 3e-6 (M) and 3e-5 (q̈) at crosscheck's 200 states;
    // these 20 states see no more than those, to within a factor of three.
    assert!(e.mass < 1e-5 && e.forward_dynamics < 1e-4, "{e:?}");
}
