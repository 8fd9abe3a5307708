//! The analytic derivatives of [`crate::dynamics::derivatives`] against
//! central differences of the same model's RNEA and ABA (the trait's
//! defaults, reached through a wrapper that hides the analytic overrides),
//! and M⁻¹ against M, on every shipped arm and random chains of 3 to 48
//! joints with prismatic and skew axes.

use nalgebra::DMatrix;

use crate::ArmModel;
use crate::dynamics::kernel_tests::{SIZES, max_abs, random_chain, random_vector, shipped_arms};
use crate::dynamics::recursive::Recursive;
use crate::dynamics::{Differenced, Dynamics};
use crate::rng::SplitMix64;

/// Relative difference of two matrices, to the larger's largest entry.
fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    max_abs(&(a - b)) / max_abs(a).max(max_abs(b)).max(f64::MIN_POSITIVE)
}

/// Analytic against differenced at `states` random states of `arm`; the
/// worst relative differences of the RNEA and ABA derivatives.
fn compare(arm: &ArmModel, seed: u64, states: usize) -> (f64, f64) {
    let n = arm.dof();
    let mut analytic = Recursive::new(arm);
    let mut differenced = Differenced(Recursive::new(arm));
    let mut rng = SplitMix64::new(seed);
    let zero = || DMatrix::zeros(n, n);
    let (mut a_dq, mut a_dqd, mut d_dq, mut d_dqd) = (zero(), zero(), zero(), zero());
    let (mut a_minv, mut d_minv, mut m) = (zero(), zero(), zero());
    let (mut rnea_worst, mut aba_worst): (f64, f64) = (0.0, 0.0);
    for _ in 0..states {
        let q = random_vector(&mut rng, n, -3.0, 3.0);
        let qd = random_vector(&mut rng, n, -2.0, 2.0);
        let qdd = random_vector(&mut rng, n, -5.0, 5.0);
        analytic
            .rnea_derivatives(&q, &qd, &qdd, &mut a_dq, &mut a_dqd)
            .expect("analytic RNEA derivatives");
        differenced
            .rnea_derivatives(&q, &qd, &qdd, &mut d_dq, &mut d_dqd)
            .expect("differenced RNEA derivatives");
        rnea_worst = rnea_worst
            .max(relative(&a_dq, &d_dq))
            .max(relative(&a_dqd, &d_dqd));
        let tau = random_vector(&mut rng, n, -5.0, 5.0);
        analytic
            .aba_derivatives(&q, &qd, &tau, &mut a_dq, &mut a_dqd, &mut a_minv)
            .expect("analytic ABA derivatives");
        differenced
            .aba_derivatives(&q, &qd, &tau, &mut d_dq, &mut d_dqd, &mut d_minv)
            .expect("differenced ABA derivatives");
        // Differences of q̈ = M⁻¹(τ − b − G) carry ABA's rounding, about
        // κ(M) ε along M's softest directions, divided by h: up to 1e-6 of
        // ∂q̈ on the Puma (κ ≈ 1e5). Multiplied by M, that error is back to
        // ε^(2/3) of ∂τ's scale, like the RNEA differences, and an error in
        // the analytic ∂q̈ still shows, as M is invertible.
        analytic.mass_matrix(&q, &mut m).expect("M");
        aba_worst = aba_worst
            .max(relative(&(&m * &a_dq), &(&m * &d_dq)))
            .max(relative(&(&m * &a_dqd), &(&m * &d_dqd)));
        // M⁻¹ in O(n²) against the Cholesky inverse of CRBA's M, and
        // M M⁻¹ = 1: both are off by the rounding of an inverse, about
        // c κ(M) n ε (κ from M's eigenvalues, up to 1e6 at 48 joints; c a
        // small constant of the error analysis, 10 here; measured up to 2).
        let eigenvalues = m.clone().symmetric_eigenvalues();
        let bound = 10.0 * eigenvalues.max() / eigenvalues.min() * n as f64 * f64::EPSILON;
        let identity = DMatrix::<f64>::identity(n, n);
        let (against_cholesky, residual) = (
            relative(&a_minv, &d_minv),
            relative(&(&m * &a_minv), &identity),
        );
        assert!(
            against_cholesky <= bound && residual <= bound,
            "{}: M⁻¹ off by {against_cholesky:.2e} from Cholesky's, M M⁻¹ − 1 by {residual:.2e} (bound {bound:.2e})",
            arm.name()
        );
    }
    (rnea_worst, aba_worst)
}

// Central differences with h = ∛ε·max(1, |x|) carry truncation and rounding
// errors of about ε^(2/3) ≈ 4e-11 of the terms' scale, times the size of the
// third derivatives relative to the first (the lever arms, O(1) m here), so
// 1e-7 relative leaves three orders of margin; a term missing from the
// analytic form (e.g. the γ or the Bᶜ part, each O(1) of the entries it
// enters) would be off by far more.
const DIFFERENCE_TOLERANCE: f64 = 1e-7;

#[test]
fn derivatives_equal_central_differences_on_every_shipped_arm() {
    for arm in shipped_arms() {
        let (rnea, aba) = compare(&arm, 28, 10);
        eprintln!(
            "{} ({} joints): RNEA derivatives {rnea:.1e}, ABA {aba:.1e}",
            arm.name(),
            arm.dof()
        );
        assert!(rnea <= DIFFERENCE_TOLERANCE && aba <= DIFFERENCE_TOLERANCE);
    }
}

#[test]
fn derivatives_equal_central_differences_on_chains_of_3_to_48_joints() {
    for n in SIZES {
        let arm = random_chain(n, 2800 + n as u64);
        let (rnea, aba) = compare(&arm, n as u64, 4);
        eprintln!("chain of {n}: RNEA derivatives {rnea:.1e}, ABA {aba:.1e}");
        assert!(rnea <= DIFFERENCE_TOLERANCE && aba <= DIFFERENCE_TOLERANCE);
    }
}
