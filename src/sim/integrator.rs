//! Time integrators for second-order systems q̈ = f(q, q̇).
//!
//! * [`Integrator::Rk4`]: classical fixed-step Runge–Kutta, order 4 (the default).
//! * [`Integrator::SemiImplicitEuler`]: q̇ ← q̇ + h f(q, q̇), then q ← q + h q̇;
//!   symplectic for conservative systems, order 1.
//! * [`Integrator::DormandPrince`]: adaptive Dormand–Prince 5(4) with local
//!   error control, a reference for convergence studies.
//! * [`Integrator::Rodas4`]: Hairer & Wanner's Rosenbrock method RODAS4,
//!   fixed step, order 4, L-stable and stiffly accurate: linearly implicit
//!   in the system's Jacobian, so a decaying mode of any rate (a light
//!   link's joint damping d/I) is damped at any h·|λ|, where RK4 needs
//!   h·|λ| ≤ 2.79.
//!
//! All work in a caller-owned [`Workspace`], so a step does not allocate.

use nalgebra::{DMatrix, DVector};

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

    /// ∂f/∂q into `dq` and ∂f/∂q̇ into `dqd` at (q, q̇), for the linearly
    /// implicit [`Integrator::Rodas4`] (the others never ask). The default
    /// differences [`acceleration`](Self::acceleration) centrally with the
    /// step h = ∛ε·max(1, |x_j|) of the dynamics models' own differences
    /// (truncation and rounding both about ε^(2/3) of f's scale), and
    /// allocates; a system on a hot path gives its analytic derivatives.
    fn jacobian(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        dq: &mut DMatrix<f64>,
        dqd: &mut DMatrix<f64>,
    ) -> Result<(), Self::Error> {
        crate::dynamics::central_jacobian(|x, qdd| self.acceleration(x, qd, qdd), q, dq)?;
        crate::dynamics::central_jacobian(|x, qdd| self.acceleration(q, x, qdd), qd, dqd)
    }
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
    /// RODAS4 (Hairer & Wanner, *Solving ODEs II*, §IV.7): a Rosenbrock
    /// method, fixed step, order 4, L-stable and stiffly accurate. Each step
    /// takes the system's [`jacobian`](SecondOrderSystem::jacobian) once,
    /// one LU of an n×n matrix and six evaluations of f.
    Rodas4,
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

/// A Rosenbrock method for an autonomous system in the form of Hairer's
/// `rodas.f` and KPP: with G = I/(hγ) − J,
/// Yᵢ = Y₀ + Σⱼ aᵢⱼ Kⱼ, G Kᵢ = F(Yᵢ) + Σⱼ (cᵢⱼ/h) Kⱼ, Y₁ = Y₀ + Σⱼ mⱼ Kⱼ
/// (the Kᵢ are increments, already multiplied by h).
struct Rosenbrock {
    gamma: f64,
    a: &'static [&'static [f64]],
    c: &'static [&'static [f64]],
    m: &'static [f64],
}

/// RODAS4's coefficients as `rodas.f` (METH = 1) gives them, in KPP's
/// transcription; the last two stages make it stiffly accurate (m is the
/// sixth row of a plus 1 on the sixth stage, so Y₁ = Y₆ + K₆).
const RODAS4: Rosenbrock = Rosenbrock {
    gamma: 0.25,
    a: &[
        &[],
        &[1.544],
        &[0.946_678_528_081_582_6, 0.255_701_169_898_328_4],
        &[
            3.314_825_187_068_521,
            2.896_124_015_972_201,
            0.998_641_913_997_781_7,
        ],
        &[
            1.221_224_509_226_641,
            6.019_134_481_288_629,
            12.537_083_329_320_87,
            -0.687_886_036_105_895,
        ],
        &[
            1.221_224_509_226_641,
            6.019_134_481_288_629,
            12.537_083_329_320_87,
            -0.687_886_036_105_895,
            1.0,
        ],
    ],
    c: &[
        &[],
        &[-5.6688],
        &[-2.430_093_356_833_875, -0.206_359_915_709_191_5],
        &[
            -0.107_352_905_815_137_5,
            -9.594_562_251_023_355,
            -20.470_286_148_096_16,
        ],
        &[
            7.496_443_313_967_647,
            -10.246_804_314_643_52,
            -33.999_903_528_199_05,
            11.708_908_932_061_6,
        ],
        &[
            8.083_246_795_921_522,
            -7.981_132_988_064_893,
            -31.521_594_328_743_71,
            16.319_305_431_231_36,
            -6.058_818_238_834_054,
        ],
    ],
    m: &[
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        1.0,
        1.0,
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
    /// The Rosenbrock step's ∂f/∂q and ∂f/∂q̇.
    dq: DMatrix<f64>,
    dqd: DMatrix<f64>,
    /// Its reduced matrix S = g² I − g ∂f/∂q̇ − ∂f/∂q (g = 1/(hγ)), LU-factored in place.
    lu: DMatrix<f64>,
    pivots: Vec<usize>,
    /// A stage's right-hand side (q and q̇ parts) and ∂f/∂q times its q part.
    rq: DVector<f64>,
    rv: DVector<f64>,
    arq: DVector<f64>,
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
            dq: DMatrix::zeros(n, n),
            dqd: DMatrix::zeros(n, n),
            lu: DMatrix::zeros(n, n),
            pivots: vec![0; n],
            rq: DVector::zeros(n),
            rv: DVector::zeros(n),
            arq: DVector::zeros(n),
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
    /// The linearly implicit step's matrix I − γhJ is singular (or not
    /// finite) at this step: the Jacobian has a growing mode of rate 1/(γh).
    Singular {
        /// The step length (s).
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
            Integrator::Rodas4 => rosenbrock(&RODAS4, system, q, qd, dt, ws),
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

/// One step of the Rosenbrock method `tab` on x = (q, q̇), x' = F(x) =
/// (q̇, f(q, q̇)), whose Jacobian J = [[0, I], [∂f/∂q, ∂f/∂q̇]] is taken once
/// at the step's start. G K = R splits into n×n solves: with g = 1/(hγ),
/// g K_q − K_v = R_q and −∂f/∂q K_q + (g − ∂f/∂q̇) K_v = R_v give
/// S K_v = g R_v + ∂f/∂q R_q, S = g² I − g ∂f/∂q̇ − ∂f/∂q, and
/// K_q = (R_q + K_v)/g.
fn rosenbrock<S: SecondOrderSystem>(
    tab: &Rosenbrock,
    system: &mut S,
    q: &mut DVector<f64>,
    qd: &mut DVector<f64>,
    h: f64,
    ws: &mut Workspace,
) -> Result<(), StepError<S::Error>> {
    system
        .jacobian(q, qd, &mut ws.dq, &mut ws.dqd)
        .map_err(StepError::System)?;
    let g = 1.0 / (h * tab.gamma);
    for ((s, b), a) in ws.lu.iter_mut().zip(ws.dqd.iter()).zip(ws.dq.iter()) {
        *s = -g * b - a;
    }
    for i in 0..q.len() {
        ws.lu[(i, i)] += g * g;
    }
    if !lu_in_place(&mut ws.lu, &mut ws.pivots) {
        return Err(StepError::Singular { h });
    }
    for (i, (row, c_row)) in tab.a.iter().zip(tab.c).enumerate() {
        ws.q_stage.copy_from(q);
        ws.qd_stage.copy_from(qd);
        for (j, &a) in row.iter().enumerate() {
            if a != 0.0 {
                ws.q_stage.axpy(a, &ws.kq[j], 1.0);
                ws.qd_stage.axpy(a, &ws.kv[j], 1.0);
            }
        }
        system
            .acceleration(&ws.q_stage, &ws.qd_stage, &mut ws.rv)
            .map_err(StepError::System)?;
        ws.rq.copy_from(&ws.qd_stage);
        for (j, &c) in c_row.iter().enumerate() {
            ws.rq.axpy(c / h, &ws.kq[j], 1.0);
            ws.rv.axpy(c / h, &ws.kv[j], 1.0);
        }
        ws.arq.gemv(1.0, &ws.dq, &ws.rq, 0.0);
        let kv = &mut ws.kv[i];
        kv.copy_from(&ws.arq);
        kv.axpy(g, &ws.rv, 1.0);
        lu_solve(&ws.lu, &ws.pivots, kv);
        let kq = &mut ws.kq[i];
        kq.copy_from(&ws.rq);
        kq.axpy(1.0 / g, &ws.kv[i], 1.0 / g);
    }
    for (j, &m) in tab.m.iter().enumerate() {
        q.axpy(m, &ws.kq[j], 1.0);
        qd.axpy(m, &ws.kv[j], 1.0);
    }
    Ok(())
}

/// LU factorisation with partial pivoting of the square `a` in place (L's
/// unit diagonal implied), the row swaps in `pivots`; false when a pivot is
/// zero or not finite.
fn lu_in_place(a: &mut DMatrix<f64>, pivots: &mut [usize]) -> bool {
    let n = a.nrows();
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if a[(i, k)].abs() > a[(p, k)].abs() {
                p = i;
            }
        }
        let pivot = a[(p, k)];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        pivots[k] = p;
        a.swap_rows(k, p);
        for i in k + 1..n {
            let l = a[(i, k)] / pivot;
            a[(i, k)] = l;
            for j in k + 1..n {
                let u = a[(k, j)];
                a[(i, j)] -= l * u;
            }
        }
    }
    true
}

/// Solves A x = b in place with the factors of [`lu_in_place`].
fn lu_solve(lu: &DMatrix<f64>, pivots: &[usize], b: &mut DVector<f64>) {
    let n = b.len();
    for (k, &p) in pivots.iter().enumerate() {
        b.swap_rows(k, p);
    }
    for i in 1..n {
        let s: f64 = (0..i).map(|j| lu[(i, j)] * b[j]).sum();
        b[i] -= s;
    }
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| lu[(i, j)] * b[j]).sum();
        b[i] = (b[i] - s) / lu[(i, i)];
    }
}
