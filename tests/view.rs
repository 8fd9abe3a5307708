//! `armcheck view` and the pages' bad input (issue 26, item 4), without a
//! browser: a missing mesh is drawn as a bounding primitive with a warning,
//! a mesh over the budget is decimated, a non-finite number writes nothing,
//! `-o` goes through a temporary file.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// The scene JSON inside a page.
fn scene(page: &Path) -> Value {
    let html = std::fs::read_to_string(page).unwrap();
    let start = html.find("id=\"armcheck-data\">").unwrap() + "id=\"armcheck-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

/// A one-joint arm whose moving link's collision is `geometry`.
fn arm_with(geometry: &str) -> String {
    format!(
        r#"<robot name="m">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm">
    <inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry>{geometry}</geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
</robot>"#
    )
}

#[test]
fn a_missing_mesh_is_drawn_as_the_bounding_primitive_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("arm.urdf");
    std::fs::write(&urdf, arm_with(r#"<mesh filename="gone.stl"/>"#)).unwrap();
    let page = dir.path().join("arm.html");
    let out = armcheck(&["view", urdf.to_str().unwrap(), "-o", page.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("link 'arm': mesh 'gone.stl'") && err.contains("bounding primitive"),
        "{err}"
    );
    let s = scene(&page);
    assert!(
        s["warnings"][0].as_str().unwrap().contains("gone.stl"),
        "{}",
        s["warnings"]
    );
    let arm = &s["arms"][0]["links"][1];
    assert_eq!(arm["bounding"], true);
    // The declared equivalent-inertia box: I = (0.02, 0.02, 0.004), m = 2:
    // a² = 3/(2m)(I₂ + I₃ − I₁) = 0.75 · 0.004 = 0.003, c² = 0.75 (0.02 + 0.02 − 0.004) = 0.027.
    let size: Vec<f64> = arm["solids"][0]["size"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let mut sorted = size.clone();
    sorted.sort_by(f64::total_cmp);
    let want = [
        2.0 * 0.003f64.sqrt(),
        2.0 * 0.003f64.sqrt(),
        2.0 * 0.027f64.sqrt(),
    ];
    for (s, w) in sorted.iter().zip(want) {
        assert!((s - w).abs() < 1e-12, "{size:?}");
    }
}

/// An ASCII STL of a closed UV sphere of radius 0.05 m with 2·n·2n triangles (less the poles' slivers).
fn sphere_stl(n: usize) -> String {
    let p = |i: usize, j: usize| {
        let (th, ph) = (
            std::f64::consts::PI * i as f64 / n as f64,
            std::f64::consts::PI * j as f64 / n as f64,
        );
        [
            0.05 * th.sin() * ph.cos(),
            0.05 * th.sin() * ph.sin(),
            0.05 * th.cos(),
        ]
    };
    let mut s = String::from("solid s\n");
    let mut tri = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        s += "facet normal 0 0 0\nouter loop\n";
        for v in [a, b, c] {
            s += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        s += "endloop\nendfacet\n";
    };
    for i in 0..n {
        for j in 0..2 * n {
            if i > 0 {
                tri(p(i, j), p(i + 1, j), p(i, j + 1));
            }
            if i < n - 1 {
                tri(p(i, j + 1), p(i + 1, j), p(i + 1, j + 1));
            }
        }
    }
    s + "endsolid s\n"
}

#[test]
fn a_mesh_over_the_budget_is_decimated_not_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ball.stl"), sphere_stl(70)).unwrap();
    let urdf = dir.path().join("arm.urdf");
    std::fs::write(&urdf, arm_with(r#"<mesh filename="ball.stl"/>"#)).unwrap();
    let page = dir.path().join("arm.html");
    let out = armcheck(&["view", urdf.to_str().unwrap(), "-o", page.to_str().unwrap()]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mesh = &scene(&page)["meshes"][0];
    // 2·70·140 − 2·140 triangles read; at most the budget kept.
    assert_eq!(mesh["triangles_read"], 2 * 70 * 140 - 2 * 140);
    let kept = mesh["triangles"].as_u64().unwrap();
    assert!(
        kept <= armcheck::view::mesh::TRIANGLE_BUDGET as u64 && kept > 1000,
        "{kept}"
    );
    // 12 bytes of base64-coded float32 per vertex, 12 per triangle.
    assert_eq!(
        mesh["indices"].as_str().unwrap().len() as u64,
        (12 * kept).div_ceil(3) * 4
    );
}

#[test]
fn a_non_finite_q_or_a_folder_that_is_not_there_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("p.html");
    let out = armcheck(&[
        "view",
        "urdf/spherical_arm.urdf",
        "--q",
        "0,NaN,0",
        "-o",
        page.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let inside = dir.path().join("no/such/folder/p.html");
    let out = armcheck(&[
        "view",
        "urdf/spherical_arm.urdf",
        "-o",
        inside.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/folder/p.html"));
    // Nothing left behind: not the page, not a temporary file.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// `crosscheck --html` prints the same document as without it, and its page
/// plays the study's finest runs: analytic solid, Rapier (and MuJoCo) as ghosts.
#[test]
fn crosscheck_html_changes_no_printed_number_and_plays_the_finest_runs() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("c.html");
    let plain = ["crosscheck", "urdf/spherical_arm.urdf", "--states", "20"];
    let json = armcheck(&[&plain[..], &["--json"]].concat());
    let with_page = armcheck(&[&plain[..], &["--json", "--html", page.to_str().unwrap()]].concat());
    assert!(json.status.success() && with_page.status.success());
    assert_eq!(json.stdout, with_page.stdout);
    let report: Value = serde_json::from_slice(&json.stdout).unwrap();
    let scene = scene(&page);
    let arms = scene["arms"].as_array().unwrap();
    let labels: Vec<(&str, bool)> = arms
        .iter()
        .map(|a| (a["label"].as_str().unwrap(), a["ghost"].as_bool().unwrap()))
        .collect();
    // MuJoCo's plant (feature `mujoco`) is a second ghost.
    #[allow(unused_mut)]
    let mut expected = vec![("analytic lqr", false), ("rapier lqr", true)];
    #[cfg(feature = "mujoco")]
    expected.push(("mujoco lqr", true));
    assert_eq!(labels, expected);
    // Each run's kept samples span the study's whole run (no sample past it).
    let duration = report["trajectory"]["duration"].as_f64().unwrap();
    for arm in arms {
        let t = arm["motion"]["t"].as_array().unwrap();
        assert!(t.len() > 100 && t.len() <= armcheck::crosscheck::KEPT_SAMPLES);
        let last = t[t.len() - 1].as_f64().unwrap();
        // Decimation keeps every stride-th sample of 2,001 (stride 2): the last is one.
        assert!((last - duration).abs() < 1e-9, "{last} vs {duration}");
    }
}

/// `identify --html`: the ghost is the consistent fit, body by body, with
/// the masses and centres of mass of `identify --json`; one torque plot per
/// joint with the measured and the three fits' curves.
#[test]
fn the_identify_page_shows_the_fit_the_report_prints() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("i.html");
    let out = armcheck(&[
        "identify",
        "urdf/panda.urdf",
        "tests/fixtures/panda_gaz2019/exciting_traj_1.csv",
        "--tip",
        "panda_hand",
        "--json",
        "--html",
        page.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let scene = scene(&page);
    assert_eq!(scene["kind"], "identify");
    let fit = &scene["arms"][1];
    assert_eq!(fit["ghost"], true);
    let links = report["links"].as_array().unwrap();
    assert_eq!(fit["links"].as_array().unwrap().len(), links.len());
    for (drawn, found) in fit["links"].as_array().unwrap().iter().zip(links) {
        assert_eq!(drawn["name"], found["name"]);
        assert_eq!(drawn["mass"], found["mass"]);
        assert_eq!(drawn["com"], found["com"]);
    }
    let plots = scene["plots"].as_array().unwrap();
    assert_eq!(plots.len(), 7);
    for p in plots {
        let names: Vec<&str> = p["series"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["name"].as_str().unwrap())
            .collect();
        assert_eq!(
            names,
            ["measured", "nominal (URDF)", "least squares", "consistent"]
        );
        for s in p["series"].as_array().unwrap() {
            assert_eq!(
                s["values"].as_array().unwrap().len(),
                p["t"].as_array().unwrap().len()
            );
        }
    }
}
