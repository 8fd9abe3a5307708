//! The continuous algebraic Riccati equation (CARE)
//!
//! ```text
//! AᵀS + SA − S B R⁻¹ Bᵀ S + Q = 0,   K = R⁻¹ Bᵀ S,   A − BK Hurwitz,
//! ```
//!
//! solved by the matrix sign function of the Hamiltonian (Gardiner & Laub
//! 1986, with determinant scaling, Byers 1987) and polished by Newton–Kleinman
//! steps in residual form (each a Lyapunov solve, [`super::lyapunov`]).

use nalgebra::{Complex, DMatrix, DVector, Schur};
use thiserror::Error;

use super::lyapunov::solve_lyapunov;

/// Why the CARE could not be solved.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CareError {
    /// A matrix has the wrong shape.
    #[error("{what} is {got_rows}×{got_cols}, expected {rows}×{cols}")]
    WrongSize {
        /// What was checked.
        what: &'static str,
        /// Rows expected.
        rows: usize,
        /// Columns expected.
        cols: usize,
        /// Rows given.
        got_rows: usize,
        /// Columns given.
        got_cols: usize,
    },
    /// A matrix has an entry that is NaN or infinite.
    #[error("{what} has a non-finite entry")]
    NotFinite {
        /// What was checked.
        what: &'static str,
    },
    /// A weight that must be symmetric is not.
    #[error("{what} is not symmetric: ‖{what} − {what}ᵀ‖_F = {asymmetry:e}")]
    NotSymmetric {
        /// What was checked.
        what: &'static str,
        /// The largest asymmetry.
        asymmetry: f64,
    },
    /// R has an eigenvalue that is not positive.
    #[error("R is not positive definite: smallest eigenvalue {}", crate::number::Num(*min_eigenvalue))]
    RNotPositiveDefinite {
        /// The smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// Q has a negative eigenvalue.
    #[error("Q is not positive semidefinite: smallest eigenvalue {min_eigenvalue:e}")]
    QNotPositiveSemidefinite {
        /// The smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// A mode with Re λ ≥ 0 that B cannot move (PBH test).
    #[error("(A, B) is not stabilisable: the mode λ = {re} + {im}i is not controllable")]
    NotStabilisable {
        /// Real part.
        re: f64,
        /// Imaginary part.
        im: f64,
    },
    /// A mode with Re λ ≥ 0 that Q does not see (PBH test).
    #[error("(A, Q^½) is not detectable: the mode λ = {re} + {im}i is not observable")]
    NotDetectable {
        /// Real part.
        re: f64,
        /// Imaginary part.
        im: f64,
    },
    /// A matrix has an entry so large that its square overflows.
    #[error(
        "{what} has the entry {value:e}; entries beyond {limit:e} overflow the solver (their squares exceed f64)"
    )]
    TooLarge {
        /// What was checked.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// An eigenvalue or singular value iteration did not converge.
    #[error("the {what} did not converge in {iterations} iterations")]
    DecompositionFailed {
        /// What was checked.
        what: &'static str,
        /// Iterations used.
        iterations: usize,
    },
    /// The sign-function iteration did not converge.
    #[error(
        "the matrix sign iteration did not converge in {iterations} steps (last change {change:e})"
    )]
    NotConverged {
        /// Iterations used.
        iterations: usize,
        /// The last change.
        change: f64,
    },
    /// A linear solve met a singular matrix.
    #[error("the {what} is singular")]
    Singular {
        /// What was checked.
        what: &'static str,
    },
    /// The computed S has a negative eigenvalue.
    #[error("the computed S is not positive semidefinite: smallest eigenvalue {min_eigenvalue:e}")]
    SNotPositiveSemidefinite {
        /// The smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// The computed closed loop is not stable.
    #[error("the closed loop A − BK has the pole {re} + {im}i with Re ≥ 0")]
    NotStabilising {
        /// Real part.
        re: f64,
        /// Imaginary part.
        im: f64,
    },
}

/// The stabilising solution of the CARE and what it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct CareSolution {
    /// S (symmetric, positive semidefinite).
    pub s: DMatrix<f64>,
    /// The optimal gain K = R⁻¹ Bᵀ S.
    pub k: DMatrix<f64>,
    /// Eigenvalues of A − BK, sorted by real part then imaginary part.
    pub poles: Vec<Complex<f64>>,
    /// ‖AᵀS + SA − SBR⁻¹BᵀS + Q‖_F.
    pub residual: f64,
    /// The residual over ‖Q‖_F + 2‖AᵀS‖_F + ‖SBR⁻¹BᵀS‖_F.
    pub relative_residual: f64,
    /// Sign-function iterations taken.
    pub sign_iterations: usize,
    /// Newton–Kleinman refinement steps taken.
    pub newton_steps: usize,
}

/// Most sign-function iterations before giving up (the scaled iteration
/// needs about 10 to 20 on well-posed problems).
const MAX_SIGN_ITERATIONS: usize = 100;
/// Most Newton–Kleinman refinement steps (each squares the error; 2 to 3 suffice).
const MAX_NEWTON_STEPS: usize = 5;
/// Most sweeps of an eigenvalue or SVD iteration (nalgebra's default is
/// unlimited, and a matrix near overflow made it spin); well-posed problems
/// of this size need a few dozen.
const MAX_DECOMPOSITION_ITERATIONS: usize = 10_000;

/// The deflation tolerance [`eigenvalues`] falls back to when ε does not
/// converge (clustered eigenvalues).
const CLUSTER_TOLERANCE: f64 = 1e-12;

/// Solves AᵀS + SA − S B R⁻¹ Bᵀ S + Q = 0 for the stabilising S.
///
/// Sizes: A n×n, B n×m, Q n×n (symmetric PSD), R m×m (symmetric PD), with
/// every entry finite, and those of A and B at most [`max_entry`] in magnitude
/// (Q and R are scaled first; after scaling, every matrix is held to it).
/// (A, B) must be stabilisable and (A, Q^½) detectable; both are checked by
/// the PBH rank test on scale-free forms of the matrices (see `check_pbh`).
/// The definiteness tests of Q and R are made on Q/max|Qᵢⱼ| and R/max|Rᵢⱼ|,
/// with the threshold 100 ε ‖·‖_F, so they do not depend on the units.
/// The equation is solved in balanced coordinates (see the body), which have
/// the same S and K in exact arithmetic; `relative_residual` is measured
/// there, `residual` in the original coordinates.
/// The Lyapunov solves of the refinement are Bartels–Stewart's (O(n³); see
/// [`super::lyapunov`]).
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<CareSolution, CareError> {
    let (n, m) = (a.nrows(), b.ncols());
    check_size("A", a, n, n)?;
    check_size("B", b, n, m)?;
    check_size("Q", q, n, n)?;
    check_size("R", r, m, m)?;
    let (q_unit, q_scale) = unit_scaled(q);
    check_symmetric("Q", &q_unit, q_scale)?;
    check_r(r)?;
    let q_min = min_eigenvalue(&q_unit)?;
    if q_min < -symmetric_tolerance(&q_unit) {
        return Err(CareError::QNotPositiveSemidefinite {
            min_eigenvalue: q_min * q_scale,
        });
    }
    check_pbh(a, b, &q_unit)?;

    // Tried in turn until one succeeds: the problem as given; balanced by A
    // with the weights scaled; balanced to even out the diagonals of G and
    // Q. The first error is reported when all fail.
    let identity = DVector::from_element(a.nrows(), 1.0);
    solve_scaled(a, b, q, r, &identity, false).or_else(|first| {
        solve_scaled(a, b, q, r, &balancing(a), true)
            .or_else(|_| solve_scaled(a, b, q, r, &hamiltonian_balancing(a, b, r, q), true))
            .map_err(|_| first)
    })
}

/// The CARE solved in the coordinates x = D x̂ (D diagonal of powers of two,
/// so exact), with (Q̂, R̂) = (DQD, R)/ρ, ρ = max(max|Rᵢⱼ|,
/// √(max|Q̂ᵢⱼ|·max|Rᵢⱼ|)), which keeps Ŝ of order one whether R or Q dominates. Then S = ρ D⁻¹ŜD⁻¹ and K = K̂ D⁻¹,
/// the same S and K in exact arithmetic. Without `scale_weights`, ρ = 1.
fn solve_scaled(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    d: &DVector<f64>,
    scale_weights: bool,
) -> Result<CareSolution, CareError> {
    let n = a.nrows();
    let limit = max_entry(n);
    let d_inv = d.map(|v| 1.0 / v);
    let a_hat = scaled(&d_inv, a, d);
    let b_hat = scaled(&d_inv, b, &DVector::from_element(b.ncols(), 1.0));
    let q_hat = scaled(d, q, d);
    // S grows like R when R dominates (R → ∞: the least-effort stabiliser)
    // and like √(QR) when Q does.
    let rho = if scale_weights {
        r.amax().max(q_hat.amax().sqrt() * r.amax().sqrt())
    } else {
        1.0
    };
    let q_hat = q_hat / rho;
    let r_hat = r / rho;
    for (what, x) in [("A", &a_hat), ("B", &b_hat), ("Q", &q_hat), ("R", &r_hat)] {
        check_magnitude(what, x, limit)?;
    }
    let r_inv = r_hat
        .clone()
        .cholesky()
        .ok_or(CareError::Singular { what: "scaled R" })?
        .inverse();
    let g = &b_hat * &r_inv * b_hat.transpose();
    check_magnitude("B R⁻¹ Bᵀ", &g, limit)?;
    let (s0, sign_iterations) = sign_function_solution(&a_hat, &g, &q_hat)?;
    let (s_hat, newton_steps) = newton_kleinman(&a_hat, &g, &q_hat, s0)?;
    check_finite_result("S", &s_hat)?;

    let s_min = min_eigenvalue(&s_hat)?;
    if s_min < -1e-9 * s_hat.norm() {
        return Err(CareError::SNotPositiveSemidefinite {
            min_eigenvalue: s_min * rho,
        });
    }
    let k_hat = &r_inv * b_hat.transpose() * &s_hat;
    check_finite_result("K", &k_hat)?;
    // A − BK = D (Â − B̂K̂) D⁻¹: the same poles.
    let poles = eigenvalues(
        &(&a_hat - &b_hat * &k_hat),
        "eigenvalue iteration of A − BK",
    )?;
    if let Some(p) = poles.iter().find(|p| p.re >= 0.0) {
        return Err(CareError::NotStabilising { re: p.re, im: p.im });
    }
    let res_hat = residual(&a_hat, &g, &q_hat, &s_hat);
    let res = frobenius(&scaled(&d_inv, &res_hat, &d_inv)) * rho;
    let scale =
        q_hat.norm() + 2.0 * (a_hat.transpose() * &s_hat).norm() + (&s_hat * &g * &s_hat).norm();
    let res_hat = res_hat.norm();
    let s = scaled(&d_inv, &s_hat, &d_inv) * rho;
    let k = scaled(&DVector::from_element(b.ncols(), 1.0), &k_hat, &d_inv);
    check_finite_result("S", &s)?;
    check_finite_result("K", &k)?;
    Ok(CareSolution {
        relative_residual: if scale > 0.0 {
            res_hat / scale
        } else {
            res_hat
        },
        residual: res,
        s,
        k,
        poles,
        sign_iterations,
        newton_steps,
    })
}

/// diag(left) · X · diag(right).
fn scaled(left: &DVector<f64>, x: &DMatrix<f64>, right: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| left[i] * x[(i, j)] * right[j])
}

/// ‖X‖_F without overflow of the squares.
fn frobenius(x: &DMatrix<f64>) -> f64 {
    let largest = x.amax();
    if largest > 0.0 {
        largest * (x / largest).norm()
    } else {
        0.0
    }
}

/// The diagonal D of a Parlett–Reinsch balancing of A (powers of two, so that
/// D⁻¹AD is exact), computed on A over its largest entry so that the row and
/// column norms cannot overflow.
fn balancing(a: &DMatrix<f64>) -> DVector<f64> {
    let (mut unit, _) = unit_scaled(a);
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut unit)
}

/// D for the solve: the balancing of A, then, for each state i that both
/// G = B R⁻¹ Bᵀ and Q weigh, the power of two that makes the diagonal
/// entries Ĝᵢᵢ = Gᵢᵢ/dᵢ² and Q̂ᵢᵢ = Qᵢᵢ dᵢ² equal. A link of 1e9 kg beside
/// one of 1 kg spreads G over 18 orders; this gathers it.
fn hamiltonian_balancing(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> DVector<f64> {
    let mut d = balancing(a);
    let (r_unit, r_scale) = unit_scaled(r);
    let Some(r_inv) = r_unit.cholesky().map(|c| c.inverse()) else {
        return d;
    };
    for i in 0..d.len() {
        // Gᵢᵢ = bᵢ R⁻¹ bᵢᵀ of row i of B.
        let row = b.row(i);
        let g_ii = (row * &r_inv * row.transpose())[(0, 0)] / r_scale;
        let q_ii = q[(i, i)];
        if g_ii > 0.0 && q_ii > 0.0 && g_ii.is_finite() {
            let quarter = 0.25 * (g_ii.log2() - q_ii.log2());
            d[i] = 2f64.powi(quarter.round() as i32);
        }
    }
    d
}

/// Largest entry accepted in the matrices of an n-state problem: the solver
/// forms Frobenius norms and products of 2n × 2n matrices, whose sums of
/// squares (at most 4n² of them, and 2n terms in a product) must stay below
/// f64::MAX; √(f64::MAX / 64n²) leaves a factor 16 to spare (4.2e152 at n = 4).
pub fn max_entry(n: usize) -> f64 {
    let n = n.max(1) as f64;
    (f64::MAX / (64.0 * n * n)).sqrt()
}

/// Entries must be finite and at most `limit`.
fn check_magnitude(what: &'static str, x: &DMatrix<f64>, limit: f64) -> Result<(), CareError> {
    check_finite_result(what, x)?;
    let largest = x.amax();
    if largest > limit {
        return Err(CareError::TooLarge {
            what,
            value: largest,
            limit,
        });
    }
    Ok(())
}

fn check_size(
    what: &'static str,
    x: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), CareError> {
    if x.shape() != (rows, cols) {
        return Err(CareError::WrongSize {
            what,
            rows,
            cols,
            got_rows: x.nrows(),
            got_cols: x.ncols(),
        });
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(CareError::NotFinite { what });
    }
    // A and B enter products unscaled; Q and R are scaled before they do.
    if matches!(what, "A" | "B") {
        check_magnitude(what, x, max_entry(rows))?;
    }
    Ok(())
}

/// An intermediate result must be finite (it can overflow for extreme inputs).
fn check_finite_result(what: &'static str, x: &DMatrix<f64>) -> Result<(), CareError> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(CareError::NotFinite { what })
    }
}

/// X / max|Xᵢⱼ| and max|Xᵢⱼ| (X itself and 1 when X is zero).
/// R as [`solve_care`] needs it: symmetric and positive definite, judged
/// on R/max|Rᵢⱼ| with the threshold 100 ε ‖·‖_F.
pub(crate) fn check_r(r: &DMatrix<f64>) -> Result<(), CareError> {
    let (r_unit, r_scale) = unit_scaled(r);
    check_symmetric("R", &r_unit, r_scale)?;
    let r_min = min_eigenvalue(&r_unit)?;
    if r_min <= symmetric_tolerance(&r_unit) {
        return Err(CareError::RNotPositiveDefinite {
            min_eigenvalue: r_min * r_scale,
        });
    }
    Ok(())
}

fn unit_scaled(x: &DMatrix<f64>) -> (DMatrix<f64>, f64) {
    let largest = x.amax();
    if largest > 0.0 {
        (x / largest, largest)
    } else {
        (x.clone(), 1.0)
    }
}

/// An orthonormal basis of the column space of X: the left singular vectors
/// whose singular values exceed n·ε·σ_max (the numerical rank; X is divided
/// by its largest entry first).
fn range_basis(x: &DMatrix<f64>) -> Result<DMatrix<f64>, CareError> {
    let (unit, _) = unit_scaled(x);
    check_finite_result("scaled PBH matrix", &unit)?;
    let svd = unit
        .try_svd(true, false, f64::EPSILON, MAX_DECOMPOSITION_ITERATIONS)
        .ok_or(CareError::DecompositionFailed {
            what: "range singular value iteration",
            iterations: MAX_DECOMPOSITION_ITERATIONS,
        })?;
    let largest = svd.singular_values.max();
    let floor = x.nrows().max(x.ncols()) as f64 * f64::EPSILON * largest;
    let u = svd.u.ok_or(CareError::DecompositionFailed {
        what: "range singular value iteration",
        iterations: MAX_DECOMPOSITION_ITERATIONS,
    })?;
    let kept: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&j| largest > 0.0 && svd.singular_values[j] > floor)
        .collect();
    Ok(u.select_columns(&kept))
}

/// Rounding-level tolerance for a symmetric weight: 100 ε ‖X‖_F.
fn symmetric_tolerance(x: &DMatrix<f64>) -> f64 {
    100.0 * f64::EPSILON * x.norm()
}

/// Symmetry of `x` = X / `scale`, judged on `x`, reported for X.
fn check_symmetric(what: &'static str, x: &DMatrix<f64>, scale: f64) -> Result<(), CareError> {
    let asymmetry = (x - x.transpose()).norm();
    if asymmetry > symmetric_tolerance(x) {
        return Err(CareError::NotSymmetric {
            what,
            asymmetry: asymmetry * scale,
        });
    }
    Ok(())
}

fn min_eigenvalue(x: &DMatrix<f64>) -> Result<f64, CareError> {
    x.clone()
        .try_symmetric_eigen(f64::EPSILON, MAX_DECOMPOSITION_ITERATIONS)
        .map(|e| e.eigenvalues.min())
        .ok_or(CareError::DecompositionFailed {
            what: "symmetric eigenvalue iteration",
            iterations: MAX_DECOMPOSITION_ITERATIONS,
        })
}

/// Eigenvalues of a real matrix, sorted by real part then imaginary part,
/// with a bounded iteration.
pub(crate) fn eigenvalues(
    x: &DMatrix<f64>,
    what: &'static str,
) -> Result<Vec<Complex<f64>>, CareError> {
    check_finite_result(what, x)?;
    // nalgebra's QR iteration deflates a subdiagonal entry once it is below
    // tol × (|h_kk| + |h_k+1,k+1|). At tol = ε a matrix with many equal
    // eigenvalues may never get there: the decoupled PID's closed loop on the
    // 48-joint chain (each of the cubic's three roots 48 times) fails in
    // 10,000 iterations at ε and at 1e-14, and converges in under 10 ms at 1e-12
    // with its |λ| from 1.21998 to 9.05366 /s (the cubic's roots, 1.2 and
    // |−7.4 ± 5.2i|, to their printed digits). So 1e-12 is tried when ε
    // fails: an eigenvalue then moves by about 1e-12 of the matrix's scale.
    let schur = [f64::EPSILON, CLUSTER_TOLERANCE]
        .into_iter()
        .find_map(|tol| Schur::try_new(x.clone(), tol, MAX_DECOMPOSITION_ITERATIONS))
        .ok_or(CareError::DecompositionFailed {
            what,
            iterations: MAX_DECOMPOSITION_ITERATIONS,
        })?;
    let mut values: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    values.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    Ok(values)
}

/// PBH tests, made scale-free first. Ranks do not change under
/// [A − λI, B] ↦ D⁻¹[A − λI, B]·diag(D, E) and [A − λI; Q] ↦
/// diag(D⁻¹, F)[A − λI; Q]·D for invertible D, E, F, nor when B is replaced
/// by a basis of its column space and Q by one of its row space, nor under
/// scaling by a positive number. So the test runs on
///
/// - Â = D⁻¹AD/α: A divided by its largest entry, balanced (Parlett–Reinsch,
///   powers of two, so D is exact; the test is repeated with D = I, and a
///   mode is reported only when both find it), then divided by α = ‖D⁻¹AD‖_F;
/// - B̂: an orthonormal basis of the column space of D⁻¹B;
/// - Q̂: an orthonormal basis (as rows) of the row space of QD;
///
/// (numerical ranks at n·ε·σ_max) and the modes μ of Â with Re μ ≥ −√ε
/// (λ = α μ is reported). [Â − μI, B̂] must have full row rank (stabilisable)
/// and [Â − μI; Q̂] full column rank (detectable; Q and Q^½ have the same
/// kernel). Rank-deficient means the smallest singular value is at most √ε
/// times the Frobenius norm of the stacked matrix. A mass of 1e-12 or 1e9 kg
/// or a centre of mass at 1e6 m scales B and blocks of A, which this removes.
fn check_pbh(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<(), CareError> {
    // Rank-deficient in exact arithmetic means under every D: the verdict
    // is the balanced test's only when the unbalanced one agrees (balancing
    // can spread the blocks of a mechanical A as badly as it joins them).
    let identity = DVector::from_element(a.nrows(), 1.0);
    check_pbh_scaled(a, b, q, &balancing(a))
        .or_else(|first| check_pbh_scaled(a, b, q, &identity).map_err(|_| first))
}

/// The PBH tests in the coordinates x = D x̂.
fn check_pbh_scaled(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    d: &DVector<f64>,
) -> Result<(), CareError> {
    let n = a.nrows();
    let (unit, _) = unit_scaled(a);
    let d_inv = d.map(|v| 1.0 / v);
    let mut a_hat = scaled(&d_inv, &unit, d);
    let alpha = a_hat.norm();
    if alpha > 0.0 {
        a_hat /= alpha;
    }
    let alpha = alpha * a.amax();
    // Only the column space of B and the row space of Q matter: take
    // orthonormal bases of them (through D), so that B = M⁻¹ of an arm with
    // nearly parallel columns (a centre of mass at 1e6 m) stays full rank.
    let b_hat = range_basis(&scaled(&d_inv, b, &DVector::from_element(b.ncols(), 1.0)))?;
    let q_hat = range_basis(&scaled(d, q, &DVector::from_element(n, 1.0)))?.transpose();
    for m in [&a_hat, &b_hat, &q_hat] {
        check_finite_result("scaled PBH matrix", m)?;
    }
    let marginal = f64::EPSILON.sqrt();
    let complex = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
    let modes = eigenvalues(&a_hat, "eigenvalue iteration of the balanced A")?;
    for mu in modes.iter().filter(|l| l.re >= -marginal) {
        let shifted = complex(&a_hat) - DMatrix::<Complex<f64>>::identity(n, n) * *mu;
        let deficient = |x: DMatrix<Complex<f64>>| -> Result<bool, CareError> {
            let scale = x.norm().max(f64::MIN_POSITIVE);
            let sv = x
                .try_svd(false, false, f64::EPSILON, MAX_DECOMPOSITION_ITERATIONS)
                .ok_or(CareError::DecompositionFailed {
                    what: "PBH singular value iteration",
                    iterations: MAX_DECOMPOSITION_ITERATIONS,
                })?
                .singular_values;
            Ok(sv.len() < n || sv.min() <= f64::EPSILON.sqrt() * scale)
        };
        let mut controllability = DMatrix::zeros(n, n + b_hat.ncols());
        controllability.columns_mut(0, n).copy_from(&shifted);
        controllability
            .columns_mut(n, b_hat.ncols())
            .copy_from(&complex(&b_hat));
        if deficient(controllability)? {
            return Err(CareError::NotStabilisable {
                re: mu.re * alpha,
                im: mu.im * alpha,
            });
        }
        // A Q of full rank sees every mode: [A − μI; Q̂] has the rank of Q̂.
        if q_hat.nrows() < n {
            let mut observability = DMatrix::zeros(n + q_hat.nrows(), n);
            observability.rows_mut(0, n).copy_from(&shifted);
            observability
                .rows_mut(n, q_hat.nrows())
                .copy_from(&complex(&q_hat));
            if deficient(observability)? {
                return Err(CareError::NotDetectable {
                    re: mu.re * alpha,
                    im: mu.im * alpha,
                });
            }
        }
    }
    Ok(())
}

/// The Riccati residual AᵀS + SA − S G S + Q, G = B R⁻¹ Bᵀ.
fn residual(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    s: &DMatrix<f64>,
) -> DMatrix<f64> {
    a.transpose() * s + s * a - s * g * s + q
}

/// S from the sign of H = [[A, −G], [−Q, −Aᵀ]]: the stable invariant subspace
/// [I; S] is the kernel of W + I, W = sign(H), so [W₁₂; W₂₂ + I] S =
/// −[W₁₁ + I; W₂₁] (solved in the least-squares sense). The iteration is
/// Z ← (Z/c + c Z⁻¹)/2 with c = |det Z|^(1/2n).
fn sign_function_solution(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, usize), CareError> {
    let n = a.nrows();
    let mut z = DMatrix::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let tolerance = 1e-13 * (2 * n) as f64;
    let mut change = f64::INFINITY;
    for iteration in 1..=MAX_SIGN_ITERATIONS {
        let previous = change;
        let lu = z.clone().lu();
        let z_inv = lu.try_inverse().ok_or(CareError::Singular {
            what: "Hamiltonian sign iterate",
        })?;
        let log_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
        // Determinant scaling only while far from convergence (it would slow the quadratic end).
        let c = if change > 1e-2 {
            (log_det / (2 * n) as f64).exp()
        } else {
            1.0
        };
        let next = (&z / c + &z_inv * c) * 0.5;
        change = (&next - &z).norm() / next.norm();
        z = next;
        if !change.is_finite() {
            return Err(CareError::NotConverged {
                iterations: iteration,
                change,
            });
        }
        // Converged, or stalled at the rounding level (Newton–Kleinman polishes from there).
        if change <= tolerance || (change < 1e-8 && change >= previous) {
            let mut lhs = DMatrix::zeros(2 * n, n);
            lhs.rows_mut(0, n).copy_from(&z.view((0, n), (n, n)));
            lhs.rows_mut(n, n)
                .copy_from(&(z.view((n, n), (n, n)) + DMatrix::identity(n, n)));
            let mut rhs = DMatrix::zeros(2 * n, n);
            rhs.rows_mut(0, n)
                .copy_from(&(-(z.view((0, 0), (n, n)) + DMatrix::identity(n, n))));
            rhs.rows_mut(n, n).copy_from(&(-z.view((n, 0), (n, n))));
            let s = lhs
                .try_svd(true, true, f64::EPSILON, MAX_DECOMPOSITION_ITERATIONS)
                .ok_or(CareError::DecompositionFailed {
                    what: "stable-subspace singular value iteration",
                    iterations: MAX_DECOMPOSITION_ITERATIONS,
                })?
                .solve(&rhs, f64::EPSILON)
                .map_err(|_| CareError::Singular {
                    what: "stable-subspace system",
                })?;
            return Ok((symmetrised(&s), iteration));
        }
    }
    Err(CareError::NotConverged {
        iterations: MAX_SIGN_ITERATIONS,
        change,
    })
}

/// Newton–Kleinman in residual form: with A_k = A − G S_k, solve
/// A_kᵀ N + N A_k = −Res(S_k) and set S_{k+1} = S_k + N, while the residual
/// keeps falling.
fn newton_kleinman(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    mut s: DMatrix<f64>,
) -> Result<(DMatrix<f64>, usize), CareError> {
    let mut res = residual(a, g, q, &s);
    let mut steps = 0;
    while steps < MAX_NEWTON_STEPS {
        let closed = a - g * &s;
        let next = symmetrised(&(&s + solve_lyapunov(&closed, &res)?));
        let next_res = residual(a, g, q, &next);
        if next_res.norm() >= res.norm() {
            break;
        }
        s = next;
        res = next_res;
        steps += 1;
    }
    Ok((s, steps))
}

fn symmetrised(x: &DMatrix<f64>) -> DMatrix<f64> {
    (x + x.transpose()) * 0.5
}
