//! One step of the paper's arm, all in one benchmark: the `RapierPlant`
//! wrapper (1 and 4 solver iterations) interleaved step by step with the raw
//! Rapier pipeline, which prints the wrapper's overhead, one analytic step
//! (RK4, semi-implicit Euler) on the `recursive` and `closed-form` models,
//! and, with feature `mujoco`, the `MujocoPlant` step per MuJoCo integrator
//! interleaved in the same way with the raw `mj_step`, which prints the
//! MuJoCo wrapper's overhead.

use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::engine::EngineOptions;
use armcheck::model::{ArmModel, LoadOptions};
use armcheck::paper::ClosedForm;
use armcheck::sim::RapierPlant;
use armcheck::sim::{AnalyticPlant, Integrator, Plant, State};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DVector;
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::{PhysicsWorld, RigidBodyHandle};
use std::hint::black_box;
use std::time::{Duration, Instant};

const DT: f64 = 1e-3;

fn model() -> ArmModel {
    ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &LoadOptions::default()).unwrap()
}

/// A swing about the hanging pose; with zero torque (the cost does not depend
/// on it) long benchmark runs stay bounded.
fn start() -> State {
    State {
        q: DVector::from_vec(vec![0.0, -1.2, 0.2]),
        qd: DVector::from_vec(vec![0.5, 0.0, 0.0]),
    }
}

/// What a direct Rapier user does each step: reset the body forces, add ±τ
/// about the joint axes, run `PhysicsPipeline::step` through
/// `PhysicsWorld::step`.
fn raw_step(
    world: &mut PhysicsWorld,
    handles: &[RigidBodyHandle],
    axes: &[Vector],
    tau: &DVector<f64>,
) {
    for &h in handles {
        world.bodies[h].reset_forces(false);
        world.bodies[h].reset_torques(false);
    }
    for (i, axis) in axes.iter().enumerate() {
        let turn = world.bodies[handles[i + 1]].position().rotation;
        let torque = turn * *axis * tau[i];
        world.bodies[handles[i + 1]].add_torque(torque, false);
        world.bodies[handles[i]].add_torque(-torque, false);
    }
    world.step()
}

fn rapier_steps(c: &mut Criterion) {
    let model = model();
    // Small torques on the gravity-loaded joints: they only shift the swing.
    let tau = DVector::from_vec(vec![0.0, 0.01, 0.01]);
    let axes: Vec<Vector> = model
        .joints()
        .iter()
        .map(|j| Vector::new(j.axis.x, j.axis.y, j.axis.z))
        .collect();
    for iterations in [1, 4] {
        let options = EngineOptions {
            solver_iterations: iterations,
            ..EngineOptions::default()
        };
        let mut raw = RapierPlant::new(&model, options).unwrap();
        raw.set_state(&start()).unwrap();
        let handles = raw.arm().body_handles().to_vec();
        let world = raw.arm_mut().world_mut();
        world.integration_parameters.dt = DT;
        let mut plant = RapierPlant::new(&model, options).unwrap();
        plant.set_state(&start()).unwrap();
        // The two worlds follow the same trajectory.
        interleaved(
            c,
            &format!("rapier plant step, {iterations} iteration(s)"),
            || raw_step(world, &handles, &axes, &tau),
            || plant.step(black_box(&tau), DT).unwrap(),
        );
    }
}

/// Benchmarks `wrapped` (a plant step) under `name`, with `raw` (the bare
/// engine step it wraps, on a second copy of the same arm) run just before
/// each of its steps, one of each in turn, so that a slow spell of the shared
/// machine hits both alike. Criterion measures the wrapper's step; the raw
/// step is timed beside it. Prints, per step, the median over the samples of
/// each and the wrapper's overhead: from the totals, and the median of the
/// samples' ratios (nothing when a filter skipped the benchmark).
fn interleaved(c: &mut Criterion, name: &str, mut raw: impl FnMut(), mut wrapped: impl FnMut()) {
    // Per sample: (raw, wrapped) time per step in ns.
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let (mut raw_total, mut wrapped_total) = (Duration::ZERO, Duration::ZERO);
    c.bench_function(name, |b| {
        b.iter_custom(|steps| {
            let (mut raw_time, mut wrapped_time) = (Duration::ZERO, Duration::ZERO);
            for _ in 0..steps {
                let t = Instant::now();
                raw();
                let between = Instant::now();
                wrapped();
                let done = Instant::now();
                raw_time += between - t;
                wrapped_time += done - between;
            }
            let per_step = |d: Duration| d.as_secs_f64() * 1e9 / steps as f64;
            samples.push((per_step(raw_time), per_step(wrapped_time)));
            raw_total += raw_time;
            wrapped_total += wrapped_time;
            wrapped_time
        })
    });
    if samples.is_empty() {
        return;
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let raw_ns = median(samples.iter().map(|s| s.0).collect());
    let wrapped_ns = median(samples.iter().map(|s| s.1).collect());
    let ratio = median(samples.iter().map(|s| s.1 / s.0).collect());
    println!(
        "{name}, interleaved with the raw engine step ({} samples): raw {raw_ns:.0} ns, \
         wrapper {wrapped_ns:.0} ns (medians); wrapper overhead {:+.1} % (totals), \
         {:+.1} % (median of the samples)",
        samples.len(),
        100.0 * (wrapped_total.as_secs_f64() / raw_total.as_secs_f64() - 1.0),
        100.0 * (ratio - 1.0)
    );
}

/// One RK4 and one semi-implicit Euler step of `dynamics`.
fn analytic_steps<D: Dynamics + Clone>(c: &mut Criterion, model: &ArmModel, dynamics: D) {
    let tau = DVector::zeros(3);
    for (label, integrator) in [
        ("rk4", Integrator::Rk4),
        ("semi-implicit euler", Integrator::SemiImplicitEuler),
    ] {
        let mut plant = AnalyticPlant::new(model, dynamics.clone(), integrator);
        plant.set_state(&start()).unwrap();
        c.bench_function(
            &format!("analytic {label} step, {}", dynamics.name()),
            |b| b.iter(|| plant.step(black_box(&tau), DT).unwrap()),
        );
    }
}

fn analytic(c: &mut Criterion) {
    let model = model();
    analytic_steps(c, &model, Recursive::new(&model));
    analytic_steps(c, &model, ClosedForm::from_model(&model).unwrap());
}

/// Per MuJoCo integrator, the `MujocoPlant` step (what `simulate` and
/// `crosscheck` run, through the `Plant` trait, torques given each step)
/// interleaved step by step with the raw `mj_step` on a second compiled copy
/// of the arm, which prints the wrapper's overhead.
#[cfg(feature = "mujoco")]
fn mujoco_steps(c: &mut Criterion) {
    use armcheck::engine::mujoco::{MujocoArm, MujocoIntegrator, MujocoOptions};
    let model = model();
    let tau = DVector::from_vec(vec![0.0, 0.01, 0.01]);
    let s = start();
    for (label, integrator) in MujocoIntegrator::ALL {
        let options = MujocoOptions {
            integrator,
            ..MujocoOptions::default()
        };
        // Both copies are compiled from the same URDF with the same options,
        // prepared as the plant prepares its own (contacts and limits off,
        // timestep DT, this integrator) and put in the same start state with
        // the same torque: the raw copy gets τ once in qfrc_applied, which
        // MuJoCo keeps between steps, the plant is given τ at every step as
        // the simulation loop gives it. Stepped in turn, they follow the same
        // trajectory (checked bit for bit below), so each pair of steps does
        // the same work, and a slow spell of the shared machine hits both.
        let mut raw = MujocoArm::new(&model, &options).unwrap();
        raw.prepare_plant(DT, integrator).unwrap();
        raw.set_state(s.q.as_slice(), s.qd.as_slice(), tau.as_slice())
            .unwrap();
        let mut plant = armcheck::sim::MujocoPlant::new(&model, &options).unwrap();
        plant.set_state(&s).unwrap();
        interleaved(
            c,
            &format!("mujoco plant step, {label}"),
            || raw.bench_raw_step().unwrap(),
            || plant.step(black_box(&tau), DT).unwrap(),
        );
        // One more guarded step of the raw copy reads its state out.
        let (mut q, mut qd) = (DVector::zeros(3), DVector::zeros(3));
        raw.step(&mut q, &mut qd).unwrap();
        plant.step(&tau, DT).unwrap();
        assert!(
            q == plant.state().q && qd == plant.state().qd,
            "mujoco {label}: the raw copy left the plant's trajectory"
        );
    }
}

#[cfg(feature = "mujoco")]
criterion_group!(benches, rapier_steps, analytic, mujoco_steps);
#[cfg(not(feature = "mujoco"))]
criterion_group!(benches, rapier_steps, analytic);
criterion_main!(benches);
