//! MuJoCo (feature `mujoco`) reading the shipped URDFs: its M, b and G against
//! the recursive model, and its closed loop against the analytic plant.
#![cfg(feature = "mujoco")]

mod common;

use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::engine::mujoco::{MujocoDynamics, MujocoIntegrator, MujocoOptions, mujoco_urdf};
use armcheck::{ArmModel, LoadOptions};
use common::random_states;
use nalgebra::{DMatrix, DVector};

fn shipped(name: &str, tip: Option<&str>) -> ArmModel {
    let options = LoadOptions {
        tip: tip.map(str::to_string),
        ..LoadOptions::default()
    };
    let path: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "urdf", name].iter().collect();
    ArmModel::from_urdf_file(&path, &options).expect("shipped URDF loads")
}

/// Every shipped arm (the Panda to its TCP, fingers locked at 0).
fn shipped_arms() -> Vec<ArmModel> {
    vec![
        shipped("spherical_arm.urdf", None),
        shipped("planar_2link.urdf", None),
        shipped("puma560.urdf", None),
        shipped("ur5.urdf", None),
        shipped("panda.urdf", Some("panda_hand_tcp")),
        shipped("test_rotated_inertials.urdf", None),
    ]
}

/// Largest |a − b| over the largest |b| of a family of values.
fn rel(a: &[f64], b: &[f64], scale: f64) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn mujoco_terms_match_recursive_on_every_shipped_arm() {
    common::in_scratch_dir();
    for arm in shipped_arms() {
        let n = arm.dof();
        let mut mj =
            MujocoDynamics::new(&arm, &MujocoOptions::default()).expect("MuJoCo compiles the arm");
        let mut rec = Recursive::new(&arm);
        let (mut m1, mut m2) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let (mut v1, mut v2) = (DVector::zeros(n), DVector::zeros(n));
        let mut worst = [0.0f64; 4];
        for s in random_states(14, &arm, 20) {
            mj.mass_matrix(&s.q, &mut m1).unwrap();
            rec.mass_matrix(&s.q, &mut m2).unwrap();
            worst[0] = worst[0].max(rel(m1.as_slice(), m2.as_slice(), m2.amax()));
            mj.gravity(&s.q, &mut v1).unwrap();
            rec.gravity(&s.q, &mut v2).unwrap();
            worst[1] = worst[1].max(rel(v1.as_slice(), v2.as_slice(), v2.amax().max(1e-300)));
            mj.bias(&s.q, &s.qd, &mut v1).unwrap();
            rec.bias(&s.q, &s.qd, &mut v2).unwrap();
            worst[2] = worst[2].max(rel(v1.as_slice(), v2.as_slice(), v2.amax().max(1e-300)));
            mj.forward_dynamics(&s.q, &s.qd, &s.tau, &mut v1).unwrap();
            rec.forward_dynamics(&s.q, &s.qd, &s.tau, &mut v2).unwrap();
            worst[3] = worst[3].max(rel(v1.as_slice(), v2.as_slice(), v2.amax()));
        }
        eprintln!(
            "{}: M {:.1e}  G {:.1e}  b {:.1e}  qdd {:.1e}",
            arm.name(),
            worst[0],
            worst[1],
            worst[2],
            worst[3]
        );
        // Both are exact rigid-body algorithms in f64 on the same numbers: 1e-9
        // relative (to the largest entry) leaves room for conditioning, none for a
        // modelling difference, which shows at 1e-3 or more.
        for (what, w) in ["M", "G", "b", "q̈"].iter().zip(worst) {
            assert!(
                w < 1e-9,
                "{}: {what} differs from recursive by {w:e} relative",
                arm.name()
            );
        }
    }
}

#[test]
fn the_copy_for_mujoco_spells_the_compiler_out_and_drops_geometry() {
    common::in_scratch_dir();
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf")).unwrap();
    let options = MujocoOptions {
        compiler: vec![
            ("fusestatic".into(), "false".into()),
            ("balanceinertia".into(), "true".into()),
        ],
        ..MujocoOptions::default()
    };
    let urdf = armcheck::model::UrdfDocument::parse(&text, "ur5.urdf")
        .unwrap()
        .robot()
        .unwrap();
    let copy = mujoco_urdf(&urdf, &[], &[], &options.compiler).unwrap();
    assert!(copy.contains(
        r#"<mujoco><compiler discardvisual="true" inertiafromgeom="false" balanceinertia="true" fusestatic="false"/></mujoco>"#
    ), "{copy}");
    assert!(!copy.contains("<visual") && !copy.contains("<collision") && !copy.contains("<mesh"));
    // No chain given: every moving joint is off it and becomes fixed.
    assert!(!copy.contains("revolute") && !copy.contains("continuous"));
    let bad = MujocoOptions {
        compiler: vec![("angle".into(), "\"degree".into())],
        ..MujocoOptions::default()
    };
    assert!(mujoco_urdf(&urdf, &[], &[], &bad.compiler).is_err());
}

#[test]
fn integrator_names_round_trip() {
    common::in_scratch_dir();
    for (name, i) in MujocoIntegrator::ALL {
        assert_eq!(MujocoIntegrator::parse(name), Some(i));
        assert_eq!(i.name(), name);
    }
    assert_eq!(MujocoIntegrator::parse("implicit"), None);
}

#[test]
fn mujoco_closed_loop_converges_at_each_integrators_order() {
    common::in_scratch_dir();
    use armcheck::crosscheck::{ROUNDING_GAP, compare_plant_trajectories};
    use armcheck::scenario::PlantKind;
    // test_rotated_inertials has joint damping (implicit in MuJoCo's Euler and
    // implicitfast, explicit in RK4); the UR5 has six joints and none.
    for arm in [
        shipped("test_rotated_inertials.urdf", None),
        shipped("ur5.urdf", None),
    ] {
        for (name, integrator) in MujocoIntegrator::ALL {
            let agreement = compare_plant_trajectories(
                &arm,
                PlantKind::Mujoco(integrator),
                &Default::default(),
            )
            .unwrap();
            eprintln!(
                "{} {name}: dt {:?} gap {:?} order {:.3}",
                arm.name(),
                agreement.dt,
                agreement.max_joint_error,
                agreement.observed_order
            );
            match integrator.expected_order() {
                // Semi-implicit Euler and implicitfast are first-order schemes:
                // the slope over a factor 8 in dt is 1 within 0.2.
                Some(p) => assert!(
                    (agreement.observed_order - p).abs() < 0.2,
                    "{} {name}: order {}",
                    arm.name(),
                    agreement.observed_order
                ),
                // RK4 with the torque held over the step is the analytic
                // plant's own scheme: the gap is rounding at every dt.
                None => assert!(
                    agreement.max_joint_error.iter().all(|e| *e < ROUNDING_GAP),
                    "{} {name}: gaps {:?}",
                    arm.name(),
                    agreement.max_joint_error
                ),
            }
            assert!(agreement.converges);
        }
    }
}

#[test]
fn simulate_runs_the_mujoco_plant_from_the_command_line() {
    common::in_scratch_dir();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args([
            "simulate",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/urdf/test_rotated_inertials.urdf"
            ),
        ])
        .args([
            "--from",
            "0.1,0.2,0.3",
            "--to",
            "0.3,0.1,0.5",
            "--controller",
            "lqr",
        ])
        .args([
            "--plant",
            "mujoco",
            "--mujoco-integrator",
            "rk4",
            "--mujoco-compiler",
            "fusestatic=false",
        ])
        .args(["--duration", "1", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let joints = v["metrics"]["mujoco"]["lqr"]["joints"]
        .as_array()
        .expect("metrics.mujoco.lqr.joints");
    assert_eq!(joints.len(), 3, "{v}");
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args([
            "simulate",
            concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/planar_2link.urdf"),
        ])
        .args([
            "--from",
            "0,0",
            "--to",
            "0.1,0.1",
            "--plant",
            "mujoco",
            "--mujoco-integrator",
            "leapfrog",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("leapfrog"));
}
