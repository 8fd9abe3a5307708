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
//! exactly one θ. θ gives the [`GeometricPrior`] its coordinates; the fit
//! itself ([`ConsistentFit`]) is a barrier method over π, which keeps every
//! iterate positive definite.

use nalgebra::{Cholesky, DMatrix, DVector, Matrix3, Matrix4, SMatrix, SVector, Vector3};

use super::regressor::{PER_BODY, inertia_of, parameters_of};
use crate::spatial::RigidInertia;

/// The pseudo-inertia of ten standard parameters.
pub fn pseudo_inertia(p: &[f64]) -> Matrix4<f64> {
    let body = inertia_of(p);
    let i = &body.rotational;
    let sigma = Matrix3::identity() * (0.5 * i.trace()) - i;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
    j.fixed_view_mut::<3, 1>(0, 3).copy_from(&body.first_moment);
    j.fixed_view_mut::<1, 3>(3, 0)
        .copy_from(&body.first_moment.transpose());
    j[(3, 3)] = body.mass;
    j
}

/// The ten standard parameters of a pseudo-inertia (linear in J).
pub fn parameters_of_pseudo(j: &Matrix4<f64>) -> [f64; PER_BODY] {
    let sigma = j.fixed_view::<3, 3>(0, 0).into_owned();
    parameters_of(&RigidInertia {
        mass: j[(3, 3)],
        first_moment: j.fixed_view::<3, 1>(0, 3).into_owned(),
        rotational: Matrix3::identity() * sigma.trace() - sigma,
    })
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
    for (k, du) in upper_derivatives(t, &u).iter().enumerate() {
        let dj = du * u.transpose() + u * du.transpose();
        let dp = parameters_of_pseudo(&dj);
        for (i, x) in dp.iter().enumerate() {
            jac[i][k] = *x;
        }
    }
    (p, jac)
}

/// The geometric prior of one body: the log-Cholesky distance (Lin, "Riemannian
/// geometry of symmetric positive definite matrices via Cholesky
/// decomposition", SIAM J. Matrix Anal. Appl. 40(4), 2019) of the body's
/// pseudo-inertia J to the reference's J₀, measured in J₀'s own frame.
///
/// With J₀ = U₀U₀ᵀ and J = UUᵀ (U of θ), `W = U₀⁻¹U` is the triangular
/// factor of `U₀⁻¹ J U₀⁻ᵀ`, which is the identity at J = J₀; the squared
/// distance is `Σᵢ ln² Wᵢᵢ + Σᵢ<ⱼ Wᵢⱼ²`, dimensionless, and a uniform scaling
/// J = c J₀ (mass and inertia times c) lies at |ln c|. Like the affine-invariant
/// distance of Lee & Park's geometric identification (IEEE RA-L 3(4), 2018) it
/// grows without bound toward the boundary of physical consistency (a mass
/// or a principal second moment going to 0), so a body the data do not see
/// stays near its reference instead of drifting to that boundary; unlike it,
/// it is a sum of squares in θ with `ln Wᵢᵢ` linear in θ, so
/// it is a sum of squares in θ with a closed-form Jacobian.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricPrior {
    u0_inverse: Matrix4<f64>,
    log_diagonal0: [f64; 4],
}

impl GeometricPrior {
    /// The prior toward the body of θ₀.
    pub fn new(theta0: &[f64]) -> Self {
        let u0 = upper(theta0);
        // U₀ is triangular with a positive diagonal: always invertible.
        let u0_inverse = u0.try_inverse().unwrap_or_else(Matrix4::identity);
        GeometricPrior {
            u0_inverse,
            log_diagonal0: log_diagonal(theta0),
        }
    }

    /// The ten residuals at θ (`ln Wᵢᵢ`, then `Wᵢⱼ`, i < j) and their Jacobian in θ.
    pub fn residuals(&self, t: &[f64]) -> ([f64; PER_BODY], [[f64; PER_BODY]; PER_BODY]) {
        let mut r = [0.0; PER_BODY];
        let mut jac = [[0.0; PER_BODY]; PER_BODY];
        let logs = log_diagonal(t);
        for i in 0..4 {
            r[i] = logs[i] - self.log_diagonal0[i];
            // ln Uᵢᵢ = α + dᵢ (i < 3), ln U₄₄ = α.
            jac[i][0] = 1.0;
            if i < 3 {
                jac[i][1 + i] = 1.0;
            }
        }
        let u = upper(t);
        let w = self.u0_inverse * u;
        for (k, &(a, b)) in PLACES[3..].iter().enumerate() {
            r[4 + k] = w[(a, b)];
        }
        for (m, du) in upper_derivatives(t, &u).iter().enumerate() {
            let dw = self.u0_inverse * du;
            for (k, &(a, b)) in PLACES[3..].iter().enumerate() {
                jac[4 + k][m] = dw[(a, b)];
            }
        }
        (r, jac)
    }
}

/// ln of U's diagonal at θ.
fn log_diagonal(t: &[f64]) -> [f64; 4] {
    [t[0] + t[1], t[0] + t[2], t[0] + t[3], t[0]]
}

/// ∂U/∂θₖ for the ten k.
fn upper_derivatives(t: &[f64], u: &Matrix4<f64>) -> [Matrix4<f64>; PER_BODY] {
    let e = t[0].exp();
    let mut out = [Matrix4::zeros(); PER_BODY];
    // α scales all of U.
    out[0] = *u;
    // The diagonal entries are e^α e^d, the others e^α times θ.
    for (k, &(r, c)) in PLACES.iter().enumerate() {
        out[k + 1][(r, c)] = if k < 3 { u[(r, c)] } else { e };
    }
    out
}

/// (row, column) of U that θₖ moves, for k ≥ 1: the diagonal (θ₁ … θ₃), then the strictly upper entries.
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

/// How the consistent fit's solve ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Solve {
    /// The minimiser.
    pub x: DVector<f64>,
    /// The objective there (without the barrier).
    pub cost: f64,
    /// Newton steps taken.
    pub iterations: usize,
    /// True when the last stage ended at its tolerance or at rounding (not at the step cap).
    pub converged: bool,
}

/// The consistent fit: over x = (π, the rest), with π ten standard
/// parameters a body, minimise
///
/// ```text
/// F(x) = ½‖A x − b‖² + ½ w Σ_k d²(J_k, J⁰_k)
/// ```
///
/// (the weighted data, linear in x, and the [`GeometricPrior`] of every body)
/// subject to every pseudo-inertia J_k(π) ≻ 0.
///
/// Solved by a barrier (interior-point) method: Newton steps on
/// `F − μ Σ_k ln det J_k` for μ from [`Self::first_barrier`] down by tens to [`Self::final_barrier`],
/// with the data's Hessian AᵀA exact, the barrier's exact
/// (`tr(J⁻¹ E_i J⁻¹ E_j)`, E_i = ∂J/∂π_i), the prior's by Gauss–Newton, and
/// a backtracking line search that keeps every J_k positive definite (its
/// Cholesky factor exists) and lowers the objective (Armijo, 10⁻⁴). A stage
/// ends when Newton's decrement is below 10⁻¹³ of the objective, or when
/// rounding stops it falling (three full steps that do not halve its best). Every
/// iterate, the answer included, is therefore physically consistent. The
/// data are quadratic in π, so Newton's model of them is exact however stiff
/// they are; a parametrisation such as θ (log-Cholesky) makes the same data
/// a curved valley, where Levenberg–Marquardt crawled (1,000 steps, residuals
/// of 1e-2 N·m left on an exact log).
pub struct ConsistentFit<'a> {
    /// The data's matrix (k × unknowns).
    pub a: &'a DMatrix<f64>,
    /// The data's right-hand side.
    pub b: &'a DVector<f64>,
    /// The prior of every body, in π's order.
    pub priors: &'a [GeometricPrior],
    /// The prior's weight w ≥ 0.
    pub weight: f64,
}

/// ∂J/∂π_i for the ten standard parameters (J is linear in π).
fn pseudo_units() -> [Matrix4<f64>; PER_BODY] {
    std::array::from_fn(|i| {
        let mut e = [0.0; PER_BODY];
        e[i] = 1.0;
        pseudo_inertia(&e)
    })
}

impl ConsistentFit<'_> {
    /// The barrier weight of the first stage: the prior's weight (at least
    /// 10⁻¹²). Where the data are flat the prior decides, and a barrier much
    /// stronger than it would first pull those directions to the cone's centre,
    /// to be walked back by many damped steps as μ falls through w.
    pub fn first_barrier(&self) -> f64 {
        self.weight.max(1e-12)
    }

    /// The barrier weight of the last stage: 10⁻¹⁰ of the first, so the
    /// barrier moves the answer by far less than the prior does.
    pub fn final_barrier(&self) -> f64 {
        1e-10 * self.first_barrier()
    }

    /// F(x) and, with `derivatives`, its gradient and (Gauss–Newton) Hessian,
    /// with μ times the barrier added; `None` outside the cone.
    fn model(
        &self,
        x: &DVector<f64>,
        mu: f64,
        derivatives: bool,
    ) -> Option<(f64, f64, DVector<f64>, DMatrix<f64>)> {
        let p = x.len();
        let units = pseudo_units();
        let residual = self.a * x - self.b;
        let mut cost = 0.5 * residual.norm_squared();
        let mut barrier = 0.0;
        let (mut g, mut h) = if derivatives {
            (self.a.tr_mul(&residual), self.a.tr_mul(self.a))
        } else {
            (DVector::zeros(0), DMatrix::zeros(0, 0))
        };
        for (k, prior) in self.priors.iter().enumerate() {
            let at = PER_BODY * k;
            let body = &x.as_slice()[at..at + PER_BODY];
            let theta = theta_of(body)?;
            let j = pseudo_inertia(body);
            let chol = Cholesky::new(j)?;
            barrier -= 2.0 * (0..4).map(|i| chol.l_dirty()[(i, i)].ln()).sum::<f64>();
            let (r, dr) = prior.residuals(&theta);
            cost += 0.5 * self.weight * r.iter().map(|v| v * v).sum::<f64>();
            if !derivatives {
                continue;
            }
            // The prior's Jacobian in π: ∂r/∂θ (∂π/∂θ)⁻¹.
            let (_, dp) = parameters_of_theta(&theta);
            let dp = SMatrix::<f64, PER_BODY, PER_BODY>::from_fn(|i, c| dp[i][c]);
            let dr = SMatrix::<f64, PER_BODY, PER_BODY>::from_fn(|i, c| dr[i][c]);
            let d = dr * dp.try_inverse()?;
            let r = SVector::<f64, PER_BODY>::from_column_slice(&r);
            let gp = d.transpose() * r * self.weight;
            let hp = d.transpose() * d * self.weight;
            // The barrier: ∂(−ln det J)/∂π_i = −tr(J⁻¹E_i), ∂² = tr(J⁻¹E_i J⁻¹E_j).
            let inverse = chol.inverse();
            let m: [Matrix4<f64>; PER_BODY] = std::array::from_fn(|i| inverse * units[i]);
            for i in 0..PER_BODY {
                g[at + i] += gp[i] - mu * m[i].trace();
                for c in 0..PER_BODY {
                    h[(at + i, at + c)] += hp[(i, c)] + mu * (m[i] * m[c]).trace();
                }
            }
        }
        debug_assert!(!derivatives || g.len() == p);
        Some((cost, barrier, g, h))
    }

    /// The minimiser from a strictly consistent `x0`, in at most `max_iterations` Newton steps.
    pub fn solve(&self, x0: DVector<f64>, max_iterations: usize) -> Solve {
        let mut x = x0;
        let mut iterations = 0;
        let mut mu = self.first_barrier();
        let last = self.final_barrier();
        let mut converged = false;
        let Some((mut cost, _, _, _)) = self.model(&x, mu, false) else {
            return Solve {
                cost: f64::INFINITY,
                x,
                iterations,
                converged,
            };
        };
        'stages: loop {
            // Newton's decrement falls quadratically until rounding holds it: a
            // stage ends at the tolerance, or after three full steps without halving its best.
            let (mut best, mut stalled, mut full) = (f64::INFINITY, 0, false);
            loop {
                if iterations >= max_iterations {
                    break 'stages;
                }
                let Some((c, barrier, g, mut h)) = self.model(&x, mu, true) else {
                    break 'stages;
                };
                let value = c + mu * barrier;
                // The barrier's Hessian is positive definite in π (J is a bijective
                // linear map of π), so h is; should rounding say otherwise, each
                // diagonal entry is raised by 1e-12 of itself.
                let newton = match h.clone().cholesky() {
                    Some(c) => c,
                    None => {
                        for i in 0..h.nrows() {
                            h[(i, i)] *= 1.0 + 1e-12;
                        }
                        match h.cholesky() {
                            Some(c) => c,
                            None => break 'stages,
                        }
                    }
                };
                let step = -newton.solve(&g);
                let decrement = -g.dot(&step);
                iterations += 1;
                if decrement <= 1e-13 * (1.0 + value.abs()) {
                    break;
                }
                if decrement > 0.5 * best && full {
                    stalled += 1;
                    if stalled == 3 {
                        break;
                    }
                } else if decrement <= 0.5 * best {
                    (best, stalled) = (decrement, 0);
                }
                let mut t = 1.0;
                let mut moved = false;
                for _ in 0..60 {
                    let trial = &x + &step * t;
                    if let Some((ct, bt, _, _)) = self.model(&trial, mu, false)
                        && ct + mu * bt <= value - 1e-4 * t * decrement
                    {
                        x = trial;
                        cost = ct;
                        moved = true;
                        full = t == 1.0;
                        break;
                    }
                    t *= 0.5;
                }
                if !moved {
                    // No decrease along the Newton direction: the minimum to rounding.
                    break;
                }
            }
            if mu <= last {
                converged = true;
                break;
            }
            mu = (mu * 0.1).max(last);
        }
        Solve {
            x,
            cost,
            iterations,
            converged,
        }
    }
}

/// The centre of mass of ten parameters, and the inertia about the centre of mass.
pub fn com_and_inertia(p: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
    let body = inertia_of(p);
    let c = if body.mass > 0.0 {
        body.first_moment / body.mass
    } else {
        Vector3::zeros()
    };
    let shift = body.mass * (Matrix3::identity() * c.dot(&c) - c * c.transpose());
    (c, body.rotational - shift)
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
    fn the_geometric_prior_measures_a_scaling_by_its_log_and_its_jacobian_matches_differences() {
        let p0 = [2.0, 0.2, -0.1, 0.4, 0.2, 0.01, -0.02, 0.25, 0.03, 0.1];
        let t0 = theta_of(&p0).expect("positive definite");
        let prior = GeometricPrior::new(&t0);
        let (r, _) = prior.residuals(&t0);
        assert!(r.iter().all(|x| x.abs() < 1e-14), "{r:?}");
        // J = 3 J₀: W = √3 I, so the distance is |ln 3| (rounding of the Cholesky factor: 1e-14).
        let scaled: Vec<f64> = p0.iter().map(|x| 3.0 * x).collect();
        let (r, _) = prior.residuals(&theta_of(&scaled).expect("positive definite"));
        let d = r.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((d - 3f64.ln()).abs() < 1e-13, "{d}");
        // Away from J₀, central differences with h = 1e-6 (truncation 1e-12, rounding 1e-10).
        let t: Vec<f64> = t0
            .iter()
            .enumerate()
            .map(|(i, x)| x + 0.1 * (i as f64 - 4.0))
            .collect();
        let (_, jac) = prior.residuals(&t);
        for k in 0..PER_BODY {
            let (mut tp, mut tm) = (t.clone(), t.clone());
            tp[k] += 1e-6;
            tm[k] -= 1e-6;
            let (rp, _) = prior.residuals(&tp);
            let (rm, _) = prior.residuals(&tm);
            for i in 0..PER_BODY {
                let fd = (rp[i] - rm[i]) / 2e-6;
                assert!(
                    (fd - jac[i][k]).abs() < 1e-8,
                    "∂r{i}/∂θ{k}: {fd} vs {}",
                    jac[i][k]
                );
            }
        }
        // Toward the boundary (the mass to 0 with the rest fixed in θ) the distance grows without bound.
        let mut far = t0;
        far[0] -= 20.0;
        let (r, _) = prior.residuals(&far);
        assert!(r[3].abs() >= 20.0 - 1e-12, "{r:?}");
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
