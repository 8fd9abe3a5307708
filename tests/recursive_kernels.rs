//! The kernels behind the speed work of issue 16, each against an independent
//! computation: the polynomial `sin_cos` against the C library, forward
//! kinematics against isometry products, the base-frame CRBA against RNEA
//! differences and ABA against RNEA, on random serial chains of 3 to 48 joints.

use armcheck::dynamics::recursive::{self, Chain, Workspace};
use armcheck::kinematics::body_poses;
use armcheck::rng::SplitMix64;
use armcheck::spatial::sin_cos;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector, Isometry3};

/// Distance in units in the last place between two finite doubles of the
/// same sign (or both near zero, where the sign may differ).
fn ulps(a: f64, b: f64) -> u64 {
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 { i64::MIN - bits } else { bits }
    };
    key(a).abs_diff(key(b))
}

#[test]
fn sin_cos_is_within_two_ulps_of_the_c_library() {
    // fdlibm's kernels are within 1 ulp of the true value on [−π/4, π/4]
    // and the reduction adds at most about one rounding of r; the C library
    // is within 1 ulp too, so the two may differ by 2 ulps but no more. Where
    // the result is below 2⁻¹⁰²² (never for these x) ulps lose meaning.
    let mut rng = SplitMix64::new(16);
    let mut worst = 0;
    for k in 0..1_000_000 {
        let x = match k % 4 {
            0 => rng.uniform(-4.0, 4.0),
            1 => rng.uniform(-1.0e5, 1.0e5),
            // Close to multiples of π/2, where the reduction cancels most bits.
            2 => {
                (rng.uniform(-2000.0, 2000.0).round()) * std::f64::consts::FRAC_PI_2
                    + rng.uniform(-1e-6, 1e-6)
            }
            _ => rng.uniform(-1e-3, 1e-3),
        };
        let (s, c) = sin_cos(x);
        let u = ulps(s, x.sin()).max(ulps(c, x.cos()));
        assert!(
            u <= 2,
            "x = {x:e}: sin_cos {s:e} {c:e}, libm {:e} {:e}: {u} ulps",
            x.sin(),
            x.cos()
        );
        worst = worst.max(u);
    }
    eprintln!("sin_cos: worst difference from the C library {worst} ulps");
    // Exact values and the library fallback beyond the reduction range.
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    assert_eq!(
        sin_cos(std::f64::consts::FRAC_PI_2),
        (1.0, 6.123233995736766e-17)
    );
    assert_eq!(sin_cos(1.0e9), 1.0e9f64.sin_cos());
    let (s, c) = sin_cos(f64::NAN);
    assert!(s.is_nan() && c.is_nan());
}

/// A random serial chain of `n` joints, as `../shared/bench-anchors`'
/// `make_chains.py` builds them but with every feature the algorithms
/// branch on: revolute axes along ±x, ±y, ±z and skew, one prismatic joint
/// in four, rotated joint origins and full inertia tensors off the centre of
/// mass.
fn random_chain(n: usize, seed: u64) -> ArmModel {
    let mut rng = SplitMix64::new(seed);
    let mut u = |lo: f64, hi: f64| rng.uniform(lo, hi);
    let mut urdf =
        String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        let (ixx, iyy, izz) = (u(0.02, 0.03), u(0.02, 0.03), u(0.02, 0.03));
        let (ixy, ixz, iyz) = (u(-2e-3, 2e-3), u(-2e-3, 2e-3), u(-2e-3, 2e-3));
        urdf += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/><mass value=\"{}\"/>\
             <inertia ixx=\"{ixx}\" ixy=\"{ixy}\" ixz=\"{ixz}\" iyy=\"{iyy}\" iyz=\"{iyz}\" izz=\"{izz}\"/></inertial></link>\n",
            u(-0.05, 0.05),
            u(-0.05, 0.05),
            u(0.0, 0.1),
            u(0.5, 2.0)
        );
        let axis = match (u(0.0, 7.0)) as usize {
            0 => "1 0 0".to_string(),
            1 => "0 -1 0".to_string(),
            2 => "0 0 1".to_string(),
            3 => "-1 0 0".to_string(),
            4 => "0 1 0".to_string(),
            5 => "0 0 -1".to_string(),
            _ => format!("{} {} {}", u(-1.0, 1.0), u(-1.0, 1.0), u(0.5, 1.0)),
        };
        let kind = if i % 4 == 3 { "prismatic" } else { "revolute" };
        urdf += &format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-3\" upper=\"3\" velocity=\"1\" effort=\"10\"/></joint>\n",
            i - 1,
            u(-0.1, 0.1),
            u(-0.1, 0.1),
            u(0.05, 0.2),
            u(-1.0, 1.0),
            u(-1.0, 1.0),
            u(-1.0, 1.0)
        );
    }
    urdf += "</robot>\n";
    ArmModel::from_urdf_str(&urdf, "<random chain>", &LoadOptions::default())
        .expect("the random chain loads")
}

/// The chain sizes of the issue: 3, 6, 12, 24 and 48 joints.
const SIZES: [usize; 5] = [3, 6, 12, 24, 48];

/// Random states per chain.
const STATES: usize = 50;

fn random_vector(rng: &mut SplitMix64, n: usize, lo: f64, hi: f64) -> DVector<f64> {
    DVector::from_fn(n, |_, _| rng.uniform(lo, hi))
}

/// Largest |entry| of a matrix.
fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, x| a.max(x.abs()))
}

#[test]
fn both_crba_forms_equal_rnea_differences_on_chains_of_3_to_48_joints() {
    // Column k of M is RNEA(q, 0, e_k) − RNEA(q, 0, 0). Every entry of either
    // side is a sum of about 100 n roundings of terms no larger than the
    // largest entry of M or G (the lever arms and masses are O(1) per body),
    // so they agree to ~100 n ε relative to that scale: 1e-12 at 48 joints.
    // 1e-10 keeps two orders of margin; a wrong frame, a missing term or a
    // transposed block is off by more than 1e-3.
    for (k, &n) in SIZES.iter().enumerate() {
        let arm = random_chain(n, 1600 + k as u64);
        let chain = Chain::new(&arm);
        let mut ws = Workspace::new(&chain);
        let mut rng = SplitMix64::new(16 + k as u64);
        let (mut local, mut base) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let mut by_rnea = DMatrix::zeros(n, n);
        let (mut tau, mut g) = (DVector::zeros(n), DVector::zeros(n));
        let zero = DVector::zeros(n);
        let mut worst: f64 = 0.0;
        for _ in 0..STATES {
            let q = random_vector(&mut rng, n, -3.0, 3.0);
            recursive::crba_local(&chain, &mut ws, &q, &mut local);
            recursive::crba_base(&chain, &mut ws, &q, &mut base);
            recursive::gravity(&chain, &mut ws, &q, &mut g);
            for c in 0..n {
                let mut e = DVector::zeros(n);
                e[c] = 1.0;
                recursive::rnea(&chain, &mut ws, &q, &zero, &e, &mut tau);
                by_rnea.set_column(c, &(&tau - &g));
            }
            let scale = max_abs(&by_rnea).max(g.amax());
            for (name, m) in [("crba_local", &local), ("crba_base", &base)] {
                let error = max_abs(&(m - &by_rnea)) / scale;
                assert!(
                    error <= 1e-10,
                    "{n} joints, {name}: M differs from RNEA by {error:.2e} relative at q = {q}"
                );
                assert_eq!(m, &m.transpose(), "{n} joints, {name}: M is not symmetric");
                worst = worst.max(error);
            }
            let mut dispatched = DMatrix::zeros(n, n);
            recursive::crba(&chain, &mut ws, &q, &mut dispatched);
            let expected = if n <= recursive::CRBA_LOCAL_MAX_DOF {
                &local
            } else {
                &base
            };
            assert_eq!(
                &dispatched, expected,
                "{n} joints: crba is not the form its size picks"
            );
        }
        eprintln!("{n} joints: CRBA against RNEA differences, worst {worst:.1e} relative");
    }
}

#[test]
fn aba_inverts_rnea_and_nonlinear_effects_are_bias_plus_gravity_on_long_chains() {
    for (k, &n) in SIZES.iter().enumerate() {
        let arm = random_chain(n, 1700 + k as u64);
        let chain = Chain::new(&arm);
        let mut ws = Workspace::new(&chain);
        let mut rng = SplitMix64::new(160 + k as u64);
        let mut m = DMatrix::zeros(n, n);
        let (mut tau, mut qdd) = (DVector::zeros(n), DVector::zeros(n));
        let (mut b, mut g, mut nle) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
        for _ in 0..STATES {
            let q = random_vector(&mut rng, n, -3.0, 3.0);
            let qd = random_vector(&mut rng, n, -1.0, 1.0);
            let a = random_vector(&mut rng, n, -1.0, 1.0);
            recursive::rnea(&chain, &mut ws, &q, &qd, &a, &mut tau);
            recursive::aba(&chain, &mut ws, &q, &qd, &tau, &mut qdd);
            // Solving M q̈ = r loses up to κ(M) ε relative; κ(M) of these
            // chains stays below 1e5, so 1e5 · 1e3 ε ≈ 2e-8 bounds the
            // round trip with a factor-1000 allowance for the sweeps.
            recursive::crba(&chain, &mut ws, &q, &mut m);
            let eig = m.clone().symmetric_eigen().eigenvalues;
            let kappa = eig.max() / eig.min();
            let limit = 1e3 * kappa * f64::EPSILON;
            let error = (&qdd - &a).amax() / a.amax();
            assert!(
                error <= limit,
                "{n} joints: ABA(RNEA(q̈)) − q̈ = {error:.2e} relative (κ = {kappa:.1e})"
            );
            // RNEA(q, q̇, 0) against its two halves: a handful of roundings
            // of terms no larger than |b| + |G|; 1e-12 relative is ~50 ε.
            recursive::bias(&chain, &mut ws, &q, &qd, &mut b);
            recursive::gravity(&chain, &mut ws, &q, &mut g);
            recursive::nonlinear_effects(&chain, &mut ws, &q, &qd, &mut nle);
            let error = (&nle - &b - &g).amax() / (b.amax() + g.amax());
            assert!(
                error <= 1e-12,
                "{n} joints: nonlinear effects − (b + G) = {error:.2e} relative"
            );
        }
    }
}

#[test]
fn forward_kinematics_matches_the_product_of_joint_isometries() {
    // The same poses from nalgebra isometries (kinematics::body_poses): the
    // rotation and the body origin agree to ~n ε (products of n rotations of
    // lever arms ≤ 0.25 m per joint): 1e-12 for the rotation, 1e-12 n m
    // for the origin, a factor-20 margin at 48 joints.
    for (k, &n) in SIZES.iter().enumerate() {
        let arm = random_chain(n, 1800 + k as u64);
        let chain = Chain::new(&arm);
        let mut ws = Workspace::new(&chain);
        let mut rng = SplitMix64::new(1600 + k as u64);
        let mut poses = vec![Isometry3::identity(); n + 1];
        for _ in 0..STATES {
            let q = random_vector(&mut rng, n, -3.0, 3.0);
            recursive::forward_kinematics(&chain, &mut ws, &q);
            body_poses(&arm, &q, &mut poses);
            for i in 0..n {
                let pose = &poses[i + 1];
                let rotation = pose.rotation.to_rotation_matrix();
                let rot_error = (ws.world[i].rot - rotation.matrix().transpose()).amax();
                let trans_error = (ws.world[i].trans - pose.translation.vector).amax();
                assert!(
                    rot_error <= 1e-12 && trans_error <= 1e-12 * n as f64,
                    "{n} joints, body {i}: rotation off by {rot_error:.1e}, origin by {trans_error:.1e} m"
                );
            }
        }
    }
}
