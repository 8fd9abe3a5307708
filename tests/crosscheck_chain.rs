//! The cross-check's convergence study on a long chain, and a modelling
//! error planted in the plant under test: the move, its weights and its
//! steps come from the arm (src/crosscheck/convergence.rs), not from
//! per-arm settings.

use armcheck::crosscheck::convergence::{
    ConvergenceMove, DT_OMEGA, GRAVITY_MARGIN, OMEGA_MIN, TIME_CONSTANTS,
};
use armcheck::crosscheck::{TermOptions, compare_plant_of, compare_trajectories};
use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::scenario::PlantKind;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector};

fn shipped(name: &str) -> ArmModel {
    let path = format!("{}/urdf/{name}", env!("CARGO_MANIFEST_DIR"));
    ArmModel::from_urdf_file(path, &LoadOptions::default()).unwrap()
}

/// √ρ(−M⁻¹ ∂G/∂q) at `q`, with ∂G/∂q by central differences of G: an
/// estimate of the gravity rate independent of the analytic gravity
/// Jacobian that the study linearises with.
fn gravity_rate_by_differences(arm: &ArmModel, q: &DVector<f64>) -> f64 {
    let n = arm.dof();
    let mut r = Recursive::new(arm);
    let mut m = DMatrix::zeros(n, n);
    r.mass_matrix(q, &mut m).unwrap();
    let h = 1e-6;
    let mut dg = DMatrix::zeros(n, n);
    let (mut gp, mut gm) = (DVector::zeros(n), DVector::zeros(n));
    for j in 0..n {
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[j] += h;
        qm[j] -= h;
        r.gravity(&qp, &mut gp).unwrap();
        r.gravity(&qm, &mut gm).unwrap();
        dg.set_column(j, &((&gp - &gm) / (2.0 * h)));
    }
    let stiffness = -m.cholesky().unwrap().inverse() * dg;
    stiffness
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
        .sqrt()
}

#[test]
fn the_48_joint_chains_cross_check_converges_at_first_order() {
    let arm = shipped("chain48.urdf");
    assert_eq!(arm.dof(), 48);
    let study = ConvergenceMove::new(&arm).unwrap();
    // The gravity rate against central differences of G: their truncation
    // (h² = 1e-12) and rounding (ε/h ≈ 2e-10) errors, relative, are far
    // below 1e-6; a wrong block or sign of ∂G/∂q would be off by O(1).
    let by_differences = gravity_rate_by_differences(&arm, &study.setup.goal);
    assert!(
        (study.gravity_rate - by_differences).abs() <= 1e-6 * by_differences,
        "{} vs {by_differences}",
        study.gravity_rate
    );
    // This chain's gravity is fast (75.6 /s), so the bandwidth follows it.
    assert!(by_differences > 70.0 && by_differences < 80.0);
    assert_eq!(study.omega, GRAVITY_MARGIN * study.gravity_rate);
    assert!(study.omega > OMEGA_MIN);
    // The poles are bounded by the bandwidth (the diagonal weights of before
    // put them at 1e4 /s): so the largest step is DT_OMEGA/ω, exactly, and
    // the run is TIME_CONSTANTS/DT_OMEGA = 250 of them.
    assert!(
        study.fastest_pole < 2.0 * study.omega,
        "{}",
        study.fastest_pole
    );
    assert_eq!(study.dt[0], DT_OMEGA / study.omega);
    assert_eq!(study.setup.duration, TIME_CONSTANTS / study.omega);
    assert_eq!((study.setup.duration / study.dt[0]).round(), 250.0);
    assert_eq!(study.dt[3], study.dt[0] / 8.0);
    // The start is 0.6 rad / 48 = 0.0125 rad below the goal on every joint.
    for (s, g) in study.setup.start.iter().zip(study.setup.goal.iter()) {
        assert!((g - s - 0.0125).abs() < 1e-15, "{s} {g}");
    }

    let agreement = compare_trajectories(&arm).unwrap();
    assert_eq!(agreement.dt, study.dt);
    println!(
        "chain48: ω {:.2} rad/s, fastest pole {:.3e} /s, dt {:?}, gaps {:?}, order {:.4}",
        agreement.omega,
        agreement.fastest_pole,
        agreement.dt,
        agreement.max_joint_error,
        agreement.observed_order
    );
    // Rapier's step is first order: the slope over a factor 8 in dt is 1
    // within 0.2, as for every other arm (measured 1.031).
    assert!(
        (0.8..=1.2).contains(&agreement.observed_order),
        "order {}",
        agreement.observed_order
    );
    assert!(agreement.converges);
    // Each halving of dt roughly halves the gap (ratios 2.08, 2.04, 2.02
    // measured); 1.7–2.3 is first order with room for the second-order term.
    for pair in agreement.max_joint_error.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((1.7..=2.3).contains(&ratio), "ratio {ratio}");
    }

    // Every link 5 % heavier in the Rapier plant: a gap that does not shrink
    // with dt (measured 1.6e-3 → 2.7e-3 rad, order −0.24), caught. (One link
    // 5 % off is below this chain's first-order gap at these steps: the
    // loop at ω = 151 rad/s rejects it, measured orders 1.08 and 1.15.)
    let mut heavier = arm.edit();
    for k in 0..arm.bodies().len() {
        heavier = heavier.body(k, |body| body.inertial.mass *= 1.05);
    }
    let heavier = heavier.build().unwrap();
    let planted =
        compare_plant_of(&arm, &heavier, PlantKind::Rapier, &TermOptions::default()).unwrap();
    assert!(!planted.converges);
    assert!(
        planted.observed_order < 0.5,
        "order {}",
        planted.observed_order
    );
}

#[test]
fn a_mass_error_planted_in_the_plant_is_caught() {
    // The UR5 with its forearm 5 % heavier in the Rapier plant only: the
    // analytic plant and the LQR keep the true arm, so the plants now
    // differ by a gap that does not shrink with dt.
    let arm = shipped("ur5.urdf");
    let forearm = arm
        .bodies()
        .iter()
        .position(|b| b.name == "forearm_link")
        .unwrap();
    let heavier = arm
        .edit()
        .body(forearm, |b| b.inertial.mass *= 1.05)
        .build()
        .unwrap();
    let options = TermOptions::default();
    let honest = compare_plant_of(&arm, &arm, PlantKind::Rapier, &options).unwrap();
    let planted = compare_plant_of(&arm, &heavier, PlantKind::Rapier, &options).unwrap();
    println!(
        "honest gaps {:?} order {:.3}; planted gaps {:?} order {:.3}",
        honest.max_joint_error,
        honest.observed_order,
        planted.max_joint_error,
        planted.observed_order
    );
    assert!(honest.converges, "order {}", honest.observed_order);
    // A constant modelling gap flattens the slope towards 0 (measured 0.064):
    // far outside 1 ± 0.2. Over the factor 8 in dt the honest gap falls to
    // 1/8 (measured 0.122); the planted one stays (measured 0.85), so half is
    // a bound no first-order gap meets.
    assert!(!planted.converges);
    assert!(
        planted.observed_order < 0.5,
        "order {}",
        planted.observed_order
    );
    assert!(planted.max_joint_error[3] > 0.5 * planted.max_joint_error[0]);
    assert!(honest.max_joint_error[3] < 0.15 * honest.max_joint_error[0]);
}

#[test]
fn a_plant_arm_with_other_joints_is_refused() {
    let (ur5, planar) = (shipped("ur5.urdf"), shipped("planar_2link.urdf"));
    let err = compare_plant_of(&ur5, &planar, PlantKind::Rapier, &TermOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("the plant arm's joints"), "{err}");
    assert!(err.contains('2') && err.contains('6'), "{err}");
}
