//! The Lyapunov solver behind the CARE's Newton–Kleinman refinement
//! (Bartels–Stewart): exact answers where they are known, the Kronecker
//! form it replaced on small problems, and the residual on a 96-state one.

use armcheck::control::CareError;
use armcheck::control::lyapunov::solve_lyapunov;
use armcheck::rng::SplitMix64;
use nalgebra::{DMatrix, dmatrix};

/// AᵀX + XA + C.
fn residual(a: &DMatrix<f64>, x: &DMatrix<f64>, c: &DMatrix<f64>) -> DMatrix<f64> {
    a.transpose() * x + x * a + c
}

/// A stable n × n matrix with complex eigenvalues, −n I plus random entries
/// in [−1, 1] (by the circular law its eigenvalues lie within about √(n/3)
/// of −n), and a random symmetric C.
fn problem(n: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut rng = SplitMix64::new(seed);
    let a = DMatrix::from_fn(n, n, |i, j| {
        rng.uniform(-1.0, 1.0) - if i == j { n as f64 } else { 0.0 }
    });
    let c = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
    (a, &c + c.transpose())
}

#[test]
fn a_diagonal_a_gives_x_ij_equal_to_c_ij_over_minus_the_sum() {
    // (Aᵀ X + X A)ᵢⱼ = (aᵢ + aⱼ) Xᵢⱼ: Xᵢⱼ = −Cᵢⱼ / (aᵢ + aⱼ). The solve goes
    // through a Schur form (here A itself, U = I up to signs) and 1×1
    // systems: exact to a few roundings.
    let a = DMatrix::from_diagonal(&nalgebra::dvector![-1.0, -2.0, -4.0]);
    let c = dmatrix![2.0, 3.0, 5.0; 3.0, 8.0, 6.0; 5.0, 6.0, 16.0];
    let x = solve_lyapunov(&a, &c).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            let expected = -c[(i, j)] / (a[(i, i)] + a[(j, j)]);
            assert!(
                (x[(i, j)] - expected).abs() <= 4.0 * f64::EPSILON * expected.abs(),
                "({i}, {j}): {} vs {expected}",
                x[(i, j)]
            );
        }
    }
}

#[test]
fn a_rotation_block_agrees_with_the_kronecker_form() {
    // Complex eigenvalues −1 ± 3i and a real −2: one 2×2 Schur block and one
    // 1×1. The Kronecker system (I ⊗ Aᵀ + Aᵀ ⊗ I) vec X = −vec C, solved
    // here directly, is the independent answer; both are backward stable on
    // this well-conditioned 9 × 9 system, so they agree to ~1e-15.
    let a = dmatrix![-1.0, 3.0, 0.5; -3.0, -1.0, 0.2; 0.0, 0.0, -2.0];
    let c = dmatrix![1.0, 0.2, 0.0; 0.2, 2.0, 0.3; 0.0, 0.3, 1.0];
    let at = a.transpose();
    let i3 = DMatrix::<f64>::identity(3, 3);
    let operator = i3.kronecker(&at) + at.kronecker(&i3);
    let vec_x = operator
        .lu()
        .solve(&-DMatrix::from_column_slice(9, 1, c.as_slice()))
        .unwrap();
    let expected = DMatrix::from_column_slice(3, 3, vec_x.as_slice());
    let x = solve_lyapunov(&a, &c).unwrap();
    assert!((&x - &expected).amax() < 1e-14, "{x} vs {expected}");
    // C symmetric: X symmetric.
    assert!((&x - x.transpose()).amax() < 1e-14);
}

#[test]
fn a_96_state_problem_has_a_rounding_level_residual() {
    // The size of a 48-joint chain's state. Backward stability bounds the
    // residual by a small multiple of n ε ‖A‖ ‖X‖ (+ ‖C‖): 1e-10 of that
    // scale is far above rounding (n ε ≈ 2e-14) and far below any wrong
    // block (an error of O(1) relative).
    let (a, c) = problem(96, 3);
    let x = solve_lyapunov(&a, &c).unwrap();
    let scale = a.norm() * x.norm() + c.norm();
    let r = residual(&a, &x, &c).norm();
    assert!(r <= 1e-10 * scale, "residual {r:e}, scale {scale:e}");
}

#[test]
fn eigenvalues_that_add_up_to_zero_make_it_singular() {
    // λ = 1 and −1: the operator has the eigenvalue λ₁ + λ₂ = 0.
    let a = DMatrix::from_diagonal(&nalgebra::dvector![1.0, -1.0]);
    let c = DMatrix::identity(2, 2);
    assert_eq!(
        solve_lyapunov(&a, &c).unwrap_err(),
        CareError::Singular {
            what: "Lyapunov operator"
        }
    );
}
