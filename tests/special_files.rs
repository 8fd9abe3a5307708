//! Special files as inputs (issue 23 item 2): a FIFO, a directory or a
//! device named as a URDF, a second description, an equations file, a mesh
//! or an OBJ's material file is refused by name at once, never read or
//! waited on. Each case runs the binary with a timeout.

use std::time::Duration;

mod common;
use common::{armcheck_within, fifo, finding, lint_json, text, urdf_with_mesh};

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

#[test]
fn special_files_as_meshes_are_named_not_missing() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = fifo(dir.path(), "pipe.stl");
    for (mesh, what) in [
        (pipe.to_str().unwrap(), "a FIFO (named pipe)"),
        ("/dev/zero", "a character device"),
        ("/tmp", "a directory"),
    ] {
        let urdf = urdf_with_mesh(dir.path(), mesh, "1 1 1");
        let report = lint_json(&urdf, &[]);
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
        let urdf = urdf_with_mesh(dir.path(), "cube.obj", "1 1 1");
        let report = lint_json(&urdf, &[]);
        let f = finding(&report, "geometry.mesh-material");
        let message = f["message"].as_str().unwrap();
        assert!(message.contains(what), "{message}");
        // The cube was still measured: 1 m³.
        let volume = report["links"][1]["volume"].as_f64().unwrap();
        assert!((volume - 1.0).abs() < 1e-12, "{volume}");
    }
}
