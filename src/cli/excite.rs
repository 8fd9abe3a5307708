//! `armcheck excite`: a periodic exciting trajectory for identification,
//! written as a CSV of t, q, q̇, q̈; the numbers are [`armcheck::identify::excite`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use armcheck::identify::excite::{
    DEFAULT_HARMONICS, DEFAULT_ITERATIONS, DEFAULT_MARGIN, DEFAULT_PERIOD, DEFAULT_SAMPLES,
    ExciteOptions, excite,
};

use super::Failure;
use super::args::{Arm, Joints, Output, parse_joints, positive};
use super::print::say;

/// Arguments of `excite`.
#[derive(Args)]
pub(crate) struct ExciteArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    /// Harmonics of the Fourier series per joint (2 to 50).
    #[arg(long, default_value_t = DEFAULT_HARMONICS)]
    harmonics: usize,
    /// Period (s).
    #[arg(long, default_value_t = DEFAULT_PERIOD, value_parser = positive)]
    period: f64,
    /// Acceleration limits (rad/s²): one per joint, or one for all (default: none).
    #[arg(long, value_name = "A[,A…]", allow_hyphen_values = true, value_parser = parse_joints)]
    acc_limit: Option<Joints>,
    /// Share of every limit kept free, in [0, 1).
    #[arg(long, default_value_t = DEFAULT_MARGIN, allow_hyphen_values = true)]
    margin: f64,
    /// Steps of the evolution strategy.
    #[arg(long, default_value_t = DEFAULT_ITERATIONS)]
    iterations: usize,
    /// Instants per period at which the regressor is stacked.
    #[arg(long, default_value_t = DEFAULT_SAMPLES)]
    samples: usize,
    /// Seed of the random shapes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Sampling step of the CSV (s).
    #[arg(long, default_value_t = 0.001, value_parser = positive)]
    dt: f64,
    /// Periods written to the CSV (the trajectory repeats; identify fits
    /// the first 60 % of a log and validates on the rest by default).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    periods: u32,
    /// Write the trajectory (t, q1…, qd1…, qdd1…) here.
    #[arg(short = 'o', long = "csv", value_name = "OUT.csv")]
    csv: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `excite`.
pub(crate) fn run(args: &ExciteArgs) -> Result<ExitCode, Failure> {
    let arm = args.arm.load()?;
    let options = ExciteOptions {
        harmonics: args.harmonics,
        period: args.period,
        acceleration: args
            .acc_limit
            .as_ref()
            .map_or_else(Vec::new, |a| a.values().to_vec()),
        margin: args.margin,
        iterations: args.iterations,
        samples: args.samples,
        seed: args.seed,
        ..ExciteOptions::default()
    };
    let rows = f64::from(args.periods) * args.period / args.dt;
    if args.csv.is_some() && rows > armcheck::log::MAX_SAMPLES as f64 {
        return Err(format!(
            "--periods {} of {} s at --dt {} s make {rows:.0} rows, more than a log may hold ({})",
            args.periods,
            args.period,
            args.dt,
            armcheck::log::MAX_SAMPLES
        )
        .into());
    }
    let e = excite(&arm, &options)?;
    if let Some(path) = &args.csv {
        armcheck::output::write_atomic(path, e.csv(args.dt, args.periods as usize).as_bytes())?;
    }
    if args.out.json {
        say(&(serde_json::to_string_pretty(&e)? + "\n"))?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut s = format!(
        "{} harmonics, period {} s: condition number {:.4e} (random trajectories of the same limits: median {:.4e}, {:.1}× higher)\n",
        e.harmonics,
        e.period,
        e.condition_number,
        e.random_condition_number,
        e.random_condition_number / e.condition_number
    );
    for j in &e.joints {
        s += &format!(
            "{:<16} q [{:>8.4}, {:>8.4}] of [{:>8.4}, {:>8.4}]  |qd| {:>7.4} of {:>7.4}  |qdd| {:>8.4}  bound by {}\n",
            j.name,
            j.reached[0],
            j.reached[1],
            j.limits[0],
            j.limits[1],
            j.reached[2],
            j.limits[2],
            j.reached[3],
            j.bound_by
        );
    }
    if let Some(path) = &args.csv {
        s += &format!("wrote {}\n", path.display());
    }
    say(&s)?;
    Ok(ExitCode::SUCCESS)
}
