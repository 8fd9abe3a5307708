//! The closed-loop study of arms with a stiff joint-damping pole (issue 27
//! item 4): TIAGo without its hand (d/I = 2.5e5 /s on `arm_7_joint`),
//! TIAGo to its tool link (4.3e3 /s) and the xArm7 (1.5e4 /s). The study
//! steps at the bandwidth's 0.04/ω with RODAS4 as the reference, where RK4
//! needed 2.5/|λ| (600,000 steps a plant on TIAGo without its hand); it must
//! still converge as before, and its reference must still be one.

use armcheck::crosscheck::convergence::{ConvergenceMove, DT_OMEGA};
use armcheck::crosscheck::{TermOptions, compare_plants_of};
use armcheck::dynamics::recursive::Recursive;
use armcheck::model::{ArmModel, LoadOptions};
use armcheck::scenario::PlantKind;
use armcheck::sim::{AnalyticPlant, Integrator, Plant, SimError, State, Trajectory, run};
use nalgebra::DVector;

/// The stiff arms: fixture, tip, the fastest pole (1/s, to 3 digits).
const STIFF: [(&str, Option<&str>, f64); 3] = [
    ("tiago_no_hand.urdf", None, 2.52e5),
    ("tiago.urdf", Some("arm_tool_link"), 4.34e3),
    ("xarm7.urdf", None, 1.46e4),
];

fn erd(name: &str, tip: Option<&str>) -> ArmModel {
    let path = format!("{}/tests/fixtures/erd/{name}", env!("CARGO_MANIFEST_DIR"));
    let options = LoadOptions {
        tip: tip.map(str::to_string),
        ..LoadOptions::default()
    };
    ArmModel::from_urdf_file(&path, &options).expect("fixture loads")
}

/// The plants whose study steps over the pole: Rapier and, with the
/// feature, MuJoCo's default Euler (both step the damping implicitly).
fn plants() -> Vec<PlantKind> {
    vec![
        PlantKind::Rapier,
        #[cfg(feature = "mujoco")]
        PlantKind::Mujoco(armcheck::engine::mujoco::MujocoIntegrator::Euler),
    ]
}

#[test]
fn the_study_over_a_stiff_pole_steps_at_the_bandwidth_and_converges() {
    for (name, tip, pole) in STIFF {
        let arm = erd(name, tip);
        let studies = compare_plants_of(&arm, &arm, &plants(), &TermOptions::default()).unwrap();
        for (plant, study) in plants().iter().zip(&studies) {
            let stiff = study.stiff_damping.as_ref().expect("a stiff pole");
            println!(
                "{name} {}: ω {:.2}, poles {:?}, explicit dt {:.3e}, dt {:?}, gaps {:?}, order {:.4}",
                plant.name(),
                study.omega,
                stiff.poles,
                stiff.explicit_dt,
                study.dt,
                study.max_joint_error,
                study.observed_order
            );
            assert!((study.fastest_pole / pole - 1.0).abs() < 5e-3, "{name}");
            assert_eq!(stiff.integrator, "rodas4");
            // The steps are the bandwidth's, not the pole's.
            assert_eq!(study.dt[0], DT_OMEGA / study.omega, "{name}");
            assert!(stiff.explicit_dt * study.fastest_pole <= 2.5 * (1.0 + 1e-12));
            assert!(study.converges, "{name} {}", plant.name());
            // A first-order gap halves with dt up to its next term, of
            // relative size ωdt ≤ DT_OMEGA: each ratio lies within 2 ± 2·0.04
            // (an order of 0.9 would give 1.87, of 1.1 2.14).
            for pair in study.max_joint_error.windows(2) {
                let ratio = pair[0] / pair[1];
                assert!(
                    (ratio - 2.0).abs() < 2.0 * DT_OMEGA,
                    "{name} {}: ratio {ratio}",
                    plant.name()
                );
            }
            // The same bound on the fitted order.
            assert!((study.observed_order - 1.0).abs() < DT_OMEGA);
        }
    }
}

/// The analytic plant stepped by RK4 in `substeps` equal parts of each
/// control step, the torque held over the whole step: the same closed loop
/// as the study's reference, integrated at RK4's own stable step.
struct Substepped {
    plant: AnalyticPlant<Recursive>,
    substeps: usize,
}

impl Plant for Substepped {
    fn name(&self) -> &str {
        "analytic, RK4 substeps"
    }
    fn dof(&self) -> usize {
        self.plant.dof()
    }
    fn state(&self) -> &State {
        self.plant.state()
    }
    fn set_state(&mut self, state: &State) -> Result<(), SimError> {
        self.plant.set_state(state)
    }
    fn step(&mut self, tau: &DVector<f64>, dt: f64) -> Result<(), SimError> {
        for _ in 0..self.substeps {
            self.plant.step(tau, dt / self.substeps as f64)?;
        }
        Ok(())
    }
}

/// The study's closed loop at control step `dt` on `plant`.
fn closed_loop(study: &ConvergenceMove, plant: &mut dyn Plant, dt: f64) -> Trajectory {
    let start = State::at_rest(study.setup.start.clone());
    let mut lqr = study.design.lqr.clone();
    run(plant, &mut lqr, &start, dt, study.setup.duration).unwrap()
}

#[test]
fn rodas4_reference_agrees_with_fine_rk4_far_below_the_plants_gaps() {
    for (name, tip, _) in STIFF {
        let arm = erd(name, tip);
        let study = ConvergenceMove::new(&arm).unwrap();
        let stiff = study.stiff.as_ref().expect("a stiff pole");
        let gaps = compare_plants_of(&arm, &arm, &[PlantKind::Rapier], &TermOptions::default())
            .unwrap()
            .remove(0)
            .max_joint_error;
        // The largest and the smallest of the study's steps.
        for k in [0, stiff.dt.len() - 1] {
            let dt = stiff.dt[k];
            let mut rodas = AnalyticPlant::new(&arm, Recursive::new(&arm), Integrator::Rodas4);
            let reference = closed_loop(&study, &mut rodas, dt);
            // RK4 at a quarter of the old reference's step (|λmax|·h ≤ 0.625)
            // and at an eighth: at the old step itself RK4's own error was
            // 9e-7 on TIAGo to its tool link, near RODAS4's.
            let m = 4 * (dt / stiff.explicit_dt).ceil() as usize;

            let [fine, finer] = [m, 2 * m].map(|substeps| {
                let mut plant = Substepped {
                    plant: AnalyticPlant::new(&arm, Recursive::new(&arm), Integrator::Rk4),
                    substeps,
                };
                closed_loop(&study, &mut plant, dt)
            });
            let rk4_own = fine.max_position_gap(&finer);
            let gap = reference.max_position_gap(&finer);

            println!(
                "{name} dt {dt:.3e}: |RODAS4 − RK4 at dt/{}| {gap:.3e}, RK4's own (dt/{m} − dt/{}) {rk4_own:.3e}, Rapier's gap {:.3e}",
                2 * m,
                2 * m,
                gaps[k]
            );
            // A reference error δ moves each gap by at most δ and the fitted
            // order by at most about δ/gap/ln 2: below 1e-2 of the plant's
            // gap it moves the order by under 0.015, inside the 0.04 the
            // test above allows and far inside the verdict's 0.2, and it
            // cannot make a wrong plant agree. Measured: 4.4e-4 (TIAGo
            // without its hand), 2.7e-3 (TIAGo), 2.8e-3 (xArm7) at the
            // largest step; 1.5e-6, 2.1e-5, 3.7e-5 at the smallest (RODAS4's
            // order 4 against the gap's 1).
            assert!(
                gap < 1e-2 * gaps[k],
                "{name} dt {dt}: {gap} against {}",
                gaps[k]
            );
            // The RK4 runs are a reference for it: their own difference is
            // smaller still.
            assert!(
                rk4_own < gap.max(1e-12),
                "{name} dt {dt}: RK4's own {rk4_own}"
            );
        }
    }
}

#[test]
fn arms_without_a_stiff_pole_keep_the_explicit_reference() {
    // The bandwidth bounds every pole of these: the study is RK4's as before
    // (their JSON is byte for byte the same), and the move has no stiff part.
    for name in ["spherical_arm.urdf", "ur5.urdf", "puma560.urdf"] {
        let path = format!("{}/urdf/{name}", env!("CARGO_MANIFEST_DIR"));
        let arm = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
        let study = ConvergenceMove::new(&arm).unwrap();
        assert!(study.stiff.is_none(), "{name}");
        assert_eq!(study.dt[0], DT_OMEGA / study.omega, "{name}");
    }
}

#[cfg(feature = "mujoco")]
#[test]
fn mujoco_rk4_keeps_the_explicit_reference_over_a_stiff_pole() {
    // MuJoCo's RK4 is the analytic plant's scheme, explicit in the damping:
    // its study keeps RK4 at 2.5/|λmax| and matches it to rounding.
    use armcheck::engine::mujoco::MujocoIntegrator;
    let arm = erd("xarm7.urdf", None);
    let study = compare_plants_of(
        &arm,
        &arm,
        &[PlantKind::Mujoco(MujocoIntegrator::Rk4)],
        &TermOptions::default(),
    )
    .unwrap()
    .remove(0);
    let explicit = ConvergenceMove::new(&arm).unwrap();
    assert!(study.stiff_damping.is_none());
    assert_eq!(study.dt, explicit.dt);
    assert_eq!(study.dt[0], 2.5 / study.fastest_pole);
    assert!(study.converges);
}
