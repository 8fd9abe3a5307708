//! The closed-form model of the paper's arm against an independent
//! computation of the Lagrangian from the URDF chain (finite differences of
//! the link poses), and its refusal of arms of another form.

use armcheck::dynamics::{Dynamics, DynamicsError};
use armcheck::kinematics::body_poses;
use armcheck::paper::ClosedForm;
use armcheck::rng::SplitMix64;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3};

const STATES: usize = 300;

fn paper_arm() -> ArmModel {
    ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &LoadOptions::default()).unwrap()
}

fn random_vec(rng: &mut SplitMix64, scale: f64) -> Vector3<f64> {
    Vector3::from_fn(|_, _| rng.uniform(-scale, scale))
}

fn dvec(v: &Vector3<f64>) -> DVector<f64> {
    DVector::from_column_slice(v.as_slice())
}

fn poses(model: &ArmModel, q: &Vector3<f64>) -> [Isometry3<f64>; 4] {
    let mut p = [Isometry3::identity(); 4];
    body_poses(model, &dvec(q), &mut p);
    p
}

/// Kinetic energy from the links' own motion: centre-of-mass velocity and
/// angular velocity by central differences of the poses along q̇.
fn kinetic_energy_from_poses(model: &ArmModel, q: &Vector3<f64>, qd: &Vector3<f64>) -> f64 {
    // Central differences: truncation h²·|x'''|/6 ≈ 1e-10 relative for h = 1e-5
    // at these velocities; rounding ε/h ≈ 1e-11.
    let h = 1e-5;
    let (plus, minus) = (poses(model, &(q + qd * h)), poses(model, &(q - qd * h)));
    let now = poses(model, q);
    (1..4)
        .map(|k| {
            let b = &model.bodies()[k].inertial;
            let com = |p: &Isometry3<f64>| p * nalgebra::Point3::from(b.com);
            let v = (com(&plus[k]) - com(&minus[k])) / (2.0 * h);
            let omega = (plus[k].rotation * minus[k].rotation.inverse()).scaled_axis() / (2.0 * h);
            let r = now[k].rotation.to_rotation_matrix();
            let inertia_world: Matrix3<f64> = r.matrix() * b.inertia * r.matrix().transpose();
            0.5 * b.mass * v.norm_squared() + 0.5 * omega.dot(&(inertia_world * omega))
        })
        .sum()
}

fn potential_energy(model: &ArmModel, q: &Vector3<f64>) -> f64 {
    let p = poses(model, q);
    (1..4)
        .map(|k| {
            let b = &model.bodies()[k].inertial;
            -b.mass
                * model
                    .gravity()
                    .dot(&(p[k] * nalgebra::Point3::from(b.com)).coords)
        })
        .sum()
}

#[test]
fn kinetic_energy_matches_the_links_motion() {
    let model = paper_arm();
    let cf = ClosedForm::from_model(&model).unwrap();
    let mut rng = SplitMix64::new(1);
    for _ in 0..STATES {
        let (q, qd) = (random_vec(&mut rng, 3.1), random_vec(&mut rng, 2.0));
        let closed = 0.5 * qd.dot(&(cf.mass(&q) * qd));
        let direct = kinetic_energy_from_poses(&model, &q, &qd);
        // Finite-difference error above ≈ 1e-10 relative; 1e-8 leaves a margin of 100.
        assert!(
            (closed - direct).abs() <= 1e-8 * direct.max(1e-3),
            "q {q:?} qd {qd:?}: ½q̇ᵀMq̇ = {closed}, links' energy = {direct}"
        );
    }
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    let model = paper_arm();
    let cf = ClosedForm::from_model(&model).unwrap();
    let mut rng = SplitMix64::new(2);
    let h = 1e-6;
    for _ in 0..STATES {
        let q = random_vec(&mut rng, 3.1);
        let g = cf.gravity(&q);
        for i in 0..3 {
            let e = Vector3::ith(i, h);
            let fd = (potential_energy(&model, &(q + e)) - potential_energy(&model, &(q - e)))
                / (2.0 * h);
            // V ≈ 10 J: rounding 10·ε/h ≈ 2e-9 N·m, truncation h²·|V'''| ≈ 1e-11.
            assert!(
                (g[i] - fd).abs() <= 1e-7,
                "q {q:?}: G{} = {}, ∂V/∂q = {fd}",
                i + 1,
                g[i]
            );
        }
    }
}

/// b from the Euler–Lagrange equations with ∂M/∂q by central differences:
/// b_i = Σ_j (Ṁ)_ij q̇_j − ½ q̇ᵀ (∂M/∂q_i) q̇.
fn bias_from_lagrangian(cf: &ClosedForm, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
    let h = 1e-6;
    let dm = |i: usize| {
        (cf.mass(&(q + Vector3::ith(i, h))) - cf.mass(&(q - Vector3::ith(i, h)))) / (2.0 * h)
    };
    let dms = [dm(0), dm(1), dm(2)];
    let mdot = dms[0] * qd[0] + dms[1] * qd[1] + dms[2] * qd[2];
    Vector3::from_fn(|i, _| (mdot * qd)[i] - 0.5 * qd.dot(&(dms[i] * qd)))
}

#[test]
fn bias_follows_from_the_mass_matrix() {
    let model = paper_arm();
    let cf = ClosedForm::from_model(&model).unwrap();
    let mut rng = SplitMix64::new(3);
    for _ in 0..STATES {
        let (q, qd) = (random_vec(&mut rng, 3.1), random_vec(&mut rng, 2.0));
        let b = cf.bias(&q, &qd);
        let fd = bias_from_lagrangian(&cf, &q, &qd);
        // M ≈ 0.2 kg·m²: rounding 0.2·ε/h ≈ 4e-11 per entry, times |q̇|² ≤ 12.
        assert!(
            (b - fd).amax() <= 1e-8,
            "q {q:?} qd {qd:?}: b = {b:?}, Lagrangian gives {fd:?}"
        );
    }
}

#[test]
fn coriolis_matrix_is_consistent() {
    let model = paper_arm();
    let mut cf = ClosedForm::from_model(&model).unwrap();
    let mut rng = SplitMix64::new(4);
    let h = 1e-6;
    let mut c = DMatrix::zeros(3, 3);
    for _ in 0..STATES {
        let (q, qd) = (random_vec(&mut rng, 3.1), random_vec(&mut rng, 2.0));
        cf.coriolis_matrix(&dvec(&q), &dvec(&qd), &mut c).unwrap();
        let cm = Matrix3::from_iterator(c.iter().copied());
        // C q̇ = b: the same terms regrouped, so only rounding (≈ 1e-16 · 0.1).
        assert!((cm * qd - cf.bias(&q, &qd)).amax() <= 1e-14);
        // Ṁ − 2C skew, with Ṁ along q̇ by central differences (error ≈ 1e-9).
        let mdot = (cf.mass(&(q + qd * h)) - cf.mass(&(q - qd * h))) / (2.0 * h);
        let n = mdot - cm * 2.0;
        assert!(
            (n + n.transpose()).amax() <= 1e-8,
            "Ṁ − 2C not skew at q {q:?} qd {qd:?}"
        );
        cf.coriolis_matrix(&dvec(&q), &DVector::zeros(3), &mut c)
            .unwrap();
        assert_eq!(c.amax(), 0.0, "C(q, 0) must vanish");
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    let model = paper_arm();
    let mut cf = ClosedForm::from_model(&model).unwrap();
    let mut rng = SplitMix64::new(5);
    let (mut tau, mut qdd) = (DVector::zeros(3), DVector::zeros(3));
    for _ in 0..STATES {
        let (q, qd, a) = (
            dvec(&random_vec(&mut rng, 3.1)),
            dvec(&random_vec(&mut rng, 2.0)),
            dvec(&random_vec(&mut rng, 10.0)),
        );
        cf.inverse_dynamics(&q, &qd, &a, &mut tau).unwrap();
        cf.forward_dynamics(&q, &qd, &tau, &mut qdd).unwrap();
        // cond(M) ≤ about 30 here, so the round trip keeps ≈ 1e-14 relative.
        assert!(
            (&qdd - &a).amax() <= 1e-11 * a.amax(),
            "q̈ {a} came back as {qdd}"
        );
    }
}

fn edited_arm(from: &str, to: &str) -> Result<ClosedForm, DynamicsError> {
    let text = std::fs::read_to_string("urdf/spherical_arm.urdf").unwrap();
    assert!(text.contains(from), "the edit must apply");
    let model = ArmModel::from_urdf_str(
        &text.replacen(from, to, 1),
        "edited.urdf",
        &LoadOptions::default(),
    )
    .unwrap();
    ClosedForm::from_model(&model)
}

#[test]
fn refuses_arms_of_another_form() {
    let tilted_axis = edited_arm(
        "<origin xyz=\"0.15 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 0 1\"/>",
        "<origin xyz=\"0.15 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 1 0\"/>",
    );
    match tilted_axis {
        Err(DynamicsError::DoesNotFit { reason, .. }) => {
            assert!(
                reason.contains("link3"),
                "the reason names the link that is off: {reason}"
            )
        }
        other => panic!("a tilted joint 3 must be refused, got {other:?}"),
    }
    let off_axis = edited_arm("<origin xyz=\"0.075 0 0\"", "<origin xyz=\"0.075 0.01 0\"");
    match off_axis {
        Err(DynamicsError::DoesNotFit { reason, .. }) => {
            assert!(
                reason.contains("link2") && reason.contains("centre of mass"),
                "{reason}"
            )
        }
        other => panic!("an off-axis centre of mass must be refused, got {other:?}"),
    }
}

#[test]
fn reduces_to_the_rod_formulas_of_the_paper() {
    // The shipped URDF's rods: M22 = m a2²/3 + m (a2² + a3²/3 + a2 a3 C3), exactly the print's (20).
    let cf = ClosedForm::from_model(&paper_arm()).unwrap();
    let (m, a) = (2.5, 0.15);
    for t3 in [-2.0, -0.5, 0.0, 0.7, 2.9] {
        let q = Vector3::new(0.3, -0.4, t3);
        let mm = cf.mass(&q);
        let m22 = m * a * a / 3.0 + m * (a * a + a * a / 3.0 + a * a * t3.cos());
        let m23 = m * (a * a / 3.0 + a * a * t3.cos() / 2.0);
        // Exact arithmetic differs only by rounding of a few operations on 0.05-sized terms.
        assert!((mm[(1, 1)] - m22).abs() <= 1e-15 && (mm[(1, 2)] - m23).abs() <= 1e-15);
        assert!((mm[(2, 2)] - m * a * a / 3.0).abs() <= 1e-15);
    }
}

#[test]
fn terms_together_equal_mass_bias_and_gravity_one_by_one() {
    // One evaluation of the sines and cosines feeds all three: the results
    // are the same floating-point operations, so they are equal bit for bit.
    let closed = ClosedForm::from_model(&paper_arm()).unwrap();
    let mut rng = SplitMix64::new(1616);
    for _ in 0..STATES {
        let (q, qd) = (random_vec(&mut rng, 3.0), random_vec(&mut rng, 2.0));
        let (m, b, g) = closed.terms(&q, &qd);
        assert_eq!(m, closed.mass(&q), "M at q = {q:?}");
        assert_eq!(b, closed.bias(&q, &qd), "b at q = {q:?}, q̇ = {qd:?}");
        assert_eq!(g, closed.gravity(&q), "G at q = {q:?}");
    }
}
