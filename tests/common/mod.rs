//! Shared test helpers: the arms under test, the models built from them (one
//! place), and seeded random states.
#![allow(dead_code)] // each test binary uses a different subset

use std::path::PathBuf;

use armcheck::dynamics::Dynamics;
pub use armcheck::dynamics::RandomState;
use armcheck::models;
use armcheck::rng::SplitMix64;
use armcheck::sim::Trajectory;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::DVector;

/// A 4-DoF arm that exercises what the shipped URDFs do not: a prismatic
/// joint on a skew axis, a continuous joint, inertial frames rotated by
/// `<inertial><origin rpy>`, products of inertia, and a fixed joint mid-chain
/// (its child link is merged into the body before it).
pub const MIXED_ARM_URDF: &str = r#"<?xml version="1.0"?>
<robot name="mixed_arm">
  <link name="base"/>
  <link name="turret">
    <inertial>
      <origin xyz="0.01 -0.02 0.1" rpy="0.3 -0.2 0.5"/>
      <mass value="3.0"/>
      <inertia ixx="0.03" ixy="0.002" ixz="-0.001" iyy="0.025" iyz="0.0015" izz="0.02"/>
    </inertial>
  </link>
  <link name="slider">
    <inertial>
      <origin xyz="0.05 0.01 -0.02" rpy="-0.4 0.1 0.9"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <link name="bracket">
    <inertial>
      <origin xyz="0.0 0.04 0.02" rpy="0.7 0.2 -0.3"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0" iyy="0.0015" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="wheel">
    <inertial>
      <origin xyz="0.1 0.0 0.03" rpy="0 0.6 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.002" ixy="0" ixz="0.0002" iyy="0.009" iyz="0" izz="0.009"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0.03 0.02 0.01" rpy="1.1 -0.5 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" velocity="3" effort="50"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="turret"/><child link="slider"/>
    <origin xyz="0.1 0 0.2" rpy="0.2 0.1 -0.3"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-3.2" upper="3.2" velocity="1" effort="200"/>
  </joint>
  <joint name="mount" type="fixed">
    <parent link="slider"/><child link="bracket"/>
    <origin xyz="0.12 0.03 0" rpy="0.5 -0.4 0.2"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="bracket"/><child link="wheel"/>
    <origin xyz="0 0.08 0.05" rpy="-0.3 0 0.6"/>
    <axis xyz="0 1 0"/>
    <limit velocity="5" effort="20"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="wheel"/><child link="hand"/>
    <origin xyz="0.2 0 0" rpy="0 0.3 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.2" upper="3.2" velocity="3" effort="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="hand"/><child link="tip"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"#;

/// Loads `urdf/NAME` from the repository.
pub fn load_urdf(name: &str) -> ArmModel {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "urdf", name].iter().collect();
    ArmModel::from_urdf_file(&path, &LoadOptions::default()).expect("shipped URDF loads")
}

/// Every arm the dynamics tests run on.
pub fn arms() -> Vec<ArmModel> {
    vec![
        load_urdf("spherical_arm.urdf"),
        load_urdf("ur5.urdf"),
        ArmModel::from_urdf_str(MIXED_ARM_URDF, "<mixed arm>", &LoadOptions::default())
            .expect("the inline arm loads"),
    ]
}

/// Every dynamics model of the library's registry that applies to `arm` and
/// is exact (Rapier, whose terms carry κ²ε, and the equations as printed are
/// judged elsewhere). Add a model to the registry and every invariant test
/// runs on it.
pub fn models(arm: &ArmModel) -> Vec<Box<dyn Dynamics>> {
    models::ALL
        .iter()
        .filter(|b| b.judged() && **b != models::RAPIER)
        .filter_map(|b| b.build(arm).ok())
        .collect()
}

/// `n` values uniform in [lo, hi).
pub fn random_vector(rng: &mut SplitMix64, n: usize, lo: f64, hi: f64) -> DVector<f64> {
    DVector::from_fn(n, |_, _| rng.uniform(lo, hi))
}

/// `count` states of `arm` from seed `seed` (the library's [`RandomState`]).
pub fn random_states(seed: u64, arm: &ArmModel, count: usize) -> Vec<RandomState> {
    RandomState::many(arm, seed, count)
}

/// The step sizes of the trajectory convergence studies (a factor 8 in dt).
pub const CONVERGENCE_STEPS: [f64; 4] = [2e-3, 1e-3, 5e-4, 2.5e-4];

/// Largest |q_a − q_b| over the common samples of two runs (rad or m).
pub fn max_joint_error(a: &Trajectory, b: &Trajectory) -> f64 {
    a.max_position_gap(b)
}

/// Moves this test process into a scratch working folder (once), so that
/// MuJoCo, which writes `MUJOCO_LOG.TXT` into the working folder when it has
/// no handler for a warning, never leaves one in the source tree. Every MuJoCo
/// test calls it first; the tests name every file by an absolute path.
pub fn in_scratch_dir() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let dir = std::env::temp_dir().join("armcheck-mujoco-tests");
        std::fs::create_dir_all(&dir).unwrap();
        std::env::set_current_dir(&dir).unwrap();
    });
}

// ---- Running the binary, and the files its tests make ----

/// The armcheck binary cargo built for these tests.
fn binary() -> &'static str {
    // Not `env!`: the test binaries that never run armcheck still build
    // without the binary's feature.
    match option_env!("CARGO_BIN_EXE_armcheck") {
        Some(path) => path,
        None => panic!("these tests run the armcheck binary: build with feature cli"),
    }
}

/// Runs armcheck with `args` in the repository's folder.
pub fn armcheck(args: &[&str]) -> std::process::Output {
    std::process::Command::new(binary())
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// Runs armcheck with `args` (stdin empty); fails the test if the run takes
/// longer than `limit` (a blocked read or an unbounded one).
pub fn armcheck_within(args: &[&str], limit: std::time::Duration) -> std::process::Output {
    use std::process::Stdio;
    let start = std::time::Instant::now();
    let mut child = std::process::Command::new(binary())
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Drained as it runs, so a chatty child never blocks on a full pipe.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let stdout = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut v).map(|_| v)
    });
    let stderr = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut v).map(|_| v)
    });
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} still running after {limit:?}: it blocks or reads without bound");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    std::process::Output {
        status,
        stdout: stdout.join().unwrap().unwrap(),
        stderr: stderr.join().unwrap().unwrap(),
    }
}

/// A run's standard output, then its standard error.
pub fn text(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr)
}

/// The names in `dir`, sorted.
pub fn names(dir: &std::path::Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    n.sort();
    n
}

/// A FIFO `name` made in `dir`.
pub fn fifo(dir: &std::path::Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    let made = std::process::Command::new("mkfifo")
        .arg(&path)
        .status()
        .unwrap();
    assert!(made.success());
    path
}

/// `dir/arm.urdf`: one link, a 1 m cube of water by its inertial (1000 kg,
/// 166.67 kg·m²), whose collision is the mesh `filename` at `scale`.
pub fn urdf_with_mesh(dir: &std::path::Path, filename: &str, scale: &str) -> PathBuf {
    let path = dir.join("arm.urdf");
    std::fs::write(
        &path,
        format!(
            r#"<robot name="m">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1000"/><inertia ixx="166.67" iyy="166.67" izz="166.67" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="{filename}" scale="{scale}"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#
        ),
    )
    .unwrap();
    path
}

/// `lint URDF --json` with `extra` options: the run must end normally
/// (exit 0 or 4, no panic) within 60 s; returns the report.
pub fn lint_json(urdf: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["lint", urdf.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    let out = armcheck_within(&args, std::time::Duration::from_secs(60));
    let all = text(&out);
    assert!(matches!(out.status.code(), Some(0 | 4)), "{all}");
    assert!(!all.contains("panicked"), "{all}");
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {all}"))
}

/// The finding `code` of a lint report (the test fails without one).
pub fn finding<'a>(report: &'a serde_json::Value, code: &str) -> &'a serde_json::Value {
    report["findings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["code"] == code)
        .unwrap_or_else(|| panic!("no {code} in {report:#}"))
}
