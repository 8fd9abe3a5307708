//! `armcheck derive`: the JSON contract, the formats, and the round trip
//! derive --format toml → audit --equations through the binary.

use std::process::{Command, Output};

use serde_json::Value;

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(args: &[&str]) -> String {
    let out = armcheck(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn json_has_the_documented_keys() {
    let v: Value = serde_json::from_str(&stdout(&[
        "derive",
        "urdf/planar_2link.urdf",
        "--terms",
        "M,G",
        "--json",
    ]))
    .unwrap();
    let first = &v["terms"][0];
    assert_eq!(first["id"], "M[1,1]");
    assert_eq!(first["term"], "M[1,1]");
    assert!(first["expr"].as_str().unwrap().contains("cos(q2)"));
    assert!(first["latex"].as_str().unwrap().contains("\\cos(q_{2})"));
    // M11, M12, M22, G1, G2.
    assert_eq!(v["terms"].as_array().unwrap().len(), 5);
    assert_eq!(v["parameters"]["m1"]["binding"], "mass(link1)");
    assert_eq!(v["parameters"]["m1"]["value"], 2.0);
    assert!(v["stats"]["monomials"].as_u64().unwrap() > 0);
    assert!(v["stats"]["seconds"].as_f64().unwrap() >= 0.0);
}

#[test]
fn formats_and_bad_words() {
    let latex = stdout(&["derive", "urdf/planar_2link.urdf", "--format", "latex"]);
    assert!(
        latex.contains("\\begin{align*}") && latex.contains("M_{1,1} &="),
        "{latex}"
    );
    let md = stdout(&[
        "derive",
        "urdf/planar_2link.urdf",
        "--format",
        "markdown",
        "--symbols",
        "none",
    ]);
    assert!(md.contains("| `G[2]` |"), "{md}");
    for bad in [
        ["--symbols", "masses"],
        ["--terms", "M,X"],
        ["--format", "pdf"],
    ] {
        let out = armcheck(&["derive", "urdf/planar_2link.urdf", bad[0], bad[1]]);
        assert_eq!(out.status.code(), Some(1), "{bad:?}");
    }
}

#[test]
fn derived_toml_audits_to_holds() {
    let dir = std::env::temp_dir().join(format!("armcheck-derive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mine.toml");
    std::fs::write(
        &file,
        stdout(&["derive", "urdf/spherical_arm.urdf", "--format", "toml"]),
    )
    .unwrap();
    let out = stdout(&[
        "audit",
        "urdf/spherical_arm.urdf",
        "--equations",
        file.to_str().unwrap(),
        "--states",
        "100",
        "--json",
    ]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let items = v["items"].as_array().unwrap();
    // 6 M, 9 C, 3 b, 3 G.
    assert_eq!(items.len(), 21);
    for i in items {
        assert_eq!(i["verdict"], "holds", "{}", i["id"]);
        assert_eq!(i["difference"], Value::Null);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
