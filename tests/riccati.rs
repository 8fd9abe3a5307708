//! The CARE solver against closed forms, on random stabilisable systems, and
//! on every input it must refuse.

use armcheck::control::{CareError, solve_care};
use armcheck::rng::SplitMix64;
use nalgebra::{DMatrix, DVector, dmatrix};

/// Closed-form cases are solved to rounding: the sign iteration plus Newton
/// refinement leave a relative residual near ε, so S and K match the closed
/// form to ~1e-12 relative; 1e-10 leaves room for the conditioning of S.
const CLOSED_FORM_TOL: f64 = 1e-10;

fn relative_error(x: &DMatrix<f64>, reference: &DMatrix<f64>) -> f64 {
    (x - reference).norm() / reference.norm()
}

#[test]
fn scalar_case_matches_closed_form() {
    for (a, b, q, r) in [
        (1.0, 1.0, 1.0, 1.0),
        (-2.0, 0.5, 3.0, 0.1),
        (5.0, 2.0, 1e4, 1.0),
        (0.0, 1.0, 1.0, 4.0),
    ] {
        let sol = solve_care(&dmatrix![a], &dmatrix![b], &dmatrix![q], &dmatrix![r]).unwrap();
        let s = (a + (a * a + b * b * q / r).sqrt()) * r / (b * b);
        assert!(
            (sol.s[(0, 0)] - s).abs() <= CLOSED_FORM_TOL * s,
            "a={a}: {} vs {s}",
            sol.s[(0, 0)]
        );
        // The single pole is a − b²s/r = −sqrt(a² + b²q/r).
        let pole = -(a * a + b * b * q / r).sqrt();
        assert!((sol.poles[0].re - pole).abs() <= CLOSED_FORM_TOL * pole.abs());
        assert!(sol.relative_residual < 1e-14);
    }
}

#[test]
fn double_integrator_matches_closed_form() {
    let a = dmatrix![0.0, 1.0; 0.0, 0.0];
    let b = dmatrix![0.0; 1.0];
    for (q1, q2, r) in [(1.0, 1.0, 1.0), (1e4, 500.0, 1.0), (2.0, 0.0, 0.5)] {
        let sol = solve_care(
            &a,
            &b,
            &DMatrix::from_diagonal(&DVector::from_column_slice(&[q1, q2])),
            &dmatrix![r],
        )
        .unwrap();
        let k1 = (q1 / r).sqrt();
        let k = dmatrix![k1, (q2 / r + 2.0 * k1).sqrt()];
        assert!(
            relative_error(&sol.k, &k) < CLOSED_FORM_TOL,
            "{} vs {k}",
            sol.k
        );
        assert!(sol.poles.iter().all(|p| p.re < 0.0));
    }
}

#[test]
fn decoupled_multi_input_is_solved_channel_by_channel() {
    // Three scalar systems side by side: S is diagonal with the scalar formula.
    let (a, b, q, r) = (
        [1.0, -0.5, 3.0],
        [2.0, 1.0, 0.3],
        [1.0, 10.0, 0.5],
        [0.5, 1.0, 2.0],
    );
    let diag = |v: [f64; 3]| DMatrix::from_diagonal(&DVector::from_column_slice(&v));
    let sol = solve_care(&diag(a), &diag(b), &diag(q), &diag(r)).unwrap();
    let s = DMatrix::from_fn(3, 3, |i, j| {
        if i == j {
            (a[i] + (a[i] * a[i] + b[i] * b[i] * q[i] / r[i]).sqrt()) * r[i] / (b[i] * b[i])
        } else {
            0.0
        }
    });
    assert!(relative_error(&sol.s, &s) < CLOSED_FORM_TOL);
}

fn random_matrix(rng: &mut SplitMix64, rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.uniform(-1.0, 1.0))
}

#[test]
fn random_stabilisable_systems_are_solved() {
    let mut rng = SplitMix64::new(2026);
    let mut worst = 0.0_f64;
    for case in 0..200 {
        let n = 1 + case % 8;
        let m = 1 + (case / 8) % 4;
        // Random A with entries of size up to 3 is unstable about half the time;
        // a random B is controllable with probability 1.
        let a = random_matrix(&mut rng, n, n) * 3.0;
        let b = random_matrix(&mut rng, n, m);
        let c = random_matrix(&mut rng, n, n);
        let q = c.transpose() * &c + DMatrix::identity(n, n) * 0.01;
        let l = random_matrix(&mut rng, m, m);
        let r = &l * l.transpose() + DMatrix::identity(m, m) * 0.1;
        let sol = solve_care(&a, &b, &q, &r)
            .unwrap_or_else(|e| panic!("case {case} (n={n}, m={m}): {e}"));
        worst = worst.max(sol.relative_residual);
        assert!(
            sol.relative_residual < 1e-9,
            "case {case}: {}",
            sol.relative_residual
        );
        assert!(sol.poles.iter().all(|p| p.re < 0.0), "case {case}");
        let closed = (&a - &b * &sol.k).complex_eigenvalues();
        assert!(closed.iter().all(|p| p.re < 0.0));
        assert_eq!(sol.s, sol.s.transpose());
        assert!(sol.s.clone().symmetric_eigen().eigenvalues.min() >= -1e-9 * sol.s.norm());
    }
    eprintln!("worst relative residual over 200 random systems: {worst:e}");
}

fn unit() -> DMatrix<f64> {
    dmatrix![1.0]
}

#[test]
fn unstabilisable_pair_is_refused() {
    // The unstable mode λ = 1 is not reached by B.
    let a = dmatrix![1.0, 0.0; 0.0, -1.0];
    let b = dmatrix![0.0; 1.0];
    let err = solve_care(&a, &b, &DMatrix::identity(2, 2), &unit()).unwrap_err();
    assert!(
        matches!(err, CareError::NotStabilisable { re, .. } if (re - 1.0).abs() < 1e-12),
        "{err}"
    );
}

#[test]
fn undetectable_pair_is_refused() {
    // The marginal mode λ = 0 of the double integrator's position is not weighted.
    let a = dmatrix![0.0, 1.0; 0.0, 0.0];
    let b = dmatrix![0.0; 1.0];
    let q = dmatrix![0.0, 0.0; 0.0, 1.0];
    let err = solve_care(&a, &b, &q, &unit()).unwrap_err();
    assert!(matches!(err, CareError::NotDetectable { .. }), "{err}");
}

#[test]
fn bad_weights_are_refused() {
    let a = dmatrix![0.0, 1.0; 0.0, 0.0];
    let b = dmatrix![0.0; 1.0];
    let q = DMatrix::identity(2, 2);
    let r2 = dmatrix![1.0, 0.5; 0.0, 1.0];
    let b2 = DMatrix::identity(2, 2);
    assert!(matches!(
        solve_care(&a, &b, &q, &dmatrix![0.0]),
        Err(CareError::RNotPositiveDefinite { .. })
    ));
    assert!(matches!(
        solve_care(&a, &b, &q, &dmatrix![-1.0]),
        Err(CareError::RNotPositiveDefinite { .. })
    ));
    assert!(matches!(
        solve_care(&a, &b2, &q, &r2),
        Err(CareError::NotSymmetric { what: "R", .. })
    ));
    let q_asym = dmatrix![1.0, 0.1; 0.0, 1.0];
    assert!(matches!(
        solve_care(&a, &b, &q_asym, &unit()),
        Err(CareError::NotSymmetric { what: "Q", .. })
    ));
    let q_indef = dmatrix![1.0, 0.0; 0.0, -1.0];
    assert!(matches!(
        solve_care(&a, &b, &q_indef, &unit()),
        Err(CareError::QNotPositiveSemidefinite { .. })
    ));
    let q_nan = dmatrix![f64::NAN, 0.0; 0.0, 1.0];
    assert!(matches!(
        solve_care(&a, &b, &q_nan, &unit()),
        Err(CareError::NotFinite { what: "Q" })
    ));
}

#[test]
fn mismatched_sizes_are_refused() {
    let a = dmatrix![0.0, 1.0; 0.0, 0.0];
    let b = dmatrix![0.0; 1.0];
    let q = DMatrix::identity(2, 2);
    let err = |a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>| {
        solve_care(a, b, q, r).unwrap_err()
    };
    assert!(matches!(
        err(&dmatrix![0.0, 1.0], &b, &q, &unit()),
        CareError::WrongSize { what: "A", .. }
    ));
    assert!(matches!(
        err(&a, &dmatrix![0.0, 1.0, 2.0], &q, &unit()),
        CareError::WrongSize { what: "B", .. }
    ));
    assert!(matches!(
        err(&a, &b, &DMatrix::identity(3, 3), &unit()),
        CareError::WrongSize { what: "Q", .. }
    ));
    assert!(matches!(
        err(&a, &b, &q, &DMatrix::identity(2, 2)),
        CareError::WrongSize { what: "R", .. }
    ));
}
