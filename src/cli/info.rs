//! `armcheck info`: the chain, joints, links, masses, inertias, warnings.

use std::process::ExitCode;

use clap::Args;

use armcheck::model::ArmSummary;
use armcheck::number::{self, Num};

use super::Failure;
use super::args::{Arm, Output};
use super::print::emit;

/// Arguments of `info`.
#[derive(Args)]
pub(crate) struct InfoArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `info`.
pub(crate) fn run(args: &InfoArgs) -> Result<ExitCode, Failure> {
    let model = args.arm.load()?;
    emit(&args.out, &ArmSummary::new(&model), |s| {
        let mut t = format!(
            "{} ({}): {} moving joints, {} → {}, moving mass {} kg\n\njoints:\n",
            s.name,
            s.source,
            s.dof,
            s.root,
            s.tip,
            Num(s.moving_mass)
        );
        for j in &s.joints {
            let lim = |v: Option<f64>| v.map_or("none".to_string(), |x| Num(x).to_string());
            t += &format!(
                "  {:<16} {:<10?} axis [{}]  limits [{}, {}]  vel {}  effort {}  damping {}\n",
                j.name,
                j.kind,
                number::list(&j.axis),
                lim(j.lower),
                lim(j.upper),
                lim(j.velocity_limit),
                lim(j.effort_limit),
                j.damping
            );
        }
        t += "\nlinks (mass kg, centre of mass m, inertia about it kg·m²):\n";
        for l in &s.links {
            t += &format!(
                "  {:<16} {:>8}  com [{}]  inertia [{}]",
                l.name,
                Num(l.mass),
                number::list(&l.com),
                l.inertia
                    .iter()
                    .map(|row| format!("[{}]", number::list(row)))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            if !l.merged.is_empty() {
                t += &format!("  (+ {})", l.merged.join(", "));
            }
            t += "\n";
        }
        if !s.warnings.is_empty() {
            t += "\nwarnings:\n";
            for w in &s.warnings {
                t += &format!("  {w}\n");
            }
        }
        t
    })?;
    Ok(ExitCode::SUCCESS)
}
