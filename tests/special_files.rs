//! Special files as inputs (issue 23 item 2): a FIFO, a directory or a
//! device named as a URDF, a second description, an equations file, a mesh
//! or an OBJ's material file is refused by name at once, never read or
//! waited on. Each case runs the binary with a timeout.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs armcheck; fails the test if it takes longer than `limit` (a blocked read).
fn armcheck_within(args: &[&str], limit: Duration) -> Output {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} still running after {limit:?}: it blocks or reads without bound");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn text(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr)
}

/// A FIFO in a fresh temporary folder.
fn fifo(dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    let made = Command::new("mkfifo").arg(&path).status().unwrap();
    assert!(made.success());
    path
}

// The reader refuses before opening: 10 s is far more than any refusal takes
// and far less than "forever" (a blocked open) or a 2 GB read.
const LIMIT: Duration = Duration::from_secs(10);

fn refused(args: &[&str], culprit: &str, kind: &str) {
    let out = armcheck_within(args, LIMIT);
    let all = text(&out);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {all}");
    assert!(all.contains(culprit), "{args:?}: '{culprit}' not in: {all}");
    assert!(all.contains(kind), "{args:?}: '{kind}' not in: {all}");
    assert!(!all.contains("not found"), "{args:?}: {all}");
}

#[test]
fn a_fifo_is_refused_by_every_command_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = fifo(dir.path(), "pipe.urdf");
    let p = pipe.to_str().unwrap();
    let kind = "FIFO";
    refused(&["info", p], p, kind);
    refused(&["lint", p], p, kind);
    refused(&["diff", p, "urdf/ur5.urdf"], p, kind);
    refused(&["diff", "urdf/ur5.urdf", p], p, kind);
    let eq = fifo(dir.path(), "eq.toml");
    let e = eq.to_str().unwrap();
    refused(&["audit", "--equations", e], e, kind);
}

#[test]
fn dev_zero_and_directories_are_refused_before_a_byte_is_read() {
    for kind in [("/dev/zero", "character device"), ("/tmp", "directory")] {
        let (p, what) = kind;
        refused(&["info", p], p, what);
        refused(&["lint", p], p, what);
        refused(&["diff", p, "urdf/ur5.urdf"], p, what);
        refused(&["audit", "--equations", p], p, what);
    }
}

/// A URDF with one link whose collision is the mesh `filename`.
fn urdf_with_mesh(dir: &Path, filename: &str) -> PathBuf {
    let path = dir.join("arm.urdf");
    std::fs::write(
        &path,
        format!(
            r#"<robot name="m">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="{filename}"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#
        ),
    )
    .unwrap();
    path
}

fn lint_json(urdf: &Path) -> serde_json::Value {
    let out = armcheck_within(&["lint", urdf.to_str().unwrap(), "--json"], LIMIT);
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&out)))
}

fn finding<'a>(report: &'a serde_json::Value, code: &str) -> &'a serde_json::Value {
    report["findings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["code"] == code)
        .unwrap_or_else(|| panic!("no {code} in {report:#}"))
}

#[test]
fn special_files_as_meshes_are_named_not_missing() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = fifo(dir.path(), "pipe.stl");
    for (mesh, what) in [
        (pipe.to_str().unwrap(), "a FIFO (named pipe)"),
        ("/dev/zero", "a character device"),
        ("/tmp", "a directory"),
    ] {
        let urdf = urdf_with_mesh(dir.path(), mesh);
        let report = lint_json(&urdf);
        let f = finding(&report, "geometry.mesh-unreadable");
        let message = f["message"].as_str().unwrap();
        assert!(
            message.contains(&format!("it is {what}, not a regular file")),
            "{message}"
        );
    }
}

/// A closed unit cube as OBJ, naming the material file `mtl`.
fn cube_obj(mtl: &str) -> String {
    let mut s = format!("mtllib {mtl}\n");
    for v in [
        "0 0 0", "1 0 0", "1 1 0", "0 1 0", "0 0 1", "1 0 1", "1 1 1", "0 1 1",
    ] {
        s += &format!("v {v}\n");
    }
    for f in [
        "1 3 2", "1 4 3", "5 6 7", "5 7 8", "1 2 6", "1 6 5", "2 3 7", "2 7 6", "3 4 8", "3 8 7",
        "4 1 5", "4 5 8",
    ] {
        s += &format!("f {f}\n");
    }
    s
}

#[test]
fn an_obj_material_file_that_is_special_is_skipped_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = fifo(dir.path(), "pipe.mtl");
    for (mtl, what) in [
        (pipe.to_str().unwrap(), "a FIFO (named pipe)"),
        ("/dev/zero", "a character device"),
    ] {
        std::fs::write(dir.path().join("cube.obj"), cube_obj(mtl)).unwrap();
        let urdf = urdf_with_mesh(dir.path(), "cube.obj");
        let report = lint_json(&urdf);
        let f = finding(&report, "geometry.mesh-material");
        let message = f["message"].as_str().unwrap();
        assert!(message.contains(what), "{message}");
        // The cube was still measured: 1 m³.
        let volume = report["links"][1]["volume"].as_f64().unwrap();
        assert!((volume - 1.0).abs() < 1e-12, "{volume}");
    }
}
