//! The MuJoCo plant's one-call step (`MujocoArm::step_with_torque`) against
//! the plain write-then-step path, and the engine benchmark's reference step
//! (`MujocoArm::bench_raw_step`) against the plant it is compared with.
#![cfg(feature = "mujoco")]

mod common;

use armcheck::engine::mujoco::{MujocoArm, MujocoError, MujocoIntegrator, MujocoOptions};
use armcheck::sim::{MujocoPlant, Plant, SimError, State};
use armcheck::{ArmModel, LoadOptions};
use nalgebra::DVector;

fn paper_arm() -> ArmModel {
    let path: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "urdf", "spherical_arm.urdf"]
        .iter()
        .collect();
    ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap()
}

fn options(integrator: MujocoIntegrator) -> MujocoOptions {
    MujocoOptions {
        integrator,
        ..MujocoOptions::default()
    }
}

const DT: f64 = 1e-3;
const Q: [f64; 3] = [0.0, -1.2, 0.2];
const QD: [f64; 3] = [0.5, 0.0, 0.0];

/// A torque that changes every step, so that a step which kept an old τ,
/// or took none, leaves the trajectory.
fn torque(k: usize) -> [f64; 3] {
    let s = k as f64 * 0.01;
    [0.2 * s.sin(), 0.5 + 0.1 * s.cos(), -0.3 * s]
}

fn arm(integrator: MujocoIntegrator) -> MujocoArm {
    let mut arm = MujocoArm::new(&paper_arm(), &options(integrator)).unwrap();
    arm.prepare_plant(DT, integrator).unwrap();
    arm
}

/// Bit for bit, because both paths hand MuJoCo the same doubles: the
/// one-call step only leaves out writing back the (q, q̇) MuJoCo holds.
#[test]
fn the_one_call_step_is_the_write_then_step_path() {
    common::in_scratch_dir();
    for (label, integrator) in MujocoIntegrator::ALL {
        let (mut plain, mut fused) = (arm(integrator), arm(integrator));
        fused.set_state(&Q, &QD, &[0.0; 3]).unwrap();
        let (mut q, mut qd) = (DVector::from_row_slice(&Q), DVector::from_row_slice(&QD));
        let (mut q2, mut qd2) = (q.clone(), qd.clone());
        for k in 0..500 {
            let tau = torque(k);
            plain.set_state(q.as_slice(), qd.as_slice(), &tau).unwrap();
            plain.step(&mut q, &mut qd).unwrap();
            assert!(fused.step_with_torque(&tau, &mut q2, &mut qd2).unwrap());
            assert_eq!((&q, &qd), (&q2, &qd2), "{label}, step {k}");
        }
        assert!((q[0] - Q[0]).abs() > 0.1, "{label}: the arm moved: {q}");
    }
}

/// The benchmark's raw copy, given τ once, and the plant, given the same τ
/// at every step, follow the same trajectory bit for bit: the benchmark's
/// pairs of steps do the same work.
#[test]
fn the_benchmarks_raw_step_follows_the_plant() {
    common::in_scratch_dir();
    let tau = [0.0, 0.01, 0.01];
    for (label, integrator) in MujocoIntegrator::ALL {
        let mut raw = arm(integrator);
        raw.set_state(&Q, &QD, &tau).unwrap();
        let mut plant = MujocoPlant::new(&paper_arm(), &options(integrator)).unwrap();
        let start = State {
            q: DVector::from_row_slice(&Q),
            qd: DVector::from_row_slice(&QD),
        };
        plant.set_state(&start).unwrap();
        let tau = DVector::from_row_slice(&tau);
        for _ in 0..1000 {
            raw.bench_raw_step().unwrap();
            plant.step(&tau, DT).unwrap();
        }
        // One guarded step more of each reads the raw copy's state out.
        let (mut q, mut qd) = (DVector::zeros(3), DVector::zeros(3));
        raw.step(&mut q, &mut qd).unwrap();
        plant.step(&tau, DT).unwrap();
        assert_eq!((&q, &qd), (&plant.state().q, &plant.state().qd), "{label}");
        assert_ne!(q.as_slice(), &Q, "{label}: the arm moved");
    }
}

#[test]
fn the_one_call_step_refuses_bad_torques_and_lengths() {
    common::in_scratch_dir();
    let mut arm = arm(MujocoIntegrator::Euler);
    arm.set_state(&Q, &QD, &[0.0; 3]).unwrap();
    let (mut q, mut qd) = (DVector::zeros(3), DVector::zeros(3));
    let e = arm.step_with_torque(&[0.0, f64::NAN, 0.0], &mut q, &mut qd);
    assert!(
        matches!(e, Err(MujocoError::BadValue { what: "τ", value }) if value.is_nan()),
        "{e:?}"
    );
    let e = arm.step_with_torque(&[0.0; 2], &mut q, &mut qd);
    assert!(matches!(e, Err(MujocoError::WrongLength(_))), "{e:?}");
    let mut short = DVector::zeros(2);
    let e = arm.step_with_torque(&[0.0; 3], &mut short, &mut qd);
    assert!(matches!(e, Err(MujocoError::WrongLength(_))), "{e:?}");
    // Nothing was stepped: one step now lands where a fresh arm's first does.
    arm.step_with_torque(&[0.0; 3], &mut q, &mut qd).unwrap();
    let mut fresh = self::arm(MujocoIntegrator::Euler);
    fresh.set_state(&Q, &QD, &[0.0; 3]).unwrap();
    let (mut q1, mut qd1) = (DVector::zeros(3), DVector::zeros(3));
    fresh.step(&mut q1, &mut qd1).unwrap();
    assert_eq!((&q, &qd), (&q1, &qd1));
    // The plant maps a non-finite torque to a divergence at its time.
    let mut plant = MujocoPlant::new(&paper_arm(), &options(MujocoIntegrator::Euler)).unwrap();
    let e = plant.step(&DVector::from_row_slice(&[f64::INFINITY, 0.0, 0.0]), DT);
    assert!(
        matches!(e, Err(SimError::Diverged { what: "tau", value, .. }) if value == f64::INFINITY),
        "{e:?}"
    );
}

/// The checks the plant's step hoists out of its hot path still run: a bad
/// dt (checked when it changes), a state MuJoCo leaves non-finite (found
/// when the shim flags it) and a MuJoCo warning.
#[test]
fn the_plants_step_still_refuses_bad_steps_values_and_warnings() {
    common::in_scratch_dir();
    let model = paper_arm();
    let start = State {
        q: DVector::from_row_slice(&Q),
        qd: DVector::from_row_slice(&QD),
    };
    let zero = DVector::zeros(3);
    let mut plant = MujocoPlant::new(&model, &options(MujocoIntegrator::Euler)).unwrap();
    plant.set_state(&start).unwrap();
    plant.step(&zero, 2e-3).unwrap();
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let e = plant.step(&zero, dt);
        assert!(matches!(e, Err(SimError::BadStep { .. })), "dt {dt}: {e:?}");
    }
    plant.step(&zero, 2e-3).unwrap();
    plant.step(&zero, DT).unwrap();

    // A finite but enormous step overflows the position update.
    plant.set_state(&start).unwrap();
    let e = plant.step(&zero, 1e300);
    assert!(
        matches!(e, Err(SimError::Diverged { what: "q" | "qd", value, .. }) if !value.is_finite()),
        "{e:?}"
    );

    // A torque of 1e12 N·m gives accelerations past MuJoCo's bound (1e10),
    // which it answers with a warning and a reset.
    let mut plant = MujocoPlant::new(&model, &options(MujocoIntegrator::Euler)).unwrap();
    plant.set_state(&start).unwrap();
    let e = plant.step(&DVector::from_row_slice(&[1e12, 0.0, 0.0]), DT);
    assert!(
        matches!(e, Err(SimError::Diverged { what, .. }) if what.contains("MuJoCo warning")),
        "{e:?}"
    );
}
