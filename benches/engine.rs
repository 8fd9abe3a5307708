//! One step of the paper's arm, all in one benchmark: the `RapierPlant`
//! wrapper (1 and 4 solver iterations) interleaved step by step with the raw
//! Rapier pipeline, which prints the wrapper's overhead, one analytic step
//! (RK4, semi-implicit Euler) on the `recursive` and `closed-form` models,
//! and, with feature `mujoco`, one `MujocoPlant` step per MuJoCo integrator.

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
        .joints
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
        // The two worlds follow the same trajectory, one step of each in
        // turn, so a slow spell of the shared machine hits both alike; the
        // measured time is the wrapper's, the raw step's is summed beside it.
        let (mut raw_time, mut plant_time) = (Duration::ZERO, Duration::ZERO);
        c.bench_function(
            &format!("rapier plant step, {iterations} iteration(s)"),
            |b| {
                b.iter_custom(|steps| {
                    let mut wrapped = Duration::ZERO;
                    for _ in 0..steps {
                        let t = Instant::now();
                        raw_step(world, &handles, &axes, &tau);
                        let between = Instant::now();
                        plant.step(black_box(&tau), DT).unwrap();
                        let done = Instant::now();
                        raw_time += between - t;
                        wrapped += done - between;
                    }
                    plant_time += wrapped;
                    wrapped
                })
            },
        );
        println!(
            "rapier, {iterations} iteration(s), interleaved: raw step {:.3} of the wrapper's time \
             (wrapper overhead {:+.1} %)",
            raw_time.as_secs_f64() / plant_time.as_secs_f64(),
            100.0 * (plant_time.as_secs_f64() / raw_time.as_secs_f64() - 1.0)
        );
    }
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

/// One MuJoCo step (torques in, state out) per integrator.
#[cfg(feature = "mujoco")]
fn mujoco_steps(c: &mut Criterion) {
    use armcheck::engine::mujoco::{MujocoIntegrator, MujocoOptions};
    let model = model();
    let tau = DVector::from_vec(vec![0.0, 0.01, 0.01]);
    for (label, integrator) in MujocoIntegrator::ALL {
        let options = MujocoOptions {
            integrator,
            ..MujocoOptions::default()
        };
        let mut plant = armcheck::sim::MujocoPlant::new(&model, &options).unwrap();
        plant.set_state(&start()).unwrap();
        c.bench_function(&format!("mujoco plant step, {label}"), |b| {
            b.iter(|| plant.step(black_box(&tau), DT).unwrap())
        });
    }
}

#[cfg(feature = "mujoco")]
criterion_group!(benches, rapier_steps, analytic, mujoco_steps);
#[cfg(not(feature = "mujoco"))]
criterion_group!(benches, rapier_steps, analytic);
criterion_main!(benches);
