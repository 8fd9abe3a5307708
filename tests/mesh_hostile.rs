//! Hostile meshes (issue 23 items 1 and 11): COLLADA files that made
//! mesh-loader 0.1.13 panic, abort or overflow the stack, and mesh paths and
//! scales that were misreported, each run through `armcheck lint`.

mod common;
use common::{finding, lint_json, urdf_with_mesh};

fn message_of(report: &serde_json::Value, code: &str) -> String {
    finding(report, code)["message"]
        .as_str()
        .unwrap()
        .to_string()
}

/// A unit cube as COLLADA: 8 positions (24 floats), 12 triangles.
/// `accessor` is the accessor's attributes; `count` the triangles' count;
/// `p` the index list.
fn cube_dae(accessor: &str, count: &str, p: &str) -> String {
    format!(
        r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <library_geometries><geometry id="g"><mesh>
    <source id="pos">
      <float_array id="pos-a" count="24">0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1</float_array>
      <technique_common><accessor source="#pos-a" {accessor}>
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common>
    </source>
    <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
    <triangles count="{count}"><input semantic="VERTEX" source="#v" offset="0"/>
      <p>{p}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##
    )
}

const CUBE_P: &str = "0 2 1 0 3 2 4 5 6 4 6 7 0 1 5 0 5 4 1 2 6 1 6 5 2 3 7 2 7 6 3 0 4 3 4 7";

fn lint_dae(dae: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.dae"), dae).unwrap();
    lint_json(&urdf_with_mesh(dir.path(), "m.dae", "1 1 1"), &[])
}

#[test]
fn a_sound_collada_cube_is_measured() {
    // The control case: the checks must not refuse a well-formed file.
    let report = lint_dae(&cube_dae(r#"count="8" stride="3""#, "12", CUBE_P));
    let volume = report["links"][1]["volume"].as_f64().unwrap();
    // An exact cube from exact f32 corners: the volume is 1 to rounding.
    assert!((volume - 1.0).abs() < 1e-12, "{report:#}");
}

#[test]
fn hostile_collada_is_reported_unreadable_with_the_reason() {
    let cases = [
        // collada/iter.rs:69: accessor count × stride beyond the data.
        (
            cube_dae(r#"count="9" stride="3""#, "12", CUBE_P),
            "needs more than the 24 values",
        ),
        // collada/instance.rs:129: index 99999999 of 8 positions.
        (
            cube_dae(
                r#"count="8" stride="3""#,
                "12",
                &CUBE_P.replacen("0 2 1", "0 2 99999999", 1),
            ),
            "index 99999999 of a source of 8 items",
        ),
        // stride 0.
        (
            cube_dae(r#"count="8" stride="0""#, "12", CUBE_P),
            "stride 0",
        ),
        // A count that would reserve 48 GB.
        (
            cube_dae(r#"count="8" stride="3""#, "4000000000", CUBE_P),
            "count=\"4000000000\"> but its <p> holds 36 indices",
        ),
        // 20,000 nested elements overflowed the reader's stack.
        (
            cube_dae(r#"count="8" stride="3""#, "12", CUBE_P).replace(
                "<scene>",
                &("<extra>".repeat(20_000) + &"</extra>".repeat(20_000) + "<scene>"),
            ),
            "nested more than 256 deep",
        ),
    ];
    for (dae, reason) in cases {
        let report = lint_dae(&dae);
        let message = message_of(&report, "geometry.mesh-unreadable");
        assert!(message.contains(reason), "'{reason}' not in: {message}");
    }
}

#[test]
fn an_unknown_mesh_kind_is_named_without_debug_placeholders() {
    let report = lint_dae("just some text, no mesh");
    // (written as .dae: the COLLADA check runs and says it is not XML)
    let message = message_of(&report, "geometry.mesh-unreadable");
    assert!(message.contains("COLLADA: malformed XML"), "{message}");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.ply"), "ply\n").unwrap();
    let report = lint_json(&urdf_with_mesh(dir.path(), "m.ply", "1 1 1"), &[]);
    let message = message_of(&report, "geometry.mesh-unreadable");
    assert!(
        message.contains("not an STL, OBJ or COLLADA file"),
        "{message}"
    );
    assert!(!message.contains("{path"), "{message}");
}

#[test]
fn degenerate_open_meshes_name_no_internal_error() {
    let dir = tempfile::tempdir().unwrap();
    // Two triangles in one plane: not closed, and its hull is flat.
    std::fs::write(
        dir.path().join("flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n",
    )
    .unwrap();
    let report = lint_json(&urdf_with_mesh(dir.path(), "flat.obj", "1 1 1"), &[]);
    let message = message_of(&report, "geometry.mesh-unreadable");
    assert!(message.contains("encloses no volume"), "{message}");
    // Two distinct vertices: parry's hull says IncompleteInput.
    std::fs::write(dir.path().join("two.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 2\n").unwrap();
    let report = lint_json(&urdf_with_mesh(dir.path(), "two.obj", "1 1 1"), &[]);
    let message = message_of(&report, "geometry.mesh-unreadable");
    assert!(
        message.contains("fewer than 3 distinct vertices"),
        "{message}"
    );
    for internal in ["MissingSupportPoint", "IncompleteInput"] {
        assert!(!message.contains(internal), "{message}");
    }
}

#[test]
fn an_overflowing_scale_is_said_to_overflow() {
    let report = lint_dae(&cube_dae(r#"count="8" stride="3""#, "12", CUBE_P));
    assert!(report["links"][1]["volume"].is_number());
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.dae"),
        cube_dae(r#"count="8" stride="3""#, "12", CUBE_P),
    )
    .unwrap();
    let report = lint_json(
        &urdf_with_mesh(dir.path(), "m.dae", "1e300 1e300 1e300"),
        &[],
    );
    let message = message_of(&report, "geometry.mesh-unreadable");
    assert!(message.contains("overflows"), "{message}");
    assert!(!message.contains("encloses no volume"), "{message}");
}

#[test]
fn package_paths_that_climb_out_are_refused_and_absolute_ones_warned() {
    let dir = tempfile::tempdir().unwrap();
    let pkg = dir.path().join("pkg");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    let cube = cube_dae(r#"count="8" stride="3""#, "12", CUBE_P);
    std::fs::write(dir.path().join("secret.dae"), &cube).unwrap();
    let urdf = urdf_with_mesh(dir.path(), "package://pkg/../secret.dae", "1 1 1");
    let report = lint_json(&urdf, &["--package-path", dir.path().to_str().unwrap()]);
    let message = message_of(&report, "geometry.mesh-refused");
    assert!(message.contains("climbs out of package 'pkg'"), "{message}");
    let absolute = dir.path().join("secret.dae");
    let urdf = urdf_with_mesh(dir.path(), absolute.to_str().unwrap(), "1 1 1");
    let report = lint_json(&urdf, &[]);
    let message = message_of(&report, "geometry.mesh-absolute");
    assert!(message.contains("absolute path"), "{message}");
    // Still measured: a warning, not a refusal.
    assert!(report["links"][1]["volume"].is_number(), "{report:#}");
}
