//! The paper's experiment: Table IV's move under its LQR (Q, R of eqs 42–43)
//! and the default PID, on the analytic and the Rapier plant.

use armcheck::audit::Verdict;
use armcheck::crosscheck::log_log_slope;
use armcheck::paper::experiment::{PaperExperiment, paper_experiment};
use armcheck::paper::tradeoff::{
    LQR_SCALE_RANGE, PID_OMEGA_RANGE, SWEEP_POINTS, TradeoffPoint, judge,
};
use armcheck::scenario::{MoveSetup, PlantKind, design_lqr, run_move};
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector};

fn paper_arm() -> ArmModel {
    ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &LoadOptions::default()).unwrap()
}

fn experiment() -> PaperExperiment {
    let base = MoveSetup::new(DVector::zeros(3), DVector::zeros(3));
    paper_experiment(&paper_arm(), &base).unwrap()
}

#[test]
fn gain_has_the_derived_structure() {
    let e = experiment();
    let k = DMatrix::from_fn(3, 6, |i, j| e.gain.k[i][j]);
    // Joint 1 decouples: M12 = M13 = 0 and gravity does not depend on θ1, so
    // its row is the LQR of the double integrator M11 θ̈1 = τ1 with
    // Q = diag(1e4, 800), R = 1: K = [√1e4, √(800 + 2·100·M11)].
    let m11 = e.gain.inertia_at_goal[0][0];
    assert!((k[(0, 0)] - 100.0).abs() <= 1e-9, "{}", k[(0, 0)]);
    assert!(
        (k[(0, 3)] - (800.0 + 200.0 * m11).sqrt()).abs() <= 1e-9,
        "{}",
        k[(0, 3)]
    );
    for (i, j) in [
        (0, 1),
        (0, 2),
        (0, 4),
        (0, 5),
        (1, 0),
        (2, 0),
        (1, 3),
        (2, 3),
    ] {
        // Cross terms between joint 1 and joints 2–3 vanish to rounding of a 6×6 CARE.
        assert!(k[(i, j)].abs() <= 1e-9, "K[{i}][{j}] = {}", k[(i, j)]);
    }
    // Joints 2–3 feel the gravity stiffness ∂G/∂q, so their position gains
    // are not exactly √Qp = 100, but close (the stiffness is small against 1e4).
    assert!((k[(1, 1)] - 100.0).abs() < 5.0 && (k[(2, 2)] - 100.0).abs() < 5.0);
    // recursive and closed-form give the same K (both linearisations are exact).
    assert!(
        e.gain.k_closed_form_difference <= 1e-9,
        "{}",
        e.gain.k_closed_form_difference
    );
    assert!(e.gain.care_relative_residual <= 1e-12);
}

#[test]
fn printed_gain_is_no_lqr_gain_of_this_arm() {
    let e = experiment();
    // (44)'s position block is exactly √Qp, as for any double integrator ...
    assert!(e.gain.printed_position_block_residual <= 1e-15);
    // ... but its velocity block needs an inertia thousands of times this
    // arm's (M22 ≈ 0.147 kg·m² at the goal against ≈ 550 implied) ...
    let ratio = e.gain.implied_inertia[1][1] / e.gain.inertia_at_goal[1][1];
    assert!(ratio > 1000.0, "{ratio}");
    // ... and no equilibrium of this arm comes close to it.
    assert!(
        e.gain.nearest_relative_difference > 0.5,
        "{}",
        e.gain.nearest_relative_difference
    );
}

#[test]
fn lqr_settles_without_overshoot_and_the_default_pid_overshoots() {
    let e = experiment();
    for run in &e.runs {
        for (j, m) in run.metrics.joints.iter().enumerate() {
            let overshoot = m.overshoot_pct.unwrap();
            match run.controller.as_str() {
                "lqr" => {
                    assert!(
                        m.settling_time_s.is_some(),
                        "{:?} lqr θ{}",
                        run.plant,
                        j + 1
                    );
                    // Real poles only (all six are on the negative real axis): no overshoot at all.
                    assert!(
                        overshoot < 1e-6,
                        "{:?} lqr θ{}: {overshoot} %",
                        run.plant,
                        j + 1
                    );
                }
                "pid" => assert!(
                    overshoot > 5.0,
                    "{:?} pid θ{}: {overshoot} %",
                    run.plant,
                    j + 1
                ),
                _ => {}
            }
        }
    }
}

#[test]
fn the_claims_come_out_as_measured() {
    let e = experiment();
    let verdicts: Vec<(String, Verdict)> = e
        .claims
        .iter()
        .map(|c| (c.what.clone(), c.verdict))
        .collect();
    // Ours: θ1 1.12 s (claimed 1.2), θ2 0.87 s (1.2), θ3 0.87 s (1.5).
    let expected = [
        Verdict::Holds,
        Verdict::Wrong,
        Verdict::Wrong,
        Verdict::Holds,
        Verdict::HoldsIf,
        Verdict::HoldsIf,
        Verdict::HoldsIf,
    ];
    assert_eq!(verdicts.len(), expected.len(), "{verdicts:?}");
    for ((what, got), want) in verdicts.iter().zip(expected) {
        assert_eq!(*got, want, "{what}");
    }
}

/// The analytic and Rapier closed loops under the paper's LQR converge to
/// each other at Rapier's first order. dt must stay below about 2/|λmax| =
/// 4e-4 s (fastest pole −5.1e3 /s) for both schemes to be stable.
#[test]
fn analytic_and_rapier_lqr_runs_agree_within_the_convergence_bound() {
    let model = paper_arm();
    let e = experiment();
    let mut setup = MoveSetup::new(
        DVector::from_vec(e.start.q.clone()),
        DVector::from_vec(e.goal.q.clone()),
    );
    setup.duration = 1.0;
    let mut design = design_lqr(&model, &setup).unwrap();
    let u_eq = design.linearization.u_eq.clone();
    let dts = [2e-4, 1e-4, 5e-5];
    let mut errors = Vec::new();
    for dt in dts {
        setup.dt = dt;
        let a = run_move(
            &model,
            &setup,
            PlantKind::Analytic,
            "lqr",
            &mut design.lqr,
            &u_eq,
        )
        .unwrap();
        let r = run_move(
            &model,
            &setup,
            PlantKind::Rapier,
            "lqr",
            &mut design.lqr,
            &u_eq,
        )
        .unwrap();
        let err = a
            .trajectory
            .q
            .iter()
            .zip(&r.trajectory.q)
            .map(|(x, y)| (x - y).amax())
            .fold(0.0, f64::max);
        errors.push(err);
    }
    let order = log_log_slope(&dts, &errors);
    eprintln!("paper LQR, analytic vs Rapier: errors {errors:?}, order {order:.3}");
    assert!((0.8..=1.2).contains(&order), "order {order}");
    // Measured C = error/dt = 3.09, 3.07, 3.06 rad/s (errors 6.2e-4, 3.1e-4,
    // 1.5e-4): constant to 1 %, as a first-order error is. The bound 1.5 C
    // leaves room for another platform's rounding, not for another order.
    for (dt, err) in dts.iter().zip(&errors) {
        assert!(*err <= 1.5 * 3.1 * dt, "dt {dt}: {err}");
    }
}

/// The items the equations language cannot state, with values derived by
/// hand or from the linearisation independently of `printed_checks`.
#[test]
fn printed_items_checked_by_computation() {
    let model = paper_arm();
    let e = experiment();
    let item = |id: &str| e.checks.items.iter().find(|i| i.id == id).unwrap();
    // Printed M, m = 2.5 kg, a2 = a3 = 0.15 m: M22 = 0.09375 + 0.05625 c3,
    // M23 = 0.075 + 0.01875 c3, M33 = 0.01875, so the 2–3 determinant is
    // −0.0059765625 at θ3 = 0 (a sample) and −0.0024609375 at θ3 = π.
    // 1e-15: a handful of roundings of numbers below 0.1.
    let m = item("printed-M.positive-definite");
    assert_eq!(m.verdict, Verdict::Wrong);
    assert!((m.value + 0.0059765625).abs() < 1e-15, "{m:?}");
    assert!(m.note.contains("-0.0025]"), "{}", m.note);
    // (36): the linearisation's largest entry lies in the position block the
    // print sets to zero (it exceeds the identity's 1), so the relative error
    // is exactly 1; without gravity A₃₆ is the linearisation.
    let a = item("eq36");
    assert_eq!(a.verdict, Verdict::HoldsIf);
    assert_eq!(a.value, 1.0);
    assert!(a.condition.as_deref().unwrap().contains("g = 0"));
    // (41) without G(q*): at rest u = −Kp Δq must hold the arm, so to first
    // order (Kp + ∂G/∂q) Δq = −G(q*). The neglected second-order term is
    // ∂²G Δq²/2 ≈ 7.4 N m · 0.07² / 2 ≈ 0.02 N m, over Kp ≈ 100: 2e-4 rad;
    // 1e-3 rad leaves room for the transient left at 3 s.
    let design = design_lqr(&model, &e.setup).unwrap();
    let kp = design.lqr.gain().columns(0, 3).into_owned();
    let mut dg = DMatrix::zeros(3, 3);
    let mut dynamics = e.setup.model.build(&model).unwrap();
    dynamics.gravity_jacobian(&e.setup.goal, &mut dg).unwrap();
    let predicted = (kp + dg)
        .lu()
        .solve(&(-&design.linearization.u_eq))
        .unwrap();
    let law = item("eq41");
    assert_eq!(law.verdict, Verdict::HoldsIf);
    for o in e.checks.eq41.iter().filter(|o| o.law.starts_with("u = −K")) {
        for j in 0..3 {
            assert!(
                (o.final_error_rad[j] - predicted[j]).abs() < 1e-3,
                "{} θ{}: {} vs {}",
                o.plant,
                j + 1,
                o.final_error_rad[j],
                predicted[j]
            );
        }
        // θ3 overshoots under the printed law (1.4 %), beyond the 0.5 % of
        // "no overshoot".
        assert!(o.overshoot_pct[2].unwrap() > 1.0, "{o:?}");
    }
    for o in e.checks.eq41.iter().filter(|o| o.law.starts_with("u = G")) {
        assert!(o.settles_without_overshoot(), "{o:?}");
    }
}

fn point(parameter: f64, settling: f64, peak: f64, overshoot: f64) -> TradeoffPoint {
    TradeoffPoint {
        parameter,
        plant: "analytic",
        settling_time_s: vec![Some(settling); 3],
        overshoot_pct: vec![Some(overshoot); 3],
        peak_torque_nm: vec![peak; 3],
        effort: 0.0,
    }
}

/// The front comparison on made-up points whose answer is known.
#[test]
fn fronts_are_compared_at_equal_peak_torque() {
    let lqr = [point(1.0, 1.0, 10.0, 0.0), point(2.0, 0.8, 20.0, 0.0)];
    let slow_pid = [point(5.0, 2.0, 5.0, 10.0), point(10.0, 1.5, 25.0, 10.0)];
    let v = judge(
        "analytic",
        &lqr.iter().collect::<Vec<_>>(),
        &slow_pid.iter().collect::<Vec<_>>(),
    );
    assert_eq!(v.verdict, Verdict::Holds, "{v:?}");
    assert_eq!(v.compared_torque_nm, [10.0, 20.0]);
    // A PID reaching 0.9 s at 15 N m beats the LQR's 1.0 s there, and loses
    // to its 0.8 s from 20 N m on.
    let mixed = [point(5.0, 2.0, 5.0, 10.0), point(10.0, 0.9, 15.0, 10.0)];
    let v = judge(
        "analytic",
        &lqr.iter().collect::<Vec<_>>(),
        &mixed.iter().collect::<Vec<_>>(),
    );
    assert_eq!(v.verdict, Verdict::HoldsIf, "{v:?}");
    let firsts: Vec<(&str, [f64; 2])> = v.ranges.iter().map(|r| (r.first, r.torque_nm)).collect();
    assert_eq!(
        firsts,
        [("lqr", [10.0, 15.0]), ("pid", [15.0, 15.0])],
        "{v:?}"
    );
    let fast_pid = [point(5.0, 0.5, 5.0, 10.0)];
    let v = judge(
        "analytic",
        &lqr.iter().collect::<Vec<_>>(),
        &fast_pid.iter().collect::<Vec<_>>(),
    );
    assert_eq!(v.verdict, Verdict::Wrong, "{v:?}");
}

/// The sweeps: 12 points each on both plants over the stated ranges; a
/// larger ω or s gives a higher peak torque (Kp ∝ ω², K ∝ √s); the LQR never
/// overshoots; the plants agree.
#[test]
fn the_sweeps_trend_as_the_gains_grow() {
    let e = experiment();
    let t = &e.tradeoff;
    for (points, range) in [(&t.lqr, LQR_SCALE_RANGE), (&t.pid, PID_OMEGA_RANGE)] {
        assert_eq!(points.len(), 2 * SWEEP_POINTS);
        for plant in ["analytic", "rapier"] {
            let mine: Vec<&TradeoffPoint> = points.iter().filter(|p| p.plant == plant).collect();
            assert_eq!(mine.len(), SWEEP_POINTS);
            // Log-spacing by powf: a few ulp.
            assert!((mine[0].parameter - range[0]).abs() < 1e-12);
            assert!((mine[SWEEP_POINTS - 1].parameter - range[1]).abs() < 1e-12 * range[1]);
            for w in mine.windows(2) {
                assert!(w[1].parameter > w[0].parameter);
                assert!(
                    w[1].peak_torque() >= w[0].peak_torque(),
                    "{plant}: peak torque falls from {:?} to {:?}",
                    w[0],
                    w[1]
                );
            }
        }
    }
    assert!(t.lqr.iter().all(TradeoffPoint::overshoot_free));
    // Fast PID beats the LQR's slowest joint: ω = 60 settles well under 1 s.
    let fastest = t
        .pid
        .iter()
        .filter_map(TradeoffPoint::slowest_settling)
        .fold(f64::INFINITY, f64::min);
    assert!(fastest < 0.6, "{fastest}");
    assert_eq!(t.verdict.len(), 2);
    assert_eq!(t.verdict[0].verdict, t.verdict[1].verdict);
}

/// The audit's wrong items split into the five misprints and the three
/// alternative readings that `docs/guide/reproduction.md` explains one by
/// one (its numbers are generated from the report, `tests/guide.rs`).
#[test]
fn the_wrong_items_are_five_misprints_and_three_readings() {
    let audit = armcheck::audit::audit(
        &paper_arm(),
        &armcheck::audit::equations::Equations::from_file(
            std::path::Path::new("equations/paper.toml"),
            3,
        )
        .unwrap(),
        &armcheck::audit::AuditOptions::default(),
    )
    .unwrap();
    let split = audit.wrong_split();
    // The split itself.
    assert_eq!(
        split.misprints,
        ["table3.x3", "table3.y3", "eq10", "eq21.M23", "eq21.M32"]
    );
    let readings: Vec<(&str, &str)> = split
        .alternative_readings
        .iter()
        .map(|r| (r.item.as_str(), r.other_reading.as_str()))
        .collect();
    assert_eq!(
        readings,
        [
            ("eq3.literal", "eq3.intended"),
            ("eq11.literal", "eq11.intended"),
            ("eq17.literal", "eq17.intended"),
        ]
    );
}

/// The experiment refuses an arm of another form, saying why.
#[test]
fn other_arm_forms_are_refused() {
    let ur5 = ArmModel::from_urdf_file("urdf/ur5.urdf", &LoadOptions::default()).unwrap();
    let base = MoveSetup::new(DVector::zeros(6), DVector::zeros(6));
    let err = paper_experiment(&ur5, &base).err().unwrap().to_string();
    assert!(err.contains("not the paper's 3-DoF spherical arm"), "{err}");
}
