//! The cross-check's derivatives row: a model whose values agree but whose
//! derivatives do not is caught, whether it claims analytic derivatives or
//! differences its own; the floor of central differences holds every
//! shipped arm's models, and is not allowed past its cap.

use armcheck::crosscheck::{
    MAX_RAPIER_FLOOR, ModelAgreement, TermOptions, compare_terms, derivative_floor,
    derivative_states,
};
use armcheck::dynamics::recursive::Recursive;
use armcheck::dynamics::{Differenced, Dynamics, DynamicsError};
use armcheck::registry::ModelBuilder;
use armcheck::{ArmModel, LoadOptions, models};
use nalgebra::{DMatrix, DVector};

fn shipped(name: &str) -> ArmModel {
    ArmModel::from_urdf_file(
        format!("{}/urdf/{name}", env!("CARGO_MANIFEST_DIR")),
        &LoadOptions::default(),
    )
    .unwrap()
}

/// The planted error: ∂τ/∂q's entry (0, n−1) moved by this fraction of the
/// matrix's largest entry at each state, so that the relative error over
/// the states is this fraction (the reference's scale is the largest entry
/// over the same states).
const PLANTED: f64 = 1e-6;

/// `recursive` in every value and in ABA's derivatives; RNEA's ∂τ/∂q carries
/// the planted error. With `DIFFERENCED` it says its derivatives are central
/// differences (and its ABA derivatives are the trait's differences), and
/// the planted error is 100 times larger. It holds `recursive` through
/// [`Differenced`], whose derivatives are the trait's differences.
struct Skewed<const DIFFERENCED: bool>(Differenced<Recursive>);

impl<const DIFFERENCED: bool> Dynamics for Skewed<DIFFERENCED> {
    fn name(&self) -> &'static str {
        if DIFFERENCED {
            "skewed-differenced"
        } else {
            "skewed"
        }
    }
    fn dof(&self) -> usize {
        self.0.dof()
    }
    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.mass_matrix_unchecked(q, m)
    }
    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.bias_unchecked(q, qd, b)
    }
    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.gravity_unchecked(q, g)
    }
    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.inverse_dynamics_unchecked(q, qd, qdd, tau)
    }
    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.forward_dynamics_unchecked(q, qd, tau, qdd)
    }
    fn rnea_derivatives_unchecked(
        &mut self,
        state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        dtau_dq: &mut DMatrix<f64>,
        dtau_dqd: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.0
            .0
            .rnea_derivatives_unchecked(state, dtau_dq, dtau_dqd)?;
        let n = dtau_dq.ncols();
        let planted = if DIFFERENCED {
            100.0 * PLANTED
        } else {
            PLANTED
        };
        dtau_dq[(0, n - 1)] += planted * dtau_dq.amax();
        Ok(())
    }
    fn aba_derivatives_unchecked(
        &mut self,
        state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        outputs: (&mut DMatrix<f64>, &mut DMatrix<f64>, &mut DMatrix<f64>),
    ) -> Result<(), DynamicsError> {
        if DIFFERENCED {
            // The trait's default: central differences of forward dynamics.
            self.0.aba_derivatives_unchecked(state, outputs)
        } else {
            self.0.0.aba_derivatives_unchecked(state, outputs)
        }
    }
    fn derivatives_by_differences(&self) -> bool {
        DIFFERENCED
    }
}

const SKEWED: ModelBuilder = ModelBuilder::new("skewed", |arm| {
    Ok(Box::new(Skewed::<false>(Differenced(Recursive::new(arm)))))
});
const SKEWED_DIFFERENCED: ModelBuilder = ModelBuilder::new("skewed-differenced", |arm| {
    Ok(Box::new(Skewed::<true>(Differenced(Recursive::new(arm)))))
});

fn row(arm: &ArmModel, builder: ModelBuilder, states: usize) -> ModelAgreement {
    let options = TermOptions {
        states,
        ..TermOptions::default()
    };
    compare_terms(arm, &[builder], &options).unwrap().remove(0)
}

#[test]
fn a_model_whose_values_agree_but_whose_derivatives_do_not_is_caught() {
    let arm = shipped("ur5.urdf");
    let row = row(&arm, SKEWED, 200);
    let e = row.errors.unwrap();
    // Every value is recursive's own, bit for bit.
    for v in [
        e.mass,
        e.bias,
        e.gravity,
        e.inverse_dynamics,
        e.forward_dynamics,
    ] {
        assert_eq!(v, 0.0);
    }
    let d = row.derivative_errors.unwrap();
    // The planted fraction, up to the rounding of x + δ − x (ε·|x| ≤ ε of
    // the scale, 2.2e-10 of δ = 1e-6 of it).
    assert!((d.dtau_dq - PLANTED).abs() < 1e-9 * PLANTED, "{d:?}");
    assert_eq!(
        (d.dtau_dqd, d.dqdd_dq, d.dqdd_dqd, d.minv),
        (0.0, 0.0, 0.0, 0.0)
    );
    assert_eq!(e.derivatives, Some(d.dtau_dq));
    // Analytic against analytic: the terms' tolerance (1e-9), no floor.
    assert_eq!(row.derivatives_by, Some("analytic"));
    assert_eq!(row.derivative_tolerance, 1e-9);
    assert!(row.derivatives_judged);
    assert_eq!(row.agrees, Some(false));
    // UR5's 6 joints at 200 states: 5·200/(8·6) → 21 wanted, stride 10, 20 states.
    assert_eq!(row.derivative_states, 20);
    assert_eq!(derivative_states(200, 6), 20);
}

#[test]
fn a_differenced_model_with_a_planted_derivative_error_is_caught_above_its_floor() {
    // The same error, 100 times larger, in a model whose derivatives are central
    // differences: its floor (η·S_f/∛ε from its values' noise, at most the
    // reference's own nε here, plus the truncation (4/3)h²·S_f) stays far
    // below 1e-4, so the error is still caught; without the plant, the
    // differences alone agree (next test).
    let arm = shipped("ur5.urdf");
    let row = row(&arm, SKEWED_DIFFERENCED, 200);
    let d = row.derivative_errors.unwrap();
    assert_eq!(row.derivatives_by, Some("central differences"));
    assert!(
        row.derivative_tolerance < 1e-5,
        "{}",
        row.derivative_tolerance
    );
    assert!(
        (d.dtau_dq - 100.0 * PLANTED).abs() < 1e-9 * PLANTED,
        "{d:?}"
    );
    // Its ABA derivatives are differences of recursive's own ABA: within the floor.
    assert!(
        d.dqdd_dq.max(d.dqdd_dqd) <= row.derivative_tolerance,
        "{d:?}"
    );
    assert_eq!(
        row.agrees,
        Some(false),
        "a 1e-4 error against a floor of {:e}",
        row.derivative_tolerance
    );
}

#[test]
fn every_shipped_arms_models_agree_on_their_derivatives_within_the_floor() {
    // Lagrange–Euler, the closed form and Rapier difference their own values
    // centrally; the floor derived in `derivative_floor` bounds their errors
    // (measured 1e-11 to 5e-7, the floors 1e-9 to 4e-4) on every arm except
    // Rapier's on the paper's ideal rods, whose values' noise (2.9e-5 of q̈)
    // over a step of 6e-6 puts the floor far above the cap: not judged.
    for name in [
        "ur5.urdf",
        "puma560.urdf",
        "planar_2link.urdf",
        "test_rotated_inertials.urdf",
        "spherical_arm.urdf",
    ] {
        let arm = shipped(name);
        let options = TermOptions {
            states: 100,
            ..TermOptions::default()
        };
        for row in compare_terms(&arm, models::ALL, &options).unwrap() {
            if !row.available || row.reason.is_some() {
                continue;
            }
            let e = row.errors.unwrap().derivatives.unwrap();
            assert_eq!(row.agrees, Some(true), "{name} {}: {e:e}", row.model);
            assert_eq!(row.derivatives_by, Some("central differences"));
            if name == "spherical_arm.urdf" && row.model == "rapier" {
                assert!(!row.derivatives_judged);
                assert_eq!(row.derivative_tolerance, MAX_RAPIER_FLOOR);
            } else {
                assert!(row.derivatives_judged, "{name} {}", row.model);
                assert!(e <= row.derivative_tolerance, "{name} {}: {e:e}", row.model);
            }
        }
    }
}

#[test]
fn the_floor_is_truncation_plus_rounding() {
    let h = f64::EPSILON.cbrt();
    // No noise and no third derivative: no floor.
    assert_eq!(derivative_floor((2.0, 0.0), 1.0, None), 0.0);
    // Rounding alone: η S_f / (∛ε S_d).
    let r = derivative_floor((2.0, 1e-12), 4.0, None);
    assert!((r - 1e-12 * 2.0 / (h * 4.0)).abs() < 1e-15 * r);
    // Truncation alone, at a step of π∛ε: (4/3)(π∛ε)² S_f / S_d = 4.8e-10 for S_f = S_d.
    let t = derivative_floor((1.0, 0.0), 1.0, Some(std::f64::consts::PI * h));
    assert_eq!(format!("{t:.1e}"), "4.8e-10");
}
