//! Times every kernel of the `recursive` model the way
//! `../shared/bench-anchors` times Pinocchio and MuJoCo (like MuJoCo's
//! `testspeed`): NCALLS calls, each on a distinct pre-generated random state
//! (q uniform within the joint limits, ±π for continuous joints; q̇, q̈ and τ
//! uniform in [−1, 1]); a warm-up block per op (min(NCALLS, 20000) calls);
//! then NREP repeats taken round-robin over all ops, so that a slow spell hits
//! one repeat of several ops rather than every repeat of one op; the median
//! and the minimum over the repeats, in ns per call.
//!
//! ```text
//! cargo run --release --example testspeed -- [URDF] [--tip LINK] [--calls N] [--reps R] [--json]
//! ```
//!
//! Without a URDF it times the paper's arm. Without `--tip`, a tree with several leaves (the Panda's two fingers) is
//! timed along the chain to the first leaf the loader lists, said on stderr.
//!
//! NCALLS and NREP come from `--calls`/`--reps`, else from the environment
//! variables of the same names (the anchors harness exports them), else
//! 100000 and 5. `--json` prints
//! `{"robot", "dof", "ncalls", "nrep", "ops": {"rnea": {"median_ns", "min_ns"}, "crba", "aba", "gravity", "bias", "fk",
//! "rnea_derivatives", "aba_derivatives", "minverse", "regressor"}}`.
//!
//! The ops and what they compute (Pinocchio's name in brackets): `rnea`
//! τ(q, q̇, q̈) [rnea]; `crba` M(q), both triangles [crba, upper triangle];
//! `aba` q̈(q, q̇, τ) [aba]; `gravity` G(q) [computeGeneralizedGravity];
//! `bias` C(q, q̇) q̇ + G(q) [nonLinearEffects]; `fk` the base-to-body transform
//! of every body [forwardKinematics + updateFramePlacements];
//! `rnea_derivatives` ∂τ/∂q, ∂τ/∂q̇ [computeRNEADerivatives, which gives ∂τ/∂q̈ = M
//! too]; `aba_derivatives` ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹ [computeABADerivatives];
//! `minverse` M⁻¹, both triangles [computeMinverse, upper triangle];
//! `regressor` the joint-torque regressor Y(q, q̇, q̈), n × 10n, τ = Y π
//! ([`armcheck::identify::regressor`]) [computeJointTorqueRegressor].

use std::hint::black_box;
use std::time::Instant;

use armcheck::dynamics::derivatives::{self, DerivativesWorkspace};
use armcheck::dynamics::recursive::{self, Chain, Workspace};
use armcheck::identify::regressor::{PER_BODY, Regressor};
use armcheck::model::JointKind;
use armcheck::rng::SplitMix64;
use armcheck::{ArmModel, LoadOptions, ModelError};
use clap::Parser;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Upper bound on `--calls`: the state tables take 32 bytes per call and joint.
const MAX_CALLS: usize = 10_000_000;
/// Upper bound on `--reps`.
const MAX_REPS: usize = 1000;
/// Calls in the warm-up block of each op (fewer when NCALLS is smaller).
const WARM_UP_CALLS: usize = 20_000;

#[derive(Parser)]
#[command(about = "ns per call of every recursive kernel, bench-anchors methodology")]
struct Args {
    /// The robot's URDF (default: the paper's arm, `urdf/spherical_arm.urdf`).
    #[arg(default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/spherical_arm.urdf"))]
    urdf: String,
    /// The tip link (default: the end of the longest chain).
    #[arg(long)]
    tip: Option<String>,
    /// Calls per timed block, each on its own state (default: $NCALLS, else 100000).
    #[arg(long)]
    calls: Option<usize>,
    /// Round-robin repeats (default: $NREP, else 5).
    #[arg(long)]
    reps: Option<usize>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Median and minimum of one op over the repeats.
#[derive(Serialize)]
struct Timing {
    median_ns: f64,
    min_ns: f64,
}

/// The timings of every op, in the anchors' order.
#[derive(Serialize)]
struct Ops {
    rnea: Timing,
    crba: Timing,
    aba: Timing,
    gravity: Timing,
    bias: Timing,
    fk: Timing,
    rnea_derivatives: Timing,
    aba_derivatives: Timing,
    minverse: Timing,
    regressor: Timing,
}

/// What `--json` prints.
#[derive(Serialize)]
struct Report {
    robot: String,
    dof: usize,
    ncalls: usize,
    nrep: usize,
    ops: Ops,
}

/// The pre-generated random states, one per call.
struct States {
    q: Vec<DVector<f64>>,
    v: Vec<DVector<f64>>,
    a: Vec<DVector<f64>>,
    tau: Vec<DVector<f64>>,
}

impl States {
    fn new(model: &ArmModel, count: usize) -> Self {
        let mut rng = SplitMix64::new(12345);
        let bounds: Vec<(f64, f64)> = model
            .joints()
            .iter()
            .map(|j| {
                if j.kind == JointKind::Continuous || !j.limits.lower.is_finite() {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                } else {
                    (j.limits.lower, j.limits.upper)
                }
            })
            .collect();
        let q = (0..count)
            .map(|_| {
                DVector::from_iterator(
                    bounds.len(),
                    bounds.iter().map(|&(lo, hi)| rng.uniform(lo, hi)),
                )
            })
            .collect();
        let n = model.dof();
        let mut unit = || -> Vec<DVector<f64>> {
            (0..count)
                .map(|_| DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0)))
                .collect()
        };
        let (v, a, tau) = (unit(), unit(), unit());
        States { q, v, a, tau }
    }
}

/// The model, its workspace and the output buffers.
struct Bench {
    chain: Chain,
    ws: Workspace,
    dws: DerivativesWorkspace,
    out: DVector<f64>,
    m: DMatrix<f64>,
    /// The derivatives' two further outputs.
    m2: DMatrix<f64>,
    m3: DMatrix<f64>,
    /// The regressor's evaluator and its n × 10n output.
    reg: Regressor,
    y: DMatrix<f64>,
}

/// The ops, in report order.
const OPS: [&str; 10] = [
    "rnea",
    "crba",
    "aba",
    "gravity",
    "bias",
    "fk",
    "rnea_derivatives",
    "aba_derivatives",
    "minverse",
    "regressor",
];

impl Bench {
    /// Runs op `op` on states 0..calls and returns ns per call.
    fn block(&mut self, op: usize, s: &States, calls: usize) -> f64 {
        let Bench {
            chain,
            ws,
            dws,
            out,
            m,
            m2,
            m3,
            reg,
            y,
        } = self;
        let start = Instant::now();
        for i in 0..calls {
            match op {
                0 => recursive::rnea(chain, ws, &s.q[i], &s.v[i], &s.a[i], out),
                1 => recursive::crba(chain, ws, &s.q[i], m),
                2 => recursive::aba(chain, ws, &s.q[i], &s.v[i], &s.tau[i], out),
                3 => recursive::gravity(chain, ws, &s.q[i], out),
                4 => recursive::nonlinear_effects(chain, ws, &s.q[i], &s.v[i], out),
                5 => recursive::forward_kinematics(chain, ws, &s.q[i]),
                6 => derivatives::rnea_derivatives(
                    chain,
                    ws,
                    dws,
                    (&s.q[i], &s.v[i], &s.a[i]),
                    m,
                    m2,
                ),
                7 => derivatives::aba_derivatives(
                    chain,
                    ws,
                    dws,
                    (&s.q[i], &s.v[i], &s.tau[i]),
                    (m, m2, m3),
                ),
                8 => derivatives::minverse(chain, ws, dws, &s.q[i], m),
                _ => reg.evaluate(s.q[i].as_slice(), s.v[i].as_slice(), s.a[i].as_slice(), y),
            }
            black_box(&*out);
            black_box(&*m);
            black_box(&*m2);
            black_box(&*m3);
            black_box(&*y);
            black_box(&*ws);
        }
        start.elapsed().as_secs_f64() * 1e9 / calls as f64
    }
}

fn count(flag: Option<usize>, env: &str, default: usize, max: usize) -> Result<usize, String> {
    let n = match flag {
        Some(n) => n,
        None => match std::env::var(env) {
            Ok(text) => text
                .trim()
                .parse()
                .map_err(|_| format!("${env} = '{text}' is not a whole number"))?,
            Err(_) => default,
        },
    };
    if n == 0 || n > max {
        return Err(format!("{env} = {n} is outside 1..={max}"));
    }
    Ok(n)
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let k = xs.len();
    if k % 2 == 1 {
        xs[k / 2]
    } else {
        0.5 * (xs[k / 2 - 1] + xs[k / 2])
    }
}

fn run(args: &Args) -> Result<Report, String> {
    let ncalls = count(args.calls, "NCALLS", 100_000, MAX_CALLS)?;
    let nrep = count(args.reps, "NREP", 5, MAX_REPS)?;
    let options = LoadOptions {
        tip: args.tip.clone(),
        ..LoadOptions::default()
    };
    let model = match ArmModel::from_urdf_file(&args.urdf, &options) {
        // A tree such as a hand with two fingers: time the chain to the first
        // leaf (the harness passes no --tip), and say so.
        Err(ModelError::AmbiguousTip { candidates, .. }) if args.tip.is_none() => {
            let tip = candidates.first().cloned();
            eprintln!(
                "testspeed: {}: several tips {candidates:?}; timing the chain to {tip:?}",
                args.urdf
            );
            let options = LoadOptions { tip, ..options };
            ArmModel::from_urdf_file(&args.urdf, &options)
        }
        loaded => loaded,
    }
    .map_err(|e| e.to_string())?;
    let n = model.dof();
    let states = States::new(&model, ncalls);
    let chain = Chain::new(&model);
    let ws = Workspace::new(&chain);
    let dws = DerivativesWorkspace::new(&chain);
    let mut bench = Bench {
        chain,
        ws,
        dws,
        out: DVector::zeros(n),
        m: DMatrix::zeros(n, n),
        m2: DMatrix::zeros(n, n),
        m3: DMatrix::zeros(n, n),
        reg: Regressor::new(&model),
        y: DMatrix::zeros(n, PER_BODY * n),
    };
    for op in 0..OPS.len() {
        bench.block(op, &states, ncalls.min(WARM_UP_CALLS));
    }
    let mut samples = vec![Vec::with_capacity(nrep); OPS.len()];
    for _ in 0..nrep {
        for (op, times) in samples.iter_mut().enumerate() {
            times.push(bench.block(op, &states, ncalls));
        }
    }
    let mut timings = samples.into_iter().map(|times| Timing {
        min_ns: times.iter().copied().fold(f64::INFINITY, f64::min),
        median_ns: median(times),
    });
    let mut next = || timings.next().ok_or("an op without timings".to_string());
    let ops = Ops {
        rnea: next()?,
        crba: next()?,
        aba: next()?,
        gravity: next()?,
        bias: next()?,
        fk: next()?,
        rnea_derivatives: next()?,
        aba_derivatives: next()?,
        minverse: next()?,
        regressor: next()?,
    };
    Ok(Report {
        robot: model.name().to_string(),
        dof: n,
        ncalls,
        nrep,
        ops,
    })
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    let report = match run(&args) {
        Ok(report) => report,
        Err(e) => {
            // The error names the file itself.
            eprintln!("testspeed: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    if args.json {
        match serde_json::to_string(&report) {
            Ok(text) => println!("{text}"),
            Err(e) => {
                eprintln!("testspeed: {e}");
                return std::process::ExitCode::FAILURE;
            }
        }
    } else {
        println!(
            "{} ({} dof), {} calls x {} repeats, ns per call:",
            report.robot, report.dof, report.ncalls, report.nrep
        );
        let o = &report.ops;
        for (name, t) in OPS.iter().zip([
            &o.rnea,
            &o.crba,
            &o.aba,
            &o.gravity,
            &o.bias,
            &o.fk,
            &o.rnea_derivatives,
            &o.aba_derivatives,
            &o.minverse,
            &o.regressor,
        ]) {
            println!(
                "  {name:16} median {:9.1}  min {:9.1}",
                t.median_ns, t.min_ns
            );
        }
    }
    std::process::ExitCode::SUCCESS
}
