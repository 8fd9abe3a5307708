//! Identification of an arm's inertial parameters (and joint friction) from a
//! measured torque log: τ = Y(q, q̇, q̈) π + friction.
//!
//! 1. [`regressor`]: Y per sample by the recursive algorithm, and the
//!    friction columns (Coulomb with a smooth sign `tanh(q̇/w)`, viscous q̇,
//!    offset 1).
//! 2. The rows of every joint are folded into a triangular factor as they
//!    come ([`qr`]), so the stacked regressor of a long log is never stored;
//!    joint j's rows only touch the bodies j..n and its own friction.
//! 3. Base parameters: a Householder QR with columns pivoted by the largest
//!    remaining norm on the stacked factor (the same columns as on the
//!    stacked regressor) gives the rank: the |R_kk| above
//!    max(rows, columns)·ε·|R₁₁| (the rule of [`crate::symbolic::base`]),
//!    with the gap |R_rr| / |R_r+1,r+1|. The base parameters are named by
//!    the combinations `derive --terms regressor` gives: the same random
//!    states, rank rule and order of preference as
//!    [`crate::symbolic::base::base_parameters`], on the numeric Y (the
//!    symbolic one costs a second on a 7-joint arm); the coefficients by least
//!    squares, to 12 digits. When the log does not excite them all,
//!    identification stops and names the ones it cannot see.
//! 4. Ordinary least squares, then weighted least squares with each joint's
//!    noise variance from the ordinary residual (σ_j² = SSR_j / m_j scaled by
//!    rows / (rows − rank)); each parameter's relative standard deviation from
//!    the weighted covariance (white, independent noise assumed: filtered,
//!    oversampled logs have correlated noise, so these are lower bounds), and
//!    the condition number of the base regressor.
//! 5. Physically consistent parameters ([`consistent`]): every body's
//!    pseudo-inertia kept positive definite by a barrier (interior-point)
//!    Newton method over π ([`consistent::ConsistentFit`]), minimising the
//!    weighted data plus `prior`/4 times each body's log-determinant
//!    divergence from the URDF's ([`consistent::GeometricPrior`], as in Lee,
//!    Wensing & Park's convex geometric identification): convex, infinite at
//!    the boundary of consistency, so the problem has one minimiser inside
//!    the cone. The data term is in units of the noise variance, so
//!    `prior = 1` weighs a body scaled by c like ½ ln² c (near c = 1) of the
//!    fit's χ²/2: the data decide what they see, the prior what they do not
//!    (such as link 1's mass on an arm whose first axis is vertical), and no
//!    body is driven to zero mass. The start is the least squares with a
//!    quadratic prior (mass by the URDF mass m, first moments by m ρ,
//!    inertias by m ρ², ρ the URDF body's radius of gyration about its frame
//!    origin), with the URDF's body where that is not consistent.
//! 6. Validation on the samples from `validate_from` on, which no fit used.
//!
//! # Example
//!
//! ```
//! use armcheck::identify::{Options, identify};
//! use armcheck::{ArmModel, LoadOptions};
//! use nalgebra::DMatrix;
//!
//! let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
//! let (n, samples) = (arm.dof(), 400);
//! let q = DMatrix::from_fn(samples, n, |s, j| (0.01 * s as f64 * (j + 1) as f64).sin());
//! let qd = DMatrix::from_fn(samples, n, |s, j| (0.013 * s as f64 + j as f64).cos());
//! let qdd = DMatrix::from_fn(samples, n, |s, j| (0.017 * s as f64 - j as f64).sin());
//! // Torques from the URDF itself: the fit gives back the URDF's base parameters.
//! let mut tau = DMatrix::zeros(samples, n);
//! armcheck::identify::predict(&arm, &q, &qd, &qdd, &mut tau);
//! let found = identify(&arm, &q, &qd, &qdd, &tau, &Options { friction: false, ..Options::default() })?;
//! assert!(found.base_parameters.iter().all(|b| (b.value - b.urdf).abs() < 1e-8 * (1.0 + b.urdf.abs())));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use thiserror::Error;

use crate::dynamics::RandomState;
use crate::dynamics::recursive::{Chain, Workspace, rnea};
use crate::model::ArmModel;
use crate::symbolic::base::{
    DEFAULT_SEED, DEFAULT_STATES, greedy_columns, pivoted_qr, preference_order,
};
use crate::symbolic::regressor::STANDARD;

pub mod consistent;
pub mod excite;
pub mod qr;
pub mod regressor;
pub mod report;
pub mod urdf;

use consistent::{ConsistentFit, GeometricPrior, is_consistent, positive_definite};
use regressor::{
    FRICTION_PER_JOINT, PER_BODY, Regressor, friction_columns, smooth_sign, standard_vector,
};

/// Default width of the smooth sign tanh(q̇/w) of Coulomb friction (rad/s):
/// below it the joint counts as near rest, where stiction and the torque
/// sensor's offset are not a clean step. 0.02 rad/s is about 1 % of the
/// Panda's velocity limits.
pub const DEFAULT_FRICTION_WIDTH: f64 = 0.02;
/// Default prior weight toward the URDF's parameters (see the module documentation).
pub const DEFAULT_PRIOR: f64 = 1.0;
/// Default start of the validation part of the log (share of the samples).
pub const DEFAULT_VALIDATE_FROM: f64 = 0.6;
/// Newton steps allowed for the consistent fit (per start; see [`consistent::ConsistentFit`]).
pub const MAX_ITERATIONS: usize = 300;
/// The least noise standard deviation assumed, relative to a joint's torque
/// RMS: no torque log is good to better than a millionth (a 16-bit sensor
/// resolves 1.5e-5 of its range). It keeps the weights of an exact
/// (synthetic) log finite and the fits well conditioned.
pub const NOISE_FLOOR: f64 = 1e-6;
/// Samples folded into the triangular factors at a time.
const CHUNK: usize = 128;

/// What to identify, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Fit Coulomb, viscous and offset friction per joint.
    pub friction: bool,
    /// Width w of the smooth sign tanh(q̇/w) (rad/s or m/s).
    pub friction_width: f64,
    /// Weight of the prior toward the URDF in the consistent fit (≥ 0).
    pub prior: f64,
    /// The share of the log (0 < F ≤ 1) after which samples validate and do not fit.
    pub validate_from: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            friction: true,
            friction_width: DEFAULT_FRICTION_WIDTH,
            prior: DEFAULT_PRIOR,
            validate_from: DEFAULT_VALIDATE_FROM,
        }
    }
}

/// Why identification failed.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum IdentifyError {
    /// The data matrices do not have one column per joint and one row per sample.
    #[error("{what} is {rows} × {columns}; expected {samples} samples × {joints} joints")]
    Shape {
        /// Which matrix.
        what: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        columns: usize,
        /// Samples expected (the rows of q).
        samples: usize,
        /// Joints of the arm.
        joints: usize,
    },
    /// A value is not a finite number.
    #[error("{what} of joint {joint} at sample {sample} is {value}, not a finite number")]
    NotFinite {
        /// Which quantity.
        what: &'static str,
        /// The sample (from 0).
        sample: usize,
        /// The joint's name.
        joint: String,
        /// The value.
        value: f64,
    },
    /// An option out of range.
    #[error("{name} = {value}: {why}")]
    BadOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        why: &'static str,
    },
    /// Too few samples to fit what is asked.
    #[error(
        "{fit} samples before validate-from give {rows} equations for {unknowns} unknowns: use a longer log or a later --validate-from"
    )]
    TooFewSamples {
        /// Samples in the fitting part.
        fit: usize,
        /// Equations (samples × joints).
        rows: usize,
        /// Unknowns.
        unknowns: usize,
    },
    /// The log does not excite every base parameter.
    #[error(
        "the log excites {rank} independent parameter combinations of the {needed} the arm has: it cannot identify {unidentified:?}; move joints {joints:?} more (faster, over a wider range, with more changes of direction)"
    )]
    RankDeficient {
        /// The rank of the stacked regressor.
        rank: usize,
        /// The rank of the arm's regressor over random states (plus friction).
        needed: usize,
        /// The base parameters (or friction terms) that the log does not determine.
        unidentified: Vec<String>,
        /// The joints whose motion would determine them.
        joints: Vec<String>,
    },
}

/// One base parameter as the log identifies it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaseEstimate {
    /// Its name, as `derive` gives it (`ZZ1R`), or the kept standard parameter's.
    pub name: String,
    /// The combination of standard parameters it stands for (`ZZ1 + YY2`).
    pub expr: String,
    /// The weighted least-squares value (SI).
    pub value: f64,
    /// Its standard deviation relative to |value| (a fraction, not %).
    pub std_rel: f64,
    /// The ordinary least-squares value.
    pub ordinary: f64,
    /// The value for the URDF.
    pub urdf: f64,
}

/// The friction of one joint: τ_f = coulomb · tanh(q̇/width) + viscous · q̇ + offset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrictionEstimate {
    /// The joint.
    pub joint: String,
    /// Coulomb friction (N·m or N).
    pub coulomb: f64,
    /// Viscous friction (N·m·s/rad or N·s/m).
    pub viscous: f64,
    /// Offset (N·m or N).
    pub offset: f64,
    /// Relative standard deviations of the three.
    pub std_rel: [f64; 3],
}

/// A body of the consistent fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkEstimate {
    /// The body's link (with the links merged into it).
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: [f64; 3],
    /// Inertia about the centre of mass, link axes (kg·m²), rows.
    pub inertia: [[f64; 3]; 3],
    /// Mass > 0 and pseudo-inertia positive semidefinite.
    pub consistent: bool,
    /// The same test on the standard parameters of the least-squares fit (with the prior, no constraint).
    pub least_squares_consistent: bool,
}

/// Residual RMS per joint of the three parameter sets on the validation samples (N·m or N).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResidualRms {
    /// The URDF (its own damping and friction included).
    pub nominal: Vec<f64>,
    /// The weighted least-squares base parameters and friction.
    pub least_squares: Vec<f64>,
    /// The physically consistent fit.
    pub consistent: Vec<f64>,
}

/// The check on data not used to fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Validation {
    /// The share of the log where validation starts.
    pub from: f64,
    /// The first validation sample (from 0).
    pub first_sample: usize,
    /// Validation samples.
    pub samples: usize,
    /// Residual RMS per joint.
    pub residual_rms: ResidualRms,
    /// RMS of the measured torque per joint there.
    pub torque_rms: Vec<f64>,
    /// The three parameter sets' torques on the validation samples
    /// (samples × joints each), for a page (not in the JSON).
    #[serde(skip)]
    pub predicted: Predicted,
}

/// Torques predicted on the validation samples (samples × joints).
#[derive(Debug, Clone, PartialEq)]
pub struct Predicted {
    /// By the URDF.
    pub nominal: DMatrix<f64>,
    /// By the least-squares fit.
    pub least_squares: DMatrix<f64>,
    /// By the physically consistent fit.
    pub consistent: DMatrix<f64>,
}

/// How the barrier-method solve of the consistent fit ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConsistentSolve {
    /// The prior weight.
    pub prior: f64,
    /// Iterations.
    pub iterations: usize,
    /// Whether it converged ([`consistent::Solve::converged`]).
    pub converged: bool,
    /// The bound on how far its objective is above the minimum ([`consistent::Solve::gap`]).
    pub gap: f64,
    /// Whether it started from the least-squares fit (consistent already), or, for the bodies that are not, from the URDF's.
    pub started_consistent: bool,
}

/// What a log says about an arm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identification {
    /// Samples in the log.
    pub samples: usize,
    /// Samples fitted (before `validation.first_sample`).
    pub fit_samples: usize,
    /// Rank of the stacked regressor (base inertial parameters plus friction terms).
    pub rank: usize,
    /// The rank rule.
    pub rank_rule: String,
    /// Its threshold on |R_kk|.
    pub rank_threshold: f64,
    /// |R_rr| / |R_r+1,r+1| (`None` at full rank or when the rest is exactly 0).
    pub rank_gap: Option<f64>,
    /// σ_max / σ_min of the base regressor (friction columns included), unweighted.
    pub condition_number: f64,
    /// Noise standard deviation per joint, from the ordinary residual (N·m or N).
    pub noise_std: Vec<f64>,
    /// The base parameters.
    pub base_parameters: Vec<BaseEstimate>,
    /// Friction per joint (weighted least squares); empty without friction.
    pub friction: Vec<FrictionEstimate>,
    /// Width of the smooth sign (rad/s or m/s).
    pub friction_width: f64,
    /// The consistent fit, body by body.
    pub links: Vec<LinkEstimate>,
    /// The consistent fit's solve.
    pub consistent_fit: ConsistentSolve,
    /// Validation.
    pub validation: Validation,
    /// Wall time (s).
    pub seconds: f64,
    /// The consistent fit's standard parameters (10 per body) and friction (3 per joint, zeros without).
    #[serde(skip)]
    pub consistent_parameters: (Vec<f64>, Vec<f64>),
    /// The standard parameters of the least-squares fit with the prior and no constraint (10 per body).
    #[serde(skip)]
    pub least_squares_parameters: Vec<f64>,
}

/// τ = Y(q, q̇, q̈) π of the URDF, sample by sample (RNEA), into `tau` (samples × joints).
pub fn predict(
    model: &ArmModel,
    q: &DMatrix<f64>,
    qd: &DMatrix<f64>,
    qdd: &DMatrix<f64>,
    tau: &mut DMatrix<f64>,
) {
    let chain = Chain::new(model);
    let mut ws = Workspace::new(&chain);
    let n = model.dof();
    let mut out = DVector::zeros(n);
    for s in 0..q.nrows() {
        let row = |m: &DMatrix<f64>| DVector::from_iterator(n, m.row(s).iter().copied());
        rnea(&chain, &mut ws, &row(q), &row(qd), &row(qdd), &mut out);
        tau.row_mut(s).copy_from(&out.transpose());
    }
}

/// The layout of the unknowns: 10 per body, then 3 per joint with friction.
struct Layout {
    n: usize,
    friction: bool,
}

impl Layout {
    fn standard(&self) -> usize {
        PER_BODY * self.n
    }
    fn unknowns(&self) -> usize {
        self.standard()
            + if self.friction {
                FRICTION_PER_JOINT * self.n
            } else {
                0
            }
    }
    /// Joint j's columns among the unknowns: bodies j..n, then its friction.
    fn columns(&self, j: usize) -> Vec<usize> {
        let mut c: Vec<usize> = (PER_BODY * j..self.standard()).collect();
        if self.friction {
            c.extend((0..FRICTION_PER_JOINT).map(|f| self.standard() + FRICTION_PER_JOINT * j + f));
        }
        c
    }
}

fn check_inputs(
    model: &ArmModel,
    data: [(&'static str, &DMatrix<f64>); 4],
    options: &Options,
) -> Result<(), IdentifyError> {
    let (samples, joints) = (data[0].1.nrows(), model.dof());
    for (what, m) in data {
        if m.nrows() != samples || m.ncols() != joints {
            return Err(IdentifyError::Shape {
                what,
                rows: m.nrows(),
                columns: m.ncols(),
                samples,
                joints,
            });
        }
        for s in 0..samples {
            for j in 0..joints {
                let value = m[(s, j)];
                if !value.is_finite() {
                    return Err(IdentifyError::NotFinite {
                        what,
                        sample: s,
                        joint: model.joints()[j].name.clone(),
                        value,
                    });
                }
            }
        }
    }
    let bad = |name, value, why| Err(IdentifyError::BadOption { name, value, why });
    if !(options.validate_from > 0.0 && options.validate_from <= 1.0) {
        return bad(
            "validate-from",
            options.validate_from,
            "a share of the log in (0, 1]",
        );
    }
    if !(options.prior >= 0.0 && options.prior.is_finite()) {
        return bad("prior", options.prior, "a finite weight ≥ 0");
    }
    if options.friction && !(options.friction_width > 0.0 && options.friction_width.is_finite()) {
        return bad(
            "friction-width",
            options.friction_width,
            "a positive finite velocity",
        );
    }
    Ok(())
}

/// The fitted columns of one sample: Y and the friction columns, into `row` (n × unknowns + 1, τ last).
struct SampleRows {
    regressor: Regressor,
    y: DMatrix<f64>,
}

impl SampleRows {
    fn new(model: &ArmModel) -> Self {
        let n = model.dof();
        SampleRows {
            regressor: Regressor::new(model),
            y: DMatrix::zeros(n, PER_BODY * n),
        }
    }

    fn fill(
        &mut self,
        layout: &Layout,
        width: f64,
        s: usize,
        data: [&DMatrix<f64>; 4],
        out: &mut DMatrix<f64>,
    ) {
        let n = layout.n;
        let take = |m: &DMatrix<f64>| -> [f64; crate::model::MAX_DOF] {
            let mut a = [0.0; crate::model::MAX_DOF];
            for j in 0..n {
                a[j] = m[(s, j)];
            }
            a
        };
        let (q, qd, qdd) = (take(data[0]), take(data[1]), take(data[2]));
        self.regressor
            .evaluate(&q[..n], &qd[..n], &qdd[..n], &mut self.y);
        out.fill(0.0);
        out.view_mut((0, 0), (n, layout.standard()))
            .copy_from(&self.y);
        for j in 0..n {
            if layout.friction {
                let f = friction_columns(qd[j], width);
                for (k, x) in f.iter().enumerate() {
                    out[(j, layout.standard() + FRICTION_PER_JOINT * j + k)] = *x;
                }
            }
            out[(j, layout.unknowns())] = data[3][(s, j)];
        }
    }
}

/// Identifies `model`'s parameters from a log: `q`, `qd`, `qdd`, `tau` are samples × joints (SI, chain order).
pub fn identify(
    model: &ArmModel,
    q: &DMatrix<f64>,
    qd: &DMatrix<f64>,
    qdd: &DMatrix<f64>,
    tau: &DMatrix<f64>,
    options: &Options,
) -> Result<Identification, IdentifyError> {
    let started = Instant::now();
    check_inputs(
        model,
        [("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau)],
        options,
    )?;
    let n = model.dof();
    let layout = Layout {
        n,
        friction: options.friction,
    };
    let (p, samples) = (layout.unknowns(), q.nrows());
    let split = ((options.validate_from * samples as f64).floor() as usize).min(samples);
    let rows_total = split * n;
    if rows_total < 2 * p {
        return Err(IdentifyError::TooFewSamples {
            fit: split,
            rows: rows_total,
            unknowns: p,
        });
    }
    let data = [q, qd, qdd, tau];
    let width = options.friction_width;

    // Fold each joint's rows into its triangular factor.
    let columns: Vec<Vec<usize>> = (0..n).map(|j| layout.columns(j)).collect();
    let mut factors: Vec<DMatrix<f64>> = columns
        .iter()
        .map(|c| DMatrix::zeros(c.len() + 1, c.len() + 1))
        .collect();
    let mut blocks: Vec<DMatrix<f64>> = columns
        .iter()
        .map(|c| DMatrix::zeros(CHUNK, c.len() + 1))
        .collect();
    let mut rows = SampleRows::new(model);
    let mut sample_rows = DMatrix::zeros(n, p + 1);
    let mut start = 0;
    while start < split {
        let count = CHUNK.min(split - start);
        for b in &mut blocks {
            b.fill(0.0);
        }
        for i in 0..count {
            rows.fill(&layout, width, start + i, data, &mut sample_rows);
            for j in 0..n {
                for (c, &g) in columns[j].iter().chain(std::iter::once(&p)).enumerate() {
                    blocks[j][(i, c)] = sample_rows[(j, g)];
                }
            }
        }
        for (r, b) in factors.iter_mut().zip(blocks.iter_mut()) {
            qr::absorb(r, b);
        }
        start += count;
    }
    // Each joint's factor in the global columns (τ last).
    let embedded: Vec<DMatrix<f64>> = factors
        .iter()
        .zip(&columns)
        .map(|(r, c)| {
            let mut e = DMatrix::zeros(r.nrows(), p + 1);
            for (k, &g) in c.iter().chain(std::iter::once(&p)).enumerate() {
                e.column_mut(g).copy_from(&r.column(k));
            }
            e
        })
        .collect();
    let stack = |weights: &[f64]| -> DMatrix<f64> {
        let height: usize = embedded.iter().map(DMatrix::nrows).sum();
        let mut s = DMatrix::zeros(height, p + 1);
        let mut at = 0;
        for (e, w) in embedded.iter().zip(weights) {
            s.view_mut((at, 0), e.shape()).copy_from(&(e / *w));
            at += e.nrows();
        }
        qr::triangular(&s)
    };
    let ones = vec![1.0; n];
    let unweighted = stack(&ones);
    let a = unweighted.columns(0, p).clone_owned();

    // Rank, the base columns and their names.
    let (_, diagonal) = pivoted_qr(a.clone());
    let largest = diagonal.first().copied().unwrap_or(0.0);
    let threshold = rows_total.max(p) as f64 * f64::EPSILON * largest;
    let rank = diagonal.iter().take_while(|r| **r > threshold).count();
    let rank_gap = match (rank.checked_sub(1), diagonal.get(rank)) {
        (Some(last), Some(next)) if *next > 0.0 => Some(diagonal[last] / next),
        _ => None,
    };
    let friction_names: Vec<String> = if options.friction {
        (1..=n)
            .flat_map(|j| [format!("fc{j}"), format!("fv{j}"), format!("fo{j}")])
            .collect()
    } else {
        Vec::new()
    };
    let pi0 = standard_vector(model);
    let (kept, names, exprs) = choose_base(model, &a, threshold, rank, &layout, &friction_names)?;

    // Ordinary, then weighted least squares on the kept columns.
    let solve_kept = |r: &DMatrix<f64>| -> (DVector<f64>, DMatrix<f64>) {
        let ab = r.select_columns(&kept);
        let b = r.column(p).clone_owned();
        let x = lstsq(ab.clone(), &b);
        let gram = ab.tr_mul(&ab);
        let cov = gram
            .try_inverse()
            .unwrap_or_else(|| DMatrix::from_element(kept.len(), kept.len(), f64::NAN));
        (x, cov)
    };
    let (x_ols, _) = solve_kept(&unweighted);
    let embed = |x: &DVector<f64>| {
        let mut full = DVector::zeros(p + 1);
        for (i, &c) in kept.iter().enumerate() {
            full[c] = x[i];
        }
        full[p] = -1.0;
        full
    };
    let full_ols = embed(&x_ols);
    let ssr: Vec<f64> = embedded
        .iter()
        .map(|e| (e * &full_ols).norm_squared())
        .collect();
    let dof_scale = rows_total as f64 / (rows_total - rank).max(1) as f64;
    let noise_std: Vec<f64> = (0..n)
        .map(|j| {
            let tau_rms = (tau.column(j).rows(0, split).norm_squared() / split as f64).sqrt();
            (ssr[j] / split as f64 * dof_scale)
                .sqrt()
                .max(NOISE_FLOOR * tau_rms)
                .max(f64::MIN_POSITIVE)
        })
        .collect();
    let weighted = stack(&noise_std);
    let (x_wls, cov) = solve_kept(&weighted);
    let std_rel: Vec<f64> = (0..kept.len())
        .map(|i| cov[(i, i)].max(0.0).sqrt() / x_wls[i].abs())
        .collect();
    let singular = a.select_columns(&kept).singular_values();
    let condition_number = singular.max() / singular.min();

    // URDF values of the base parameters: Y_B π_B = Y π⁰ on every sample, so π_B⁰ solves R_B π_B = R π⁰.
    let urdf_base = {
        let ab = a.select_columns(&kept);
        let mut x0 = DVector::zeros(p);
        x0.rows_mut(0, layout.standard())
            .copy_from(&DVector::from_column_slice(&pi0));
        lstsq(ab, &(&a * x0))
    };
    let n_inertial = kept.iter().filter(|&&c| c < layout.standard()).count();
    let base_parameters = (0..n_inertial)
        .map(|i| BaseEstimate {
            name: names[i].clone(),
            expr: exprs[i].clone(),
            value: x_wls[i],
            std_rel: std_rel[i],
            ordinary: x_ols[i],
            urdf: urdf_base[i],
        })
        .collect();
    let friction = if options.friction {
        (0..n)
            .map(|j| {
                let column = |f: usize| layout.standard() + FRICTION_PER_JOINT * j + f;
                let at = |f: usize| kept.iter().position(|&c| c == column(f));
                let value = |f: usize| at(f).map_or(0.0, |i| x_wls[i]);
                let std = |f: usize| at(f).map_or(f64::NAN, |i| std_rel[i]);
                FrictionEstimate {
                    joint: model.joints()[j].name.clone(),
                    coulomb: value(0),
                    viscous: value(1),
                    offset: value(2),
                    std_rel: [std(0), std(1), std(2)],
                }
            })
            .collect()
    } else {
        Vec::new()
    };

    // Standard parameters: least squares with the prior, then the consistent fit.
    let scales = prior_scales(model, &pi0);
    let prior = options.prior;
    let (data_a, data_b) = identifiable(&weighted, p, rows_total);
    let regularised = {
        let (extra, k) = (layout.standard(), data_a.nrows());
        let mut s = DMatrix::zeros(k + extra, p + 1);
        s.view_mut((0, 0), (k, p)).copy_from(&data_a);
        s.view_mut((0, p), (k, 1)).copy_from(&data_b);
        for i in 0..extra {
            let w = prior.sqrt() / scales[i];
            s[(k + i, i)] = w;
            s[(k + i, p)] = w * pi0[i];
        }
        let (ax, b) = (s.columns(0, p).clone_owned(), s.column(p).clone_owned());
        lstsq(ax, &b)
    };
    // The prior toward the URDF's bodies ([`GeometricPrior::toward`]).
    let s_len = layout.standard();
    let priors: Vec<GeometricPrior> = (0..n)
        .map(|k| GeometricPrior::toward(&pi0[PER_BODY * k..PER_BODY * (k + 1)]))
        .collect();
    let fit = ConsistentFit {
        a: &data_a,
        b: &data_b,
        priors: &priors,
        weight: prior,
    };
    // The start: the regularised least squares where it is consistent, else
    // the URDF's body (the prior's centre, where the first stage's prior holds it).
    let mut x0 = regularised.clone();
    let mut started_consistent = true;
    for (k, prior) in priors.iter().enumerate() {
        let body = &regularised.as_slice()[PER_BODY * k..PER_BODY * (k + 1)];
        if !positive_definite(body) || !is_consistent(body) {
            started_consistent = false;
            x0.rows_mut(PER_BODY * k, PER_BODY)
                .copy_from_slice(prior.body());
        }
    }
    let solved = fit.solve(x0, MAX_ITERATIONS);
    let pi_c = solved.x.as_slice()[..s_len].to_vec();
    let mut friction_c = vec![0.0; FRICTION_PER_JOINT * n];
    friction_c[..p - s_len].copy_from_slice(&solved.x.as_slice()[s_len..]);
    let links = (0..n)
        .map(|k| {
            let body = &pi_c[PER_BODY * k..PER_BODY * (k + 1)];
            let (com, inertia) = consistent::com_and_inertia(body);
            LinkEstimate {
                name: model.bodies()[k + 1].name.clone(),
                mass: body[0],
                com: [com.x, com.y, com.z],
                inertia: crate::model::rows3(&inertia),
                consistent: is_consistent(body),
                least_squares_consistent: is_consistent(
                    &regularised.as_slice()[PER_BODY * k..PER_BODY * (k + 1)],
                ),
            }
        })
        .collect();

    let validation = validate(
        model,
        &layout,
        options,
        data,
        split,
        &kept,
        &x_wls,
        &pi_c,
        &friction_c,
    );
    Ok(Identification {
        samples,
        fit_samples: split,
        rank,
        rank_rule: "rank = number of |R_kk| > max(rows, columns)·ε·|R_11| (Householder QR of the stacked regressor, columns pivoted by largest remaining norm)".into(),
        rank_threshold: threshold,
        rank_gap,
        condition_number,
        noise_std,
        base_parameters,
        friction,
        friction_width: width,
        links,
        consistent_fit: ConsistentSolve { prior, iterations: solved.iterations, converged: solved.converged, gap: solved.gap, started_consistent },
        validation,
        seconds: started.elapsed().as_secs_f64(),
        consistent_parameters: (pi_c, friction_c),
        least_squares_parameters: regularised.as_slice()[..layout.standard()].to_vec(),
    })
}

/// The directions of the unknowns that the weighted data determine: with
/// the factor's SVD `U S Vᵀ`, the rows `S_k V_kᵀ` and `U_kᵀ b` of the singular
/// values above the rank rule's max(rows, columns)·ε of the largest. The
/// others are rounding, and left to the prior.
fn identifiable(factor: &DMatrix<f64>, p: usize, rows: usize) -> (DMatrix<f64>, DVector<f64>) {
    let a = factor.columns(0, p).clone_owned();
    let b = factor.column(p).clone_owned();
    let svd = a.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return (DMatrix::zeros(0, p), DVector::zeros(0));
    };
    let top = svd.singular_values.max();
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&i| svd.singular_values[i] > rows.max(p) as f64 * f64::EPSILON * top)
        .collect();
    let mut da = DMatrix::zeros(keep.len(), p);
    let mut db = DVector::zeros(keep.len());
    for (r, &i) in keep.iter().enumerate() {
        da.row_mut(r)
            .copy_from(&(vt.row(i) * svd.singular_values[i]));
        db[r] = u.column(i).dot(&b);
    }
    (da, db)
}

/// The least-squares solution of a x = b by SVD, singular values below 1e-13 of the largest counted as 0
/// (the minimum-norm solution where a is rank-deficient).
fn lstsq(a: DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let columns = a.ncols();
    let svd = a.svd(true, true);
    let eps = 1e-13 * svd.singular_values.max();
    svd.solve(b, eps)
        .unwrap_or_else(|_| DVector::zeros(columns))
}

/// The names of the arm's base parameters (`m2`, `ZZ1R`, …), chosen as
/// `derive --terms regressor` and [`identify`] choose them; their number is
/// the rank of the inertial regressor.
///
/// ```
/// use armcheck::{ArmModel, LoadOptions};
/// let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
/// assert!(armcheck::identify::base_parameter_names(&arm).len() < 10 * arm.dof());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn base_parameter_names(model: &ArmModel) -> Vec<String> {
    reference_base(model).names
}

/// The arm's base parameters as `derive --terms regressor` chooses them
/// ([`crate::symbolic::base`]): Y stacked over the same random states, the same
/// rank rule, the same greedy choice of columns in the same order of preference;
/// the combinations K (Y_D = Y_B K) by least squares on those states.
struct Reference {
    /// Kept columns of π, ascending.
    kept: Vec<usize>,
    /// Their names: the kept parameter's, with `R` when others regroup into it.
    names: Vec<String>,
    /// The combinations: `ZZ1 + 0.1225*m2`.
    exprs: Vec<String>,
}

fn reference_base(model: &ArmModel) -> Reference {
    let n = model.dof();
    let states = RandomState::many(model, DEFAULT_SEED, DEFAULT_STATES);
    let mut reg = Regressor::new(model);
    let mut y = DMatrix::zeros(n, PER_BODY * n);
    let mut stacked = DMatrix::zeros(n * states.len(), PER_BODY * n);
    for (k, s) in states.iter().enumerate() {
        reg.evaluate(s.q.as_slice(), s.qd.as_slice(), s.qdd.as_slice(), &mut y);
        stacked.rows_mut(k * n, n).copy_from(&y);
    }
    let rows = stacked.nrows();
    let a = qr::triangular(&stacked);
    let (_, diagonal) = pivoted_qr(a.clone());
    let threshold =
        rows.max(a.ncols()) as f64 * f64::EPSILON * diagonal.first().copied().unwrap_or(0.0);
    let (mut kept, _) = greedy_columns(&a, threshold, preference_order(n));
    kept.sort_unstable();
    let dropped: Vec<usize> = (0..a.ncols()).filter(|c| !kept.contains(c)).collect();
    let ab = a.select_columns(&kept);
    let k: Vec<DVector<f64>> = dropped
        .iter()
        .map(|&d| lstsq(ab.clone(), &a.column(d).clone_owned()))
        .collect();
    let mut names = Vec::with_capacity(kept.len());
    let mut exprs = Vec::with_capacity(kept.len());
    for (b, &c) in kept.iter().enumerate() {
        let mut expr = standard_name(c);
        let mut regrouped = false;
        for (kd, &d) in k.iter().zip(&dropped) {
            let x = kd[b];
            // A coefficient whose share of its column is below the rank threshold is rounding.
            if x.abs() * a.column(c).norm() <= threshold {
                continue;
            }
            regrouped = true;
            let magnitude = format!("{:.11e}", x.abs())
                .parse::<f64>()
                .unwrap_or(x.abs());
            let sign = if x < 0.0 { " - " } else { " + " };
            expr += sign;
            if magnitude == 1.0 {
                expr += &standard_name(d);
            } else {
                expr += &format!("{magnitude}*{}", standard_name(d));
            }
        }
        names.push(if regrouped {
            format!("{}R", standard_name(c))
        } else {
            standard_name(c)
        });
        exprs.push(expr);
    }
    Reference { kept, names, exprs }
}

/// Kept columns, their names, their combinations.
type BaseChoice = (Vec<usize>, Vec<String>, Vec<String>);

/// Names of the standard parameters: `m1`, `MX1`, ….
fn standard_name(c: usize) -> String {
    format!("{}{}", STANDARD[c % PER_BODY], c / PER_BODY + 1)
}

/// The kept columns (derive's base parameters, then friction), their names and
/// combinations; an error naming what the log does not excite.
fn choose_base(
    model: &ArmModel,
    a: &DMatrix<f64>,
    threshold: f64,
    rank: usize,
    layout: &Layout,
    friction_names: &[String],
) -> Result<BaseChoice, IdentifyError> {
    let reference = reference_base(model);
    let mut candidates = reference.kept.clone();
    candidates.extend(layout.standard()..layout.unknowns());
    let needed = candidates.len();
    let (_, missing) = greedy_columns(a, threshold, candidates.iter().copied());
    if !missing.is_empty() {
        let mut names = Vec::new();
        let mut joints = Vec::new();
        for c in missing {
            let (name, joint) = if c < layout.standard() {
                let i = reference.kept.iter().position(|&k| k == c).unwrap_or(0);
                (reference.names[i].clone(), c / PER_BODY)
            } else {
                let f = c - layout.standard();
                (friction_names[f].clone(), f / FRICTION_PER_JOINT)
            };
            names.push(name);
            let joint = model.joints()[joint].name.clone();
            if !joints.contains(&joint) {
                joints.push(joint);
            }
        }
        return Err(IdentifyError::RankDeficient {
            rank,
            needed,
            unidentified: names,
            joints,
        });
    }
    let mut names = reference.names;
    let mut exprs = reference.exprs;
    names.extend(friction_names.iter().cloned());
    exprs.extend(friction_names.iter().cloned());
    Ok((candidates, names, exprs))
}

/// Prior scales of the standard parameters: m, m ρ, m ρ² of the URDF body.
fn prior_scales(model: &ArmModel, pi0: &[f64]) -> Vec<f64> {
    let n = model.dof();
    let mean_mass = (model.moving_mass() / n as f64).max(1e-3);
    (0..n)
        .flat_map(|k| {
            let p = &pi0[PER_BODY * k..PER_BODY * (k + 1)];
            let m = if p[0] > 0.0 { p[0] } else { mean_mass };
            // tr(Ī) = 2 ∫|r|² dm: ρ² = tr(Ī) / (2m), at least 1 cm.
            let rho = ((p[4] + p[7] + p[9]) / (2.0 * m)).max(1e-4).sqrt();
            let mut s = [m * rho * rho; PER_BODY];
            s[0] = m;
            s[1..4].fill(m * rho);
            s
        })
        .collect()
}

/// Residual RMS per joint of the URDF, the least-squares and the consistent fits on the samples from `split` on.
#[allow(clippy::too_many_arguments)]
fn validate(
    model: &ArmModel,
    layout: &Layout,
    options: &Options,
    data: [&DMatrix<f64>; 4],
    split: usize,
    kept: &[usize],
    x_wls: &DVector<f64>,
    pi_c: &[f64],
    friction_c: &[f64],
) -> Validation {
    let (n, p) = (layout.n, layout.unknowns());
    let samples = data[0].nrows() - split;
    let mut rows = SampleRows::new(model);
    let mut sample_rows = DMatrix::zeros(n, p + 1);
    let pi0 = standard_vector(model);
    let width = if options.friction {
        options.friction_width
    } else {
        DEFAULT_FRICTION_WIDTH
    };
    let mut sums = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut predicted = Predicted {
        nominal: DMatrix::zeros(samples, n),
        least_squares: DMatrix::zeros(samples, n),
        consistent: DMatrix::zeros(samples, n),
    };
    for s in split..data[0].nrows() {
        rows.fill(layout, width, s, data, &mut sample_rows);
        for j in 0..n {
            let row = sample_rows.row(j);
            let measured = row[p];
            let rigid = |pi: &[f64]| (0..layout.standard()).map(|c| row[c] * pi[c]).sum::<f64>();
            let qd = data[1][(s, j)];
            let joint = &model.joints()[j];
            let nominal =
                rigid(&pi0) + joint.damping * qd + joint.friction * smooth_sign(qd, width);
            let fitted: f64 = kept
                .iter()
                .enumerate()
                .map(|(i, &c)| row[c] * x_wls[i])
                .sum();
            let f = friction_columns(qd, width);
            let fc = &friction_c[FRICTION_PER_JOINT * j..FRICTION_PER_JOINT * (j + 1)];
            let consistent = rigid(pi_c) + f[0] * fc[0] + f[1] * fc[1] + f[2] * fc[2];
            predicted.nominal[(s - split, j)] = nominal;
            predicted.least_squares[(s - split, j)] = fitted;
            predicted.consistent[(s - split, j)] = consistent;
            for (sum, pred) in sums.iter_mut().zip([nominal, fitted, consistent, 0.0]) {
                sum[j] += (measured - pred).powi(2);
            }
        }
    }
    let rms = |v: &[f64]| {
        v.iter()
            .map(|x| (x / samples.max(1) as f64).sqrt())
            .collect::<Vec<f64>>()
    };
    Validation {
        from: options.validate_from,
        first_sample: split,
        samples,
        residual_rms: ResidualRms {
            nominal: rms(&sums[0]),
            least_squares: rms(&sums[1]),
            consistent: rms(&sums[2]),
        },
        torque_rms: rms(&sums[3]),
        predicted,
    }
}
