//! The URDF `identify --write-urdf` writes for the real Panda log loads in
//! MuJoCo (feature `mujoco`): MuJoCo's own URDF importer of the written file
//! gives the rigid-body terms (M, b, G) armcheck's recursive model gives on
//! the same file.
#![cfg(feature = "mujoco")]

mod common;

use std::path::Path;

use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::engine::mujoco::{MujocoArm, MujocoDynamics, MujocoOptions};
use armcheck::identify::Options;
use armcheck::identify::report::identify_log;
use armcheck::log::LogOptions;
use armcheck::model::UrdfDocument;
use armcheck::{ArmModel, LoadOptions};
use common::random_states;
use nalgebra::{DMatrix, DVector};

const LOG: &str = "tests/fixtures/panda_gaz2019/exciting_traj_1.csv";

fn tip() -> LoadOptions {
    LoadOptions {
        tip: Some("panda_hand".into()),
        ..LoadOptions::default()
    }
}

/// MuJoCo's importer of `text`, for the chain of `arm` (read from `text`):
/// constraints (friction loss), springs and dampers off, so the URDF's
/// `<dynamics damping friction>` cannot enter M, b or G.
fn mujoco_of(text: &str, arm: &ArmModel) -> MujocoDynamics {
    let doc = UrdfDocument::parse(text, "panda_identified.urdf").unwrap();
    let urdf = doc.robot().unwrap();
    MujocoDynamics::from_arm(MujocoArm::from_urdf(&urdf, arm, &MujocoOptions::default()).unwrap())
}

/// Largest |a − b| over the largest |b|.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

/// The worst relative differences of M, G and b between `mj` and `rec` over random states.
fn gaps(mj: &mut MujocoDynamics, rec: &mut Recursive, arm: &ArmModel) -> [f64; 3] {
    let n = arm.dof();
    let (mut m1, mut m2) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let (mut v1, mut v2) = (DVector::zeros(n), DVector::zeros(n));
    let mut worst = [0.0f64; 3];
    for s in random_states(24, arm, 50) {
        mj.mass_matrix(&s.q, &mut m1).unwrap();
        rec.mass_matrix(&s.q, &mut m2).unwrap();
        worst[0] = worst[0].max(rel(m1.as_slice(), m2.as_slice()));
        mj.gravity(&s.q, &mut v1).unwrap();
        rec.gravity(&s.q, &mut v2).unwrap();
        worst[1] = worst[1].max(rel(v1.as_slice(), v2.as_slice()));
        mj.bias(&s.q, &s.qd, &mut v1).unwrap();
        rec.bias(&s.q, &s.qd, &mut v2).unwrap();
        worst[2] = worst[2].max(rel(v1.as_slice(), v2.as_slice()));
    }
    worst
}

#[test]
fn mujoco_reads_the_identified_panda_urdf_as_armcheck_does() {
    common::in_scratch_dir();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let log = root.join(LOG);
    if !log.exists() {
        eprintln!("skipped: {} is not here", log.display());
        return;
    }
    let nominal_text = std::fs::read_to_string(root.join("urdf/panda.urdf")).unwrap();
    let doc = UrdfDocument::parse(&nominal_text, "panda.urdf").unwrap();
    let nominal = ArmModel::from_urdf(&doc.robot().unwrap(), &tip()).unwrap();
    let (report, written) = identify_log(
        &doc,
        &nominal,
        &log,
        &LogOptions::default(),
        &Options::default(),
        true,
    )
    .unwrap();
    assert!(report.found.links.iter().all(|l| l.consistent));
    let text = written.expect("the fitted URDF");
    let arm = ArmModel::from_urdf_str(&text, "panda_identified.urdf", &tip()).unwrap();

    let mut mj = mujoco_of(&text, &arm);
    // MuJoCo read the written joint friction: every joint's damping is the
    // fit's viscous coefficient as written (negative ones as 0; Rust prints
    // the shortest text that reads back to the same f64), switched off above
    // for the rigid-body terms.
    let joints = mj.arm().joints();
    let friction = &report.found.consistent_parameters.1;
    for (k, model_joint) in arm.joints().iter().enumerate() {
        let j = joints.iter().find(|j| j.name == model_joint.name).unwrap();
        assert_eq!(j.damping, friction[3 * k + 1].max(0.0), "{}", j.name);
        assert_eq!(j.damping, model_joint.damping, "{}", j.name);
    }
    assert!(joints.iter().any(|j| j.damping > 0.0));
    let [m, g, b] = gaps(&mut mj, &mut Recursive::new(&arm), &arm);
    eprintln!("identified Panda, MuJoCo against recursive: M {m:.1e}  G {g:.1e}  b {b:.1e}");
    // Two exact rigid-body algorithms in f64 on the same numbers (as in
    // tests/mujoco.rs): 1e-9 of the largest entry leaves room for rounding
    // and conditioning, none for a modelling difference.
    for (what, w) in [("M", m), ("G", g), ("b", b)] {
        assert!(
            w < 1e-9,
            "{what}: MuJoCo differs from recursive by {w:e} relative"
        );
    }
    // The comparison can fail: MuJoCo's reading of the nominal URDF is far from
    // the identified arm (the fit moved every link's inertial).
    let [m, g, _] = gaps(
        &mut mujoco_of(&nominal_text, &nominal),
        &mut Recursive::new(&arm),
        &arm,
    );
    assert!(
        m > 1e-3 && g > 1e-3,
        "nominal against identified: M {m:e}, G {g:e}"
    );
}
