//! `armcheck lint`: arguments and printing; the judgement is [`armcheck::lint`].

use std::path::PathBuf;
use std::process::ExitCode;

use armcheck::lint::{self, Finding, LintOptions, LintReport, Severity};
use armcheck::number::Num;
use clap::{Args, ValueEnum};

use super::Failure;
use super::print::say;

/// Exit status when there are errors (or warnings under `--deny warnings`).
const EXIT_FINDINGS: u8 = 4;

/// What `--deny` turns into failures.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Deny {
    /// Warnings fail like errors (exit status 4).
    Warnings,
}

/// Arguments of `armcheck lint`.
#[derive(Args)]
pub struct LintArgs {
    /// The URDF file.
    urdf: PathBuf,
    /// Check only the chain root → LINK and the links fixed to it (default: every link).
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
    /// Where package:// meshes are found: a folder of packages or a package folder (repeatable; then ROS_PACKAGE_PATH).
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
    /// Plausible density range, kg/m³.
    #[arg(long, value_name = "LO,HI", value_parser = parse_range, default_value = "100,25000")]
    density: (f64, f64),
    /// Fail (exit status 4) on warnings too.
    #[arg(long, value_enum)]
    deny: Option<Deny>,
    /// Write a copy with every flagged <inertial> replaced by the geometry-derived one.
    #[arg(long, value_name = "OUT.urdf")]
    fix: Option<PathBuf>,
    /// Also write one self-contained HTML page: the findings on their links.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    /// Print one JSON document on stdout instead of tables.
    #[arg(long)]
    pub json: bool,
}

fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    match parts.as_slice() {
        [lo, hi] => {
            let num = |t: &str| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|e| format!("'{t}' is not a number: {e}"))
            };
            Ok((num(lo)?, num(hi)?))
        }
        _ => Err(format!("'{s}': expected LO,HI")),
    }
}

/// Runs the command: exit 0 clean, 4 on errors (or warnings with `--deny warnings`).
pub fn run(args: &LintArgs) -> Result<ExitCode, Failure> {
    let options = LintOptions {
        tip: args.tip.clone(),
        package_paths: lint::package_search_path(&args.package_paths),
        density: args.density,
    };
    let (report, text) = lint::lint_file(&args.urdf, &options)?;
    if let Some(html) = &args.html {
        super::view::write_page(
            &armcheck::view::lint_page(&args.urdf, &report, &options)?,
            html,
        )?;
    }
    if let Some(out) = &args.fix {
        lint::write_fixed(&report, &text, &args.urdf, out)?;
        let line = format!(
            "fixed: {} <inertial> element(s) replaced, written to {}",
            report.fix_count(),
            out.display()
        );
        if args.json {
            eprintln!("{line}");
        } else {
            say(&format!("{line}\n\n"))?;
        }
    }
    if args.json {
        say(&(serde_json::to_string_pretty(&report)? + "\n"))?;
    } else {
        say(&render_report(&report))?;
    }
    Ok(if report.fails(args.deny.is_some()) {
        ExitCode::from(EXIT_FINDINGS)
    } else {
        ExitCode::SUCCESS
    })
}

fn subject(f: &Finding) -> String {
    match (&f.link, &f.joint) {
        (Some(l), _) => format!("link {l}"),
        (None, Some(j)) => format!("joint {j}"),
        (None, None) => "file".to_string(),
    }
}

fn severity_word(s: Severity) -> &'static str {
    match s {
        Severity::Error => "error",
        Severity::Warning => "warning",
        Severity::Note => "note",
    }
}

fn render_report(report: &LintReport) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    // Findings grouped by link or joint; groups worst first (findings are sorted worst first).
    let mut groups: Vec<(String, Vec<&Finding>)> = Vec::new();
    for f in &report.findings {
        let s = subject(f);
        match groups.iter_mut().find(|(g, _)| *g == s) {
            Some((_, list)) => list.push(f),
            None => groups.push((s, vec![f])),
        }
    }
    for (name, findings) in &groups {
        let _ = writeln!(t, "{name}");
        for f in findings {
            let _ = writeln!(
                t,
                "  {:<8} {:<30} {}",
                severity_word(f.severity),
                f.code,
                f.message
            );
        }
    }
    if !groups.is_empty() {
        let _ = writeln!(t);
    }
    let _ = writeln!(
        t,
        "{:<24} {:>12} {:<9} {:>12} {:>12} {:>10}",
        "link", "mass kg", "geometry", "volume m³", "kg/m³", "κ"
    );
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| Num(v).to_string());
    for l in &report.links {
        let geometry = serde_json::to_value(l.geometry)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let _ = writeln!(
            t,
            "{:<24} {:>12} {:<9} {:>12} {:>12} {:>10}",
            l.name,
            Num(l.mass).to_string(),
            geometry,
            opt(l.volume),
            opt(l.density),
            opt(l.inertia_ratio)
        );
    }
    let s = report.summary;
    let _ = writeln!(
        t,
        "\n{} error(s), {} warning(s), {} note(s)",
        s.errors, s.warnings, s.notes
    );
    t
}
