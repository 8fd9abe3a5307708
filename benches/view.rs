//! Time to interactive of the UR5 page with its meshes, measured in the
//! browser (issue 26): from the start of navigation to the first frame
//! drawn with its controls bound (`armcheck.interactiveMs`), in headless
//! chromium with software WebGL, and where that time went
//! (`armcheck.stages`: script start, JSON parsed, WebGL context, shader
//! programs, meshes decoded and uploaded, side panel, first frame issued).
//! The UR5 is example-robot-data's (`ARMCHECK_ERD` = its share folder),
//! else `urdf/ur5.urdf` (no meshes). `ARMCHECK_VIEW_HTML=FILE,FILE,…` times
//! those pages instead, their loads interleaved (to compare variants of the
//! renderer without a rebuild, under the same load of the machine).
//! `cargo bench --bench view`.

#[allow(dead_code)]
#[path = "../tests/browser/cdp.rs"]
mod cdp;

use std::path::PathBuf;

use armcheck::nalgebra::DVector;
use armcheck::{ArmModel, LoadOptions};

const RUNS: usize = 9;

/// The stages of `armcheck.stages`, in load order.
const STAGES: [&str; 7] = [
    "script", "parsed", "context", "programs", "meshes", "panel", "frame",
];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let (urdf, packages) = match std::env::var_os("ARMCHECK_ERD") {
        Some(share) => (
            PathBuf::from(&share)
                .join("example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"),
            vec![PathBuf::from(share)],
        ),
        None => (root.join("urdf/ur5.urdf"), Vec::new()),
    };
    let model = ArmModel::from_urdf_file(&urdf, &LoadOptions::default()).expect("the UR5 loads");
    let q = DVector::from_vec(vec![0.3, -1.2, 1.4, -0.4, 0.5, 0.0]);
    let page = armcheck::view::view_page(&urdf, &model, &q, packages).expect("the page builds");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let files: Vec<PathBuf> = match std::env::var("ARMCHECK_VIEW_HTML") {
        Ok(list) => list.split(',').map(PathBuf::from).collect(),
        Err(_) => {
            let file = dir.path().join("ur5.html");
            std::fs::write(&file, page.html().expect("the page serialises"))
                .expect("the page is written");
            vec![file]
        }
    };
    let Some(mut browser) = cdp::browser_or_skip("bench view") else {
        return;
    };
    // The browser's first WebGL page starts its GPU process (seconds under
    // load): one load before the timed ones, reported apart.
    let first = browser.open(&files[0], 1000, 600);
    let cold = first.eval(&mut browser, "armcheck.interactiveMs");
    println!("view/ur5: first load of a fresh browser (GPU process start): {cold} ms");
    let mut timed = vec![(Vec::new(), vec![Vec::new(); STAGES.len()]); files.len()];
    for _ in 0..RUNS {
        for (file, (ms, stages)) in files.iter().zip(&mut timed) {
            let tab = browser.open(file, 1000, 600);
            ms.push(
                tab.eval(&mut browser, "armcheck.interactiveMs")
                    .as_f64()
                    .expect("a time"),
            );
            let at = tab.eval(&mut browser, "armcheck.stages");
            for (k, s) in STAGES.iter().enumerate() {
                stages[k].push(at[*s].as_f64().unwrap_or(f64::NAN));
            }
        }
    }
    for (file, (ms, stages)) in files.iter().zip(&timed) {
        report(file, &page, ms, stages);
    }
}

/// Prints the times of `file`'s loads.
fn report(file: &std::path::Path, page: &armcheck::view::Page, ms: &[f64], stages: &[Vec<f64>]) {
    let bytes = std::fs::metadata(file).expect("the page").len();
    let mut sorted = ms.to_vec();
    sorted.sort_by(f64::total_cmp);
    println!(
        "view/ur5: {} ({bytes} bytes, {} meshes, {} triangles): time to interactive median {:.0} ms, min {:.0} ms, max {:.0} ms over {RUNS} loads",
        file.display(),
        page.meshes.len(),
        page.meshes.iter().map(|m| m.triangles).sum::<usize>(),
        sorted[RUNS / 2],
        sorted[0],
        sorted[RUNS - 1]
    );
    // Each stage's median time since the one before (the first since navigation start).
    let mut line = String::from("  stages (median ms since the previous):");
    let mut before = vec![0.0; RUNS];
    for (name, at) in STAGES.iter().zip(stages) {
        let spent: Vec<f64> = at.iter().zip(&before).map(|(a, b)| a - b).collect();
        line += &format!(" {name} {:.0};", median(spent));
        before.clone_from(at);
    }
    println!("{line}");
}
