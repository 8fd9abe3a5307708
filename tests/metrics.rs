//! Metrics on synthetic runs whose answers are known in closed form.

use armcheck::control::LqrWeights;
use armcheck::metrics::{MetricsError, evaluate};
use armcheck::sim::Trajectory;
use nalgebra::{DVector, dvector};

/// Sampling step of the synthetic runs (s).
const DT: f64 = 1e-3;

/// One joint following `q(t)` from 0 to `duration`, q̇ = `qd(t)`, τ = `tau(t)`.
fn run(
    duration: f64,
    q: impl Fn(f64) -> f64,
    qd: impl Fn(f64) -> f64,
    tau: impl Fn(f64) -> f64,
) -> Trajectory {
    let samples = (duration / DT).round() as usize + 1;
    let t: Vec<f64> = (0..samples).map(|k| k as f64 * DT).collect();
    Trajectory {
        q: t.iter().map(|&s| dvector![q(s)]).collect(),
        qd: t.iter().map(|&s| dvector![qd(s)]).collect(),
        tau: t.iter().map(|&s| dvector![tau(s)]).collect(),
        t,
    }
}

fn weights() -> LqrWeights {
    LqrWeights::diagonal(&[1.0, 1.0], &[1.0])
}

#[test]
fn first_order_step_settles_at_tau_ln50_and_rises_in_tau_ln9() {
    // q = start + step (1 − e^{−t/τ}), a step downward to test the direction.
    let (start, goal, tc) = (0.5, -1.5, 0.3);
    let step = goal - start;
    let traj = run(
        3.0,
        |t| start + step * (1.0 - (-t / tc).exp()),
        |t| step / tc * (-t / tc).exp(),
        |_| 0.0,
    );
    let m = evaluate(
        &traj,
        &dvector![start],
        &dvector![goal],
        &weights(),
        &dvector![0.0],
    )
    .unwrap();
    let j = &m.joints[0];
    // Settling is the first sample after the band entry at τ ln 50: within one step after it.
    let settle = j.settling_time_s.unwrap();
    let exact = tc * 50f64.ln();
    assert!(
        settle >= exact && settle <= exact + DT,
        "{settle} vs {exact}"
    );
    // Linear interpolation of a crossing errs by at most |q''| dt² / 8 / |q'|, i.e.
    // dt²/(8τ) ≈ 4e-7 s here; 1e-6 s covers it.
    let rise = j.rise_time_s.unwrap();
    assert!((rise - tc * 9f64.ln()).abs() < 1e-6, "{rise}");
    assert_eq!(j.overshoot_pct, Some(0.0));
    // e^{−10} of the step is left at t = 3 s = 10 τ.
    assert!((j.steady_state_error - step * -(-10f64).exp()).abs() < 1e-12);
    assert!((j.peak_velocity - step.abs() / tc).abs() < 1e-12);
}

#[test]
fn damped_oscillation_overshoots_by_the_textbook_amount() {
    let (zeta, wn): (f64, f64) = (0.3, 8.0);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let x = |t: f64| {
        1.0 - (-zeta * wn * t).exp()
            * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
    };
    let traj = run(
        4.0,
        x,
        |t| wn / (1.0 - zeta * zeta).sqrt() * (-zeta * wn * t).exp() * (wd * t).sin(),
        |_| 0.0,
    );
    let m = evaluate(
        &traj,
        &dvector![0.0],
        &dvector![1.0],
        &weights(),
        &dvector![0.0],
    )
    .unwrap();
    let expected = 100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
    // The sampled peak misses the true one by at most |q''| (dt/2)²/2 = wn² e^{..} dt²/8 < 1e-5 (in units
    // of the step), i.e. 1e-3 %.
    let overshoot = m.joints[0].overshoot_pct.unwrap();
    assert!(
        (overshoot - expected).abs() < 1e-3,
        "{overshoot} vs {expected}"
    );
    // The envelope bound: settled no earlier than the last time the envelope
    // e^{−ζωt}/√(1−ζ²) exceeds 2 % minus one oscillation half-period, and no later than it.
    let envelope_exit = -(0.02 * (1.0 - zeta * zeta).sqrt()).ln() / (zeta * wn);
    let settle = m.joints[0].settling_time_s.unwrap();
    assert!(
        settle <= envelope_exit + DT && settle >= envelope_exit - std::f64::consts::PI / wd,
        "{settle}"
    );
}

#[test]
fn never_settling_and_zero_steps_are_reported_as_none() {
    let traj = run(
        1.0,
        |t| 0.4 * (10.0 * t).sin(),
        |t| 4.0 * (10.0 * t).cos(),
        |_| 0.0,
    );
    let m = evaluate(
        &traj,
        &dvector![0.0],
        &dvector![1.0],
        &weights(),
        &dvector![0.0],
    )
    .unwrap();
    assert_eq!(m.joints[0].settling_time_s, None);
    assert_eq!(m.joints[0].rise_time_s, None);
    let still = evaluate(
        &traj,
        &dvector![1.0],
        &dvector![1.0],
        &weights(),
        &dvector![0.0],
    )
    .unwrap();
    assert_eq!(still.joints[0].overshoot_pct, None);
    assert_eq!(still.joints[0].settling_time_s, None);
}

#[test]
fn effort_and_cost_follow_the_zero_order_hold() {
    // τ_k = k dt held on [t_k, t_{k+1}): Σ (k dt)² dt over k < N for N intervals.
    let duration = 1.0;
    let traj = run(duration, |t| 1.0 - t, |_| -1.0, |t| t);
    let n = (duration / DT).round() as usize;
    let effort: f64 = (0..n).map(|k| (k as f64 * DT).powi(2) * DT).sum();
    let u_eq = 0.25;
    let w = LqrWeights::diagonal(&[3.0, 2.0], &[5.0]);
    let m = evaluate(&traj, &dvector![0.0], &dvector![1.0], &w, &dvector![u_eq]).unwrap();
    assert!((m.effort - effort).abs() < 1e-12, "{}", m.effort);
    // State part: 3 ∫ t² + 2 ∫ 1 = 1 + 2; the trapezoid errs by 3 dt²/6 = 5e-7 on t².
    let input: f64 = (0..n)
        .map(|k| 5.0 * (k as f64 * DT - u_eq).powi(2) * DT)
        .sum();
    assert!((m.cost_j - (3.0 + input)).abs() < 1e-6, "{}", m.cost_j);
    assert!((m.joints[0].peak_torque_nm - 1.0).abs() < 1e-12);
}

#[test]
fn malformed_inputs_are_refused() {
    let empty = Trajectory::default();
    let one = dvector![0.0];
    assert_eq!(
        evaluate(&empty, &one, &one, &weights(), &one),
        Err(MetricsError::Empty)
    );
    let traj = run(0.01, |t| t, |_| 1.0, |_| 0.0);
    let two = DVector::zeros(2);
    assert!(matches!(
        evaluate(&traj, &two, &two, &weights(), &one),
        Err(MetricsError::WrongLength(_))
    ));
    assert!(matches!(
        evaluate(
            &traj,
            &one,
            &one,
            &LqrWeights::diagonal(&[1.0], &[1.0]),
            &one
        ),
        Err(MetricsError::WrongLength(_))
    ));
}
