//! Big meshes (issue 23 item 3): a 1 M-triangle open STL is measured from a
//! sampled convex hull (and says so, with the error), and a URDF that
//! references one such mesh 40 times measures it once; a closed 1 M-triangle
//! mesh is measured exactly. The meshes are generated here (50 MB each, in a
//! temporary folder), never committed. The times are printed (run with
//! `--nocapture`), not asserted: the machine is shared.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A UV sphere of radius `r` as binary STL: `rings` × `segments` grid,
/// 2 · segments · (rings − 1) triangles, consistently oriented (outward);
/// `open` drops the first triangle. Returns the triangle count and the
/// volume the triangles enclose, Σ det[a b c]/6 over the f32 vertices as
/// written, summed in f64.
fn sphere_stl(path: &Path, rings: usize, segments: usize, r: f32, open: bool) -> (usize, f64) {
    let mut v = Vec::new();
    for i in 1..rings {
        let th = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..segments {
            let ph = 2.0 * std::f32::consts::PI * j as f32 / segments as f32;
            v.push([
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r * th.cos(),
            ]);
        }
    }
    let (top, bottom) = (v.len(), v.len() + 1);
    v.push([0.0, 0.0, r]);
    v.push([0.0, 0.0, -r]);
    let at = |i: usize, j: usize| i * segments + j % segments;
    let mut t = Vec::new();
    for j in 0..segments {
        t.push([top, at(0, j), at(0, j + 1)]);
        t.push([bottom, at(rings - 2, j + 1), at(rings - 2, j)]);
    }
    for i in 0..rings - 2 {
        for j in 0..segments {
            t.push([at(i, j), at(i + 1, j), at(i, j + 1)]);
            t.push([at(i, j + 1), at(i + 1, j), at(i + 1, j + 1)]);
        }
    }
    if open {
        t.remove(0);
    }
    let volume: f64 = t
        .iter()
        .map(|tri| {
            let [a, b, c] = tri.map(|k| v[k].map(f64::from));
            let cross = [
                b[1] * c[2] - b[2] * c[1],
                b[2] * c[0] - b[0] * c[2],
                b[0] * c[1] - b[1] * c[0],
            ];
            (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0
        })
        .sum();
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    out.write_all(&[0u8; 80]).unwrap();
    out.write_all(&(t.len() as u32).to_le_bytes()).unwrap();
    for tri in &t {
        out.write_all(&[0u8; 12]).unwrap();
        for &k in tri {
            for c in v[k] {
                out.write_all(&c.to_le_bytes()).unwrap();
            }
        }
        out.write_all(&[0u8; 2]).unwrap();
    }
    out.flush().unwrap();
    (t.len(), volume)
}

/// A chain of `links` links, each with the mesh `mesh` as its collision.
fn chain_urdf(path: &Path, mesh: &str, links: usize) {
    let mut s = String::from("<robot name=\"big\">\n<link name=\"base\"/>\n");
    let mut parent = "base".to_string();
    for i in 0..links {
        s += &format!(
            r#"<link name="l{i}"><inertial><mass value="0.5"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><mesh filename="{mesh}"/></geometry></collision></link>
<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
"#
        );
        parent = format!("l{i}");
    }
    s += "</robot>\n";
    std::fs::write(path, s).unwrap();
}

/// Lints `urdf` and times it. One lint at a time, so that the times these
/// tests report are not of two 50 MB meshes measured at once.
fn lint(urdf: &Path) -> (Output, Duration) {
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _turn = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(["lint", urdf.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    (out, start.elapsed())
}

#[test]
fn a_million_triangle_open_mesh_is_sampled_and_measured_once() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("sphere.stl");
    // 501 rings × 1000 segments: 1,000,000 triangles, one dropped (open).
    let (triangles, _) = sphere_stl(&stl, 501, 1000, 0.05, true);
    assert_eq!(triangles, 999_999);
    let one = dir.path().join("one.urdf");
    chain_urdf(&one, "sphere.stl", 1);
    let (out, took) = lint(&one);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    // Timing is reported, not asserted (the machine is shared): the
    // issue's bound is 10 s.
    eprintln!("open 1 M-triangle mesh: lint took {took:?}");
    let sampled = report["findings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["code"] == "geometry.mesh-sampled")
        .unwrap_or_else(|| panic!("{report:#}"));
    let message = sampled["message"].as_str().unwrap();
    assert!(message.contains("999999 triangles"), "{message}");
    // The sampled hull's volume against the ball's, 4/3 π r³ (the
    // 1000-segment sphere itself is within 0.001 % of it): a hull over every
    // 26th of the 500,002 vertices misses under 1 %, and the stated estimate
    // is within a factor 2 of what it misses (it samples 1000 vertices of
    // the surface, so a factor 2 is far outside its noise).
    let volume = report["links"][1]["volume"].as_f64().unwrap();
    let ball = 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
    let missed = 1.0 - volume / ball;
    assert!(missed > 0.0 && missed < 0.01, "{volume} vs {ball}");
    let stated: f64 = message
        .split("by an estimated ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{message}"));
    let stated = stated / 100.0;
    assert!(
        stated > missed / 2.0 && stated < missed * 2.0,
        "stated {stated}, missed {missed}"
    );
    // Forty references to the same file: measured once.
    let forty = dir.path().join("forty.urdf");
    chain_urdf(&forty, "sphere.stl", 40);
    let (out, took) = lint(&forty);
    assert!(matches!(out.status.code(), Some(0 | 4)));
    // The issue's bound is 15 s (reported, as above).
    eprintln!("40 references to it: lint took {took:?}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let volumes: Vec<f64> = report["links"].as_array().unwrap()[1..]
        .iter()
        .map(|l| l["volume"].as_f64().unwrap())
        .collect();
    assert_eq!(volumes, vec![volume; 40]);
}

#[test]
fn a_million_triangle_closed_mesh_is_measured_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("sphere.stl");
    // 501 rings × 1000 segments: 1,000,000 triangles, closed.
    let (triangles, exact) = sphere_stl(&stl, 501, 1000, 0.05, false);
    assert_eq!(triangles, 1_000_000);
    let urdf = dir.path().join("one.urdf");
    chain_urdf(&urdf, "sphere.stl", 1);
    let (out, took) = lint(&urdf);
    // Timing is reported, not asserted (the machine is shared): the
    // issue's bound is 10 s.
    eprintln!("closed 1 M-triangle mesh: lint took {took:?}");
    assert!(matches!(out.status.code(), Some(0 | 4)));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    // A closed mesh takes the exact path at any size (its volume integral
    // is one linear pass): neither a hull nor a sample.
    let codes: Vec<&str> = report["findings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|f| f["code"].as_str())
        .collect();
    assert!(
        !codes.contains(&"geometry.mesh-sampled") && !codes.contains(&"geometry.mesh-open"),
        "{codes:?}"
    );
    // Its volume is the polyhedron's own, from the triangles as written:
    // both sums run over 1 M terms of one sign-consistent size, so their
    // rounding differs by at most ~1e6 · ε ≈ 2e-10 relative.
    let volume = report["links"][1]["volume"].as_f64().unwrap();
    assert!(
        ((volume - exact) / exact).abs() < 1e-9,
        "{volume} vs {exact}"
    );
}
