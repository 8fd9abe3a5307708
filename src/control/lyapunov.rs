//! The continuous Lyapunov equation Aᵀ X + X A + C = 0, by Bartels and
//! Stewart (1972): A = U T Uᵀ in real Schur form (T quasi-upper-triangular,
//! with 1×1 and 2×2 diagonal blocks), then Tᵀ Y + Y T = −Uᵀ C U is solved
//! block by block, forward in both indices, and X = U Y Uᵀ.
//!
//! It costs O(n³) time and O(n²) memory. The Kronecker form it replaces
//! solved an n² × n² system: O(n⁶) time and n⁴ numbers, 5 × 10¹¹ flops and
//! 680 MB at n = 96 (the state of a 48-joint chain).

use nalgebra::{DMatrix, Schur};

use super::riccati::CareError;

/// Most QR sweeps of the Schur decomposition (as the CARE solver's other
/// eigenvalue iterations; a well-posed matrix needs a few per eigenvalue).
const MAX_SCHUR_ITERATIONS: usize = 10_000;

/// Solves Aᵀ X + X A + C = 0 for X (A and C n × n, A's entries finite).
///
/// The equation has a unique solution when no two eigenvalues of A add up
/// to zero (λᵢ + λⱼ ≠ 0), as for a Hurwitz A; otherwise one of the small
/// block systems is singular and the error says so. For a symmetric C the
/// solution is symmetric up to rounding.
///
/// # Example
///
/// ```
/// use armcheck::control::lyapunov::solve_lyapunov;
/// use nalgebra::dmatrix;
///
/// // A = −1: −2x + 4 = 0.
/// let x = solve_lyapunov(&dmatrix![-1.0], &dmatrix![4.0])?;
/// assert_eq!(x[(0, 0)], 2.0);
/// # Ok::<(), armcheck::control::CareError>(())
/// ```
pub fn solve_lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>, CareError> {
    let n = a.nrows();
    let schur = Schur::try_new(a.clone(), f64::EPSILON, MAX_SCHUR_ITERATIONS).ok_or(
        CareError::DecompositionFailed {
            what: "Schur decomposition of the Lyapunov operator's A",
            iterations: MAX_SCHUR_ITERATIONS,
        },
    )?;
    let (u, t) = schur.unpack();
    let c_hat = u.transpose() * c * &u;
    let blocks = diagonal_blocks(&t);
    let mut y = DMatrix::zeros(n, n);
    for &(sk, pk) in &blocks {
        for &(sl, ql) in &blocks {
            // T_kkᵀ Y_kl + Y_kl T_ll = −C_kl − Σ_{i<k} T_ikᵀ Y_il − Σ_{j<l} Y_kj T_jl;
            // the blocks above and to the left of (k, l) are already known.
            let mut rhs = -c_hat.view((sk, sl), (pk, ql)).clone_owned();
            if sk > 0 {
                rhs -= t.view((0, sk), (sk, pk)).transpose() * y.view((0, sl), (sk, ql));
            }
            if sl > 0 {
                rhs -= y.view((sk, 0), (pk, sl)) * t.view((0, sl), (sl, ql));
            }
            let block = small_sylvester(
                &t.view((sk, sk), (pk, pk)).clone_owned(),
                &t.view((sl, sl), (ql, ql)).clone_owned(),
                &rhs,
            )?;
            y.view_mut((sk, sl), (pk, ql)).copy_from(&block);
        }
    }
    Ok(&u * y * u.transpose())
}

/// The diagonal blocks of a real Schur form as (first row, size): a 2×2
/// block where the subdiagonal entry is not zero (the decomposition sets the
/// entries it deflates to exactly zero), else 1×1.
fn diagonal_blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut blocks = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && t[(i + 1, i)] != 0.0 {
            2
        } else {
            1
        };
        blocks.push((i, size));
        i += size;
    }
    blocks
}

/// Solves Pᵀ Z + Z L = R for Z (P p × p, L q × q, p, q ≤ 2) through its
/// Kronecker form (I ⊗ Pᵀ + Lᵀ ⊗ I) vec Z = vec R, at most 4 × 4.
fn small_sylvester(
    p: &DMatrix<f64>,
    l: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, CareError> {
    let (pn, qn) = (p.nrows(), l.nrows());
    let operator = DMatrix::<f64>::identity(qn, qn).kronecker(&p.transpose())
        + l.transpose().kronecker(&DMatrix::<f64>::identity(pn, pn));
    let rhs = DMatrix::from_column_slice(pn * qn, 1, r.as_slice());
    let z = operator.lu().solve(&rhs).ok_or(CareError::Singular {
        what: "Lyapunov operator",
    })?;
    Ok(DMatrix::from_column_slice(pn, qn, z.as_slice()))
}
