//! An exciting trajectory for identification: a periodic finite Fourier series
//! per joint (Swevers et al., "Optimal robot excitation and identification",
//! IEEE T-RA 13(5), 1997) within the URDF's position and velocity limits (and
//! given acceleration limits), whose base regressor has a small condition number.
//!
//! Joint j follows, with ω = 2π / period and H harmonics,
//!
//! ```text
//! q_j(t) = c_j + Σₗ a_jl / (lω) sin(lωt) − b_jl / (lω) cos(lωt)
//! q̇_j(t) =       Σₗ a_jl cos(lωt) + b_jl sin(lωt)
//! q̈_j(t) =       Σₗ lω (b_jl cos(lωt) − a_jl sin(lωt))
//! ```
//!
//! with Σₗ a_jl = 0 and Σₗ l b_jl = 0, so every period starts and ends at rest
//! (q̇ = q̈ = 0) and a controller can play it from a standstill.
//!
//! **Limits.** A joint's shape (its a, b up to a factor) is stretched as far as
//! its position range, velocity limit and acceleration limit allow, each less
//! `margin`, and centred in the range. The extremes of each trigonometric
//! polynomial are taken on a grid of `64 H` points a period and raised by the
//! largest amount a polynomial of degree H can exceed them between points: at
//! the true extreme the derivative is 0, so the miss is at most ½‖f''‖(δ/2)²,
//! and Bernstein's inequality ‖f''‖ ≤ (Hω)²‖f − f̄‖ gives a miss of at most
//! (πH/M)²/2 of the half-range for M points (1.2e-3 at M = 64 H). The limits
//! therefore hold at every instant, not only on the grid.
//!
//! **The criterion.** The condition number σ_max/σ_min of the stacked base
//! regressor (the base parameters of [`super::identify`], with friction columns
//! unless asked not to) over `samples` instants of one period: the number
//! `identify` reports for a log of this motion. It is minimised over the
//! shapes by a (1+1) evolution strategy with Rechenberg's 1/5 success rule
//! (a step grows by 1.5 after an improvement and shrinks by 1.5^¼ after a
//! failure), from the best of [`RANDOM_DRAWS`] random shapes, seeded: the same
//! options give the same trajectory. The median of those random draws,
//! stretched to the same limits, is the reference the result is compared with.

use std::f64::consts::PI;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use thiserror::Error;

use super::regressor::FRICTION_PER_JOINT;
use super::{DEFAULT_FRICTION_WIDTH, Layout, SampleRows, qr, reference_base};
use crate::model::ArmModel;
use crate::rng::SplitMix64;

/// Default number of harmonics.
pub const DEFAULT_HARMONICS: usize = 5;
/// Default period (s): 10 s puts the fundamental at 0.1 Hz and the fifth
/// harmonic at 0.5 Hz, well below a 10 Hz log filter.
pub const DEFAULT_PERIOD: f64 = 10.0;
/// Default share of every limit kept free.
pub const DEFAULT_MARGIN: f64 = 0.05;
/// Default steps of the evolution strategy.
pub const DEFAULT_ITERATIONS: usize = 400;
/// Default instants per period at which the regressor is stacked.
pub const DEFAULT_SAMPLES: usize = 200;
/// Random shapes drawn for the start and the reference.
pub const RANDOM_DRAWS: usize = 9;
/// Half-span assumed for a joint without position limits (rad or m).
pub const UNLIMITED_HALF_SPAN: f64 = PI;

/// How to build the trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct ExciteOptions {
    /// Harmonics H per joint (≥ 2: the rest conditions take one).
    pub harmonics: usize,
    /// Period (s).
    pub period: f64,
    /// Acceleration limit per joint (rad/s² or m/s²); empty: none.
    pub acceleration: Vec<f64>,
    /// Share of every limit kept free, in [0, 1).
    pub margin: f64,
    /// Steps of the evolution strategy.
    pub iterations: usize,
    /// Instants per period for the condition number.
    pub samples: usize,
    /// Count the friction columns (Coulomb, viscous, offset) in the regressor.
    pub friction: bool,
    /// Seed of the random shapes and steps.
    pub seed: u64,
}

impl Default for ExciteOptions {
    fn default() -> Self {
        ExciteOptions {
            harmonics: DEFAULT_HARMONICS,
            period: DEFAULT_PERIOD,
            acceleration: Vec::new(),
            margin: DEFAULT_MARGIN,
            iterations: DEFAULT_ITERATIONS,
            samples: DEFAULT_SAMPLES,
            friction: true,
            seed: 1,
        }
    }
}

/// Why no trajectory could be built.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ExciteError {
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
    /// The acceleration limits are not one per joint.
    #[error("{given} acceleration limits for {joints} joints: give one per joint, or one for all")]
    AccelerationCount {
        /// Values given.
        given: usize,
        /// Joints of the arm.
        joints: usize,
    },
    /// A joint cannot move: its range or a limit is zero.
    #[error("joint {joint} cannot move: its {what} is {value}")]
    Immobile {
        /// The joint.
        joint: String,
        /// Which limit.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Even the best trajectory found leaves base parameters unexcited.
    #[error(
        "no trajectory of these harmonics excites every base parameter ({samples} instants, condition number {condition}): raise --samples or --harmonics"
    )]
    Unexcited {
        /// Instants a period.
        samples: usize,
        /// The best condition number found.
        condition: f64,
    },
}

/// One joint's series and what it reaches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointSeries {
    /// The joint.
    pub name: String,
    /// Centre c (rad or m).
    pub offset: f64,
    /// a_l (rad/s), l = 1 … H.
    pub a: Vec<f64>,
    /// b_l (rad/s).
    pub b: Vec<f64>,
    /// Its limits: lower, upper position, velocity, acceleration (∞ where none).
    pub limits: [f64; 4],
    /// The extremes the series reaches (bounds of the grid's, see the module): q min, q max, max |q̇|, max |q̈|.
    pub reached: [f64; 4],
    /// Which limit bounds its amplitude: `position`, `velocity` or `acceleration`.
    pub bound_by: &'static str,
}

/// An exciting trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Excitation {
    /// Harmonics.
    pub harmonics: usize,
    /// Period (s).
    pub period: f64,
    /// Share of the limits kept free.
    pub margin: f64,
    /// The series, joint by joint.
    pub joints: Vec<JointSeries>,
    /// Columns of the base regressor (base parameters, plus friction terms).
    pub parameters: usize,
    /// Instants per period stacked.
    pub samples: usize,
    /// The condition number of the stacked base regressor of this trajectory.
    pub condition_number: f64,
    /// The median condition number of [`RANDOM_DRAWS`] random trajectories of the same limits.
    pub random_condition_number: f64,
    /// Their condition numbers, sorted.
    pub random_condition_numbers: Vec<f64>,
    /// Steps taken by the evolution strategy.
    pub iterations: usize,
    /// Steps that improved the criterion.
    pub improvements: usize,
    /// Wall time (s).
    pub seconds: f64,
}

impl Excitation {
    /// q, q̇, q̈ at time `t`, one value per joint each.
    pub fn at(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        state_at(&self.joints, self.period, t)
    }

    /// The trajectory as CSV: a header `t,q1…,qd1…,qdd1…`, then one row every
    /// `dt` from 0 to `periods` periods (both ends included), `%.17g`-exact.
    pub fn csv(&self, dt: f64, periods: usize) -> String {
        let n = self.joints.len();
        let mut s = String::from("t");
        for prefix in ["q", "qd", "qdd"] {
            for j in 1..=n {
                s += &format!(",{prefix}{j}");
            }
        }
        s.push('\n');
        let steps = (periods as f64 * self.period / dt).round() as usize;
        for k in 0..=steps {
            let t = k as f64 * dt;
            let (q, qd, qdd) = self.at(t);
            s += &format!("{t}");
            for x in q.iter().chain(&qd).chain(&qdd) {
                s += &format!(",{x}");
            }
            s.push('\n');
        }
        s
    }
}

/// One joint's Fourier sums (q without its offset, q̇, q̈) from sin(lωt), cos(lωt), l = 1 … H.
fn sums(a: &[f64], b: &[f64], omega: f64, sin_cos: impl Iterator<Item = (f64, f64)>) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (l, (sin, cos)) in sin_cos.enumerate() {
        let lw = (l + 1) as f64 * omega;
        out[0] += (a[l] * sin - b[l] * cos) / lw;
        out[1] += a[l] * cos + b[l] * sin;
        out[2] += lw * (b[l] * cos - a[l] * sin);
    }
    out
}

/// q, q̇, q̈ of the series at time `t`.
fn state_at(joints: &[JointSeries], period: f64, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let omega = 2.0 * PI / period;
    let n = joints.len();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (j, s) in joints.iter().enumerate() {
        let harmonics = (1..=s.a.len()).map(|l| (l as f64 * omega * t).sin_cos());
        let [x, v, acc] = sums(&s.a, &s.b, omega, harmonics);
        q[j] = s.offset + x;
        qd[j] = v;
        qdd[j] = acc;
    }
    (q, qd, qdd)
}

/// A joint's limits: lower, upper, velocity, acceleration (∞ where none).
fn joint_limits(model: &ArmModel, options: &ExciteOptions) -> Result<Vec<[f64; 4]>, ExciteError> {
    let n = model.dof();
    let acceleration = match options.acceleration.len() {
        0 => vec![f64::INFINITY; n],
        1 => vec![options.acceleration[0]; n],
        k if k == n => options.acceleration.clone(),
        given => return Err(ExciteError::AccelerationCount { given, joints: n }),
    };
    model
        .joints()
        .iter()
        .zip(acceleration)
        .map(|(joint, acc)| {
            let l = joint.limits;
            let (lower, upper) = if l.lower.is_finite() && l.upper.is_finite() {
                (l.lower, l.upper)
            } else {
                (-UNLIMITED_HALF_SPAN, UNLIMITED_HALF_SPAN)
            };
            let velocity = if l.velocity > 0.0 {
                l.velocity
            } else {
                f64::INFINITY
            };
            let immobile = |what, value| ExciteError::Immobile {
                joint: joint.name.clone(),
                what,
                value,
            };
            if upper.partial_cmp(&lower) != Some(std::cmp::Ordering::Greater) {
                return Err(immobile("position range", upper - lower));
            }
            if acc.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(immobile("acceleration limit", acc));
            }
            Ok([lower, upper, velocity, acc])
        })
        .collect()
}

fn check(options: &ExciteOptions) -> Result<(), ExciteError> {
    let bad = |name, value: f64, why| Err(ExciteError::BadOption { name, value, why });
    if options.harmonics < 2 || options.harmonics > 50 {
        return bad(
            "harmonics",
            options.harmonics as f64,
            "a whole number from 2 to 50",
        );
    }
    if !(options.period > 0.0 && options.period.is_finite()) {
        return bad("period", options.period, "a positive finite time (s)");
    }
    if !(0.0..1.0).contains(&options.margin) {
        return bad("margin", options.margin, "a share in [0, 1)");
    }
    if options.samples < 2 * options.harmonics + 1 {
        return bad(
            "samples",
            options.samples as f64,
            "at least 2 × harmonics + 1 instants a period",
        );
    }
    Ok(())
}

/// The series of a shape (H values of a and H of b per joint, before the rest
/// conditions), stretched to the limits.
struct Shaper {
    harmonics: usize,
    omega: f64,
    margin: f64,
    limits: Vec<[f64; 4]>,
    /// sin(lωt), cos(lωt) on the grid, [point][harmonic].
    grid: Vec<Vec<(f64, f64)>>,
    /// The bound of the grid's miss, relative to a half-range.
    miss: f64,
}

impl Shaper {
    fn new(limits: Vec<[f64; 4]>, options: &ExciteOptions) -> Self {
        let h = options.harmonics;
        let omega = 2.0 * PI / options.period;
        let points = 64 * h;
        let grid = (0..points)
            .map(|k| {
                let t = options.period * k as f64 / points as f64;
                (1..=h).map(|l| (l as f64 * omega * t).sin_cos()).collect()
            })
            .collect();
        let miss = 0.5 * (PI * h as f64 / points as f64).powi(2);
        Shaper {
            harmonics: h,
            omega,
            margin: options.margin,
            limits,
            grid,
            miss,
        }
    }

    /// The series of joint j for a shape x (2H values): rest conditions, stretch, centre.
    fn series(&self, name: &str, j: usize, x: &[f64]) -> JointSeries {
        let h = self.harmonics;
        // Project onto Σ a = 0 and Σ l b = 0.
        let mean = x[..h].iter().sum::<f64>() / h as f64;
        let mut a: Vec<f64> = x[..h].iter().map(|v| v - mean).collect();
        let ls: Vec<f64> = (1..=h).map(|l| l as f64).collect();
        let lb = ls.iter().zip(&x[h..]).map(|(l, b)| l * b).sum::<f64>()
            / ls.iter().map(|l| l * l).sum::<f64>();
        let mut b: Vec<f64> = ls.iter().zip(&x[h..]).map(|(l, v)| v - lb * l).collect();
        // Extremes of the unit-scale polynomials on the grid.
        let (mut lo, mut hi, mut vmax, mut amax) =
            (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64);
        for point in &self.grid {
            let [q, qd, qdd] = sums(&a, &b, self.omega, point.iter().copied());
            lo = lo.min(q);
            hi = hi.max(q);
            vmax = vmax.max(qd.abs());
            amax = amax.max(qdd.abs());
        }
        // Raised by the most a degree-H polynomial can miss between points.
        let half = 0.5 * (hi - lo) * (1.0 + self.miss);
        let (vmax, amax) = (vmax * (1.0 + self.miss), amax * (1.0 + self.miss));
        let [lower, upper, vlim, alim] = self.limits[j];
        let keep = 1.0 - self.margin;
        let by = [
            (0.5 * (upper - lower) * keep / half, "position"),
            (vlim * keep / vmax, "velocity"),
            (alim * keep / amax, "acceleration"),
        ];
        let (scale, bound_by) = by.into_iter().filter(|(s, _)| s.is_finite()).fold(
            (f64::INFINITY, "position"),
            |best, c| {
                if c.0 < best.0 { c } else { best }
            },
        );
        let scale = if scale.is_finite() { scale } else { 0.0 };
        for v in a.iter_mut().chain(b.iter_mut()) {
            *v *= scale;
        }
        let offset = 0.5 * (lower + upper) - scale * 0.5 * (hi + lo);
        let half = scale * half;
        let centre = offset + scale * 0.5 * (hi + lo);
        JointSeries {
            name: name.to_string(),
            offset,
            a,
            b,
            limits: self.limits[j],
            reached: [centre - half, centre + half, scale * vmax, scale * amax],
            bound_by,
        }
    }
}

/// The stacked base regressor's condition number.
struct Criterion {
    rows: SampleRows,
    layout: Layout,
    kept: Vec<usize>,
    samples: usize,
    period: f64,
}

impl Criterion {
    fn condition(&mut self, joints: &[JointSeries]) -> f64 {
        let n = self.layout.n;
        let p = self.layout.unknowns();
        let mut data = [
            DMatrix::zeros(1, n),
            DMatrix::zeros(1, n),
            DMatrix::zeros(1, n),
            DMatrix::zeros(1, n),
        ];
        let width = self.kept.len();
        let mut r = DMatrix::zeros(width, width);
        let mut block = DMatrix::zeros(n, width);
        let mut sample = DMatrix::zeros(n, p + 1);
        for k in 0..self.samples {
            let t = self.period * k as f64 / self.samples as f64;
            let (q, qd, qdd) = state_at(joints, self.period, t);
            for j in 0..n {
                data[0][(0, j)] = q[j];
                data[1][(0, j)] = qd[j];
                data[2][(0, j)] = qdd[j];
            }
            let [q, qd, qdd, tau] = &data;
            self.rows.fill(
                &self.layout,
                DEFAULT_FRICTION_WIDTH,
                0,
                [q, qd, qdd, tau],
                &mut sample,
            );
            for (c, &g) in self.kept.iter().enumerate() {
                block.column_mut(c).copy_from(&sample.column(g));
            }
            qr::absorb(&mut r, &mut block);
        }
        // nalgebra's SVD may loop without end on non-finite entries: refuse those, and bound its sweeps.
        if !r.iter().all(|v| v.is_finite()) {
            return f64::INFINITY;
        }
        let Some(svd) = r.try_svd(false, false, f64::EPSILON, 1000) else {
            return f64::INFINITY;
        };
        let s = svd.singular_values;
        let (top, bottom) = (s.max(), s.min());
        if bottom > 0.0 && top.is_finite() {
            top / bottom
        } else {
            f64::INFINITY
        }
    }
}

/// A standard normal deviate (Box–Muller).
fn gauss(rng: &mut SplitMix64) -> f64 {
    let (u1, u2) = (1.0 - rng.unit(), rng.unit());
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// The exciting trajectory of `model` (see the module documentation).
pub fn excite(model: &ArmModel, options: &ExciteOptions) -> Result<Excitation, ExciteError> {
    let started = Instant::now();
    check(options)?;
    let limits = joint_limits(model, options)?;
    let n = model.dof();
    let h = options.harmonics;
    let shaper = Shaper::new(limits, options);
    let layout = Layout {
        n,
        friction: options.friction,
    };
    let mut kept = reference_base(model).kept;
    if options.friction {
        kept.extend(layout.standard()..layout.standard() + FRICTION_PER_JOINT * n);
    }
    let mut criterion = Criterion {
        rows: SampleRows::new(model),
        layout,
        kept,
        samples: options.samples,
        period: options.period,
    };
    let names: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
    let shape = |x: &DVector<f64>| -> Vec<JointSeries> {
        (0..n)
            .map(|j| shaper.series(names[j], j, &x.as_slice()[2 * h * j..2 * h * (j + 1)]))
            .collect()
    };
    let mut rng = SplitMix64::new(options.seed);
    let mut draws: Vec<(f64, DVector<f64>)> = (0..RANDOM_DRAWS)
        .map(|_| {
            let x = DVector::from_fn(2 * h * n, |_, _| gauss(&mut rng));
            (criterion.condition(&shape(&x)), x)
        })
        .collect();
    draws.sort_by(|a, b| a.0.total_cmp(&b.0));
    let random: Vec<f64> = draws.iter().map(|d| d.0).collect();
    let (mut best, mut x) = draws.swap_remove(0);
    let mut step = 0.3;
    let mut improvements = 0;
    for _ in 0..options.iterations {
        let trial = &x + DVector::from_fn(x.len(), |_, _| step * gauss(&mut rng));
        let c = criterion.condition(&shape(&trial));
        if c < best {
            best = c;
            x = trial;
            improvements += 1;
            step *= 1.5;
        } else {
            step /= 1.5f64.powf(0.25);
        }
    }
    if !best.is_finite() {
        return Err(ExciteError::Unexcited {
            samples: options.samples,
            condition: best,
        });
    }
    Ok(Excitation {
        harmonics: h,
        period: options.period,
        margin: options.margin,
        joints: shape(&x),
        parameters: criterion.kept.len(),
        samples: options.samples,
        condition_number: best,
        random_condition_number: random[RANDOM_DRAWS / 2],
        random_condition_numbers: random,
        iterations: options.iterations,
        improvements,
        seconds: started.elapsed().as_secs_f64(),
    })
}
