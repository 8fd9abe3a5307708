//! Row compression: the triangular factor R of a tall matrix, built a block
//! of rows at a time, so that a log's stacked regressor is never stored.
//!
//! `[R; B] = Q [R'; 0]` by Householder reflections that each touch one row
//! of R and the rows of the block B (R is already triangular, so below its
//! diagonal only B has entries). Then `RᵀR = AᵀA` for all the rows A seen,
//! and any least-squares problem in A's columns, or a pivoted QR that reveals
//! A's rank, can be solved on R instead: pivoting by the largest remaining
//! column norm chooses the same columns on R as on A, since Q preserves norms.

use nalgebra::DMatrix;

/// Squared tails of a reflector below this, or above [`SCALED_ABOVE`], are
/// reflected by the scaled vector (see [`absorb`]). Inside, every quantity
/// of the plain formulas stays far from overflow and underflow.
const SCALED_BELOW: f64 = 1e-250;
/// See [`SCALED_BELOW`].
const SCALED_ABOVE: f64 = 1e250;

/// Folds the rows of `block` (c × w) into the upper-triangular `r` (w × w).
/// `block` is left overwritten.
pub fn absorb(r: &mut DMatrix<f64>, block: &mut DMatrix<f64>) {
    let w = r.ncols();
    debug_assert!(r.nrows() == w && block.ncols() == w);
    for k in 0..w {
        let mut x0 = r[(k, k)];
        let mut tail = block.column(k).norm_squared();
        // The reflection depends only on v's direction. Outside this range
        // 2/(v0² + tail) can overflow (a rank-deficient block's rounding
        // residues shrink by about ε per column they are reflected against:
        // a PUMA 560 excitation reached a tail of 1.7e-319) or tail itself
        // can (entries above 1e154): then reflect by v/max|v| instead. A
        // zero tail needs no reflection.
        let mut unit = 1.0;
        if !(SCALED_BELOW..=SCALED_ABOVE).contains(&tail) {
            let largest = block.column(k).amax();
            if largest == 0.0 {
                continue;
            }
            unit = largest.max(x0.abs());
            block.column_mut(k).unscale_mut(unit);
            x0 /= unit;
            tail = block.column(k).norm_squared();
        }
        let norm = (x0 * x0 + tail).sqrt();
        let alpha = if x0 > 0.0 { -norm } else { norm };
        let v0 = x0 - alpha;
        let scale = 2.0 / (v0 * v0 + tail);
        for j in k + 1..w {
            let s = scale
                * (v0 * r[(k, j)] + dot(block.column(k).as_slice(), block.column(j).as_slice()));
            r[(k, j)] -= s * v0;
            let (vk, cj) = columns_pair(block, k, j);
            for (c, v) in cj.iter_mut().zip(vk) {
                *c -= s * v;
            }
        }
        r[(k, k)] = alpha * unit;
    }
}

/// Column k (read) and column j > k (written) of a column-major matrix.
fn columns_pair(m: &mut DMatrix<f64>, k: usize, j: usize) -> (&[f64], &mut [f64]) {
    let rows = m.nrows();
    let (head, tail) = m.as_mut_slice().split_at_mut(j * rows);
    (&head[k * rows..(k + 1) * rows], &mut tail[..rows])
}

/// x · y with four running sums (the order of a plain loop keeps the compiler from vectorising it).
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (xc, xr) = x.split_at(x.len() / 4 * 4);
    let (yc, yr) = y.split_at(xc.len());
    for (a, b) in xc.chunks_exact(4).zip(yc.chunks_exact(4)) {
        for i in 0..4 {
            s[i] += a[i] * b[i];
        }
    }
    let rest: f64 = xr.iter().zip(yr).map(|(a, b)| a * b).sum();
    (s[0] + s[1]) + (s[2] + s[3]) + rest
}

/// The triangular factor of a small matrix (rows folded in one block).
pub fn triangular(a: &DMatrix<f64>) -> DMatrix<f64> {
    let mut r = DMatrix::zeros(a.ncols(), a.ncols());
    let mut block = a.clone();
    absorb(&mut r, &mut block);
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compressed_rows_keep_the_gram_matrix() {
        let mut rng = crate::rng::SplitMix64::new(3);
        let a = DMatrix::from_fn(37, 5, |_, _| rng.uniform(-1.0, 1.0));
        let mut r = DMatrix::zeros(5, 5);
        for start in (0..37).step_by(10) {
            let rows = 10.min(37 - start);
            let mut block = a.rows(start, rows).clone_owned();
            absorb(&mut r, &mut block);
        }
        let gram = a.transpose() * &a;
        // Householder QR is backward stable: RᵀR = AᵀA to a few ε of |A|².
        assert!((r.transpose() * &r - &gram).amax() < 1e-13 * gram.amax());
        for i in 0..5 {
            for j in 0..i {
                assert_eq!(r[(i, j)], 0.0);
            }
        }
    }

    /// Columns [s, s] and [1, 2]: R = [[√2 s, 3/√2], [0, 1/√2]] up to the
    /// rows' signs, for any scale s of the first column.
    fn two_columns_at(s: f64) -> DMatrix<f64> {
        let r = triangular(&DMatrix::from_column_slice(2, 2, &[s, s, 1.0, 2.0]));
        assert!(r.iter().all(|v| v.is_finite()), "s = {s:e}: {r}");
        r
    }

    #[test]
    fn tiny_and_huge_reflectors_neither_underflow_nor_overflow() {
        // s² = 1e-320 is subnormal: the plain 2/(v0² + tail) was +inf and
        // the factor NaN. s² = 1e400 overflows. Each entry below is a few
        // roundings of a product, quotient and square root: 1e-15 relative.
        let half = std::f64::consts::FRAC_1_SQRT_2;
        for s in [1e-160, 1e-300, 1e200, 1e300, 1.0] {
            let r = two_columns_at(s);
            let expected = [std::f64::consts::SQRT_2 * s, 3.0 * half, half];
            let got = [r[(0, 0)].abs(), r[(0, 1)].abs(), r[(1, 1)].abs()];
            for (g, e) in got.iter().zip(expected) {
                assert!(
                    (g - e).abs() <= 1e-15 * e,
                    "s = {s:e}: {got:?} against {expected:?}"
                );
            }
            assert_eq!(r[(1, 0)], 0.0);
        }
    }
}
