//! The integrators on problems with known solutions: observed orders, the
//! reference integrator's accuracy, and energy behaviour on an oscillator.

use armcheck::sim::integrator::{Integrator, SecondOrderSystem, Workspace};
use nalgebra::DVector;

/// q̈ = −ω² q − 2ζω q̇, one coordinate.
struct Oscillator {
    omega: f64,
    zeta: f64,
}

impl SecondOrderSystem for Oscillator {
    type Error = ();
    fn acceleration(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), ()> {
        qdd[0] = -self.omega * self.omega * q[0] - 2.0 * self.zeta * self.omega * qd[0];
        Ok(())
    }
}

impl Oscillator {
    /// Exact (q, q̇) at time t from q(0) = 1, q̇(0) = 0 (underdamped).
    fn exact(&self, t: f64) -> (f64, f64) {
        let wd = self.omega * (1.0 - self.zeta * self.zeta).sqrt();
        let s = self.zeta * self.omega;
        let decay = (-s * t).exp();
        let q = decay * ((wd * t).cos() + s / wd * (wd * t).sin());
        let qd = -decay * (self.omega * self.omega / wd) * (wd * t).sin();
        (q, qd)
    }
}

/// Integrates from (1, 0) for `steps` steps of `h`; calls `visit` after each.
fn integrate(
    integrator: Integrator,
    system: &mut Oscillator,
    h: f64,
    steps: usize,
    mut visit: impl FnMut(usize, f64, f64),
) -> (f64, f64) {
    let mut q = DVector::from_element(1, 1.0);
    let mut qd = DVector::zeros(1);
    let mut ws = Workspace::new(1);
    for k in 0..steps {
        integrator
            .step(system, &mut q, &mut qd, h, &mut ws)
            .unwrap();
        visit(k + 1, q[0], qd[0]);
    }
    (q[0], qd[0])
}

/// Max over the run of |q − q_exact| + |q̇ − q̇_exact|/ω.
fn global_error(integrator: Integrator, system: &mut Oscillator, h: f64, t_end: f64) -> f64 {
    let steps = (t_end / h).round() as usize;
    let (omega, exact) = (system.omega, Oscillator { ..*system });
    let mut worst = 0.0f64;
    integrate(integrator, system, h, steps, |k, q, qd| {
        let (qe, qde) = exact.exact(k as f64 * h);
        worst = worst.max((q - qe).abs() + (qd - qde).abs() / omega);
    });
    worst
}

/// Least-squares slope of log e against log h.
fn slope(h: &[f64], e: &[f64]) -> f64 {
    let x: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let y: Vec<f64> = e.iter().map(|v| v.ln()).collect();
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

const STEPS: [f64; 4] = [0.08, 0.04, 0.02, 0.01];

fn observed_order(integrator: Integrator, zeta: f64) -> f64 {
    let errors: Vec<f64> = STEPS
        .iter()
        .map(|&h| {
            let mut sys = Oscillator { omega: 2.0, zeta };
            global_error(integrator, &mut sys, h, 10.0)
        })
        .collect();
    let order = slope(&STEPS, &errors);
    println!("{integrator:?}, zeta {zeta}: errors {errors:?}, observed order {order:.4}");
    order
}

// Orders: with ωh ≤ 0.16 the next term of the error expansion is at most
// ωh ≈ 16 % of the leading one at the largest step, which tilts a fitted
// slope by well under 0.1; ±0.15 accepts that and rejects the neighbouring
// integer orders.
const ORDER_TOL: f64 = 0.15;

#[test]
fn rk4_is_fourth_order() {
    for zeta in [0.0, 0.1] {
        let order = observed_order(Integrator::Rk4, zeta);
        assert!((order - 4.0).abs() < ORDER_TOL, "order {order}");
    }
}

#[test]
fn semi_implicit_euler_is_first_order() {
    for zeta in [0.0, 0.1] {
        let order = observed_order(Integrator::SemiImplicitEuler, zeta);
        assert!((order - 1.0).abs() < ORDER_TOL, "order {order}");
    }
}

#[test]
fn dormand_prince_meets_its_tolerance() {
    // Over 10 s (3 periods) the local errors, each below tol, add up to a
    // global error of a few tol per unit time at most; 50·tol allows for that
    // and for the error estimate being that of the 4th-order solution.
    let mut previous = f64::INFINITY;
    for tol in [1e-6, 1e-8, 1e-10] {
        let dp = Integrator::DormandPrince {
            rtol: tol,
            atol: tol,
        };
        for zeta in [0.0, 0.1] {
            let mut sys = Oscillator { omega: 2.0, zeta };
            // One long step per 0.5 s: the error control picks the substeps.
            let e = global_error(dp, &mut sys, 0.5, 10.0);
            println!("Dormand–Prince tol {tol:e}, zeta {zeta}: global error {e:.3e}");
            assert!(e < 50.0 * tol, "tol {tol}: error {e}");
            if zeta == 0.0 {
                // Error ∝ tol: two decades of tolerance buy at least one of error.
                assert!(
                    e < previous / 10.0,
                    "tol {tol}: error {e}, before {previous}"
                );
                previous = e;
            }
        }
    }
}

#[test]
fn semi_implicit_euler_conserves_its_modified_energy() {
    // Symplectic Euler on q̈ = −ω²q conserves H̃ = q̇² + ω²q² − hω² q q̇
    // exactly (the step map has determinant 1 and leaves H̃ invariant), so the
    // true energy does not drift: it oscillates within hω·E of its start.
    let (omega, h, steps) = (2.0, 0.01, 100_000);
    let mut sys = Oscillator { omega, zeta: 0.0 };
    let modified = |q: f64, qd: f64| qd * qd + omega * omega * q * q - h * omega * omega * q * qd;
    let (h0, e0) = (modified(1.0, 0.0), omega * omega);
    let (mut worst_modified, mut worst_energy) = (0.0f64, 0.0f64);
    integrate(
        Integrator::SemiImplicitEuler,
        &mut sys,
        h,
        steps,
        |_, q, qd| {
            worst_modified = worst_modified.max((modified(q, qd) - h0).abs() / h0);
            worst_energy = worst_energy.max((qd * qd + omega * omega * q * q - e0).abs() / e0);
        },
    );
    println!(
        "symplectic Euler over {steps} steps: modified energy {worst_modified:.3e}, energy {worst_energy:.3e}"
    );
    // Rounding only: ~1e-16 per step, growing at most like a random walk (√1e5 · 1e-16 ≈ 3e-14) or linearly (1e-11).
    assert!(worst_modified < 1e-11);
    assert!(worst_energy <= h * omega * 1.01);
}

#[test]
fn rk4_energy_loss_is_its_known_amplification() {
    // RK4 on q̈ = −ω²q multiplies the energy by exactly
    // |R(iz)|² = 1 − z⁶/72 + z⁸/576 per step (z = ωh), so after N steps
    // E/E0 = |R(iz)|^(2N): a steady loss, no random drift.
    let (omega, h, steps) = (2.0f64, 0.05f64, 100_000);
    let mut sys = Oscillator { omega, zeta: 0.0 };
    let (q, qd) = integrate(Integrator::Rk4, &mut sys, h, steps, |_, _, _| {});
    let ratio = (qd * qd + omega * omega * q * q) / (omega * omega);
    let z = omega * h;
    let predicted = (1.0 - z.powi(6) / 72.0 + z.powi(8) / 576.0).powi(steps as i32);
    println!("RK4 energy ratio after {steps} steps: {ratio:.12}, predicted {predicted:.12}");
    // The loss is ≈ 1.4e-3; what separates ratio and prediction is rounding,
    // ~1e-16 per step, at most 1e-11 over 1e5 steps. 1e-10 allows for that.
    assert!((1.0 - predicted) > 1e-3);
    assert!((ratio - predicted).abs() < 1e-10);
}
