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

#[test]
fn rodas4_is_fourth_order() {
    for zeta in [0.0, 0.1] {
        let order = observed_order(Integrator::Rodas4, zeta);
        assert!((order - 4.0).abs() < ORDER_TOL, "order {order}");
    }
}

/// A stiff linear system with a known solution: a slow oscillator (ω = 2)
/// and, on a second coordinate coupled to it, a damping pole λ = −d that
/// follows the oscillator's velocity, q̈₂ = −d (q̇₂ − q̇₁) − q₂ + q₁. With
/// q₂ = q₁ + e the error obeys ë = −d ė − e − q̈₁, which at large d
/// relaxes at rate d onto the slow manifold. Its Jacobian is given exactly,
/// so [`SecondOrderSystem::jacobian`]'s default is not involved.
struct StiffPair {
    omega: f64,
    d: f64,
}

impl SecondOrderSystem for StiffPair {
    type Error = ();
    fn acceleration(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), ()> {
        qdd[0] = -self.omega * self.omega * q[0];
        qdd[1] = -self.d * (qd[1] - qd[0]) - (q[1] - q[0]);
        Ok(())
    }

    fn jacobian(
        &mut self,
        _q: &DVector<f64>,
        _qd: &DVector<f64>,
        dq: &mut nalgebra::DMatrix<f64>,
        dqd: &mut nalgebra::DMatrix<f64>,
    ) -> Result<(), ()> {
        dq.copy_from_slice(&[-self.omega * self.omega, 1.0, 0.0, -1.0]);
        dqd.copy_from_slice(&[0.0, self.d, 0.0, -self.d]);
        Ok(())
    }
}

impl StiffPair {
    /// The exact (q₁, q₂, q̇₁, q̇₂) at t from q = (1, 1), q̇ = (0, 0):
    /// q₁ = cos ωt, and e = q₂ − q₁ solves ë + d ė + e = ω² cos ωt, a
    /// particular solution A cos ωt + B sin ωt plus C₁e^{r₁t} + C₂e^{r₂t}
    /// with r₁r₂ = 1, r₁ + r₂ = −d (r₂ ≈ −d the stiff root, r₁ ≈ −1/d).
    fn exact(&self, t: f64) -> [f64; 4] {
        let (w, d) = (self.omega, self.d);
        let den = (1.0 - w * w).powi(2) + (d * w).powi(2);
        let (a, b) = (w * w * (1.0 - w * w) / den, d * w.powi(3) / den);
        let r2 = (-d - (d * d - 4.0).sqrt()) / 2.0;
        let r1 = 1.0 / r2;
        let c1 = (r2 * a - b * w) / (r1 - r2);
        let c2 = -a - c1;
        let (s, c) = (w * t).sin_cos();
        let e = a * c + b * s + c1 * (r1 * t).exp() + c2 * (r2 * t).exp();
        let ed = -a * w * s + b * w * c + c1 * r1 * (r1 * t).exp() + c2 * r2 * (r2 * t).exp();
        [c, c + e, -w * s, -w * s + ed]
    }

    /// |x − x_exact|∞ (q̇ scaled by 1/ω) at `t_end` and the largest over
    /// the run, from q = (1, 1), q̇ = 0.
    fn errors(&mut self, integrator: Integrator, h: f64, t_end: f64) -> (f64, f64) {
        let steps = (t_end / h).round() as usize;
        let (mut q, mut qd) = (DVector::from_element(2, 1.0), DVector::zeros(2));
        let mut ws = Workspace::new(2);
        let (mut last, mut worst) = (0.0, 0.0f64);
        for k in 1..=steps {
            integrator.step(self, &mut q, &mut qd, h, &mut ws).unwrap();
            let x = self.exact(k as f64 * h);
            let w = self.omega;
            let gap = [
                q[0] - x[0],
                q[1] - x[1],
                (qd[0] - x[2]) / w,
                (qd[1] - x[3]) / w,
            ];
            last = gap.iter().fold(0.0, |m: f64, g| m.max(g.abs()));
            worst = worst.max(last);
        }
        (last, worst)
    }
}

#[test]
fn rodas4_keeps_its_order_over_a_stiff_pole_rk4_cannot_step() {
    // d = 2.5e5 /s, TIAGo's wrist pole; h·d from 5e3 to 625 at the four
    // steps (ωh 0.08 to 0.01), where RK4 is stable only to h·d = 2.79.
    let mut sys = StiffPair {
        omega: 2.0,
        d: 2.5e5,
    };
    let h: Vec<f64> = STEPS.iter().map(|h| h / 2.0).collect();
    let (last, worst): (Vec<f64>, Vec<f64>) = h
        .iter()
        .map(|&h| sys.errors(Integrator::Rodas4, h, 5.0))
        .unzip();
    let order = slope(&h, &last);
    println!("RODAS4 over d = 2.5e5: errors at 5 s {last:?} (order {order:.4}), largest {worst:?}");
    // The stiff mode's own start (q̇₂ − q̇₁ = 0 where the slow manifold has
    // about ω/d·ω) is damped by R(−hd) ≈ 1/(hd) a step (L-stable: R(∞) =
    // 0), so after the first steps only the slow oscillator's error is
    // left, and at the end the order is its 4.
    assert!((order - 4.0).abs() < ORDER_TOL, "order {order}");
    // Over the run the largest error is the oscillator's at the largest h
    // (2.8e-7) or, at the smaller ones, the first steps' residue of that
    // start, R(−hd)·ω/d (scaled), which grows as h·d falls: 2.8e-8 at
    // h·d = 1250, 5.6e-8 at 625. 1e-6 bounds both with room, and fails a
    // scheme that lets the stiff mode ring (|R(∞)| = 1, the trapezoidal
    // rule's): the start's ω/d = 8e-6 would stay.
    assert!(worst.iter().all(|e| *e < 1e-6), "{worst:?}");
    // RK4 at the smallest of these steps, h·d = 625, blows up.
    let mut q = DVector::from_element(2, 1.0);
    let mut qd = DVector::from_column_slice(&[0.0, 1e-6]);
    let mut ws = Workspace::new(2);
    for _ in 0..20 {
        Integrator::Rk4
            .step(&mut sys, &mut q, &mut qd, h[3], &mut ws)
            .unwrap();
    }
    // (NaN, where it overflowed, counts as unbounded too.)
    assert!(
        qd[1].abs() >= 1e3 || qd[1].is_nan(),
        "RK4 stayed bounded: {}",
        qd[1]
    );
}

#[test]
fn rodas4_damps_a_stiff_mode_at_any_step() {
    // One stiff coordinate alone, q̈ = −d q̇ from q̇ = 1: the exact q̇ is
    // e^{−d t}, gone after one step at h·d ≥ 1e2. L-stability: the step's
    // amplification R(h·λ) → 0 as h·λ → −∞, so |q̇| after one step is at most
    // |R(hλ)| ≤ (a few)/(h·d), and it keeps falling step after step.
    struct Damper(f64);
    impl SecondOrderSystem for Damper {
        type Error = ();
        fn acceleration(
            &mut self,
            _q: &DVector<f64>,
            qd: &DVector<f64>,
            qdd: &mut DVector<f64>,
        ) -> Result<(), ()> {
            qdd[0] = -self.0 * qd[0];
            Ok(())
        }
    }
    for hd in [1e2, 1e4, 1e6, 1e9] {
        let d = 2.5e5;
        let h = hd / d;
        let (mut q, mut qd) = (DVector::zeros(1), DVector::from_element(1, 1.0));
        let mut ws = Workspace::new(1);
        // The Jacobian here is the default's central differences.
        let mut previous = 1.0f64;
        for _ in 0..5 {
            Integrator::Rodas4
                .step(&mut Damper(d), &mut q, &mut qd, h, &mut ws)
                .unwrap();
            assert!(qd[0].abs() <= previous, "h·d {hd}: q̇ {}", qd[0]);
            previous = qd[0].abs();
        }
        // The exact q moves by 1/d in all: the scheme's q stays within 1 % of it.
        println!("h·d {hd:e}: q̇ {previous:.3e}, q·d {:.6}", q[0] * d);
        assert!(previous < 10.0 / hd, "h·d {hd}: q̇ {previous}");
        assert!((q[0] * d - 1.0).abs() < 1e-2, "h·d {hd}: q·d {}", q[0] * d);
    }
}
