//! Each printed term of eqs (16)–(30) against the correct derivation
//! (`closed-form`) at random states: the outcome found is asserted term by term.

use armcheck::paper::ClosedForm;
use armcheck::paper::PaperPrinted;
use armcheck::rng::SplitMix64;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::Vector3;

const STATES: usize = 1000;

/// Largest error over the states, relative to the largest correct value (the term's scale).
struct Gap {
    max_abs: f64,
    min_abs: f64,
    scale: f64,
}

impl Gap {
    fn relative(&self) -> f64 {
        self.max_abs / self.scale.max(f64::MIN_POSITIVE)
    }
}

/// The paper's arm with link 2 a uniform rod of another mass (kg).
fn arm(link2_mass: f64) -> (ClosedForm, PaperPrinted) {
    let text = std::fs::read_to_string("urdf/spherical_arm.urdf").unwrap();
    let link2 = "<mass value=\"2.5\"/>\n      <inertia ixx=\"1e-9\" ixy=\"0\" ixz=\"0\" iyy=\"0.0046875\" iyz=\"0\" izz=\"0.0046875\"/>";
    let rod = link2_mass * 0.15 * 0.15 / 12.0;
    let edited = text.replacen(
        link2,
        &format!(
            "<mass value=\"{link2_mass}\"/>\n      <inertia ixx=\"1e-9\" ixy=\"0\" ixz=\"0\" iyy=\"{rod}\" iyz=\"0\" izz=\"{rod}\"/>"
        ),
        1,
    );
    assert!(text.contains(link2));
    let model = ArmModel::from_urdf_str(&edited, "arm.urdf", &LoadOptions::default()).unwrap();
    (
        ClosedForm::from_model(&model).unwrap(),
        PaperPrinted::from_model(&model).unwrap(),
    )
}

/// Compares one term (picked by `term` from the model outputs) at random states.
fn gap(
    cf: &ClosedForm,
    pp: &PaperPrinted,
    term: impl Fn(&dyn Terms, &Vector3<f64>, &Vector3<f64>) -> f64,
) -> Gap {
    let mut rng = SplitMix64::new(16);
    let mut g = Gap {
        max_abs: 0.0,
        min_abs: f64::INFINITY,
        scale: 0.0,
    };
    for _ in 0..STATES {
        let q = Vector3::from_fn(|_, _| rng.uniform(-3.1, 3.1));
        let qd = Vector3::from_fn(|_, _| rng.uniform(-2.0, 2.0));
        let (right, printed) = (term(cf, &q, &qd), term(pp, &q, &qd));
        let err = (right - printed).abs();
        g.max_abs = g.max_abs.max(err);
        g.min_abs = g.min_abs.min(err);
        g.scale = g.scale.max(right.abs());
    }
    g
}

/// The three matrices of (15), from either model.
trait Terms {
    fn m(&self, q: &Vector3<f64>, r: usize, c: usize) -> f64;
    fn v(&self, q: &Vector3<f64>, qd: &Vector3<f64>, r: usize) -> f64;
    fn g(&self, q: &Vector3<f64>, r: usize) -> f64;
}

impl Terms for ClosedForm {
    fn m(&self, q: &Vector3<f64>, r: usize, c: usize) -> f64 {
        self.mass(q)[(r, c)]
    }
    fn v(&self, q: &Vector3<f64>, qd: &Vector3<f64>, r: usize) -> f64 {
        self.bias(q, qd)[r]
    }
    fn g(&self, q: &Vector3<f64>, r: usize) -> f64 {
        self.gravity(q)[r]
    }
}

impl Terms for PaperPrinted {
    fn m(&self, q: &Vector3<f64>, r: usize, c: usize) -> f64 {
        self.mass(q)[(r, c)]
    }
    fn v(&self, q: &Vector3<f64>, qd: &Vector3<f64>, r: usize) -> f64 {
        self.coriolis_vector(q, qd)[r]
    }
    fn g(&self, q: &Vector3<f64>, r: usize) -> f64 {
        self.gravity(q)[r]
    }
}

/// The shipped rods carry a 1e-9 kg·m² polar inertia that the print (ideal
/// rods) leaves out: it moves M11 and V by ≤ 4e-9 against scales ≥ 0.05, so
/// "holds" means within 1e-7 of the term's scale.
const HOLDS: f64 = 1e-7;

#[test]
fn mass_matrix_terms() {
    let (cf, pp) = arm(2.5);
    // (17) M11 holds: the URDF's link-1 inertia is the print's ½ m1 (a1² + a2²).
    assert!(gap(&cf, &pp, |t, q, _| t.m(q, 0, 0)).relative() <= HOLDS);
    // (18), (19) M12 = M13 = 0 hold exactly.
    for (r, c) in [(0, 1), (0, 2), (1, 0), (2, 0)] {
        assert_eq!(gap(&cf, &pp, |t, q, _| t.m(q, r, c)).max_abs, 0.0);
    }
    // (20) M22 and (22) M33 hold to rounding.
    assert!(gap(&cf, &pp, |t, q, _| t.m(q, 1, 1)).relative() <= 1e-14);
    assert!(gap(&cf, &pp, |t, q, _| t.m(q, 2, 2)).relative() <= 1e-14);
    // (21) M23 is wrong at every state: the print adds a2² m3 = 0.05625 and
    // takes ⅓ for ½ on a2 a3 m3 C3, an error of m a² (1 − C3/6) ≥ 0.0469.
    let m23 = gap(&cf, &pp, |t, q, _| t.m(q, 1, 2));
    assert!(
        m23.min_abs >= 0.0468 && m23.max_abs <= 0.0657,
        "M23 error range {} .. {}",
        m23.min_abs,
        m23.max_abs
    );
}

#[test]
fn coriolis_terms_hold_when_m2_equals_m3() {
    let (cf, pp) = arm(2.5);
    for r in 0..3 {
        let v = gap(&cf, &pp, |t, q, qd| t.v(q, qd, r));
        assert!(
            v.relative() <= HOLDS,
            "V{}1 off by {} of its scale",
            r + 1,
            v.relative()
        );
    }
}

#[test]
fn v11_needs_m2_equal_to_m3() {
    // With m2 = 1.5 kg, (24)'s −(4/3) m2 a2² sin 2θ2 should be −(⅓ m2 + m3) a2² sin 2θ2:
    // the coefficients differ by (m3 − m2) a2² = 0.0225, a large part of V11's scale.
    let (cf, pp) = arm(1.5);
    let v11 = gap(&cf, &pp, |t, q, qd| t.v(q, qd, 0));
    assert!(
        v11.relative() > 0.1,
        "V11 relative error {}",
        v11.relative()
    );
    // V21 and V31 carry m2 correctly, so they still hold.
    for r in 1..3 {
        assert!(gap(&cf, &pp, |t, q, qd| t.v(q, qd, r)).relative() <= HOLDS);
    }
}

#[test]
fn gravity_terms_hold() {
    for mass in [2.5, 1.5] {
        let (cf, pp) = arm(mass);
        for r in 0..3 {
            // Same products in another order: rounding only.
            assert!(
                gap(&cf, &pp, |t, q, _| t.g(q, r)).max_abs <= 1e-13,
                "G{}1",
                r + 1
            );
        }
    }
}
