//! The Rapier multibody against independent references: its M(q) and q̈
//! state by state, and its trajectories as a convergence study.

use armcheck::dynamics::recursive::Recursive;
use armcheck::dynamics::{Dynamics, DynamicsError};
use armcheck::engine::{EngineError, EngineOptions, RapierArm, RapierDynamics};
use armcheck::kinematics::body_poses;
use armcheck::model::{ArmModel, JointKind, LoadOptions};
use armcheck::rng::SplitMix64;
use armcheck::sim::RapierPlant;
use armcheck::sim::{AnalyticPlant, Controller, Integrator, Plant, SimError, State, run};
use nalgebra::{DMatrix, DVector, Isometry3, Vector3};

mod common;
use armcheck::crosscheck::log_log_slope as observed_order;
use common::{CONVERGENCE_STEPS as STEPS, max_joint_error};

const SPHERICAL: &str = "urdf/spherical_arm.urdf";
const ROTATED: &str = "urdf/test_rotated_inertials.urdf";

fn load(path: &str) -> ArmModel {
    ArmModel::from_urdf_file(path, &LoadOptions::default()).unwrap()
}

/// An independent reference for small chains: Newton–Euler in world
/// coordinates, written here from the textbook (Craig ch. 6) and sharing with
/// the library only the chain forward kinematics.
mod newton_euler {
    use super::*;

    pub struct NewtonEuler {
        model: ArmModel,
    }

    impl NewtonEuler {
        pub fn new(model: &ArmModel) -> Self {
            NewtonEuler {
                model: model.clone(),
            }
        }

        /// τ = M q̈ + b + (G if `gravity`).
        pub fn rnea(
            &self,
            q: &DVector<f64>,
            qd: &DVector<f64>,
            qdd: &DVector<f64>,
            gravity: bool,
        ) -> DVector<f64> {
            let m = &self.model;
            let n = m.dof();
            let mut poses = vec![Isometry3::identity(); n + 1];
            body_poses(m, q, &mut poses);
            let g = if gravity {
                m.gravity()
            } else {
                Vector3::zeros()
            };
            // Forward: angular velocity/acceleration, acceleration of each body origin.
            let (mut w, mut dw, mut a) = (Vector3::zeros(), Vector3::zeros(), -g);
            let mut p_prev = Vector3::zeros();
            let mut forces = Vec::with_capacity(n);
            for (i, joint) in m.joints().iter().enumerate() {
                let pose = &poses[i + 1];
                let s = pose.rotation * joint.axis.into_inner();
                let p = pose.translation.vector;
                let r = p - p_prev;
                a += dw.cross(&r) + w.cross(&w.cross(&r));
                match joint.kind {
                    JointKind::Prismatic => a += s * qdd[i] + 2.0 * w.cross(&(s * qd[i])),
                    _ => {
                        dw += s * qdd[i] + w.cross(&(s * qd[i]));
                        w += s * qd[i];
                    }
                }
                let body = &m.bodies()[i + 1].inertial;
                let c = pose.rotation * body.com;
                let ac = a + dw.cross(&c) + w.cross(&w.cross(&c));
                let rot = pose.rotation.to_rotation_matrix();
                let inertia = rot.matrix() * body.inertia * rot.matrix().transpose();
                let f = ac * body.mass;
                let torque = inertia * dw + w.cross(&(inertia * w));
                forces.push((p, s, c, f, torque));
                p_prev = p;
            }
            // Backward: force f_i and moment n_i (about body origin i) through joint i.
            let mut tau = DVector::zeros(n);
            let (mut f_next, mut n_next, mut p_next) = (Vector3::zeros(), Vector3::zeros(), None);
            for i in (0..n).rev() {
                let (p, s, c, f, torque) = forces[i];
                let lever = p_next.map_or(Vector3::zeros(), |pn: Vector3<f64>| pn - p);
                let n_i = torque + c.cross(&f) + n_next + lever.cross(&f_next);
                let f_i = f + f_next;
                tau[i] = match m.joints()[i].kind {
                    JointKind::Prismatic => s.dot(&f_i),
                    _ => s.dot(&n_i),
                };
                (f_next, n_next, p_next) = (f_i, n_i, Some(p));
            }
            tau
        }
    }

    impl Dynamics for NewtonEuler {
        fn name(&self) -> &'static str {
            "test-newton-euler"
        }
        fn dof(&self) -> usize {
            self.model.dof()
        }
        fn mass_matrix_unchecked(
            &mut self,
            q: &DVector<f64>,
            mm: &mut DMatrix<f64>,
        ) -> Result<(), DynamicsError> {
            let n = self.dof();
            let zero = DVector::zeros(n);
            for j in 0..n {
                let mut e = DVector::zeros(n);
                e[j] = 1.0;
                mm.set_column(j, &self.rnea(q, &zero, &e, false));
            }
            Ok(())
        }
        fn bias_unchecked(
            &mut self,
            q: &DVector<f64>,
            qd: &DVector<f64>,
            b: &mut DVector<f64>,
        ) -> Result<(), DynamicsError> {
            b.copy_from(&self.rnea(q, qd, &DVector::zeros(self.dof()), false));
            Ok(())
        }
        fn gravity_unchecked(
            &mut self,
            q: &DVector<f64>,
            g: &mut DVector<f64>,
        ) -> Result<(), DynamicsError> {
            let zero = DVector::zeros(self.dof());
            g.copy_from(&self.rnea(q, &zero, &zero, true));
            Ok(())
        }
        fn inverse_dynamics_unchecked(
            &mut self,
            q: &DVector<f64>,
            qd: &DVector<f64>,
            qdd: &DVector<f64>,
            tau: &mut DVector<f64>,
        ) -> Result<(), DynamicsError> {
            tau.copy_from(&self.rnea(q, qd, qdd, true));
            Ok(())
        }
        fn forward_dynamics_unchecked(
            &mut self,
            q: &DVector<f64>,
            qd: &DVector<f64>,
            tau: &DVector<f64>,
            qdd: &mut DVector<f64>,
        ) -> Result<(), DynamicsError> {
            let n = self.dof();
            let mut mm = DMatrix::zeros(n, n);
            self.mass_matrix(q, &mut mm)?;
            let rhs = tau - self.rnea(q, qd, &DVector::zeros(n), true);
            let chol = mm.cholesky().ok_or(DynamicsError::NotPositiveDefinite {
                model: "test-newton-euler",
                q: q.iter().copied().collect(),
            })?;
            qdd.copy_from(&chol.solve(&rhs));
            Ok(())
        }
    }
}

use newton_euler::NewtonEuler;

/// The paper's M(q) of the spherical arm (m = 2.5 kg, a2 = a3 = 0.15 m), with
/// the rods' polar moment (1e-9 kg·m² in the URDF) added where it enters (M11 only: the
/// rods' own axes have vertical components sin θ2 and sin(θ2 + θ3)).
fn paper_mass_matrix(q: &DVector<f64>, polar: f64) -> DMatrix<f64> {
    let (m, a2, a3) = (2.5, 0.15, 0.15);
    let (t2, t3) = (q[1], q[2]);
    let (c2, c23, c3) = (t2.cos(), (t2 + t3).cos(), t3.cos());
    let m11 = 0.10625
        + m * a2 * a2 * c2 * c2 / 3.0
        + m * (a2 * a2 * c2 * c2 + a2 * a3 * c2 * c23 + a3 * a3 * c23 * c23 / 3.0)
        + polar * (t2.sin().powi(2) + (t2 + t3).sin().powi(2));
    let m22 = m * a2 * a2 / 3.0 + m * (a2 * a2 + a3 * a3 / 3.0 + a2 * a3 * c3);
    let m23 = m * (a3 * a3 / 3.0 + a2 * a3 * c3 / 2.0);
    let m33 = m * a3 * a3 / 3.0;
    DMatrix::from_row_slice(3, 3, &[m11, 0.0, 0.0, 0.0, m22, m23, 0.0, m23, m33])
}

fn random_vector(rng: &mut SplitMix64, n: usize, half_width: f64) -> DVector<f64> {
    DVector::from_fn(n, |_, _| rng.uniform(-half_width, half_width))
}

/// max |a − b| / max |b|.
fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    diff / scale
}

/// The spherical arm with the rods' polar moment set to `polar` (kg·m²).
fn spherical_with_polar(polar: f64) -> ArmModel {
    let text = std::fs::read_to_string(SPHERICAL).unwrap();
    let text = text.replace(r#"ixx="1e-9""#, &format!(r#"ixx="{polar:e}""#));
    ArmModel::from_urdf_str(
        &text,
        "spherical arm (polar moment changed)",
        &LoadOptions::default(),
    )
    .unwrap()
}

// Well-conditioned inertias: Rapier assembles M from the same rigid-body data
// in another order (world-frame Jacobians, world inertias rebuilt from the
// inverse principal moments), so only rounding separates the two: measured
// 6e-15 on M and 1e-11 on q̈ (the probe step's h·|q̇| ≈ 1e-12 · 5 shift). 1e-9
// leaves two orders of magnitude.
const STATE_TOL: f64 = 1e-9;

// The paper arm's rods have principal moments 1e-9 and 4.6875e-3 kg·m².
// Rapier stores the inverse moments (1e9, 213), rotates them into the world
// and inverts that tensor with the cofactor formula every step, which loses
// accuracy as κ²·ε with κ = 4.7e6: a bound of κ²·ε·4.7e-3 = 2.3e-5 kg·m² on M,
// 1.35e-4 relative to |M|max = 0.17. Measured: 1.2e-6, 1.1e-8, 1.0e-10 and
// 1.2e-12 kg·m² for polar moments 1e-9, 1e-8, 1e-7, 1e-6 (the κ² law), i.e.
// 9e-6 relative on M and up to 8e-5 on q̈, b and τ (M⁻¹ amplifies it). 3e-4
// is the bound on M with room for that amplification; the same arm with
// polar moment 1e-5 is held to STATE_TOL.
const PAPER_ARM_TOL: f64 = 3e-4;

fn worst_paper_m_error(model: &ArmModel, polar: f64) -> f64 {
    let mut rapier = RapierDynamics::new(model).unwrap();
    let mut rng = SplitMix64::new(11);
    let mut m = DMatrix::zeros(3, 3);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let q = random_vector(&mut rng, 3, std::f64::consts::PI);
        rapier.mass_matrix(&q, &mut m).unwrap();
        let reference = paper_mass_matrix(&q, polar);
        worst = worst.max(rel_err(m.as_slice(), reference.as_slice()));
    }
    println!("polar moment {polar:e}: max relative M error vs the paper = {worst:.3e}");
    worst
}

#[test]
fn rapier_mass_matrix_matches_the_paper_closed_form() {
    let worst = worst_paper_m_error(&load(SPHERICAL), 1e-9);
    assert!(worst < PAPER_ARM_TOL, "max relative M error {worst:e}");
    let worst = worst_paper_m_error(&spherical_with_polar(1e-5), 1e-5);
    assert!(worst < STATE_TOL, "max relative M error {worst:e}");
}

/// Rapier's M, q̈ (and the terms derived from them) against `reference` at
/// 200 random states; returns the worst relative errors (M, q̈, G, b, τ).
fn compare_states(model: &ArmModel, reference: &mut dyn Dynamics, seed: u64) -> [f64; 5] {
    let n = model.dof();
    let mut rapier = RapierDynamics::new(model).unwrap();
    let mut rng = SplitMix64::new(seed);
    let (mut m1, mut m2) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let mut v1 = DVector::zeros(n);
    let mut v2 = DVector::zeros(n);
    let mut worst = [0.0f64; 5];
    let mut track = |k: usize, a: &DVector<f64>, b: &DVector<f64>| {
        worst[k] = worst[k].max(rel_err(a.as_slice(), b.as_slice()));
    };
    for _ in 0..200 {
        let q = random_vector(&mut rng, n, std::f64::consts::PI);
        let qd = random_vector(&mut rng, n, 3.0);
        let tau = random_vector(&mut rng, n, 5.0);
        rapier.mass_matrix(&q, &mut m1).unwrap();
        reference.mass_matrix(&q, &mut m2).unwrap();
        let (a, b) = (
            DVector::from_column_slice(m1.as_slice()),
            DVector::from_column_slice(m2.as_slice()),
        );
        track(0, &a, &b);
        rapier.forward_dynamics(&q, &qd, &tau, &mut v1).unwrap();
        reference.forward_dynamics(&q, &qd, &tau, &mut v2).unwrap();
        track(1, &v1, &v2);
        rapier.gravity(&q, &mut v1).unwrap();
        reference.gravity(&q, &mut v2).unwrap();
        track(2, &v1, &v2);
        rapier.bias(&q, &qd, &mut v1).unwrap();
        reference.bias(&q, &qd, &mut v2).unwrap();
        track(3, &v1, &v2);
        let qdd = random_vector(&mut rng, n, 10.0);
        rapier.inverse_dynamics(&q, &qd, &qdd, &mut v1).unwrap();
        reference.inverse_dynamics(&q, &qd, &qdd, &mut v2).unwrap();
        track(4, &v1, &v2);
    }
    println!(
        "{}: max relative error M {:.2e}, qdd {:.2e}, G {:.2e}, b {:.2e}, ID {:.2e}",
        model.name(),
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        worst[4]
    );
    worst
}

/// Rapier against the library's `recursive` model (the reference) and the
/// test's own Newton–Euler (independent of the library's spatial algebra).
fn assert_states_match(model: &ArmModel, seed: u64, tol: f64) {
    let references: [Box<dyn Dynamics>; 2] = [
        Box::new(Recursive::new(model)),
        Box::new(NewtonEuler::new(model)),
    ];
    for mut reference in references {
        print!("against {}: ", reference.name());
        let worst = compare_states(model, reference.as_mut(), seed);
        assert!(
            worst.iter().all(|e| *e < tol),
            "{}: {worst:?}",
            reference.name()
        );
    }
}

#[test]
fn rapier_matches_the_references_on_the_spherical_arm() {
    assert_states_match(&load(SPHERICAL), 1, PAPER_ARM_TOL);
    assert_states_match(&spherical_with_polar(1e-5), 1, STATE_TOL);
}

#[test]
fn rapier_matches_the_references_on_rotated_inertials() {
    let model = load(ROTATED);
    assert_eq!(model.dof(), 3);
    assert_states_match(&model, 2, STATE_TOL);
}

/// A revolute–prismatic–revolute arm: the prismatic joint's force must act
/// along one line on both bodies, or it would also torque the first joint.
const SLIDER: &str = r#"<robot name="slider">
  <link name="base"/>
  <link name="turret">
    <inertial><origin xyz="0.01 0.02 0.05" rpy="0.1 0.2 0.3"/><mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.025"/></inertial>
  </link>
  <link name="ram">
    <inertial><origin xyz="0.1 -0.02 0.01" rpy="-0.3 0.1 0.6"/><mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial>
  </link>
  <link name="wrist">
    <inertial><origin xyz="0.03 0 0.02" rpy="0 0.4 0"/><mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0007"/></inertial>
  </link>
  <joint name="yaw" type="continuous"><parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="slide" type="prismatic"><parent link="turret"/><child link="ram"/>
    <origin xyz="0.05 0 0.1" rpy="0 -0.5 0.2"/><axis xyz="1 0.2 0"/>
    <limit lower="-0.2" upper="0.4" velocity="1" effort="100"/></joint>
  <joint name="roll" type="continuous"><parent link="ram"/><child link="wrist"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/></joint>
</robot>"#;

#[test]
fn rapier_matches_the_references_with_a_prismatic_joint() {
    let model = ArmModel::from_urdf_str(SLIDER, "slider", &LoadOptions::default()).unwrap();
    assert_eq!(model.joints()[1].kind, JointKind::Prismatic);
    assert_states_match(&model, 3, STATE_TOL);
}

/// τ_i = A_i sin(ω_i t + φ_i).
struct Sinusoid {
    name: &'static str,
    amplitude: Vec<f64>,
    omega: Vec<f64>,
    phase: Vec<f64>,
}

impl Controller for Sinusoid {
    fn name(&self) -> &str {
        self.name
    }
    fn torque(&mut self, t: f64, _x: &State, tau: &mut DVector<f64>) {
        for i in 0..tau.len() {
            tau[i] = self.amplitude[i] * (self.omega[i] * t + self.phase[i]).sin();
        }
    }
}

fn zero_torque() -> Sinusoid {
    Sinusoid {
        name: "zero torque",
        amplitude: vec![0.0; 3],
        omega: vec![0.0; 3],
        phase: vec![0.0; 3],
    }
}

fn sinusoid() -> Sinusoid {
    Sinusoid {
        name: "sinusoidal torque",
        amplitude: vec![0.2, 0.5, 0.2],
        omega: vec![3.0, 5.0, 7.0],
        phase: vec![0.0, 0.4, 1.1],
    }
}

/// Total energy ½ q̇ᵀ M q̇ − Σ m_i g·c_i along a trajectory, from the reference model.
fn energy(
    model: &ArmModel,
    reference: &mut dyn Dynamics,
    q: &DVector<f64>,
    qd: &DVector<f64>,
) -> f64 {
    let n = model.dof();
    let mut m = DMatrix::zeros(n, n);
    reference.mass_matrix(q, &mut m).unwrap();
    let mut poses = vec![Isometry3::identity(); n + 1];
    body_poses(model, q, &mut poses);
    let potential: f64 = model
        .bodies()
        .iter()
        .zip(&poses)
        .map(|(b, p)| {
            -b.inertial.mass
                * model
                    .gravity()
                    .dot(&(p * nalgebra::Point3::from(b.inertial.com)).coords)
        })
        .sum();
    0.5 * qd.dot(&(&m * qd)) + potential
}

const DURATION: f64 = 2.0;

/// Max joint error of the Rapier plant against RK4 on `recursive` at each
/// dt of [`STEPS`], and the fitted log-log slope.
fn convergence(model: &ArmModel, controller: &mut Sinusoid, initial: &State) -> ([f64; 4], f64) {
    let model = model.clone();
    let mut errors = [0.0; 4];
    for (k, &dt) in STEPS.iter().enumerate() {
        let mut rapier = RapierPlant::new(&model, EngineOptions::default()).unwrap();
        let mut analytic = AnalyticPlant::new(&model, Recursive::new(&model), Integrator::Rk4);
        let a = run(&mut rapier, controller, initial, dt, DURATION).unwrap();
        let b = run(&mut analytic, controller, initial, dt, DURATION).unwrap();
        errors[k] = max_joint_error(&a, &b);
        let mut reference = Recursive::new(&model);
        let drift = |t: &armcheck::sim::Trajectory, r: &mut Recursive| {
            let last = t.len() - 1;
            energy(&model, r, &t.q[last], &t.qd[last]) - energy(&model, r, &t.q[0], &t.qd[0])
        };
        println!(
            "{} {} dt {dt:.1e}: max |q_rapier − q_rk4| = {:.3e} rad, energy change rapier {:.3e} J, rk4 {:.3e} J",
            model.name(),
            controller.name(),
            errors[k],
            drift(&a, &mut reference),
            drift(&b, &mut reference),
        );
    }
    (errors, observed_order(&STEPS, &errors))
}

/// A swing about the hanging equilibrium (θ2 = −π/2): regular, not chaotic,
/// so that the error measures the integrators and not the divergence of
/// neighbouring trajectories.
fn swinging_start() -> State {
    State {
        q: DVector::from_vec(vec![0.0, -std::f64::consts::FRAC_PI_2 + 0.3, 0.2]),
        qd: DVector::from_vec(vec![0.5, 0.0, 0.0]),
    }
}

/// Asserts the observed order and e ≤ margin · C · dt at every dt.
fn assert_first_order(errors: &[f64; 4], order: f64, c_measured: f64) {
    let c: Vec<f64> = errors.iter().zip(&STEPS).map(|(e, dt)| e / dt).collect();
    println!("observed order {order:.4}, e/dt = {c:?}");
    // Rapier's steps are first order; the fit over a factor 8 in dt has no
    // visible second-order term (e/dt varies by < 1 %), so ±0.2 is wide.
    assert!((0.8..=1.2).contains(&order), "observed order {order}");
    // e/dt is constant to 1 % over the four steps; 20 % allows for rounding
    // and solver changes without hiding a loss of order.
    for (k, &e) in errors.iter().enumerate() {
        assert!(
            e <= 1.2 * c_measured * STEPS[k],
            "dt {}: error {e}",
            STEPS[k]
        );
    }
}

#[test]
fn rapier_trajectory_converges_at_first_order_under_gravity() {
    let (errors, order) = convergence(&load(SPHERICAL), &mut zero_torque(), &swinging_start());
    // Measured C = e/dt = 4.16, 4.15, 4.15, 4.14 rad/s.
    assert_first_order(&errors, order, 4.16);
}

#[test]
fn rapier_trajectory_converges_at_first_order_under_a_sinusoidal_torque() {
    let (errors, order) = convergence(&load(SPHERICAL), &mut sinusoid(), &swinging_start());
    // Measured C = e/dt = 4.39, 4.39, 4.39, 4.38 rad/s.
    assert_first_order(&errors, order, 4.39);
}

#[test]
fn rapier_trajectory_converges_with_damping_rotated_inertials_and_fixed_joints() {
    // joint_b carries 0.05 N·m·s/rad of damping: Rapier's implicit joint
    // damping against −damping·q̇ in the analytic plant.
    let start = State {
        q: DVector::from_vec(vec![0.2, -0.3, 0.4]),
        qd: DVector::from_vec(vec![0.3, 0.0, -0.2]),
    };
    // Without gravity, so that the light arm does not tumble chaotically.
    let model = load(ROTATED)
        .edit()
        .gravity(Vector3::zeros())
        .build()
        .unwrap();
    let (errors, order) = convergence(&model, &mut sinusoid(), &start);
    // Measured C = e/dt = 4.95, 4.96, 4.96, 4.96 rad/s.
    assert_first_order(&errors, order, 4.96);
}

#[test]
fn solver_iterations_are_substeps() {
    // Each Rapier solver iteration is a substep of dt/n, so with a first-order
    // scheme 4 iterations should leave a quarter of the error of 1.
    let model = load(SPHERICAL);
    let dt = 1e-3;
    let mut reference = AnalyticPlant::new(&model, Recursive::new(&model), Integrator::Rk4);
    let b = run(
        &mut reference,
        &mut zero_torque(),
        &swinging_start(),
        dt,
        DURATION,
    )
    .unwrap();
    let error = |iterations: usize| {
        let options = EngineOptions {
            solver_iterations: iterations,
            ..EngineOptions::default()
        };
        let mut rapier = RapierPlant::new(&model, options).unwrap();
        let a = run(
            &mut rapier,
            &mut zero_torque(),
            &swinging_start(),
            dt,
            DURATION,
        )
        .unwrap();
        a.q.iter()
            .zip(&b.q)
            .map(|(x, y)| (x - y).amax())
            .fold(0.0, f64::max)
    };
    let ratio = error(4) / error(1);
    println!("error with 4 iterations / error with 1 = {ratio:.4}");
    // First order in the substep: 0.25 up to the O(dt²) terms (< 1 % here, see
    // the convergence tests); ±0.05 also allows for the substeps sharing one
    // torque sample.
    assert!((ratio - 0.25).abs() < 0.05, "ratio {ratio}");
}

#[test]
fn joint_limits_are_optional_constraints() {
    // joint3 of the paper arm is limited to ±2.6 rad; start it at 2.5 rad
    // moving at +2 rad/s in zero gravity: free, it reaches 3.5 rad in 0.5 s.
    let model = load(SPHERICAL)
        .edit()
        .gravity(Vector3::zeros())
        .build()
        .unwrap();
    let start = State {
        q: DVector::from_vec(vec![0.0, 0.0, 2.5]),
        qd: DVector::from_vec(vec![0.0, 0.0, 2.0]),
    };
    let top = |joint_limits: bool| {
        let options = EngineOptions {
            joint_limits,
            ..EngineOptions::default()
        };
        let mut plant = RapierPlant::new(&model, options).unwrap();
        let t = run(&mut plant, &mut zero_torque(), &start, 1e-3, 0.5).unwrap();
        t.q.iter().map(|q| q[2]).fold(f64::MIN, f64::max)
    };
    let (free, limited) = (top(false), top(true));
    println!("joint3 peak: free {free:.4} rad, limited {limited:.4} rad");
    assert!(free > 3.4, "free joint peaked at {free}");
    // Rapier's limits are soft constraints; 0.05 rad is 2 % of the limit.
    assert!(limited < 2.6 + 0.05, "limited joint peaked at {limited}");
}

#[test]
fn engine_rejects_bad_input() {
    let model = load(SPHERICAL);
    let no_iterations = EngineOptions {
        solver_iterations: 0,
        ..EngineOptions::default()
    };
    assert!(matches!(
        RapierArm::new(&model, no_iterations),
        Err(EngineError::NoSolverIterations)
    ));
    let mut arm = RapierArm::new(&model, EngineOptions::default()).unwrap();
    assert!(matches!(
        arm.write_state(&DVector::zeros(2), &DVector::zeros(3)),
        Err(EngineError::WrongLength(w)) if w.what == "q"
    ));
    let mut plant = RapierPlant::new(&model, EngineOptions::default()).unwrap();
    let nan = DVector::from_vec(vec![0.0, f64::NAN, 0.0]);
    assert!(matches!(
        plant.step(&nan, 1e-3),
        Err(SimError::Diverged {
            joint: 2,
            what: "tau",
            ..
        })
    ));
    assert!(matches!(
        plant.step(&DVector::zeros(3), 0.0),
        Err(SimError::BadStep { .. })
    ));
}

#[test]
fn runner_records_each_held_torque_and_writes_csv_atomically() {
    let model = load(SPHERICAL);
    let mut plant = AnalyticPlant::new(&model, NewtonEuler::new(&model), Integrator::Rk4);
    let mut controller = sinusoid();
    let (dt, duration) = (0.01, 0.1);
    let traj = run(&mut plant, &mut controller, &swinging_start(), dt, duration).unwrap();
    // round(0.1 / 0.01) = 10 steps, 11 samples, t exactly k·dt.
    assert_eq!(traj.len(), 11);
    assert_eq!(traj.q[0], swinging_start().q);
    for (k, t) in traj.t.iter().enumerate() {
        assert_eq!(*t, k as f64 * dt);
        let mut expected = DVector::zeros(3);
        controller.torque(*t, &swinging_start(), &mut expected);
        assert_eq!(traj.tau[k], expected, "sample {k}: the torque of t_k, held");
    }
    assert_eq!(traj.q.last(), Some(&plant.state().q));

    let dir = std::env::temp_dir().join(format!("armcheck-engine-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.csv");
    traj.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,q1,q2,q3,qd1,qd2,qd3,tau1,tau2,tau3"));
    let row: Vec<f64> = lines
        .nth(3)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // Rust prints f64 so that it parses back to the same value.
    assert_eq!(row[0], traj.t[3]);
    assert_eq!(row[2], traj.q[3][1]);
    assert_eq!(row[9], traj.tau[3][2]);
    assert_eq!(text.lines().count(), 12);
    assert!(!dir.join("run.csv.tmp").exists());

    let missing = dir.join("no such dir").join("run.csv");
    assert!(traj.write_csv(&missing).is_err());
    assert!(!missing.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A model whose accelerations are not finite.
struct Exploding;

impl Dynamics for Exploding {
    fn name(&self) -> &'static str {
        "exploding"
    }
    fn dof(&self) -> usize {
        3
    }
    fn mass_matrix_unchecked(
        &mut self,
        _: &DVector<f64>,
        _: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        Ok(())
    }
    fn bias_unchecked(
        &mut self,
        _: &DVector<f64>,
        _: &DVector<f64>,
        _: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        Ok(())
    }
    fn gravity_unchecked(
        &mut self,
        _: &DVector<f64>,
        _: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        Ok(())
    }
    fn inverse_dynamics_unchecked(
        &mut self,
        _: &DVector<f64>,
        _: &DVector<f64>,
        _: &DVector<f64>,
        _: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        Ok(())
    }
    fn forward_dynamics_unchecked(
        &mut self,
        _: &DVector<f64>,
        _: &DVector<f64>,
        _: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        qdd.fill(0.0);
        qdd[2] = f64::INFINITY;
        Ok(())
    }
}

#[test]
fn analytic_plant_reports_divergence() {
    let model = load(SPHERICAL);
    let mut plant = AnalyticPlant::new(&model, Exploding, Integrator::SemiImplicitEuler);
    let err = plant.step(&DVector::zeros(3), 1e-3).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::Diverged {
                joint: 3,
                what: "q",
                ..
            }
        ),
        "{err}"
    );
}
