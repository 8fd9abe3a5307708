//! The kernels behind the speed work of issue 16, each against an independent
//! computation: the polynomial `sin_cos` against the C library, forward
//! kinematics against isometry products, every CRBA form (body, base and MDH
//! frames) against RNEA differences and ABA against RNEA on random serial
//! chains of 3 to 48 joints, and the MDH forms against body coordinates on
//! every shipped arm and on degenerate axes.

use crate::dynamics::recursive::{self, Chain, Workspace};
use crate::kinematics::body_poses;
use crate::rng::SplitMix64;
use crate::spatial::sin_cos;
use crate::{ArmModel, LoadOptions};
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
pub(super) fn random_chain(n: usize, seed: u64) -> ArmModel {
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
pub(super) const SIZES: [usize; 5] = [3, 6, 12, 24, 48];

/// Random states per chain.
const STATES: usize = 50;

pub(super) fn random_vector(rng: &mut SplitMix64, n: usize, lo: f64, hi: f64) -> DVector<f64> {
    DVector::from_fn(n, |_, _| rng.uniform(lo, hi))
}

/// Largest |entry| of a matrix.
pub(super) fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, x| a.max(x.abs()))
}

#[test]
fn every_crba_form_equals_rnea_differences_on_chains_of_3_to_48_joints() {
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
        assert!(chain.mdh().is_some(), "{n} joints: no MDH frames");
        let (mut local, mut base) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let (mut mdh, mut mdh_base) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let mut by_rnea = DMatrix::zeros(n, n);
        let (mut tau, mut g) = (DVector::zeros(n), DVector::zeros(n));
        let zero = DVector::zeros(n);
        let mut worst: f64 = 0.0;
        for _ in 0..STATES {
            let q = random_vector(&mut rng, n, -3.0, 3.0);
            recursive::crba_local(&chain, &mut ws, &q, &mut local);
            recursive::crba_base(&chain, &mut ws, &q, &mut base);
            recursive::crba_mdh(&chain, &mut ws, &q, &mut mdh);
            recursive::crba_mdh_base(&chain, &mut ws, &q, &mut mdh_base);
            recursive::gravity(&chain, &mut ws, &q, &mut g);
            for c in 0..n {
                let mut e = DVector::zeros(n);
                e[c] = 1.0;
                recursive::rnea(&chain, &mut ws, &q, &zero, &e, &mut tau);
                by_rnea.set_column(c, &(&tau - &g));
            }
            let scale = max_abs(&by_rnea).max(g.amax());
            let forms = [
                ("crba_local", &local),
                ("crba_base", &base),
                ("crba_mdh", &mdh),
                ("crba_mdh_base", &mdh_base),
            ];
            for (name, m) in forms {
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
            let expected = if n <= recursive::CRBA_MDH_LOCAL_MAX_DOF {
                &mdh
            } else {
                &mdh_base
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

/// Two revolute joints on one axis, a prismatic joint along it, an axis
/// parallel to it and one crossing it: every degenerate case of the common
/// normal that [`crate::dynamics::mdh`] handles.
const DEGENERATE_AXES_URDF: &str = r#"<?xml version="1.0"?>
<robot name="degenerate_axes">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.1 0.02 0.05"/><mass value="1.2"/><inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.001" izz="0.025"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.05 -0.03 0.1"/><mass value="0.8"/><inertia ixx="0.01" ixy="0" ixz="0.001" iyy="0.012" iyz="0" izz="0.009"/></inertial></link>
  <link name="c"><inertial><origin xyz="0 0.04 0.02"/><mass value="0.6"/><inertia ixx="0.005" ixy="0.0005" ixz="0" iyy="0.006" iyz="0.0002" izz="0.004"/></inertial></link>
  <link name="d"><inertial><origin xyz="0.02 0 0.08"/><mass value="0.5"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.002"/></inertial></link>
  <link name="e"><inertial><origin xyz="0.03 0.01 0"/><mass value="0.4"/><inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.2" rpy="0 0 0.7"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0 0 0.1" rpy="0 0 -0.4"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="c"/><child link="d"/><origin xyz="0.25 0 0" rpy="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j5" type="revolute"><parent link="d"/><child link="e"/><origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
"#;

/// Every arm in `urdf/` (the Panda up to its tool centre point).
pub(super) fn shipped_arms() -> Vec<ArmModel> {
    let dir: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "urdf"].iter().collect();
    let mut arms = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("urdf/ is readable") {
        let path = entry.expect("a directory entry").path();
        let options = LoadOptions {
            tip: path
                .ends_with("panda.urdf")
                .then(|| "panda_hand_tcp".to_string()),
            ..LoadOptions::default()
        };
        arms.push(ArmModel::from_urdf_file(&path, &options).expect("shipped URDF loads"));
    }
    arms
}

#[test]
fn crba_in_mdh_frames_equals_body_coordinates_on_every_shipped_arm() {
    // The two forms share no transform: crba_local carries forces through
    // the URDF's frames, crba_mdh through frames it builds from the axes. On
    // O(1) arms they agree to the rounding of ~10 n transforms (1e-15
    // relative); 1e-12 leaves three orders of margin, and a frame off by one
    // URDF digit (1e-6) would be caught.
    let mut arms = shipped_arms();
    arms.push(
        ArmModel::from_urdf_str(
            DEGENERATE_AXES_URDF,
            "<degenerate>",
            &LoadOptions::default(),
        )
        .expect("the degenerate-axes arm loads"),
    );
    assert!(arms.len() >= 8, "only {} arms found", arms.len());
    for arm in &arms {
        let chain = Chain::new(arm);
        assert!(chain.mdh().is_some(), "{}: no MDH frames", arm.name());
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        let mut rng = SplitMix64::new(161);
        let (mut local, mut mdh) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let mut worst: f64 = 0.0;
        for _ in 0..STATES {
            let q = random_vector(&mut rng, n, -3.0, 3.0);
            recursive::crba_local(&chain, &mut ws, &q, &mut local);
            recursive::crba_mdh(&chain, &mut ws, &q, &mut mdh);
            let error = max_abs(&(&mdh - &local)) / max_abs(&local);
            assert!(
                error <= 1e-12,
                "{}: crba_mdh off by {error:.2e} at q = {q}",
                arm.name()
            );
            worst = worst.max(error);
        }
        eprintln!(
            "{} ({n} joints): crba_mdh against crba_local, worst {worst:.1e}",
            arm.name()
        );
    }
}

/// `n` revolute joints 0.2 m apart along x, their axes alternately z and z
/// tilted towards x by 1e-4 rad: nearly parallel, so consecutive axes meet
/// 2 km away.
fn nearly_parallel_chain(n: usize) -> ArmModel {
    let mut urdf = String::from(
        "<?xml version=\"1.0\"?>\n<robot name=\"nearly_parallel\">\n<link name=\"l0\"/>\n",
    );
    for i in 1..=n {
        let tilt = if i % 2 == 0 { 1e-4 } else { 0.0 };
        urdf += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0.1 0.01 0.02\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.02\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0.2 0 0\" rpy=\"0 {tilt} 0\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-3\" upper=\"3\" velocity=\"1\" effort=\"10\"/></joint>\n",
            i - 1
        );
    }
    urdf += "</robot>\n";
    ArmModel::from_urdf_str(&urdf, "<nearly parallel>", &LoadOptions::default())
        .expect("the nearly parallel chain loads")
}

#[test]
fn nearly_parallel_axes_have_no_mdh_frames_and_crba_falls_back() {
    // These frames pass the pose check, but inertias carried 2 km out and
    // back lose digits: kept, they put M off by 6.8e-9 relative (measured
    // with the excursion bound lifted; 2.8e-11 at a 1e-3 tilt). MdhFrames::new
    // refuses frames beyond 10 reaches, and crba takes the general form of
    // the chain's size, bit for bit.
    for n in [3, 14] {
        let arm = nearly_parallel_chain(n);
        let chain = Chain::new(&arm);
        assert!(chain.mdh().is_none(), "{n} joints: MDH frames were kept");
        let mut ws = Workspace::new(&chain);
        let mut rng = SplitMix64::new(162);
        let (mut m, mut general) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        for _ in 0..STATES {
            let q = random_vector(&mut rng, n, -3.0, 3.0);
            recursive::crba(&chain, &mut ws, &q, &mut m);
            if n <= recursive::CRBA_MDH_LOCAL_MAX_DOF {
                recursive::crba_local(&chain, &mut ws, &q, &mut general);
            } else {
                recursive::crba_base(&chain, &mut ws, &q, &mut general);
            }
            assert_eq!(
                m, general,
                "{n} joints: crba is not the general form at q = {q}"
            );
        }
    }
}
