//! Every arm shipped in urdf/ through the whole library: the dynamics models
//! against each other, Rapier against the analytic plant, LQR about a goal,
//! and numerical inverse kinematics.

mod common;

use armcheck::control::{Lqr, LqrWeights, linearize_analytic};
use armcheck::crosscheck::log_log_slope as observed_order;
use armcheck::crosscheck::{TermOptions, compare_terms};
use armcheck::dynamics::Dynamics;
use armcheck::dynamics::RandomState;
use armcheck::dynamics::recursive::Recursive;
use armcheck::engine::EngineOptions;
use armcheck::kinematics::tool_pose;
use armcheck::kinematics::{IkOptions, IkTarget, solve_ik};
use armcheck::models;
use armcheck::rng::SplitMix64;
use armcheck::sim::RapierPlant;
use armcheck::sim::{AnalyticPlant, Controller, Integrator, Plant, State, Trajectory, run};
use armcheck::{ArmModel, LoadOptions};
use common::{CONVERGENCE_STEPS, load_urdf, max_joint_error};
use nalgebra::{DMatrix, DVector, dvector};

/// The Panda's tool link: the file is a tree (two fingers and the TCP), so
/// the default tip is ambiguous.
const PANDA_TIP: &str = "panda_hand_tcp";

fn panda() -> ArmModel {
    let options = LoadOptions {
        tip: Some(PANDA_TIP.to_string()),
        ..LoadOptions::default()
    };
    ArmModel::from_urdf_file(
        [env!("CARGO_MANIFEST_DIR"), "urdf", "panda.urdf"]
            .iter()
            .collect::<std::path::PathBuf>(),
        &options,
    )
    .expect("the Panda loads with its tip")
}

/// Every shipped arm with a goal pose inside its limits (a fixed offset from
/// a rest pose) for the LQR test.
fn shipped_arms() -> Vec<(ArmModel, DVector<f64>)> {
    vec![
        (load_urdf("spherical_arm.urdf"), dvector![0.5, 0.4, -0.3]),
        (
            load_urdf("ur5.urdf"),
            dvector![0.3, -1.2, 1.0, -0.5, 0.8, 0.1],
        ),
        (
            load_urdf("puma560.urdf"),
            dvector![0.2, 0.6, -0.8, 0.3, 0.4, 0.2],
        ),
        // The Panda's "ready" pose (0, −π/4, 0, −3π/4, 0, π/2, π/4) plus 0.1 rad.
        (
            panda(),
            dvector![0.1, -0.685, 0.1, -2.256, 0.1, 1.671, 0.885],
        ),
        (load_urdf("planar_2link.urdf"), dvector![0.3, 0.5]),
        (
            load_urdf("test_rotated_inertials.urdf"),
            dvector![0.2, -0.3, 0.4],
        ),
    ]
}

#[test]
fn the_panda_tree_needs_a_tip_and_locks_its_fingers() {
    let path = [env!("CARGO_MANIFEST_DIR"), "urdf", "panda.urdf"]
        .iter()
        .collect::<std::path::PathBuf>();
    let error = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap_err();
    let message = error.to_string();
    assert!(
        message.contains("panda_leftfinger") && message.contains("panda_rightfinger"),
        "{message}"
    );
    let model = panda();
    assert_eq!(model.dof(), 7);
    assert_eq!(model.tip(), PANDA_TIP);
    for finger in ["panda_finger_joint1", "panda_finger_joint2"] {
        assert!(
            model.warnings().iter().any(|w| w.contains(finger)),
            "{:?}",
            model.warnings()
        );
    }
    // Link 7 carries itself, the hand and both fingers: 0.735522 + 0.73 + 2 · 0.015 kg.
    let carried = model.bodies()[7].inertial.mass;
    assert!((carried - 1.495522).abs() < 1e-12, "{carried}");
}

// Every model is a different algorithm on the same rigid bodies, so only
// rounding separates them: 1e-9 relative, the library's agreement tolerance.
// The paper's arm (rods with polar moment 1e-9 kg m²) is the documented
// exception for Rapier, whose inverse-inertia storage loses κ²ε with κ = 4.7e6
// (tests/engine.rs: measured 9e-6 on M, up to 8e-5 on q̈; here 3.4e-6 on M,
// 3.0e-5 on q̈): it is held to that bound, 3e-4. Measured elsewhere: at most
// 1.1e-15 (Lagrange–Euler) and 8.2e-12 (Rapier, b on the Panda).
const RAPIER_ON_THE_PAPER_ARM_TOL: f64 = 3e-4;

#[test]
fn every_model_agrees_with_recursive_on_every_shipped_arm() {
    for (model, _) in shipped_arms() {
        let rows = compare_terms(&model, models::ALL, &TermOptions::default()).unwrap();
        for row in rows.iter().filter(|r| r.available) {
            let e = row.errors.unwrap();
            println!(
                "{} {}: M {:.2e}, b {:.2e}, G {:.2e}, τ {:.2e}, q̈ {:.2e}",
                model.name(),
                row.model,
                e.mass,
                e.bias,
                e.gravity,
                e.inverse_dynamics,
                e.forward_dynamics
            );
            if row.model == "paper-printed" {
                assert_eq!(row.agrees, None);
            } else if row.model == "rapier" && model.name() == "spherical_arm" {
                let worst = [
                    e.mass,
                    e.bias,
                    e.gravity,
                    e.inverse_dynamics,
                    e.forward_dynamics,
                ]
                .into_iter()
                .fold(0.0, f64::max);
                assert!(worst < RAPIER_ON_THE_PAPER_ARM_TOL, "{worst:e}");
            } else {
                assert_eq!(row.agrees, Some(true), "{} on {}", row.model, model.name());
            }
        }
        // lagrange-euler and rapier apply to every arm.
        assert!(
            rows.iter()
                .filter(|r| r.available && r.agrees.is_some())
                .count()
                >= 2
        );
    }
}

/// The textbook closed form of the planar 2-link arm of uniform rods
/// (Spong, Hutchinson & Vidyasagar §7.3): M(q), C(q, q̇) q̇ and G(q).
struct PlanarTwoLink {
    m: [f64; 2],
    l: [f64; 2],
    g: f64,
}

impl PlanarTwoLink {
    /// The parameters of urdf/planar_2link.urdf.
    fn shipped() -> Self {
        PlanarTwoLink {
            m: [2.0, 1.5],
            l: [0.5, 0.4],
            g: 9.81,
        }
    }

    /// lc_i = l_i / 2, I_i = m_i l_i² / 12.
    fn centre_and_inertia(&self, i: usize) -> (f64, f64) {
        (self.l[i] / 2.0, self.m[i] * self.l[i] * self.l[i] / 12.0)
    }

    fn mass_matrix(&self, q: &DVector<f64>) -> DMatrix<f64> {
        let ([m1, m2], [l1, _]) = (self.m, self.l);
        let ((lc1, i1), (lc2, i2)) = (self.centre_and_inertia(0), self.centre_and_inertia(1));
        let c2 = q[1].cos();
        let d11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let d12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let d22 = m2 * lc2 * lc2 + i2;
        DMatrix::from_row_slice(2, 2, &[d11, d12, d12, d22])
    }

    /// C(q, q̇) q̇ with h = −m2 l1 lc2 sin q2.
    fn coriolis(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DVector<f64> {
        let (lc2, _) = self.centre_and_inertia(1);
        let h = -self.m[1] * self.l[0] * lc2 * q[1].sin();
        dvector![
            h * qd[1] * qd[1] + 2.0 * h * qd[0] * qd[1],
            -h * qd[0] * qd[0]
        ]
    }

    fn gravity(&self, q: &DVector<f64>) -> DVector<f64> {
        let ([m1, m2], [l1, _]) = (self.m, self.l);
        let ((lc1, _), (lc2, _)) = (self.centre_and_inertia(0), self.centre_and_inertia(1));
        let (c1, c12) = (q[0].cos(), (q[0] + q[1]).cos());
        dvector![
            (m1 * lc1 + m2 * l1) * self.g * c1 + m2 * lc2 * self.g * c12,
            m2 * lc2 * self.g * c12
        ]
    }
}

/// max |a − b| / max |b|.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    diff / scale
}

#[test]
fn planar_two_link_matches_the_textbook_closed_form() {
    let model = load_urdf("planar_2link.urdf");
    let textbook = PlanarTwoLink::shipped();
    let mut recursive = Recursive::new(&model);
    let (mut m, mut b, mut g) = (DMatrix::zeros(2, 2), DVector::zeros(2), DVector::zeros(2));
    let mut worst = [0.0f64; 3];
    for s in common::random_states(23, &model, 50) {
        recursive.mass_matrix(&s.q, &mut m).unwrap();
        recursive.bias(&s.q, &s.qd, &mut b).unwrap();
        recursive.gravity(&s.q, &mut g).unwrap();
        worst[0] = worst[0].max(relative(
            m.as_slice(),
            textbook.mass_matrix(&s.q).as_slice(),
        ));
        worst[1] = worst[1].max(relative(
            b.as_slice(),
            textbook.coriolis(&s.q, &s.qd).as_slice(),
        ));
        worst[2] = worst[2].max(relative(g.as_slice(), textbook.gravity(&s.q).as_slice()));
    }
    println!(
        "planar 2-link vs textbook: M {:.2e}, C q̇ {:.2e}, G {:.2e}",
        worst[0], worst[1], worst[2]
    );
    // The same sums in another order: rounding only (values of order 1).
    assert!(worst.iter().all(|e| *e < 1e-12), "{worst:?}");
}

/// Zero joint torque.
struct Limp;

impl Controller for Limp {
    fn name(&self) -> &str {
        "zero torque"
    }
    fn torque(&mut self, _t: f64, _x: &State, tau: &mut DVector<f64>) {
        tau.fill(0.0);
    }
}

/// Long enough for every arm to fall by a visible angle (0.41 rad on the
/// UR5 to 1.63 rad on the paper's arm), short enough that the error stays in
/// its asymptotic regime: over 0.5 s the Panda's light wrist spins 3.9 rad
/// and e/dt drifts from 374 to 269 rad/s across the four steps.
const FALL_DURATION: f64 = 0.25;

#[test]
fn rapier_trajectories_converge_at_first_order_on_every_shipped_arm() {
    for (model, goal) in shipped_arms() {
        // Released at rest from the LQR goal pose: gravity does the moving.
        let start = State::at_rest(goal);
        let mut errors = [0.0; 4];
        for (k, &dt) in CONVERGENCE_STEPS.iter().enumerate() {
            let mut rapier = RapierPlant::new(&model, EngineOptions::default()).unwrap();
            let mut analytic = AnalyticPlant::new(&model, Recursive::new(&model), Integrator::Rk4);
            let a = run(&mut rapier, &mut Limp, &start, dt, FALL_DURATION).unwrap();
            let b = run(&mut analytic, &mut Limp, &start, dt, FALL_DURATION).unwrap();
            errors[k] = max_joint_error(&a, &b);
            if k == 0 {
                let moved = (b.q.last().unwrap() - &start.q).amax();
                println!(
                    "{}: largest joint motion in {FALL_DURATION} s: {moved:.3} rad",
                    model.name()
                );
                assert!(moved > 0.05, "{} hardly moves: {moved}", model.name());
            }
        }
        let order = observed_order(&CONVERGENCE_STEPS, &errors);
        let c: Vec<f64> = errors
            .iter()
            .zip(&CONVERGENCE_STEPS)
            .map(|(e, dt)| e / dt)
            .collect();
        println!(
            "{}: errors {:?}, e/dt {c:.4?}, observed order {order:.4}",
            model.name(),
            errors.map(|e| format!("{e:.3e}"))
        );
        // Rapier's semi-implicit Euler is first order; RK4 at the same dt is
        // four orders better, so the error is Rapier's.
        assert!(
            (0.8..=1.2).contains(&order),
            "{}: order {order}",
            model.name()
        );
    }
}

/// R = M(q*)⁻² with the default Q: uᵀRu = |M⁻¹u|² prices a torque by the
/// acceleration it gives, so that in v = M⁻¹u the problem is n unit
/// double integrators (plus the gravity stiffness) and the poles stay at the
/// default weights' unit-mass speeds (tens per second) instead of −1.7e5 /s
/// on the UR5's light wrist.
fn inertia_scaled_weights(model: &ArmModel, q: &DVector<f64>) -> LqrWeights {
    let n = model.dof();
    let mut m = DMatrix::zeros(n, n);
    Recursive::new(model).mass_matrix(q, &mut m).unwrap();
    let m_inv = m.cholesky().unwrap().inverse();
    LqrWeights {
        r: &m_inv * &m_inv,
        ..LqrWeights::default_for(n)
    }
}

fn fastest_pole(lqr: &Lqr) -> f64 {
    lqr.care()
        .poles
        .iter()
        .map(|p| p.norm())
        .fold(0.0, f64::max)
}

fn final_error(t: &Trajectory, goal: &DVector<f64>) -> f64 {
    (t.q.last().unwrap() - goal).amax()
}

const LQR_DURATION: f64 = 1.0;
/// The step of both closed loops: with the inertia-scaled weights the fastest
/// pole is below 100 /s on every arm (asserted), so dt·|pole| < 0.1, well
/// inside RK4's stability (2.8) and small for Rapier's first-order step.
const LQR_DT: f64 = 1e-3;
/// The nearby start: every joint 0.05 rad short of the goal.
const START_OFFSET: f64 = 0.05;

#[test]
fn lqr_holds_every_shipped_arm_at_a_goal_on_both_plants() {
    for (model, goal) in shipped_arms() {
        let n = model.dof();
        let lin = linearize_analytic(&model, &mut Recursive::new(&model), &goal).unwrap();
        // The default weights: a valid design, but poles too fast to simulate
        // for 1 s cheaply (measured fastest: spherical 5.29e3, UR5 1.70e5,
        // PUMA 5.71e5, Panda 3.47e3, planar 8.06e2, rotated 5.02e3 /s; the
        // Rapier plant would need dt ≪ 1/|pole|). The runs use
        // inertia-scaled weights instead (fastest 24.1 … 28.1 /s, slowest
        // real part 3.56 … 4.49 /s).
        let default = Lqr::design(&lin, &LqrWeights::default_for(n)).unwrap();
        assert!(default.care().poles.iter().all(|p| p.re < 0.0));
        let scaled = Lqr::design(&lin, &inertia_scaled_weights(&model, &goal)).unwrap();
        assert!(scaled.care().poles.iter().all(|p| p.re < 0.0));
        let slowest = scaled
            .care()
            .poles
            .iter()
            .map(|p| -p.re)
            .fold(f64::INFINITY, f64::min);
        println!(
            "{}: default weights fastest pole {:.3e} /s; scaled weights poles {:.3e} to {:.3e} /s (slowest real part)",
            model.name(),
            fastest_pole(&default),
            fastest_pole(&scaled),
            slowest
        );
        assert!(fastest_pole(&scaled) * LQR_DT < 0.1);
        let start = State::at_rest(goal.map(|g| g - START_OFFSET));
        let mut analytic = AnalyticPlant::new(&model, Recursive::new(&model), Integrator::Rk4);
        let mut rapier = RapierPlant::new(&model, EngineOptions::default()).unwrap();
        let plants: [(&str, &mut dyn Plant); 2] =
            [("analytic", &mut analytic), ("rapier", &mut rapier)];
        for (name, plant) in plants {
            let mut lqr = scaled.clone();
            let t = run(plant, &mut lqr, &start, LQR_DT, LQR_DURATION).unwrap();
            let e = final_error(&t, &goal);
            println!(
                "{} {name}: |q(1 s) − q*|max = {e:.3e} rad (start 5e-2)",
                model.name()
            );
            // The slowest pole's real part is above 3.5 /s on every arm, so
            // 1 s leaves at most e^-3.5 ≈ 3 % of the start error (measured
            // 4.6e-4 … 1.6e-3 rad of 5e-2, Rapier within 1e-5 rad of the
            // analytic plant); 1e-2 rad is a fifth of the start error.
            assert!(e < 1e-2, "{} on {name}: {e}", model.name());
        }
    }
}

#[test]
fn pose_ik_reaches_random_poses_of_the_6_and_7_dof_arms() {
    let mut rng = SplitMix64::new(2024);
    for model in [load_urdf("ur5.urdf"), load_urdf("puma560.urdf"), panda()] {
        let mut worst = (0.0f64, 0.0f64, 0usize);
        for _ in 0..10 {
            let q_true = RandomState::draw(&model, &mut rng).q;
            let target = tool_pose(&model, &q_true);
            // A start 0.3 rad from the solution in every joint: near enough
            // for damped least squares to find this branch.
            let q0 = q_true.map(|q| q + rng.uniform(-0.3, 0.3));
            let solution = solve_ik(&model, &IkTarget::Pose(target), &q0, &IkOptions::default())
                .unwrap_or_else(|e| panic!("{}: {e}", model.name()));
            let reached = tool_pose(&model, &solution.q);
            let dp = (reached.translation.vector - target.translation.vector).norm();
            let dr = (target.rotation * reached.rotation.inverse()).angle();
            worst = (
                worst.0.max(dp),
                worst.1.max(dr),
                worst.2.max(solution.iterations),
            );
        }
        println!(
            "{} pose IK: worst position error {:.2e} m, orientation {:.2e} rad, {} iterations",
            model.name(),
            worst.0,
            worst.1,
            worst.2
        );
        // The solver stops at 1e-10; 1e-9 is the task's reach.
        assert!(worst.0 < 1e-9 && worst.1 < 1e-9, "{worst:?}");
    }
}

#[test]
fn puma_gravity_at_the_zero_pose_is_the_toolboxs() {
    // At qz = 0 link 2 is horizontal and the forearm (links 4-6) vertical;
    // gravity is −y of link 2's frame, so G_2 and G_3 are weights times the
    // horizontal levers (link 2: 0.4318 − 0.3638, link 3: 0.4318, links 4-6:
    // 0.4318 + 0.0203; about joint 3: links 4-6 at 0.0203). These are the
    // values of Corke's p560.gravload(qz): 37.4837 and 0.2489 N m.
    let model = load_urdf("puma560.urdf");
    let g: f64 = 9.81;
    let forearm: f64 = 0.82 + 0.34 + 0.09;
    let g2 = g * (17.4 * 0.068 + 4.8 * 0.4318 + forearm * (0.4318 + 0.0203));
    let g3 = g * forearm * 0.0203;
    let mut got = DVector::zeros(6);
    Recursive::new(&model)
        .gravity(&DVector::zeros(6), &mut got)
        .unwrap();
    println!("PUMA G(qz) = {:?} (by hand: {g2}, {g3})", got.as_slice());
    assert!((g2 - 37.4837).abs() < 5e-5 && (g3 - 0.2489).abs() < 5e-5);
    let expected = DVector::from_vec(vec![0.0, g2, g3, 0.0, 0.0, 0.0]);
    // Rounding only on values of order 40 N m.
    assert!((got - expected).amax() < 1e-12);
}
