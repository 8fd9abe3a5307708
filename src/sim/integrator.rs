//! Time integrators for second-order systems q̈ = f(q, q̇).
//!
//! * [`Integrator::Rk4`]: classical fixed-step Runge–Kutta, order 4 (the default).
//! * [`Integrator::SemiImplicitEuler`]: q̇ ← q̇ + h f(q, q̇), then q ← q + h q̇;
//!   symplectic for conservative systems, order 1.
//! * [`Integrator::DormandPrince`]: adaptive Dormand–Prince 5(4) with local
//!   error control, a reference for convergence studies.
//!
//! All work in a caller-owned [`Workspace`], so a step does not allocate.

use nalgebra::DVector;

/// A second-order system q̈ = f(q, q̇), autonomous over one step.
pub trait SecondOrderSystem {
    /// Why an evaluation failed.
    type Error;
    /// Writes q̈ = f(q, q̇) into `qdd`.
    fn acceleration(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), Self::Error>;
}

/// A time-stepping scheme.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Integrator {
    /// Classical Runge–Kutta, fixed step, order 4.
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler, fixed step, order 1.
    SemiImplicitEuler,
    /// Dormand–Prince 5(4), substeps chosen so that the local error stays
    /// below `atol + rtol·|x|` per component (RMS norm).
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// Explicit Runge–Kutta coefficients: stage matrix `a` (lower triangle),
/// weights `b`, and for embedded pairs the weights `e = b − b̂` of the error estimate.
struct Tableau {
    a: &'static [&'static [f64]],
    b: &'static [f64],
    e: &'static [f64],
}

const RK4: Tableau = Tableau {
    a: &[&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]],
    b: &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    e: &[],
};

/// Dormand & Prince (1980), RK5(4)7M.
const DOPRI5: Tableau = Tableau {
    a: &[
        &[],
        &[1.0 / 5.0],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    b: &[
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    e: &[
        35.0 / 384.0 - 5179.0 / 57600.0,
        0.0,
        500.0 / 1113.0 - 7571.0 / 16695.0,
        125.0 / 192.0 - 393.0 / 640.0,
        -2187.0 / 6784.0 + 92097.0 / 339200.0,
        11.0 / 84.0 - 187.0 / 2100.0,
        -1.0 / 40.0,
    ],
};

/// Most stages of any tableau here.
const MAX_STAGES: usize = 7;
/// Substeps the adaptive integrator may take within one step before giving up.
const MAX_SUBSTEPS: usize = 100_000;

/// Scratch space for [`Integrator::step`], sized for one system.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Stage velocities k_q,i = q̇ at stage i.
    kq: Vec<DVector<f64>>,
    /// Stage accelerations k_v,i = f at stage i.
    kv: Vec<DVector<f64>>,
    q_stage: DVector<f64>,
    qd_stage: DVector<f64>,
    /// Last accepted adaptive substep, reused as the next first guess (0: none yet).
    h_adaptive: f64,
}

impl Workspace {
    /// Scratch for a system with `n` coordinates.
    pub fn new(n: usize) -> Self {
        Workspace {
            kq: vec![DVector::zeros(n); MAX_STAGES],
            kv: vec![DVector::zeros(n); MAX_STAGES],
            q_stage: DVector::zeros(n),
            qd_stage: DVector::zeros(n),
            h_adaptive: 0.0,
        }
    }
}

/// Why the adaptive integrator stopped, or the system's own error.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StepError<E> {
    /// The system could not be evaluated.
    System(E),
    /// The error control could not meet the tolerance (non-finite state or
    /// too many substeps); the state is left where the last accepted substep ended.
    ToleranceNotMet {
        /// Substep length at which it gave up (s).
        h: f64,
    },
}

impl Integrator {
    /// Advances (q, q̇) by `dt` in place.
    pub fn step<S: SecondOrderSystem>(
        &self,
        system: &mut S,
        q: &mut DVector<f64>,
        qd: &mut DVector<f64>,
        dt: f64,
        ws: &mut Workspace,
    ) -> Result<(), StepError<S::Error>> {
        match *self {
            Integrator::Rk4 => {
                stages(&RK4, system, q, qd, dt, ws).map_err(StepError::System)?;
                combine(RK4.b, q, qd, dt, ws);
                Ok(())
            }
            Integrator::SemiImplicitEuler => {
                system
                    .acceleration(q, qd, &mut ws.kv[0])
                    .map_err(StepError::System)?;
                qd.axpy(dt, &ws.kv[0], 1.0);
                q.axpy(dt, qd, 1.0);
                Ok(())
            }
            Integrator::DormandPrince { rtol, atol } => {
                dormand_prince(system, q, qd, dt, rtol, atol, ws)
            }
        }
    }
}

/// Evaluates the stages k_i = (q̇_i, f(q_i, q̇_i)) of `tab` at (q, q̇) with step `h`.
fn stages<S: SecondOrderSystem>(
    tab: &Tableau,
    system: &mut S,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    h: f64,
    ws: &mut Workspace,
) -> Result<(), S::Error> {
    for (i, row) in tab.a.iter().enumerate() {
        ws.q_stage.copy_from(q);
        ws.qd_stage.copy_from(qd);
        for (j, &a) in row.iter().enumerate() {
            if a != 0.0 {
                ws.q_stage.axpy(h * a, &ws.kq[j], 1.0);
                ws.qd_stage.axpy(h * a, &ws.kv[j], 1.0);
            }
        }
        ws.kq[i].copy_from(&ws.qd_stage);
        system.acceleration(&ws.q_stage, &ws.qd_stage, &mut ws.kv[i])?;
    }
    Ok(())
}

/// x ← x + h Σ w_i k_i.
fn combine(weights: &[f64], q: &mut DVector<f64>, qd: &mut DVector<f64>, h: f64, ws: &Workspace) {
    for (i, &w) in weights.iter().enumerate() {
        if w != 0.0 {
            q.axpy(h * w, &ws.kq[i], 1.0);
            qd.axpy(h * w, &ws.kv[i], 1.0);
        }
    }
}

/// RMS over all components of (Σ e_i k_i h) / (atol + rtol |x|).
fn error_norm(
    q: &DVector<f64>,
    qd: &DVector<f64>,
    h: f64,
    rtol: f64,
    atol: f64,
    ws: &Workspace,
) -> f64 {
    let mut sum = 0.0;
    for (x, k) in [(q, &ws.kq), (qd, &ws.kv)] {
        for c in 0..x.len() {
            let err: f64 = DOPRI5
                .e
                .iter()
                .zip(k.iter())
                .map(|(e, ki)| e * ki[c])
                .sum::<f64>()
                * h;
            let scale = atol + rtol * x[c].abs();
            sum += (err / scale).powi(2);
        }
    }
    (sum / (2 * q.len()).max(1) as f64).sqrt()
}

fn dormand_prince<S: SecondOrderSystem>(
    system: &mut S,
    q: &mut DVector<f64>,
    qd: &mut DVector<f64>,
    dt: f64,
    rtol: f64,
    atol: f64,
    ws: &mut Workspace,
) -> Result<(), StepError<S::Error>> {
    let mut done = 0.0;
    let mut h = if ws.h_adaptive > 0.0 {
        ws.h_adaptive.min(dt)
    } else {
        dt
    };
    for _ in 0..MAX_SUBSTEPS {
        let remaining = dt - done;
        if remaining <= dt * 1e-14 {
            return Ok(());
        }
        let last = h >= remaining;
        let h_try = if last { remaining } else { h };
        stages(&DOPRI5, system, q, qd, h_try, ws).map_err(StepError::System)?;
        let err = error_norm(q, qd, h_try, rtol, atol, ws);
        // Standard controller: safety 0.9, growth limited to [0.2, 5].
        let factor = if err > 0.0 {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        } else {
            5.0
        };
        if !err.is_finite() {
            h = h_try * 0.2;
            continue;
        }
        if err <= 1.0 {
            combine(DOPRI5.b, q, qd, h_try, ws);
            done = if last { dt } else { done + h_try };
            if !last {
                ws.h_adaptive = h_try * factor;
            }
        }
        h = h_try * factor;
    }
    Err(StepError::ToleranceNotMet { h })
}
