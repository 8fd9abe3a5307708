//! lint's mesh reading on arbitrary bytes as STL, OBJ or COLLADA (byte 0
//! picks which): the lint returns a report or an error, never panics,
//! aborts, overflows its stack or hangs, and every volume it reports is
//! finite and positive.
#![no_main]

use std::sync::OnceLock;

use armcheck::lint::{self, LintOptions};
use libfuzzer_sys::fuzz_target;

/// A folder for the mesh and a URDF whose one link's collision is `m.<ext>`.
fn folder() -> &'static std::path::Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        for ext in ["stl", "obj", "dae"] {
            std::fs::write(
                dir.path().join(format!("{ext}.urdf")),
                format!(
                    r#"<robot name="f"><link name="base"/><link name="l"><inertial><mass value="1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial><collision><geometry><mesh filename="m.{ext}"/></geometry></collision></link><joint name="j" type="revolute"><parent link="base"/><child link="l"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
                ),
            )
            .unwrap();
        }
        dir
    })
    .path()
}

fuzz_target!(|data: &[u8]| {
    let Some((&pick, mesh)) = data.split_first() else {
        return;
    };
    let ext = ["stl", "obj", "dae"][usize::from(pick % 3)];
    let dir = folder();
    std::fs::write(dir.join(format!("m.{ext}")), mesh).unwrap();
    if let Ok((report, _)) = lint::lint_file(&dir.join(format!("{ext}.urdf")), &LintOptions::default()) {
        for link in &report.links {
            if let Some(v) = link.volume {
                assert!(v.is_finite() && v > 0.0, "volume {v}");
            }
        }
    }
});
