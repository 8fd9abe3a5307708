//! Physically consistent inertial parameters by the log-Cholesky
//! parametrisation (Rucker & Wensing, "Smooth parameterization of rigid-body
//! inertia", IEEE RA-L 7(2), 2022).
//!
//! A body's ten parameters are consistent when its pseudo-inertia
//! `J = [Σ h; hᵀ m]` (`Σ = ½ tr(Ī) 1 − Ī`, the second moment ∫ r rᵀ dm) is
//! positive semidefinite: then m ≥ 0 and the principal moments obey the
//! triangle inequalities. Writing `J = U Uᵀ` with
//!
//! ```text
//! U = e^α [e^d1 s12 s13 t1; 0 e^d2 s23 t2; 0 0 e^d3 t3; 0 0 0 1]
//! ```
//!
//! maps every θ = (α, d1, d2, d3, s12, s23, s13, t1, t2, t3) ∈ ℝ¹⁰ to a
//! positive definite J (m = e^{2α} > 0), and every positive definite J to
//! exactly one θ, so an unconstrained solver over θ (Levenberg–Marquardt
//! here) can only return consistent bodies.

use nalgebra::{Cholesky, DMatrix, DVector, Matrix3, Matrix4, Vector3};

use super::regressor::PER_BODY;

/// The pseudo-inertia of ten standard parameters.
pub fn pseudo_inertia(p: &[f64]) -> Matrix4<f64> {
    let i = Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]);
    let sigma = Matrix3::identity() * (0.5 * i.trace()) - i;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
    for a in 0..3 {
        j[(a, 3)] = p[1 + a];
        j[(3, a)] = p[1 + a];
    }
    j[(3, 3)] = p[0];
    j
}

/// The ten standard parameters of a pseudo-inertia (linear in J).
pub fn parameters_of_pseudo(j: &Matrix4<f64>) -> [f64; PER_BODY] {
    let sigma = j.fixed_view::<3, 3>(0, 0).into_owned();
    let i = Matrix3::identity() * sigma.trace() - sigma;
    [
        j[(3, 3)],
        j[(0, 3)],
        j[(1, 3)],
        j[(2, 3)],
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)],
    ]
}

/// The smallest eigenvalue of the pseudo-inertia relative to its largest:
/// the body is consistent when it is ≥ 0 (up to rounding, −1e-12).
pub fn consistency_margin(p: &[f64]) -> f64 {
    let e = pseudo_inertia(p).symmetric_eigenvalues();
    let top = e.amax();
    if top == 0.0 || !top.is_finite() {
        return f64::NEG_INFINITY;
    }
    e.min() / top
}

/// Whether ten parameters describe a physical body: m > 0 and J ⪰ 0 (to 1e-12 of its scale).
pub fn is_consistent(p: &[f64]) -> bool {
    p[0] > 0.0 && consistency_margin(p) >= -1e-12
}

/// U of θ.
fn upper(t: &[f64]) -> Matrix4<f64> {
    let e = t[0].exp();
    Matrix4::new(
        t[1].exp(),
        t[4],
        t[6],
        t[7],
        0.0,
        t[2].exp(),
        t[5],
        t[8],
        0.0,
        0.0,
        t[3].exp(),
        t[9],
        0.0,
        0.0,
        0.0,
        1.0,
    ) * e
}

/// The standard parameters of θ, and their 10 × 10 Jacobian ∂π/∂θ.
pub fn parameters_of_theta(t: &[f64]) -> ([f64; PER_BODY], [[f64; PER_BODY]; PER_BODY]) {
    let u = upper(t);
    let p = parameters_of_pseudo(&(u * u.transpose()));
    let mut jac = [[0.0; PER_BODY]; PER_BODY];
    let e = t[0].exp();
    // (row, column) of U that θ_k moves, for k ≥ 1; α scales all of U.
    const PLACES: [(usize, usize); 9] = [
        (0, 0),
        (1, 1),
        (2, 2),
        (0, 1),
        (1, 2),
        (0, 2),
        (0, 3),
        (1, 3),
        (2, 3),
    ];
    for k in 0..PER_BODY {
        let du = if k == 0 {
            u
        } else {
            let (r, c) = PLACES[k - 1];
            let mut du = Matrix4::zeros();
            // The diagonal entries are e^α e^d, the others e^α times θ.
            du[(r, c)] = if k <= 3 { u[(r, c)] } else { e };
            du
        };
        let dj = du * u.transpose() + u * du.transpose();
        let dp = parameters_of_pseudo(&dj);
        for (i, x) in dp.iter().enumerate() {
            jac[i][k] = *x;
        }
    }
    (p, jac)
}

/// θ of ten parameters whose pseudo-inertia is positive definite, else `None`.
pub fn theta_of(p: &[f64]) -> Option<[f64; PER_BODY]> {
    // J = U Uᵀ with U upper: the Cholesky factor of J with rows and columns reversed.
    let j = pseudo_inertia(p);
    let flip = Matrix4::from_fn(|r, c| j[(3 - r, 3 - c)]);
    let l = Cholesky::new(flip)?.unpack();
    let u = Matrix4::from_fn(|r, c| l[(3 - r, 3 - c)]);
    let e = u[(3, 3)];
    let t = [
        e.ln(),
        (u[(0, 0)] / e).ln(),
        (u[(1, 1)] / e).ln(),
        (u[(2, 2)] / e).ln(),
        u[(0, 1)] / e,
        u[(1, 2)] / e,
        u[(0, 2)] / e,
        u[(0, 3)] / e,
        u[(1, 3)] / e,
        u[(2, 3)] / e,
    ];
    t.iter().all(|x| x.is_finite()).then_some(t)
}

/// The nearest consistent body to ten parameters, for a starting point: J's
/// eigenvalues raised to at least `1e-6` of its largest (and a positive mass).
pub fn nearest_consistent(p: &[f64]) -> [f64; PER_BODY] {
    let eig = pseudo_inertia(p).symmetric_eigen();
    let top = eig.eigenvalues.amax().max(f64::MIN_POSITIVE);
    let floor = 1e-6 * top;
    let d = eig.eigenvalues.map(|x| x.max(floor));
    let j = eig.eigenvectors * Matrix4::from_diagonal(&d) * eig.eigenvectors.transpose();
    parameters_of_pseudo(&(0.5 * (j + j.transpose())))
}

/// A least-squares problem `min ½‖r(x)‖²` for Levenberg–Marquardt.
pub trait Residual {
    /// r(x) and its Jacobian.
    fn evaluate(&self, x: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>);
}

/// How a Levenberg–Marquardt solve ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Solve {
    /// The minimiser.
    pub x: DVector<f64>,
    /// ½‖r‖² there.
    pub cost: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// True when the relative step or the gradient fell below tolerance.
    pub converged: bool,
}

/// Levenberg–Marquardt with Marquardt's diagonal scaling: steps
/// `(JᵀJ + μ diag JᵀJ) δ = −Jᵀr`, μ shrunk by 3 after a step that lowers the
/// cost and raised by 4 after one that does not. It has converged when the
/// gradient is below `1e-14` of the cost's scale, when a step taken near
/// Gauss–Newton (μ ≤ 1) changes no entry by more than `1e-12` of (1 + |x|) (a
/// step under large μ is short because μ is large, and says nothing), or when
/// no step lowers the cost; else it stops after `max_iterations`.
pub fn levenberg_marquardt(
    problem: &dyn Residual,
    x0: DVector<f64>,
    max_iterations: usize,
) -> Solve {
    let mut x = x0;
    let (mut r, mut jac) = problem.evaluate(&x);
    let mut cost = 0.5 * r.norm_squared();
    let mut mu = 1e-3;
    let mut converged = false;
    let mut iterations = 0;
    while iterations < max_iterations && !converged {
        iterations += 1;
        let jtj = jac.tr_mul(&jac);
        let g = jac.tr_mul(&r);
        if g.amax() <= 1e-14 * (1.0 + cost) {
            converged = true;
            break;
        }
        loop {
            if mu > 1e20 {
                // No step lowers the cost: a minimum to rounding.
                converged = true;
                break;
            }
            let mut a = jtj.clone();
            for i in 0..a.nrows() {
                a[(i, i)] += mu * jtj[(i, i)].max(1e-300);
            }
            let Some(chol) = a.cholesky() else {
                mu *= 4.0;
                continue;
            };
            let step = -chol.solve(&g);
            let trial = &x + &step;
            let (rt, jt) = problem.evaluate(&trial);
            let ct = 0.5 * rt.norm_squared();
            if !(ct.is_finite() && ct < cost) {
                mu *= 4.0;
                continue;
            }
            let small = step
                .iter()
                .zip(x.iter())
                .all(|(d, xi)| d.abs() <= 1e-12 * (1.0 + xi.abs()));
            converged = mu <= 1.0 && small;
            x = trial;
            r = rt;
            jac = jt;
            cost = ct;
            mu = (mu / 3.0).max(1e-15);
            break;
        }
    }
    Solve {
        x,
        cost,
        iterations,
        converged,
    }
}

/// The first moment and centre of mass of ten parameters, and the inertia about the centre of mass.
pub fn com_and_inertia(p: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
    let h = Vector3::new(p[1], p[2], p[3]);
    let c = if p[0] > 0.0 {
        h / p[0]
    } else {
        Vector3::zeros()
    };
    let io = Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]);
    let shift = p[0] * (Matrix3::identity() * c.dot(&c) - c * c.transpose());
    (c, io - shift)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn theta_round_trips_and_its_jacobian_matches_differences() {
        // A box-like body off its centre: m 2, c (0.1, −0.05, 0.2).
        let p0 = [2.0, 0.2, -0.1, 0.4, 0.2, 0.01, -0.02, 0.25, 0.03, 0.1];
        assert!(is_consistent(&p0));
        let t = theta_of(&p0).expect("positive definite");
        let (p, jac) = parameters_of_theta(&t);
        for (a, b) in p.iter().zip(&p0) {
            assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        }
        // Central differences with h = 1e-6: truncation h²·|π'''| ≈ 1e-12, rounding ε/h ≈ 1e-10.
        for k in 0..PER_BODY {
            let (mut tp, mut tm) = (t, t);
            tp[k] += 1e-6;
            tm[k] -= 1e-6;
            let (pp, _) = parameters_of_theta(&tp);
            let (pm, _) = parameters_of_theta(&tm);
            for i in 0..PER_BODY {
                let fd = (pp[i] - pm[i]) / 2e-6;
                assert!(
                    (fd - jac[i][k]).abs() < 1e-8,
                    "∂π{i}/∂θ{k}: {fd} vs {}",
                    jac[i][k]
                );
            }
        }
    }

    #[test]
    fn a_body_breaking_the_triangle_inequality_is_inconsistent() {
        // Principal moments about the centre 1, 1, 3 at the origin: 3 > 1 + 1.
        let p = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 3.0];
        assert!(!is_consistent(&p));
        assert!(theta_of(&p).is_none());
        assert!(is_consistent(&nearest_consistent(&p)));
    }
}
