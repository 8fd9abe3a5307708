//! Audit a small equations file, written inline: your own G and one M entry of
//! the paper's arm, against the recursive model at random states.
//!
//! `cargo run --release --example audit_your_terms [-- ARM.urdf]` (the file's
//! parameters are bound to the paper arm's link names).

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, audit};
use armcheck::{ArmModel, LoadOptions};

/// G3 of the paper, right, and M33 with a deliberate slip (¼ for ⅓).
const MINE: &str = r#"
[parameters]
m3 = "mass(link3)"
a3 = "length(link3)"
g = "gravity"

[[item]]
id = "G3"
term = "G[3]"
expr = "0.5 * m3 * g * a3 * cos(q2 + q3)"

[[item]]
id = "M33"
term = "M[3,3]"
expr = "m3 * a3^2 / 4"
"#;

fn main() -> std::process::ExitCode {
    armcheck::exit_status(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let options = LoadOptions::default();
    let arm = match std::env::args().nth(1) {
        Some(path) => ArmModel::from_urdf_file(&path, &options)?,
        None => ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "paper arm", &options)?,
    };
    let equations = Equations::from_str(MINE, "inline", arm.dof())?;
    let report = audit(&arm, &equations, &AuditOptions::default())?;
    for item in &report.items {
        println!(
            "{:<4} {:<9} max rel error {:.2e}",
            item.id,
            item.verdict.word(),
            item.max_rel_error
        );
    }
    Ok(())
}
