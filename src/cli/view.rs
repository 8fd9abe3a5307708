//! `armcheck view`: one self-contained HTML page of the arm
//! ([`armcheck::view`]), and the writing of every check's `--html` page.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use nalgebra::DVector;

use armcheck::output::write_atomic;
use armcheck::view::{self, Page};

use super::Failure;
use super::args::{Arm, Joints, parse_joints};

/// Arguments of `view`.
#[derive(Args)]
pub(crate) struct ViewArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    /// Joint positions, root first (rad, or m for prismatic joints; default all 0).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    q: Option<Joints>,
    /// Where package:// meshes are found: a folder of packages or a package folder (repeatable; then ROS_PACKAGE_PATH).
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
    /// The HTML file to write (atomically).
    #[arg(short = 'o', long = "out", value_name = "FILE.html")]
    out: PathBuf,
}

/// Runs `view`.
pub(crate) fn run(args: &ViewArgs) -> Result<ExitCode, Failure> {
    let model = args.arm.load()?;
    let q = match &args.q {
        Some(q) => q.vector(&model, "--q")?,
        None => DVector::zeros(model.dof()),
    };
    let page = view::view_page(
        args.arm.path(),
        &model,
        &q,
        package_paths(&args.package_paths),
    )?;
    write_page(&page, &args.out)
}

/// `--package-path` folders, then `ROS_PACKAGE_PATH`'s.
pub(crate) fn package_paths(given: &[PathBuf]) -> Vec<PathBuf> {
    let mut paths = given.to_vec();
    if let Some(ros) = std::env::var_os("ROS_PACKAGE_PATH") {
        paths.extend(std::env::split_paths(&ros).filter(|p| !p.as_os_str().is_empty()));
    }
    paths
}

/// Writes `page` to `out` atomically, its warnings on stderr.
pub(crate) fn write_page(page: &Page, out: &Path) -> Result<ExitCode, Failure> {
    let html = page.html()?;
    for w in &page.warnings {
        eprintln!("armcheck: warning: {w}");
    }
    write_atomic(out, html.as_bytes())?;
    eprintln!("page written to {}", out.display());
    Ok(ExitCode::SUCCESS)
}
