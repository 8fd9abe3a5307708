//! The continuous algebraic Riccati equation (CARE)
//!
//! ```text
//! AᵀS + SA − S B R⁻¹ Bᵀ S + Q = 0,   K = R⁻¹ Bᵀ S,   A − BK Hurwitz,
//! ```
//!
//! solved by the matrix sign function of the Hamiltonian (Gardiner & Laub
//! 1986, with determinant scaling, Byers 1987) and polished by Newton–Kleinman
//! steps in residual form (each a Lyapunov solve).

use nalgebra::{Complex, DMatrix};
use thiserror::Error;

/// Why the CARE could not be solved.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CareError {
    /// A matrix has the wrong shape.
    #[error("{what} is {got_rows}×{got_cols}, expected {rows}×{cols}")]
    WrongSize {
        what: &'static str,
        rows: usize,
        cols: usize,
        got_rows: usize,
        got_cols: usize,
    },
    /// A matrix has an entry that is NaN or infinite.
    #[error("{what} has a non-finite entry")]
    NotFinite { what: &'static str },
    /// A weight that must be symmetric is not.
    #[error("{what} is not symmetric: ‖{what} − {what}ᵀ‖_F = {asymmetry:e}")]
    NotSymmetric { what: &'static str, asymmetry: f64 },
    /// R has an eigenvalue that is not positive.
    #[error("R is not positive definite: smallest eigenvalue {min_eigenvalue:e}")]
    RNotPositiveDefinite { min_eigenvalue: f64 },
    /// Q has a negative eigenvalue.
    #[error("Q is not positive semidefinite: smallest eigenvalue {min_eigenvalue:e}")]
    QNotPositiveSemidefinite { min_eigenvalue: f64 },
    /// A mode with Re λ ≥ 0 that B cannot move (PBH test).
    #[error("(A, B) is not stabilisable: the mode λ = {re} + {im}i is not controllable")]
    NotStabilisable { re: f64, im: f64 },
    /// A mode with Re λ ≥ 0 that Q does not see (PBH test).
    #[error("(A, Q^½) is not detectable: the mode λ = {re} + {im}i is not observable")]
    NotDetectable { re: f64, im: f64 },
    /// The sign-function iteration did not converge.
    #[error(
        "the matrix sign iteration did not converge in {iterations} steps (last change {change:e})"
    )]
    NotConverged { iterations: usize, change: f64 },
    /// A linear solve met a singular matrix.
    #[error("the {what} is singular")]
    Singular { what: &'static str },
    /// The computed S has a negative eigenvalue.
    #[error("the computed S is not positive semidefinite: smallest eigenvalue {min_eigenvalue:e}")]
    SNotPositiveSemidefinite { min_eigenvalue: f64 },
    /// The computed closed loop is not stable.
    #[error("the closed loop A − BK has the pole {re} + {im}i with Re ≥ 0")]
    NotStabilising { re: f64, im: f64 },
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

/// Solves AᵀS + SA − S B R⁻¹ Bᵀ S + Q = 0 for the stabilising S.
///
/// Sizes: A n×n, B n×m, Q n×n (symmetric PSD), R m×m (symmetric PD).
/// (A, B) must be stabilisable and (A, Q^½) detectable; both are checked by
/// the PBH rank test on every eigenvalue with Re λ ≥ −√ε·max(1, ‖A‖_F).
/// The Lyapunov solves use the Kronecker form (n² unknowns), fine up to n ≈ 30.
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
    check_symmetric("Q", q)?;
    check_symmetric("R", r)?;
    let r_min = min_eigenvalue(r);
    if r_min <= symmetric_tolerance(r) {
        return Err(CareError::RNotPositiveDefinite {
            min_eigenvalue: r_min,
        });
    }
    let q_min = min_eigenvalue(q);
    if q_min < -symmetric_tolerance(q) {
        return Err(CareError::QNotPositiveSemidefinite {
            min_eigenvalue: q_min,
        });
    }
    let r_inv = r
        .clone()
        .cholesky()
        .ok_or(CareError::RNotPositiveDefinite {
            min_eigenvalue: r_min,
        })?
        .inverse();
    let g = b * &r_inv * b.transpose();
    check_pbh(a, b, q)?;

    let (s0, sign_iterations) = sign_function_solution(a, &g, q)?;
    let (s, newton_steps) = newton_kleinman(a, &g, q, s0)?;

    let s_min = min_eigenvalue(&s);
    if s_min < -1e-9 * s.norm() {
        return Err(CareError::SNotPositiveSemidefinite {
            min_eigenvalue: s_min,
        });
    }
    let k = &r_inv * b.transpose() * &s;
    let mut poles: Vec<Complex<f64>> = (a - b * &k).complex_eigenvalues().iter().copied().collect();
    poles.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    if let Some(p) = poles.iter().find(|p| p.re >= 0.0) {
        return Err(CareError::NotStabilising { re: p.re, im: p.im });
    }
    let res = residual(a, &g, q, &s).norm();
    let scale = q.norm() + 2.0 * (a.transpose() * &s).norm() + (&s * &g * &s).norm();
    Ok(CareSolution {
        relative_residual: if scale > 0.0 { res / scale } else { res },
        residual: res,
        s,
        k,
        poles,
        sign_iterations,
        newton_steps,
    })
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
    Ok(())
}

/// Rounding-level tolerance for a symmetric weight: 100 ε ‖X‖_F.
fn symmetric_tolerance(x: &DMatrix<f64>) -> f64 {
    100.0 * f64::EPSILON * x.norm()
}

fn check_symmetric(what: &'static str, x: &DMatrix<f64>) -> Result<(), CareError> {
    let asymmetry = (x - x.transpose()).norm();
    if asymmetry > symmetric_tolerance(x) {
        return Err(CareError::NotSymmetric { what, asymmetry });
    }
    Ok(())
}

fn min_eigenvalue(x: &DMatrix<f64>) -> f64 {
    x.clone().symmetric_eigen().eigenvalues.min()
}

/// PBH tests on the modes with Re λ ≥ −√ε·max(1, ‖A‖_F): [A − λI, B] must
/// have full row rank (stabilisable) and [A − λI; Q] full column rank
/// (detectable; Q and Q^½ have the same kernel). Rank-deficient means the
/// smallest singular value is below √ε times the norm of the stacked matrix.
fn check_pbh(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<(), CareError> {
    let n = a.nrows();
    let marginal = f64::EPSILON.sqrt() * a.norm().max(1.0);
    let complex = |x: &DMatrix<f64>| x.map(|v| Complex::new(v, 0.0));
    for lambda in a.complex_eigenvalues().iter().filter(|l| l.re >= -marginal) {
        let shifted = complex(a) - DMatrix::<Complex<f64>>::identity(n, n) * *lambda;
        let deficient = |x: DMatrix<Complex<f64>>| {
            let scale = x.norm().max(f64::MIN_POSITIVE);
            let sv = x.svd(false, false).singular_values;
            sv.len() < n || sv.min() <= f64::EPSILON.sqrt() * scale
        };
        let mut controllability = DMatrix::zeros(n, n + b.ncols());
        controllability.columns_mut(0, n).copy_from(&shifted);
        controllability
            .columns_mut(n, b.ncols())
            .copy_from(&complex(b));
        if deficient(controllability) {
            return Err(CareError::NotStabilisable {
                re: lambda.re,
                im: lambda.im,
            });
        }
        let mut observability = DMatrix::zeros(2 * n, n);
        observability.rows_mut(0, n).copy_from(&shifted);
        observability.rows_mut(n, n).copy_from(&complex(q));
        if deficient(observability) {
            return Err(CareError::NotDetectable {
                re: lambda.re,
                im: lambda.im,
            });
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
            let s =
                lhs.svd(true, true)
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

/// Solves Aᵀ X + X A + C = 0 through (I ⊗ Aᵀ + Aᵀ ⊗ I) vec X = −vec C.
fn solve_lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>, CareError> {
    let n = a.nrows();
    let at = a.transpose();
    let identity = DMatrix::<f64>::identity(n, n);
    let operator = identity.kronecker(&at) + at.kronecker(&identity);
    let rhs = -DMatrix::from_column_slice(n * n, 1, c.as_slice());
    let x = operator.lu().solve(&rhs).ok_or(CareError::Singular {
        what: "Lyapunov operator",
    })?;
    Ok(DMatrix::from_column_slice(n, n, x.as_slice()))
}

fn symmetrised(x: &DMatrix<f64>) -> DMatrix<f64> {
    (x + x.transpose()) * 0.5
}
