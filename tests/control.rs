//! Linearisation (finite differences against the analytic form), the gravity
//! stiffness of arbitrary chains, and the LQR and PID controllers in closed
//! loop on a textbook two-link arm and on the paper's arm.

use armcheck::control::{
    ComputedTorque, Hold, Linearization, Lqr, LqrWeights, Pid, PidGains, PidRule, PidTuning,
    TorqueLimits, linearize_analytic, linearize_numeric,
};
use armcheck::dynamics::gravity::{gravity_from_kinematics, gravity_jacobian};
use armcheck::dynamics::recursive::Recursive;
use armcheck::dynamics::{Dynamics, DynamicsError};
use armcheck::metrics::{RunMetrics, evaluate};
use armcheck::paper::ClosedForm;
use armcheck::rng::SplitMix64;
use armcheck::sim::{AnalyticPlant, Controller, Integrator, State, Trajectory, run};
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector, Matrix2, Vector2, dvector};

const G: f64 = 9.81;

/// The textbook planar two-link arm (Spong, Hutchinson & Vidyasagar §7.3),
/// angles from the horizontal, both joints turning in the vertical plane.
#[derive(Clone)]
struct TwoLink {
    m: [f64; 2],
    l1: f64,
    lc: [f64; 2],
    inertia: [f64; 2],
}

const ARM: TwoLink = TwoLink {
    m: [1.5, 0.8],
    l1: 0.4,
    lc: [0.2, 0.15],
    inertia: [0.02, 0.006],
};

/// The same arm in URDF, with joint damping 0.3 and 0.1 N·m·s/rad. Joint axes
/// are −y so that a positive angle lifts the link (x → (cos q, 0, sin q)).
fn two_link_urdf() -> String {
    let TwoLink { m, l1, lc, inertia } = ARM;
    let link = |name: &str, m: f64, lc: f64, i: f64| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{lc} 0 0"/><mass value="{m}"/>
               <inertia ixx="1e-4" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial></link>"#
        )
    };
    format!(
        r#"<robot name="two_link"><link name="base"/>{}{}
        <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>
          <axis xyz="0 -1 0"/><dynamics damping="0.3"/></joint>
        <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
          <origin xyz="{l1} 0 0"/><axis xyz="0 -1 0"/><dynamics damping="0.1"/></joint></robot>"#,
        link("l1", m[0], lc[0], inertia[0]),
        link("l2", m[1], lc[1], inertia[1]),
    )
}

fn two_link_model() -> ArmModel {
    ArmModel::from_urdf_str(&two_link_urdf(), "two_link", &LoadOptions::default()).unwrap()
}

impl TwoLink {
    fn mass(&self, q: &DVector<f64>) -> Matrix2<f64> {
        let TwoLink { m, l1, lc, inertia } = self;
        let c2 = q[1].cos();
        let m22 = m[1] * lc[1] * lc[1] + inertia[1];
        let m12 = m22 + m[1] * l1 * lc[1] * c2;
        let m11 =
            m[0] * lc[0] * lc[0] + inertia[0] + m[1] * (l1 * l1 + 2.0 * l1 * lc[1] * c2) + m22;
        Matrix2::new(m11, m12, m12, m22)
    }

    fn bias(&self, q: &DVector<f64>, qd: &DVector<f64>) -> Vector2<f64> {
        let h = -self.m[1] * self.l1 * self.lc[1] * q[1].sin();
        Vector2::new(
            h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            -h * qd[0] * qd[0],
        )
    }

    fn gravity(&self, q: &DVector<f64>) -> Vector2<f64> {
        let TwoLink { m, l1, lc, .. } = self;
        let (c1, c12) = (q[0].cos(), (q[0] + q[1]).cos());
        let g2 = m[1] * lc[1] * G * c12;
        Vector2::new((m[0] * lc[0] + m[1] * l1) * G * c1 + g2, g2)
    }

    /// ∂G/∂q by hand.
    fn gravity_stiffness(&self, q: &DVector<f64>) -> DMatrix<f64> {
        let TwoLink { m, l1, lc, .. } = self;
        let (s1, s12) = (q[0].sin(), (q[0] + q[1]).sin());
        let d22 = -m[1] * lc[1] * G * s12;
        DMatrix::from_row_slice(
            2,
            2,
            &[-(m[0] * lc[0] + m[1] * l1) * G * s1 + d22, d22, d22, d22],
        )
    }
}

impl Dynamics for TwoLink {
    fn name(&self) -> &'static str {
        "two-link-textbook"
    }
    fn dof(&self) -> usize {
        2
    }
    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        m.copy_from(&self.mass(q));
        Ok(())
    }
    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        b.copy_from(&TwoLink::bias(self, q, qd));
        Ok(())
    }
    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        g.copy_from(&TwoLink::gravity(self, q));
        Ok(())
    }
    fn gravity_jacobian_unchecked(
        &mut self,
        q: &DVector<f64>,
        dg: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        dg.copy_from(&self.gravity_stiffness(q));
        Ok(())
    }
    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        let qdd = Vector2::new(qdd[0], qdd[1]);
        tau.copy_from(
            &(self.mass(q) * qdd + TwoLink::bias(self, q, qd) + TwoLink::gravity(self, q)),
        );
        Ok(())
    }
    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        let rhs =
            Vector2::new(tau[0], tau[1]) - TwoLink::bias(self, q, qd) - TwoLink::gravity(self, q);
        qdd.copy_from(&self.mass(q).lu().solve(&rhs).unwrap());
        Ok(())
    }
}

fn paper_arm() -> ArmModel {
    ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &LoadOptions::default()).unwrap()
}

/// The goal of Table IV of the paper (rad).
fn paper_goal() -> DVector<f64> {
    dvector![1.0304, -0.3373, 0.3349]
}

fn relative_difference(x: &DMatrix<f64>, y: &DMatrix<f64>) -> f64 {
    (x - y).norm() / y.norm()
}

/// Frobenius distance of the two linearisations, relative to the analytic one.
fn disagreement(numeric: &Linearization, analytic: &Linearization) -> (f64, f64) {
    assert_eq!(numeric.u_eq, analytic.u_eq);
    (
        relative_difference(&numeric.a, &analytic.a),
        relative_difference(&numeric.b, &analytic.b),
    )
}

/// Central differences with h ≈ 6e-6 leave ε^(2/3) ≈ 4e-11 relative error per
/// entry when q̈ and its third derivative have the same scale; the two-link and
/// paper arms have gravity stiffness and inertia ratios within 1e2 of that, so
/// 1e-8 relative is a safe bound (measured: ~1e-10).
const LINEARIZATION_TOL: f64 = 1e-8;

#[test]
fn two_link_linearisations_agree_with_damping() {
    let model = two_link_model();
    let mut arm = ARM;
    let mut rng = SplitMix64::new(7);
    let mut worst = (0.0_f64, 0.0_f64);
    for _ in 0..50 {
        let q = dvector![rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let numeric = linearize_numeric(&model, &mut arm, &q).unwrap();
        let analytic = linearize_analytic(&model, &mut arm, &q).unwrap();
        let (da, db) = disagreement(&numeric, &analytic);
        worst = (worst.0.max(da), worst.1.max(db));
        assert!(
            da < LINEARIZATION_TOL && db < LINEARIZATION_TOL,
            "q = {q}: {da:e}, {db:e}"
        );
        // The damping block is −M⁻¹ D exactly.
        let m_inv = arm.mass(&q).try_inverse().unwrap();
        let expected = -m_inv * Matrix2::new(0.3, 0.0, 0.0, 0.1);
        assert!((analytic.a.view((2, 2), (2, 2)) - expected).norm() < 1e-12 * expected.norm());
    }
    eprintln!(
        "two-link: worst relative disagreement A {:e}, B {:e}",
        worst.0, worst.1
    );
}

#[test]
fn gravity_stiffness_matches_the_textbook_arm() {
    let model = two_link_model();
    let mut rng = SplitMix64::new(11);
    for _ in 0..50 {
        let q = dvector![rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        // Same formulas in another arrangement: agreement to rounding (1e-12 relative).
        let g = gravity_from_kinematics(&model, &q);
        let g_ref = ARM.gravity(&q);
        assert!((g[0] - g_ref[0]).abs() + (g[1] - g_ref[1]).abs() < 1e-12 * g_ref.norm().max(1.0));
        let dg = gravity_jacobian(&model, &q);
        let dg_ref = ARM.gravity_stiffness(&q);
        assert!(
            (&dg - &dg_ref).norm() < 1e-12 * dg_ref.norm().max(1.0),
            "{dg} vs {dg_ref}"
        );
    }
}

/// A spatial chain with tilted axes, offsets and two prismatic joints.
const SPATIAL_URDF: &str = r#"<robot name="spatial"><link name="base"/>
  <link name="a"><inertial><origin xyz="0.1 0.05 0.2"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.02 -0.1 0.05"/><mass value="1.2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="c"><inertial><origin xyz="0.2 0.03 -0.04"/><mass value="0.9"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="d"><inertial><origin xyz="-0.05 0.1 0.1"/><mass value="0.6"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="e"><inertial><origin xyz="0.1 0 0.05"/><mass value="0.4"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.3" rpy="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0.1" rpy="0 0.4 0.3"/><axis xyz="0.3 0.5 0.8"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0.2 0" rpy="0.5 -0.2 0"/><axis xyz="1 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j4" type="prismatic"><parent link="c"/><child link="d"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="j5" type="revolute"><parent link="d"/><child link="e"/><origin xyz="0 0 0.15" rpy="0 0 1.0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>"#;

#[test]
fn gravity_stiffness_of_a_spatial_chain_with_prismatic_joints_matches_differences() {
    let model = ArmModel::from_urdf_str(SPATIAL_URDF, "spatial", &LoadOptions::default()).unwrap();
    let mut rng = SplitMix64::new(3);
    for _ in 0..30 {
        let q = DVector::from_fn(5, |_, _| rng.uniform(-1.5, 1.5));
        let dg = gravity_jacobian(&model, &q);
        assert!((&dg - dg.transpose()).norm() == 0.0);
        // Central differences with h = 1e-5: truncation h² |G'''| / 6 ≈ 2e-10 of
        // the scale of G (~10 N·m), rounding ε |G| / h ≈ 2e-10; 1e-7 relative
        // to ‖∂G/∂q‖ (~10 N·m/rad) is a safe bound.
        let h = 1e-5;
        let fd = DMatrix::from_fn(5, 5, |i, j| {
            let mut plus = q.clone();
            let mut minus = q.clone();
            plus[j] += h;
            minus[j] -= h;
            (gravity_from_kinematics(&model, &plus)[i] - gravity_from_kinematics(&model, &minus)[i])
                / (2.0 * h)
        });
        assert!(
            relative_difference(&dg, &fd) < 1e-7,
            "q = {q}: {dg} vs {fd}"
        );
        // A prismatic joint's row is zero against itself and later joints.
        assert_eq!(dg[(1, 1)], 0.0);
        assert_eq!(dg[(3, 4)], 0.0);
    }
}

#[test]
fn paper_arm_linearisations_agree_and_gravity_matches_closed_form() {
    let model = paper_arm();
    let mut closed = ClosedForm::from_model(&model).unwrap();
    let mut rng = SplitMix64::new(5);
    let mut worst = 0.0_f64;
    for k in 0..20 {
        let q = if k == 0 {
            paper_goal()
        } else {
            DVector::from_fn(3, |_, _| rng.uniform(-2.5, 2.5))
        };
        let numeric = linearize_numeric(&model, &mut closed, &q).unwrap();
        let analytic = linearize_analytic(&model, &mut closed, &q).unwrap();
        let (da, db) = disagreement(&numeric, &analytic);
        worst = worst.max(da).max(db);
        assert!(
            da < LINEARIZATION_TOL && db < LINEARIZATION_TOL,
            "q = {q}: {da:e}, {db:e}"
        );
        // u* from the closed form against G from the kinematics: rounding only.
        let g = gravity_from_kinematics(&model, &q);
        assert!((&g - &analytic.u_eq).norm() < 1e-12 * g.norm().max(1.0));
    }
    eprintln!("paper arm: worst relative disagreement {worst:e}");
}

/// Runs `controller` on the analytic plant of `dynamics` (RK4, with the model's
/// joint damping) from rest at `q0` for `duration` in steps of `dt` under
/// zero-order-held torques (dt·|fastest pole| must stay below ~2 for the
/// sampled loop to be stable).
fn closed_loop<D: Dynamics>(
    model: &ArmModel,
    dynamics: D,
    controller: &mut dyn Controller,
    q0: &DVector<f64>,
    duration: f64,
    dt: f64,
) -> Trajectory {
    let mut plant = AnalyticPlant::new(model, dynamics, Integrator::Rk4);
    run(
        &mut plant,
        controller,
        &State::at_rest(q0.clone()),
        dt,
        duration,
    )
    .unwrap()
}

/// Metrics of a run from `start` to `goal` under the default weights.
fn metrics_of(
    response: &Trajectory,
    start: &DVector<f64>,
    goal: &DVector<f64>,
    u_eq: &DVector<f64>,
) -> RunMetrics {
    evaluate(
        response,
        start,
        goal,
        &LqrWeights::default_for(goal.len()),
        u_eq,
    )
    .unwrap()
}

fn final_state(response: &Trajectory) -> State {
    State {
        q: response.q.last().unwrap().clone(),
        qd: response.qd.last().unwrap().clone(),
    }
}

#[test]
fn lqr_brings_the_two_link_arm_to_its_goal() {
    let model = two_link_model();
    let mut arm = ARM;
    let goal = dvector![0.6, -0.4];
    let lin = linearize_analytic(&model, &mut arm, &goal).unwrap();
    let mut lqr = Lqr::design(&lin, &LqrWeights::default_for(2)).unwrap();
    assert_eq!(lqr.gain().shape(), (2, 4));
    assert!(lqr.care().poles.iter().all(|p| p.re < 0.0));
    assert!(lqr.care().relative_residual < 1e-12);
    // At the equilibrium the output is exactly u* = G(q*).
    let mut tau = DVector::zeros(2);
    lqr.torque(0.0, &State::at_rest(goal.clone()), &mut tau);
    assert_eq!(tau, lin.u_eq);
    // The fastest pole is at a few thousand /s (velocity weight 500 over a small
    // inertia): dt = 1e-4 keeps dt·|λ| below 1.
    let fastest = lqr.care().poles[0].norm();
    assert!(fastest * 1e-4 < 1.0, "fastest pole {fastest}");
    let start = dvector![0.2, 0.3];
    let response = closed_loop(&model, ARM, &mut lqr, &start, 4.0, 1e-4);
    let x = final_state(&response);
    // The slowest pole (|Re| ≥ 1 /s here) leaves e^{-4} or less of the 0.7 rad step;
    // the measured final error is far below that.
    assert!((&x.q - &goal).norm() < 1e-6, "final q {}", x.q);
    assert!(x.qd.norm() < 1e-5);
    let m = metrics_of(&response, &start, &goal, &lin.u_eq);
    assert!(
        m.joints.iter().all(|j| j.overshoot_pct.unwrap() < 1.0),
        "{m:?}"
    );
    eprintln!("two-link LQR: {}", serde_json::to_string(&m).unwrap());
}

#[test]
fn lqr_saturation_clamps_to_the_limits() {
    let model = two_link_model();
    let mut arm = ARM;
    let goal = dvector![0.6, -0.4];
    let lin = linearize_analytic(&model, &mut arm, &goal).unwrap();
    let limits = TorqueLimits::new(dvector![2.0, 1.0]).unwrap();
    let mut lqr = Lqr::design(&lin, &LqrWeights::default_for(2))
        .unwrap()
        .with_saturation(limits)
        .unwrap();
    assert!(lqr.saturation().is_some());
    let mut tau = DVector::zeros(2);
    lqr.torque(0.0, &State::at_rest(dvector![-1.0, 1.0]), &mut tau);
    assert_eq!(tau, dvector![2.0, -1.0]);
    assert!(TorqueLimits::new(dvector![1.0, 0.0]).is_err());
    let wrong = TorqueLimits::new(dvector![1.0]).unwrap();
    assert!(
        Lqr::design(&lin, &LqrWeights::default_for(2))
            .unwrap()
            .with_saturation(wrong)
            .is_err()
    );
}

#[test]
fn paper_arm_lqr_uses_the_papers_weights() {
    let model = paper_arm();
    let mut closed = ClosedForm::from_model(&model).unwrap();
    let lin = linearize_analytic(&model, &mut closed, &paper_goal()).unwrap();
    let weights = LqrWeights::default_for(3);
    assert_eq!(
        weights.q.diagonal(),
        dvector![1e4, 1e4, 1e4, 800.0, 500.0, 500.0]
    );
    assert_eq!(weights.r, DMatrix::identity(3, 3));
    let lqr = Lqr::design(&lin, &weights).unwrap();
    assert!(lqr.care().relative_residual < 1e-12);
    eprintln!(
        "paper arm K = {:.6}poles = {:?}",
        lqr.gain(),
        lqr.care().poles
    );
    // Joint 1 feels no gravity and is decoupled at rest (M12 = M13 = 0): its
    // loop is the double integrator q̈ = u / M11, whose closed form is
    // K = [sqrt(q1/r), sqrt(q4/r + 2 M11 sqrt(q1/r))]; CARE accuracy (1e-12) bounds the error.
    let mut m = DMatrix::zeros(3, 3);
    closed.mass_matrix(&paper_goal(), &mut m).unwrap();
    let k2 = (800.0 + 2.0 * m[(0, 0)] * 100.0).sqrt();
    assert!((lqr.gain()[(0, 0)] - 100.0).abs() < 1e-9);
    assert!(
        (lqr.gain()[(0, 3)] - k2).abs() < 1e-9,
        "{} vs {k2}",
        lqr.gain()[(0, 3)]
    );
}

#[test]
fn pid_default_gains_follow_the_tuning_rule() {
    let mut arm = ARM;
    let goal = dvector![0.6, -0.4];
    let tuning = PidTuning::default();
    // The default rule schedules the decoupled gains with M(q); its gains
    // at the goal are the decoupled rule's.
    assert_eq!(tuning.rule, PidRule::ComputedTorque);
    let m = arm.mass(&goal);
    let w = tuning.omega;
    // Both rules, entry by entry, to rounding (entries of order 1 to 100).
    let decoupled = PidGains::tuned(&mut arm, &goal, &tuning).unwrap();
    let per_joint = PidGains::tuned(
        &mut arm,
        &goal,
        &PidTuning {
            rule: PidRule::PerJoint,
            ..tuning
        },
    )
    .unwrap();
    // The two-link arm couples its joints: the rules differ off the diagonal.
    assert!(m[(0, 1)].abs() > 1e-3, "{m}");
    for i in 0..2 {
        for j in 0..2 {
            assert!((decoupled.kp[(i, j)] - m[(i, j)] * w * w).abs() < 1e-12);
            assert!((decoupled.kd[(i, j)] - 2.0 * tuning.zeta * m[(i, j)] * w).abs() < 1e-12);
            let diagonal = if i == j { m[(i, i)] } else { 0.0 };
            assert!((per_joint.kp[(i, j)] - diagonal * w * w).abs() < 1e-12);
            assert!((per_joint.kd[(i, j)] - 2.0 * tuning.zeta * diagonal * w).abs() < 1e-12);
            for g in [&decoupled, &per_joint] {
                assert!((g.ki[(i, j)] - g.kp[(i, j)] * w / tuning.integral_ratio).abs() < 1e-12);
            }
        }
    }
}

/// The decoupled rule gives every mode of the closed loop the one joint's
/// poles, the roots of s³ + 16 s² + 100 s + 100 (ω = 10, ζ = 0.8, ratio
/// 10): −1.2 and −7.4 ± 5.2i /s (to 1e-3, the roots' printed digits),
/// twice over on the two-link arm, its coupling and its URDF damping
/// (0.3 and 0.1 N·m·s/rad) included.
#[test]
fn the_decoupled_pid_rule_puts_every_mode_at_the_one_joint_poles() {
    let model = two_link_model();
    let mut arm = ARM;
    let goal = dvector![0.6, -0.4];
    let lin = linearize_analytic(&model, &mut arm, &goal).unwrap();
    let m = arm.mass(&goal);
    let m = DMatrix::from_fn(2, 2, |i, j| m[(i, j)]);
    let damping = dvector![0.3, 0.1];
    let gains = PidGains::from_inertia_and_damping(&m, &damping, &PidTuning::default());
    let mut poles = gains.closed_loop_poles(&lin, true).unwrap();
    poles.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    // The cubic's roots, by Newton from the printed values.
    let cubic = |s: nalgebra::Complex<f64>| s * s * s + 16.0 * s * s + 100.0 * s + 100.0;
    for p in &poles {
        assert!(cubic(*p).norm() < 1e-8, "{p} is no root: {poles:?}");
    }
    let real = poles.iter().filter(|p| p.im.abs() < 1e-9).count();
    assert_eq!(real, 2, "{poles:?}");
    for p in &poles {
        let expected = if p.im.abs() < 1e-9 {
            nalgebra::Complex::new(-1.2, 0.0)
        } else {
            nalgebra::Complex::new(-7.4, 5.2 * p.im.signum())
        };
        assert!((p - expected).norm() < 0.05, "{p} vs {expected}");
    }
}

#[test]
fn pid_integrates_errors_freezes_when_saturated_and_resets() {
    let goal = dvector![1.0];
    let gains = PidGains::per_joint(&dvector![2.0], &dvector![3.0], &dvector![0.5]).unwrap();
    let mut pid = Pid::new(goal.clone(), gains.clone()).unwrap();
    let mut tau = DVector::zeros(1);
    let x = State {
        q: dvector![0.5],
        qd: dvector![0.2],
    };
    // First call: no elapsed time, no integral. τ = 2·0.5 − 0.5·0.2 = 0.9.
    pid.torque(0.0, &x, &mut tau);
    assert!((tau[0] - 0.9).abs() < 1e-15);
    // After 0.1 s the integral holds 0.5·0.1: τ = 0.9 + 3·0.05.
    pid.torque(0.1, &x, &mut tau);
    assert!((tau[0] - 1.05).abs() < 1e-15);
    pid.reset();
    pid.torque(5.0, &x, &mut tau);
    assert!((tau[0] - 0.9).abs() < 1e-15);
    // Saturated at 0.5 (the unclamped output is 0.9 and more): the error keeps pushing outward, so the integral stays 0.
    let mut sat = Pid::new(goal, gains.clone())
        .unwrap()
        .with_saturation(TorqueLimits::new(dvector![0.5]).unwrap())
        .unwrap();
    let mut t = 0.0;
    for _ in 0..100 {
        sat.torque(t, &x, &mut tau);
        assert_eq!(tau[0], 0.5);
        t += 0.1;
    }
    // Back inside the band (q close to the goal) the output shows no wound-up integral.
    sat.torque(
        t,
        &State {
            q: dvector![0.9],
            qd: dvector![0.0],
        },
        &mut tau,
    );
    assert!(
        (tau[0] - (2.0 * 0.1 + 3.0 * 0.1 * 0.1)).abs() < 1e-12,
        "{}",
        tau[0]
    );
    assert!(PidGains::per_joint(&dvector![-1.0], &dvector![0.0], &dvector![0.0]).is_err());
    // A gain matrix of the wrong size, or with a NaN, is refused.
    let nan = PidGains {
        kp: DMatrix::from_element(1, 1, f64::NAN),
        ..gains.clone()
    };
    assert!(Pid::new(dvector![0.0], nan).is_err());
    assert!(Pid::new(dvector![0.0, 0.0], gains).is_err());
}

#[test]
fn default_pid_with_gravity_compensation_reaches_the_goal_after_overshooting() {
    let goal = dvector![0.6, -0.4];
    let start = dvector![0.2, 0.3];
    let mut arm = ARM;
    let gains = PidGains::tuned(&mut arm, &goal, &PidTuning::default()).unwrap();
    let mut compensated = Pid::new(goal.clone(), gains.clone())
        .unwrap()
        .with_gravity_compensation(Box::new(ARM))
        .unwrap();
    assert!(compensated.compensates_gravity());
    let model = two_link_model();
    let response = closed_loop(&model, ARM, &mut compensated, &start, 15.0, 1e-3);
    let x = final_state(&response);
    let m = metrics_of(
        &response,
        &start,
        &goal,
        &ARM.gravity(&goal).as_slice().to_vec().into(),
    );
    // The slowest root of the decoupled loop s³ + 16 s² + 100 s + 100 is −1.2 /s:
    // after 15 s, e^{-18} of the step is left; the coupling between the joints
    // slows that somewhat, hence a 1e-4 rad bound.
    assert!((&x.q - &goal).norm() < 1e-4, "final q {}", x.q);
    // The default rule is underdamped with an integral zero: it overshoots.
    assert!(
        m.joints.iter().all(|j| j.overshoot_pct.unwrap() > 1.0),
        "{m:?}"
    );
    eprintln!(
        "two-link default PID: {}",
        serde_json::to_string(&m).unwrap()
    );
}

#[test]
fn on_the_papers_move_the_default_pid_overshoots_and_the_lqr_does_not() {
    let model = paper_arm();
    let mut closed = ClosedForm::from_model(&model).unwrap();
    // The start of Table IV (0.7854 as printed is π/4 to four places).
    let start = dvector![std::f64::consts::FRAC_PI_4, -1.6280, 1.6264];
    let goal = paper_goal();
    let lin = linearize_analytic(&model, &mut closed, &goal).unwrap();
    let mut lqr = Lqr::design(&lin, &LqrWeights::default_for(3)).unwrap();
    // The fastest LQR pole is near −5e3 /s: dt = 1e-4 s keeps dt·|λ| ≈ 0.5.
    let response = closed_loop(&model, closed.clone(), &mut lqr, &start, 4.0, 1e-4);
    let lqr_metrics = metrics_of(&response, &start, &goal, &lin.u_eq);
    eprintln!(
        "paper move, LQR: {}",
        serde_json::to_string(&lqr_metrics).unwrap()
    );
    let gains = PidGains::tuned(&mut closed, &goal, &PidTuning::default()).unwrap();
    let mut pid = Pid::new(goal.clone(), gains)
        .unwrap()
        .with_gravity_compensation(Box::new(closed.clone()))
        .unwrap();
    let response = closed_loop(&model, closed.clone(), &mut pid, &start, 6.0, 1e-4);
    let pid_metrics = metrics_of(&response, &start, &goal, &lin.u_eq);
    eprintln!(
        "paper move, PID: {}",
        serde_json::to_string(&pid_metrics).unwrap()
    );
    for (l, p) in lqr_metrics.joints.iter().zip(&pid_metrics.joints) {
        assert!(l.overshoot_pct.unwrap() < 1.0, "LQR {l:?}");
        assert!(p.overshoot_pct.unwrap() > 1.0, "PID {p:?}");
        assert!(l.settling_time_s.is_some() && p.settling_time_s.is_some());
    }
}

#[test]
fn spatial_chain_linearisations_agree_on_the_recursive_model() {
    // Tilted axes and prismatic joints: the general ∂G/∂q against central
    // differences of the recursive model's forward dynamics (ABA).
    let model = ArmModel::from_urdf_str(SPATIAL_URDF, "spatial", &LoadOptions::default()).unwrap();
    let mut recursive = Recursive::new(&model);
    let mut rng = SplitMix64::new(13);
    let mut worst = 0.0_f64;
    for _ in 0..20 {
        let q = DVector::from_fn(5, |_, _| rng.uniform(-1.5, 1.5));
        let numeric = linearize_numeric(&model, &mut recursive, &q).unwrap();
        let analytic = linearize_analytic(&model, &mut recursive, &q).unwrap();
        let (da, db) = disagreement(&numeric, &analytic);
        worst = worst.max(da).max(db);
        assert!(
            da < LINEARIZATION_TOL && db < LINEARIZATION_TOL,
            "q = {q}: {da:e}, {db:e}"
        );
    }
    eprintln!("spatial chain (recursive): worst relative disagreement {worst:e}");
}

#[test]
fn ur5_lqr_with_the_generalised_weights_is_stabilising() {
    let model = ArmModel::from_urdf_file("urdf/ur5.urdf", &LoadOptions::default()).unwrap();
    let mut recursive = Recursive::new(&model);
    let q = dvector![0.3, -1.2, 1.0, -0.5, 0.8, 0.1];
    let numeric = linearize_numeric(&model, &mut recursive, &q).unwrap();
    let analytic = linearize_analytic(&model, &mut recursive, &q).unwrap();
    let (da, db) = disagreement(&numeric, &analytic);
    eprintln!("UR5 (recursive): relative disagreement A {da:e}, B {db:e}");
    assert!(da < LINEARIZATION_TOL && db < LINEARIZATION_TOL);
    let weights = LqrWeights::default_for(6);
    assert_eq!(
        weights.q.diagonal().rows(0, 6),
        DVector::from_element(6, 1e4)
    );
    assert_eq!(
        weights.q.diagonal().rows(6, 6),
        DVector::from_element(6, 500.0)
    );
    let lqr = Lqr::design(&analytic, &weights).unwrap();
    assert!(lqr.care().poles.iter().all(|p| p.re < 0.0));
    assert!(lqr.care().relative_residual < 1e-9);
    eprintln!(
        "UR5 LQR: relative residual {:e}, poles from {:.3} to {:.3}",
        lqr.care().relative_residual,
        lqr.care().poles[0],
        lqr.care().poles[11]
    );
}

/// A model whose gravity is deliberately wrong: G + δ with δ_i = 2 sin(q_i)
/// N·m, every other term the wrapped model's. Its ∂G/∂q is the trait's default
/// (central differences of its own, perturbed G).
struct PerturbedGravity<D>(D);

impl<D: Dynamics> Dynamics for PerturbedGravity<D> {
    fn name(&self) -> &'static str {
        "perturbed-gravity"
    }
    fn dof(&self) -> usize {
        self.0.dof()
    }
    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.mass_matrix_unchecked(q, m)
    }
    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.bias_unchecked(q, qd, b)
    }
    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.gravity_unchecked(q, g)?;
        *g += q.map(|x| 2.0 * x.sin());
        Ok(())
    }
}

#[test]
fn the_linearisation_takes_the_chosen_models_gravity() {
    // Only G differs between the two models, so the gains differ only if the
    // linearisation reads ∂G/∂q from the model it is given. At the Table IV
    // goal, δ adds diag(2 cos q_i) ≈ (1.03, 1.89, 1.89) N·m/rad to ∂G/∂q,
    // against ‖∂G/∂q‖ ≈ 14 N·m/rad: the gains move by more than 1e-3.
    let model = paper_arm();
    let goal = paper_goal();
    let weights = LqrWeights::default_for(3);
    let mut exact = ClosedForm::from_model(&model).unwrap();
    let mut wrong = PerturbedGravity(ClosedForm::from_model(&model).unwrap());
    let lin_exact = linearize_analytic(&model, &mut exact, &goal).unwrap();
    let lin_wrong = linearize_analytic(&model, &mut wrong, &goal).unwrap();
    let k_exact = Lqr::design(&lin_exact, &weights).unwrap().gain().clone();
    let k_wrong = Lqr::design(&lin_wrong, &weights).unwrap().gain().clone();
    let moved = relative_difference(&k_wrong, &k_exact);
    assert!(moved > 1e-3, "K moved by only {moved:e}");
    // u* is the perturbed model's G too.
    let delta = &lin_wrong.u_eq - &lin_exact.u_eq;
    let expected = goal.map(|x| 2.0 * x.sin());
    assert!((delta - expected).norm() < 1e-12);
    // And its linearisation is still right for the model it was given: the
    // analytic form (default ∂G/∂q by differences) against differences of its
    // forward dynamics.
    let numeric = linearize_numeric(&model, &mut wrong, &goal).unwrap();
    let (da, db) = disagreement(&numeric, &lin_wrong);
    assert!(
        da < LINEARIZATION_TOL && db < LINEARIZATION_TOL,
        "{da:e} {db:e}"
    );
}

#[test]
fn closed_form_gravity_stiffness_is_the_derivative_of_its_gravity() {
    // The closed form's hand-derived ∂G/∂θ against central differences of its
    // own G (h = 1e-6: truncation h²|G‴|/6 ≈ 1e-12 · 10 N·m, rounding
    // ε·|G|/h ≈ 2e-9 N·m; 1e-7 N·m/rad absolute bounds both).
    let model = paper_arm();
    let mut closed = ClosedForm::from_model(&model).unwrap();
    let mut rng = SplitMix64::new(17);
    let h = 1e-6;
    for _ in 0..50 {
        let q = DVector::from_fn(3, |_, _| rng.uniform(-3.0, 3.0));
        let mut dg = DMatrix::zeros(3, 3);
        Dynamics::gravity_jacobian(&mut closed, &q, &mut dg).unwrap();
        let (mut gp, mut gm) = (DVector::zeros(3), DVector::zeros(3));
        for j in 0..3 {
            let (mut p, mut m) = (q.clone(), q.clone());
            p[j] += h;
            m[j] -= h;
            Dynamics::gravity(&mut closed, &p, &mut gp).unwrap();
            Dynamics::gravity(&mut closed, &m, &mut gm).unwrap();
            let column = (&gp - &gm) / (2.0 * h);
            for i in 0..3 {
                assert!((dg[(i, j)] - column[i]).abs() < 1e-7, "q = {q}: {dg}");
            }
        }
    }
}

/// Computed torque on the damped two-link arm: its output is the inverse
/// dynamics of the commanded acceleration plus the damping, the closed loop
/// on the analytic plant is the one linear loop on both joints (their
/// errors stay proportional, a move of 1 rad on each, where M(q) changes by
/// 40 %), and saturated, its integral does not wind up.
#[test]
fn computed_torque_linearises_the_arm_and_does_not_wind_up() {
    let model = two_link_model();
    let tuning = PidTuning::default();
    let (w, z) = (tuning.omega, tuning.zeta);
    let d = dvector![0.3, 0.1];
    let goal = dvector![0.6, -0.4];
    let law = |limits: Option<DVector<f64>>| {
        let c = ComputedTorque::new(
            Hold(goal.clone()),
            Box::new(Recursive::new(&model)),
            d.clone(),
            &tuning,
        )
        .unwrap();
        match limits {
            Some(l) => c.with_saturation(TorqueLimits::new(l).unwrap()).unwrap(),
            None => c,
        }
    };
    let x = State {
        q: dvector![0.1, 0.2],
        qd: dvector![0.3, -0.5],
    };
    let mut c = law(None);
    let mut tau = DVector::zeros(2);
    c.torque(0.0, &x, &mut tau);
    let v = (&goal - &x.q) * (w * w) - &x.qd * (2.0 * z * w);
    let mut want = DVector::zeros(2);
    Recursive::new(&model)
        .inverse_dynamics(&x.q, &x.qd, &v, &mut want)
        .unwrap();
    want += d.component_mul(&x.qd);
    assert!((&tau - &want).amax() < 1e-12, "{tau} vs {want}");

    // Closed loop from rest 1 rad away on both joints: e2 − e1 stays 0 but
    // for the zero-order hold (the torque is held over a step while M(q)
    // moves), which is first order in dt.
    let start = &goal - dvector![1.0, 1.0];
    let gap = |c: &mut dyn Controller, dt: f64| {
        let mut plant = AnalyticPlant::new(&model, Recursive::new(&model), Integrator::Rk4);
        let r = run(&mut plant, c, &State::at_rest(start.clone()), dt, 4.0).unwrap();
        let last = &goal - r.q.last().unwrap();
        assert!(last.amax() < 0.02, "{last}");
        r.q.iter()
            .map(|q| ((&goal - q)[1] - (&goal - q)[0]).abs())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (gap(&mut law(None), 1e-3), gap(&mut law(None), 5e-4));
    // The same gains held at M(goal) (the decoupled rule): the loop is
    // linear only about the goal.
    let mut dynamics = Recursive::new(&model);
    let fixed = PidGains::tuned_with_damping(
        &mut dynamics,
        &goal,
        &d,
        &PidTuning {
            rule: PidRule::Decoupled,
            ..tuning
        },
    )
    .unwrap();
    let mut fixed = Pid::new(goal.clone(), fixed)
        .unwrap()
        .with_gravity_compensation(Box::new(Recursive::new(&model)))
        .unwrap();
    let decoupled = gap(&mut fixed, 1e-3);
    eprintln!(
        "e2 − e1 at most {coarse:.3e} (dt 1 ms), {fine:.3e} (0.5 ms); gains fixed at M(goal): {decoupled:.3e}"
    );
    // Measured 3.38e-3 and 1.69e-3: first order in dt, the hold's.
    assert!((1.9..2.1).contains(&(coarse / fine)), "{coarse} / {fine}");
    assert!(coarse < 4e-3, "{coarse}");
    assert!(decoupled > 10.0 * coarse, "{decoupled} vs {coarse}");

    // Saturated far from the goal: clamped at the limit, the integral frozen,
    // so that at the goal at rest the output is G(goal), as with no history.
    let mut g = DVector::zeros(2);
    Recursive::new(&model).gravity(&goal, &mut g).unwrap();
    // Limits just above |G(goal)| (6.2 and 1.15 N·m), below what the law
    // asks 2 rad away (at least 7.2 and 1.6 N·m).
    let limit = g.abs().add_scalar(0.2);
    let mut c = law(Some(limit.clone()));
    let far = State::at_rest(&goal - dvector![2.0, 2.0]);
    for k in 0..100 {
        c.torque(0.1 * k as f64, &far, &mut tau);
        assert_eq!(tau, limit, "call {k}: {tau}");
    }
    c.torque(10.0, &State::at_rest(goal.clone()), &mut tau);
    assert!((&tau - &g).amax() < 1e-12, "{tau} vs G {g}");
}
