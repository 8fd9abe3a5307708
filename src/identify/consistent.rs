//! Physically consistent inertial parameters: a convex fit over the
//! pseudo-inertias.
//!
//! A body's ten parameters are consistent when its pseudo-inertia
//! `J = [Σ h; hᵀ m]` (`Σ = ½ tr(Ī) 1 − Ī`, the second moment ∫ r rᵀ dm) is
//! positive semidefinite: then m ≥ 0 and the principal moments obey the
//! triangle inequalities (Wensing, Kim & Slotine, IEEE RA-L 3(1), 2018).
//! J is linear in the parameters, so the set of consistent bodies is a
//! convex cone, and the fit ([`ConsistentFit`]) is a convex problem: the
//! data are quadratic, the [`GeometricPrior`] (the log-determinant
//! divergence, as in Lee, Wensing & Park, "Geometric robot dynamic
//! identification: a convex programming approach", IEEE T-RO 36(2), 2020)
//! is convex in J and infinite at the cone's boundary. Its one minimiser is
//! found by a barrier (interior-point) Newton method that keeps every
//! iterate strictly inside the cone.

use nalgebra::{Cholesky, DMatrix, DVector, Matrix3, Matrix4, Vector3};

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

/// Whether ten parameters have a positive definite pseudo-inertia (its Cholesky factor exists).
pub fn positive_definite(p: &[f64]) -> bool {
    Cholesky::new(pseudo_inertia(p)).is_some()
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

/// The geometric prior of one body: the log-determinant divergence of its
/// pseudo-inertia J from the reference's J₀,
///
/// ```text
/// D(J ‖ J₀) = tr(J₀⁻¹ J) − ln det(J₀⁻¹ J) − 4,
/// ```
///
/// the Bregman divergence of −ln det (Lee, Wensing & Park, T-RO 2020). It is
/// ≥ 0 and 0 only at J = J₀, convex in J (so in π), invariant under a change
/// of the body's frame (J ↦ T J Tᵀ for both), and it grows without bound
/// toward the boundary of physical consistency (a mass or a principal second
/// moment going to 0): a body the data do not see stays at its reference
/// instead of drifting to that boundary. To second order it is half the
/// squared affine-invariant distance of Lee & Park (IEEE RA-L 3(4), 2018);
/// a uniform scaling J = c J₀ (mass and inertia times c) lies at 4(c − 1 − ln c).
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricPrior {
    /// The reference body's ten parameters.
    body: [f64; PER_BODY],
    /// J₀⁻¹.
    inverse: Matrix4<f64>,
    /// ln det J₀.
    log_det: f64,
}

impl GeometricPrior {
    /// The prior toward the body of ten parameters, `None` if its pseudo-inertia is not positive definite.
    pub fn new(p: &[f64]) -> Option<Self> {
        let chol = Cholesky::new(pseudo_inertia(p))?;
        Some(GeometricPrior {
            body: std::array::from_fn(|i| p[i]),
            inverse: chol.inverse(),
            log_det: log_det(&chol),
        })
    }

    /// The prior toward a URDF body: the body itself when its pseudo-inertia
    /// is positive definite, else its [`nearest_consistent`] one, else (a
    /// massless body) 1 kg at the origin with second moments ½ kg·m²
    /// (J₀ = diag(½, ½, ½, 1)).
    pub fn toward(p: &[f64]) -> Self {
        Self::new(p)
            .or_else(|| Self::new(&nearest_consistent(p)))
            .unwrap_or_else(|| GeometricPrior {
                body: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0],
                inverse: Matrix4::from_diagonal(&nalgebra::Vector4::new(2.0, 2.0, 2.0, 1.0)),
                log_det: 3.0 * 0.5f64.ln(),
            })
    }

    /// The reference body's ten parameters.
    pub fn body(&self) -> &[f64; PER_BODY] {
        &self.body
    }

    /// D(J ‖ J₀) of ten parameters, `None` if their pseudo-inertia is not positive definite.
    pub fn divergence(&self, p: &[f64]) -> Option<f64> {
        let j = pseudo_inertia(p);
        let chol = Cholesky::new(j)?;
        Some((self.inverse * j).trace() - (log_det(&chol) - self.log_det) - 4.0)
    }
}

/// ln det J from J's Cholesky factor.
fn log_det(chol: &Cholesky<f64, nalgebra::Const<4>>) -> f64 {
    2.0 * (0..4).map(|i| chol.l_dirty()[(i, i)].ln()).sum::<f64>()
}

/// How the consistent fit's solve ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Solve {
    /// The minimiser.
    pub x: DVector<f64>,
    /// The objective F_w there (Φ_μ of the stage reached, if it stopped before the last).
    pub cost: f64,
    /// Newton steps taken, over all stages.
    pub iterations: usize,
    /// A bound on F(x) − min F: the last stage's Newton decrement λ², which
    /// bounds it once λ² ≤ μ/4 (μ = w/4; F/μ is self-concordant).
    pub gap: f64,
    /// True when the last stage ended with `gap` ≤ [`GAP_TOLERANCE`]·(1 + F) and ≤ μ/4.
    pub converged: bool,
}

/// The relative tolerance of the consistent fit: the solve has converged
/// when its [`Solve::gap`] is at most this times 1 + F (F in units of the
/// noise variance, χ²/2). Newton's decrement falls quadratically to rounding
/// (about 1e-16 of F): 1e-12 leaves a margin of four digits, and it moves the
/// answer by at most √(2·1e-12) = 1.4e-6 standard deviations of the data.
pub const GAP_TOLERANCE: f64 = 1e-12;

/// The least prior weight the fit uses: `--prior 0` (no prior) is solved as
/// this weight, whose pull is 1e-12 of a χ² unit per body scaled by e.
pub const LEAST_WEIGHT: f64 = 1e-12;

/// The consistent fit: over x = (π, the rest), with π ten standard
/// parameters a body, minimise
///
/// ```text
/// F_w(x) = ½‖A x − b‖² + ¼ w Σ_k D(J_k ‖ J⁰_k)
/// ```
///
/// (the weighted data, linear in x, and the [`GeometricPrior`] of every body;
/// the ¼ makes a uniform scaling by c cost ½ w ln² c to second order).
/// F_w is convex, strictly in π, infinite outside the cone of positive
/// definite pseudo-inertias, and its one minimiser is inside it.
///
/// Solved by a path-following barrier method: damped Newton steps on
///
/// ```text
/// Φ_μ(x) = ½‖A x − b‖² + Σ_k (¼ w (tr(J⁰_k⁻¹ J_k) + ln det J⁰_k − 4) − μ ln det J_k)
/// ```
///
/// for μ from [`Self::first_barrier`] down by tens to w/4, where Φ_μ is F_w
/// (the prior's own −ln det is the barrier). Φ_μ/μ is self-concordant (a
/// convex quadratic and linear terms plus the logarithmic barrier of the
/// cone, parameter ν = 4 per body), so damped Newton converges from any
/// interior start, quadratically in the end, and its decrement
/// λ² = gᵀH⁻¹g bounds Φ_μ − min Φ_μ once λ² ≤ μ/4. The Hessian is exact
/// (AᵀA and the barrier's μ tr(J⁻¹E_iJ⁻¹E_j), E_i = ∂J/∂π_i); the step solves
/// the least-squares form of Newton's equations by SVD (see `newton`), whose
/// condition is the square root of H's (the weights of an exact log make
/// H's 1e14 and more). Each step goes at most 0.99 of the way to the cone's
/// boundary and backtracks (Armijo 10⁻⁴) until Φ_μ falls. An intermediate
/// stage ends at λ² ≤ μ/4, the last at `gap` ≤ [`GAP_TOLERANCE`]·(1 + F),
/// or when rounding stops the decrement falling.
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

/// Φ_μ's pieces at one point.
struct Point {
    /// Φ_μ.
    value: f64,
    /// The data residual A x − b.
    residual: DVector<f64>,
    /// The bodies' Cholesky factors of J.
    factors: Vec<Cholesky<f64, nalgebra::Const<4>>>,
}

impl ConsistentFit<'_> {
    /// The prior weight used: w, at least [`LEAST_WEIGHT`].
    pub fn final_weight(&self) -> f64 {
        self.weight.max(LEAST_WEIGHT)
    }

    /// The barrier weight of the first stage from `x0`: the data's cost
    /// ½‖A x₀ − b‖² per unit of the barrier's parameter ν = 4 · bodies, so
    /// the barrier holds the start's bodies inside the cone against the data's
    /// pull, and at least the last stage's w/4; at most 1,000 times the
    /// larger of w/4 and ¼ (a barrier far stronger than the prior's trace term
    /// first grows every body by their ratio, one doubling a step).
    pub fn first_barrier(&self, x0: &DVector<f64>) -> f64 {
        let data = 0.5 * (self.a * x0 - self.b).norm_squared();
        let nu = 4.0 * self.priors.len().max(1) as f64;
        let c = 0.25 * self.final_weight();
        (data / nu).min(1e3 * c.max(0.25)).max(c)
    }

    /// Φ_μ at x; `None` outside the cone.
    fn point(&self, x: &DVector<f64>, mu: f64) -> Option<Point> {
        let c = 0.25 * self.final_weight();
        let residual = self.a * x - self.b;
        let mut value = 0.5 * residual.norm_squared();
        let mut factors = Vec::with_capacity(self.priors.len());
        for (k, prior) in self.priors.iter().enumerate() {
            let j = pseudo_inertia(&x.as_slice()[PER_BODY * k..PER_BODY * (k + 1)]);
            let chol = Cholesky::new(j)?;
            value += c * ((prior.inverse * j).trace() + prior.log_det - 4.0) - mu * log_det(&chol);
            factors.push(chol);
        }
        value.is_finite().then_some(Point {
            value,
            residual,
            factors,
        })
    }

    /// The Newton step of Φ_μ at `at`, and its decrement λ² = −gᵀs.
    ///
    /// With J = LLᵀ, S_i = L⁻¹E_iL⁻ᵀ and c = w/4, the barrier's Hessian
    /// μ tr(J⁻¹E_iJ⁻¹E_j) is μ⟨S_i, S_j⟩ (Frobenius), and the gradient of
    /// c tr(J₀⁻¹J) − μ ln det J is ⟨c P − μ 1, S_i⟩ with P = LᵀJ₀⁻¹L. Newton's
    /// equations are then the normal equations of the least squares
    /// `[A; √μ S] s ≈ [b − A x; √μ 1 − c P/√μ]` (a body's sixteen rows, one per
    /// entry of the 4 × 4 matrices), solved without forming the Hessian, with
    /// the columns scaled to unit norm (the data see some directions 1e9 times
    /// more sharply than the prior sees others, and a cut of the singular values
    /// relative to the largest would drop the latter).
    fn newton(&self, x: &DVector<f64>, at: &Point, mu: f64) -> Option<(DVector<f64>, f64)> {
        const ENTRIES: usize = 16;
        let (k, p) = (self.a.nrows(), x.len());
        let units = pseudo_units();
        let c = 0.25 * self.final_weight();
        let root = mu.sqrt();
        let rows = k + ENTRIES * self.priors.len();
        let mut m = DMatrix::zeros(rows, p);
        let mut rhs = DVector::zeros(rows);
        m.rows_mut(0, k).copy_from(self.a);
        rhs.rows_mut(0, k).copy_from(&(-&at.residual));
        let mut g = self.a.tr_mul(&at.residual);
        for (body, (prior, chol)) in self.priors.iter().zip(&at.factors).enumerate() {
            let l = chol.l_dirty().lower_triangle();
            let l_inverse = l.try_inverse()?;
            let target =
                Matrix4::identity() * root - l.transpose() * prior.inverse * l * (c / root);
            let (row, column) = (k + ENTRIES * body, PER_BODY * body);
            for (i, unit) in units.iter().enumerate() {
                let s = l_inverse * unit * l_inverse.transpose();
                for e in 0..ENTRIES {
                    m[(row + e, column + i)] = root * s[e];
                }
                g[column + i] -= root * s.dot(&target);
            }
            for e in 0..ENTRIES {
                rhs[row + e] = target[e];
            }
        }
        let norms: Vec<f64> = (0..p)
            .map(|i| match m.column(i).norm() {
                n if n > 0.0 => n,
                _ => 1.0,
            })
            .collect();
        for (i, n) in norms.iter().enumerate() {
            m.column_mut(i).unscale_mut(*n);
        }
        let svd = m.svd(true, true);
        let eps = rows.max(p) as f64 * f64::EPSILON * svd.singular_values.max();
        let mut step = svd.solve(&rhs, eps).ok()?;
        for (s, n) in step.iter_mut().zip(&norms) {
            *s /= n;
        }
        let decrement = -g.dot(&step);
        (step.iter().all(|v| v.is_finite()) && decrement.is_finite()).then_some((step, decrement))
    }

    /// The longest step along `step` that keeps every J ≻ 0, times 0.99, at most 1.
    fn fraction_to_boundary(&self, at: &Point, step: &DVector<f64>) -> f64 {
        let mut t: f64 = 1.0;
        for (k, chol) in at.factors.iter().enumerate() {
            let dj = pseudo_inertia(&step.as_slice()[PER_BODY * k..PER_BODY * (k + 1)]);
            // J + t ΔJ ≻ 0 ⇔ 1 + t L⁻¹ΔJL⁻ᵀ ≻ 0.
            let l = chol.l_dirty();
            let Some(half) = l.solve_lower_triangular(&dj) else {
                return 0.0;
            };
            let Some(s) = l.solve_lower_triangular(&half.transpose()) else {
                return 0.0;
            };
            let least = (0.5 * (s + s.transpose())).symmetric_eigenvalues().min();
            if least < 0.0 {
                t = t.min(-0.99 / least);
            }
        }
        t
    }

    /// The minimiser from a strictly consistent `x0`, in at most `max_iterations` Newton steps.
    pub fn solve(&self, x0: DVector<f64>, max_iterations: usize) -> Solve {
        let last = 0.25 * self.final_weight();
        let mut mu = self.first_barrier(&x0);
        let mut x = x0;
        let mut iterations = 0;
        let mut gap = f64::INFINITY;
        let Some(mut at) = self.point(&x, mu) else {
            return Solve {
                cost: f64::INFINITY,
                x,
                iterations,
                gap,
                converged: false,
            };
        };
        let tolerance = |value: f64| (GAP_TOLERANCE * (1.0 + value.abs())).min(0.25 * last);
        'stages: loop {
            let final_stage = mu <= last;
            // The least decrement of the stage, and the full steps since it last fell by half.
            let (mut best, mut stalled) = (f64::INFINITY, 0);
            loop {
                if iterations >= max_iterations {
                    break 'stages;
                }
                let Some((step, decrement)) = self.newton(&x, &at, mu) else {
                    break 'stages;
                };
                iterations += 1;
                if final_stage {
                    gap = decrement.max(0.0);
                    if gap <= tolerance(at.value) {
                        break 'stages;
                    }
                } else if decrement <= 0.25 * mu {
                    break;
                }
                let mut t = self.fraction_to_boundary(&at, &step);
                let full = t == 1.0;
                let mut moved = false;
                for _ in 0..60 {
                    let trial = &x + &step * t;
                    if let Some(p) = self.point(&trial, mu)
                        && p.value <= at.value - 1e-4 * t * decrement
                    {
                        (x, at, moved) = (trial, p, true);
                        break;
                    }
                    t *= 0.5;
                }
                // Rounding: no decrease along the Newton direction, or, in Newton's
                // quadratic region (λ² ≤ μ/4, where a full step squares λ²/μ),
                // three full steps in a row that do not halve the least decrement.
                // (Outside it the decrement may stay level for many steps: a body
                // far inside the cone, its J doubling every step toward the centre.)
                if decrement <= 0.5 * best {
                    (best, stalled) = (decrement, 0);
                } else if full && decrement <= 0.25 * mu {
                    stalled += 1;
                }
                if !moved || stalled == 3 {
                    if final_stage {
                        break 'stages;
                    }
                    break;
                }
            }
            mu = (mu * 0.1).max(last);
            match self.point(&x, mu) {
                Some(p) => at = p,
                None => break,
            }
        }
        let converged = gap <= tolerance(at.value);
        Solve {
            x,
            cost: at.value,
            iterations,
            gap,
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

    /// A box-like body off its centre: m 2, c (0.1, −0.05, 0.2).
    const BODY: [f64; PER_BODY] = [2.0, 0.2, -0.1, 0.4, 0.2, 0.01, -0.02, 0.25, 0.03, 0.1];

    #[test]
    fn the_geometric_prior_is_zero_at_its_body_and_prices_a_scaling_by_c_minus_one_minus_ln_c() {
        assert!(is_consistent(&BODY) && positive_definite(&BODY));
        let prior = GeometricPrior::new(&BODY).expect("positive definite");
        // Rounding of a 4 × 4 inverse and Cholesky factor of a body of scale 1: 1e-14.
        assert!(prior.divergence(&BODY).expect("inside").abs() < 1e-14);
        for c in [0.1, 0.5, 3.0, std::f64::consts::E] {
            let scaled: Vec<f64> = BODY.iter().map(|x| c * x).collect();
            let d = prior.divergence(&scaled).expect("inside");
            let exact = 4.0 * (c - 1.0 - f64::ln(c));
            assert!((d - exact).abs() < 1e-13, "c {c}: {d} vs {exact}");
        }
    }

    #[test]
    fn with_no_data_the_fit_is_the_prior_and_with_exact_data_it_is_the_data() {
        let prior = [GeometricPrior::new(&BODY).expect("positive definite")];
        // No data: F = ¼ w D, whose one minimiser is the reference body.
        let (a, b) = (DMatrix::zeros(0, PER_BODY), DVector::zeros(0));
        let start = DVector::from_fn(PER_BODY, |i, _| {
            if i == 0 || i == 4 || i == 7 || i == 9 {
                1.0
            } else {
                0.0
            }
        });
        let fit = ConsistentFit {
            a: &a,
            b: &b,
            priors: &prior,
            weight: 1.0,
        };
        let solved = fit.solve(start.clone(), 100);
        assert!(solved.converged, "{solved:?}");
        // The stop, λ² ≤ 1e-12, bounds ½ eᵀHe ≤ 1e-12 for the error e; H = ¼ tr(J⁻¹EᵢJ⁻¹Eⱼ)
        // has curvature ≥ ¼ / λ_max(J)² ≈ 0.057 (λ_max(J) ≈ 2.1, the mass), so |e| ≤ 6e-6.
        // (Measured 1.6e-10: the last step is quadratic.)
        for (x, y) in solved.x.iter().zip(&BODY) {
            assert!((x - y).abs() < 6e-6, "{x} vs {y}");
        }
        // Data that fix every parameter at a consistent body other than the prior's, with the
        // prior almost off: the fit is that body, to the prior's pull w/4·|∇D|/|A|², with
        // |∇D| = |J₀⁻¹ − J⁻¹| ≈ 20 here: 5e-10.
        let target = [1.0, 0.05, 0.0, 0.0, 0.1, 0.0, 0.0, 0.1, 0.0, 0.1];
        assert!(is_consistent(&target));
        let a = DMatrix::identity(PER_BODY, PER_BODY);
        let b = DVector::from_column_slice(&target);
        let fit = ConsistentFit {
            a: &a,
            b: &b,
            priors: &prior,
            weight: 1e-10,
        };
        let solved = fit.solve(start, 200);
        assert!(solved.converged, "{solved:?}");
        // The stop adds √(2·1e-12) = 1.4e-6 in the data's metric (|A| = 1) at most.
        for (x, y) in solved.x.iter().zip(&target) {
            assert!((x - y).abs() < 1.5e-6, "{x} vs {y}");
        }
    }

    #[test]
    fn a_body_breaking_the_triangle_inequality_is_inconsistent() {
        // Principal moments about the centre 1, 1, 3 at the origin: 3 > 1 + 1.
        let p = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 3.0];
        assert!(!is_consistent(&p));
        assert!(!positive_definite(&p));
        assert!(is_consistent(&nearest_consistent(&p)));
    }
}
