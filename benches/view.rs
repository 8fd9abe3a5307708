//! Time to interactive of the UR5 page with its meshes, measured in the
//! browser (issue 26): from the start of navigation to the first frame
//! drawn with its controls bound (`armcheck.interactiveMs`), in headless
//! chromium with software WebGL. The UR5 is example-robot-data's
//! (`ARMCHECK_ERD` = its share folder), else `urdf/ur5.urdf` (no meshes).
//! `cargo bench --bench view`.

#[allow(dead_code)]
#[path = "../tests/browser/cdp.rs"]
mod cdp;

use std::path::PathBuf;

use armcheck::nalgebra::DVector;
use armcheck::{ArmModel, LoadOptions};

const RUNS: usize = 7;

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
    let html = page.html().expect("the page serialises");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let file = dir.path().join("ur5.html");
    std::fs::write(&file, &html).expect("the page is written");
    let Some(mut browser) = cdp::browser_or_skip("bench view") else {
        return;
    };
    let mut ms: Vec<f64> = (0..RUNS)
        .map(|_| {
            let tab = browser.open(&file, 1000, 600);
            tab.eval(&mut browser, "armcheck.interactiveMs")
                .as_f64()
                .expect("a time")
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "view/ur5: {} ({} bytes, {} meshes, {} triangles): time to interactive median {:.0} ms, min {:.0} ms, max {:.0} ms over {RUNS} loads",
        urdf.display(),
        html.len(),
        page.meshes.len(),
        page.meshes.iter().map(|m| m.triangles).sum::<usize>(),
        ms[RUNS / 2],
        ms[0],
        ms[RUNS - 1]
    );
}
