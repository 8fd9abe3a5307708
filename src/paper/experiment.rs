//! The paper's whole closed-loop experiment: Table IV's move under its LQR
//! (eqs 38–44) and a PID, on the analytic plant and on the Rapier plant, set
//! against what the paper claims.

use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;
use thiserror::Error;

use crate::audit::AuditOptions;
use crate::audit::Verdict;
use crate::control::{Lqr, PidRule, PidTuning, linearize_analytic, lqr::StateFeedback};
use crate::dynamics::DynamicsError;
use crate::model::ArmModel;
use crate::number::Num;
use crate::paper::printed_checks::{
    NO_OVERSHOOT_PCT, PrintedChecks, eq36, eq41, printed_m_definite,
};
use crate::paper::tradeoff::{Tradeoff, tradeoff};
use crate::paper::{Branch, ClosedForm, NotSpherical, SphericalArm, Unreachable, spherical_ik};
use crate::scenario::{
    ControllerKind, Gains, LqrDesign, MoveSetup, PlantKind, Run, ScenarioError, design_lqr,
    run_move, run_moves,
};

/// Why the paper's experiment could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// A move failed.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A Table IV point is out of reach.
    #[error(transparent)]
    Unreachable(#[from] Unreachable),
    /// The arm is not the paper's.
    #[error(transparent)]
    NotSpherical(#[from] NotSpherical),
    /// The printed model could not be bound to the arm.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The run is shorter than one time step.
    #[error("a run of {} s is shorter than one step of dt = {} s: lengthen --duration or shorten --dt", Num(*duration), Num(*dt))]
    ShorterThanStep {
        /// The run's length (s).
        duration: f64,
        /// The time step (s).
        dt: f64,
    },
}

/// Table IV's Cartesian start and goal (cm as printed, here in m).
pub const TABLE_IV_START: [f64; 3] = [0.10, 0.10, 0.10];
/// See [`TABLE_IV_START`].
pub const TABLE_IV_GOAL: [f64; 3] = [0.15, 0.25, 0.20];
/// Table IV's joint angles, as printed (rad); 0.7854 is the print's π/4.
#[allow(clippy::approx_constant)]
pub const TABLE_IV_START_Q: [f64; 3] = [0.7854, -1.6280, 1.6264];
/// See [`TABLE_IV_START_Q`].
pub const TABLE_IV_GOAL_Q: [f64; 3] = [1.0304, -0.3373, 0.3349];
/// The gain K of eq. (44), as printed.
pub const PRINTED_K: [[f64; 6]; 3] = [
    [100.0, 0.0, 0.0, 325.32, 0.0, 0.0],
    [0.0, 100.0, 0.0, 0.0, 316.35, 102.11],
    [0.0, 0.0, 100.0, 0.0, 102.11, 112.14],
];
/// Settling times the paper reads off Figs 7 and 8 (s), per joint.
pub const CLAIMED_LQR_SETTLING: [f64; 3] = [1.2, 1.2, 1.5];
/// See [`CLAIMED_LQR_SETTLING`].
pub const CLAIMED_PID_SETTLING: [f64; 3] = [1.8, 1.8, 2.1];
/// How far a settling time may sit from a claim read off a figure (s): the
/// paper gives one decimal.
pub const CLAIM_READING: f64 = 0.1;

/// How much longer than the others the printed gain's run lasts.
pub const PRINTED_K_RUN_FACTOR: f64 = 5.0;

/// One end of Table IV: the target, our IK, and the printed angles.
#[derive(Debug, Clone, Serialize)]
pub struct TableIvPoint {
    /// The Cartesian point (m).
    pub target: [f64; 3],
    /// Our closed-form IK, elbow-down.
    pub q: Vec<f64>,
    /// The printed angles.
    pub printed_q: [f64; 3],
    /// Largest |ours − printed| (rad).
    pub max_difference: f64,
}

fn table_iv_point(
    arm: &SphericalArm,
    target: [f64; 3],
    printed: [f64; 3],
) -> Result<TableIvPoint, ExperimentError> {
    let q = spherical_ik(arm, &Vector3::from(target), Branch::ElbowDown, 0.0)?;
    let max_difference = q
        .iter()
        .zip(printed)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Ok(TableIvPoint {
        target,
        q: q.to_vec(),
        printed_q: printed,
        max_difference,
    })
}

/// The printed gain against ours and what it implies.
#[derive(Debug, Clone, Serialize)]
pub struct GainComparison {
    /// diag Q and diag R used.
    pub q_diagonal: Vec<f64>,
    /// See `q_diagonal`.
    pub r_diagonal: Vec<f64>,
    /// Whether torques were clamped.
    pub saturation: bool,
    /// Our K (rows), from `recursive`.
    pub k: Vec<Vec<f64>>,
    /// Largest |K_recursive − K_closed-form|.
    pub k_closed_form_difference: f64,
    /// The printed K (44).
    pub printed_k: [[f64; 6]; 3],
    /// ‖K_ours − K_printed‖_F / ‖K_printed‖_F.
    pub relative_difference: f64,
    /// Closed-loop poles (re, im).
    pub poles: Vec<[f64; 2]>,
    /// CARE residual (absolute and relative).
    pub care_residual: f64,
    /// See `care_residual`.
    pub care_relative_residual: f64,
    /// The inertia M the printed K implies if it were the LQR gain of the
    /// gravity-free double integrator q̈ = M⁻¹u (solving Kpᵀ R M + M R Kp =
    /// Kdᵀ R Kd − Qv), rows.
    pub implied_inertia: Vec<Vec<f64>>,
    /// Our M at the goal, rows.
    pub inertia_at_goal: Vec<Vec<f64>>,
    /// ‖Kpᵀ R Kp − Qp‖ / ‖Qp‖ of the printed position block (0 when it is
    /// the LQR position gain of some double integrator).
    pub printed_position_block_residual: f64,
    /// The equilibrium (θ2, θ3) whose LQR gain is closest to the printed K, on
    /// a grid over [−π, π]², and the relative distance there.
    pub nearest_equilibrium: [f64; 2],
    /// See `nearest_equilibrium`.
    pub nearest_relative_difference: f64,
    /// The largest relative distance over the same grid: with the smallest,
    /// the range of the distance over equilibria.
    pub farthest_relative_difference: f64,
}

/// A claim of the paper against what the closed loop does here.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// What is claimed.
    pub what: String,
    /// The claimed value.
    pub claimed: f64,
    /// Ours (None: never settles).
    pub ours: Option<f64>,
    /// holds, holds-if or wrong.
    pub verdict: Verdict,
    /// Why, for holds-if.
    pub condition: Option<String>,
}

/// The paper's whole closed-loop experiment.
pub struct PaperExperiment {
    /// Table IV start.
    pub start: TableIvPoint,
    /// Table IV goal.
    pub goal: TableIvPoint,
    /// Our K against the printed one.
    pub gain: GainComparison,
    /// LQR and PID on both plants, and the printed K on the analytic plant.
    pub runs: Vec<Run>,
    /// The paper's claims, judged.
    pub claims: Vec<Claim>,
    /// The printed items checked by computation (36), (41) and M's definiteness.
    pub checks: PrintedChecks,
    /// The LQR and PID sweeps and the claim judged from their fronts.
    pub tradeoff: Tradeoff,
    /// The gains of the LQR and PID runs.
    pub gains: Gains,
    /// The setup used.
    pub setup: MoveSetup,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// Solves Kpᵀ R M + M R Kp = X for M (Kronecker form; n ≤ a few dozen).
fn implied_inertia(kp: &DMatrix<f64>, r: &DMatrix<f64>, x: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = kp.nrows();
    let left = kp.transpose() * r;
    let right = r * kp;
    let eye = DMatrix::<f64>::identity(n, n);
    let op = eye.kronecker(&left) + right.transpose().kronecker(&eye);
    let vec_x = DVector::from_column_slice(x.as_slice());
    let vec_m = op.lu().solve(&vec_x)?;
    Some(DMatrix::from_column_slice(n, n, vec_m.as_slice()))
}

fn compare_gain(
    model: &ArmModel,
    setup: &MoveSetup,
    design: &LqrDesign,
) -> Result<GainComparison, ScenarioError> {
    let n = model.dof();
    let printed = DMatrix::from_fn(n, 2 * n, |i, j| PRINTED_K[i][j]);
    let ours = design.lqr.gain();
    let mut closed = ClosedForm::from_model(model)?;
    let closed_design = Lqr::design(
        &linearize_analytic(model, &mut closed, &setup.goal)?,
        &setup.weights,
    )?;
    let (w, r) = (&setup.weights.q, &setup.weights.r);
    let kp = printed.columns(0, n).into_owned();
    let kd = printed.columns(n, n).into_owned();
    let qp = w.view((0, 0), (n, n)).into_owned();
    let qv = w.view((n, n), (n, n)).into_owned();
    let implied = implied_inertia(&kp, r, &(kd.transpose() * r * &kd - qv))
        .unwrap_or_else(|| DMatrix::zeros(n, n));
    let mut m = DMatrix::zeros(n, n);
    setup.model.build(model)?.mass_matrix(&setup.goal, &mut m)?;
    // The nearest equilibrium: K depends on θ2, θ3 only (M and ∂G/∂q do).
    let mut reference = setup.model.build(model)?;
    let grid = 24;
    let mut nearest = ([0.0, 0.0], f64::INFINITY);
    let mut farthest: f64 = 0.0;
    for i in 0..grid {
        for j in 0..grid {
            let t2 = -std::f64::consts::PI + std::f64::consts::TAU * (i as f64 + 0.5) / grid as f64;
            let t3 = -std::f64::consts::PI + std::f64::consts::TAU * (j as f64 + 0.5) / grid as f64;
            let q = DVector::from_row_slice(&[setup.goal[0], t2, t3]);
            let Ok(lin) = linearize_analytic(model, reference.as_mut(), &q) else {
                continue;
            };
            let Ok(lqr) = Lqr::design(&lin, &setup.weights) else {
                continue;
            };
            let d = (lqr.gain() - &printed).norm() / printed.norm();
            farthest = farthest.max(d);
            if d < nearest.1 {
                nearest = ([t2, t3], d);
            }
        }
    }
    let care = design.lqr.care();
    Ok(GainComparison {
        q_diagonal: w.diagonal().iter().copied().collect(),
        r_diagonal: r.diagonal().iter().copied().collect(),
        saturation: setup.saturation,
        k: rows(ours),
        k_closed_form_difference: (ours - closed_design.gain()).amax(),
        printed_k: PRINTED_K,
        relative_difference: (ours - &printed).norm() / printed.norm(),
        poles: care.poles.iter().map(|p| [p.re, p.im]).collect(),
        care_residual: care.residual,
        care_relative_residual: care.relative_residual,
        implied_inertia: rows(&implied),
        inertia_at_goal: rows(&m),
        printed_position_block_residual: (kp.transpose() * r * &kp - &qp).norm() / qp.norm(),
        nearest_equilibrium: nearest.0,
        nearest_relative_difference: nearest.1,
        farthest_relative_difference: farthest,
    })
}

fn settling(run: &Run, joint: usize) -> Option<f64> {
    run.metrics.joints[joint].settling_time_s
}

fn judge_claims(runs: &[Run], tradeoff: &Tradeoff, setup: &MoveSetup) -> Vec<Claim> {
    let find = |c: &str| {
        runs.iter()
            .find(|r| r.plant == PlantKind::Analytic && r.controller == c)
    };
    let mut claims = Vec::new();
    if let Some(lqr) = find("lqr") {
        for (j, &claimed) in CLAIMED_LQR_SETTLING.iter().enumerate() {
            let ours = settling(lqr, j);
            let close = ours.is_some_and(|t| (t - claimed).abs() <= CLAIM_READING);
            claims.push(Claim {
                what: format!("LQR settling time of θ{} (s)", j + 1),
                claimed,
                ours,
                verdict: if close {
                    Verdict::Holds
                } else {
                    Verdict::Wrong
                },
                condition: None,
            });
        }
        let overshoot = lqr
            .metrics
            .joints
            .iter()
            .filter_map(|m| m.overshoot_pct)
            .fold(0.0, f64::max);
        claims.push(Claim {
            what: "LQR: no overshoot on any joint (largest overshoot, %)".into(),
            claimed: 0.0,
            ours: Some(overshoot),
            verdict: if overshoot <= NO_OVERSHOOT_PCT {
                Verdict::Holds
            } else {
                Verdict::Wrong
            },
            condition: None,
        });
    }
    if let Some(pid) = find("pid") {
        for (j, &claimed) in CLAIMED_PID_SETTLING.iter().enumerate() {
            let ours = settling(pid, j);
            // The paper prints no PID gains: the claim holds for the tuning
            // rule's ω between adjacent sweep points whose settling times
            // bracket the claim (within its reading).
            let points: Vec<(f64, f64)> = tradeoff
                .pid
                .iter()
                .filter(|p| p.plant == PlantKind::Analytic.name())
                .filter_map(|p| Some((p.parameter, p.settling_time_s[j]?)))
                .collect();
            let matching: Vec<String> = points
                .windows(2)
                .filter(|w| {
                    let (lo, hi) = (w[0].1.min(w[1].1), w[0].1.max(w[1].1));
                    lo <= claimed + CLAIM_READING && hi >= claimed - CLAIM_READING
                })
                .map(|w| {
                    format!(
                        "{:.1}–{:.1} rad/s ({:.2} s at {:.1}, {:.2} s at {:.1})",
                        w[0].0, w[1].0, w[0].1, w[0].0, w[1].1, w[1].0
                    )
                })
                .collect();
            let default = format!(
                "the default ω = {} rad/s gives {}",
                setup.pid_tuning.omega,
                ours.map_or("no settling".to_string(), |t| format!("{t:.3} s"))
            );
            claims.push(Claim {
                what: format!("PID settling time of θ{} (s)", j + 1),
                claimed,
                ours,
                verdict: if matching.is_empty() {
                    Verdict::Wrong
                } else {
                    Verdict::HoldsIf
                },
                condition: Some(if matching.is_empty() {
                    format!("no two adjacent ω of the sweep bracket it within ±{CLAIM_READING} s; {default}")
                } else {
                    format!(
                        "the PID is tuned with ω in {} (ζ = {}; the paper prints no PID gains); {default}",
                        matching.join(" or "),
                        setup.pid_tuning.zeta
                    )
                }),
            });
        }
    }
    claims
}

/// The printed gain (44) on the analytic plant, about the goal with u* = G(q*).
/// Its velocity block is heavy for this arm's inertia, so its slow poles get
/// [`PRINTED_K_RUN_FACTOR`] times as long to show their settling time.
fn printed_k_run(
    model: &ArmModel,
    setup: &MoveSetup,
    u_eq: &DVector<f64>,
) -> Result<Run, ScenarioError> {
    let printed = DMatrix::from_fn(3, 6, |i, j| PRINTED_K[i][j]);
    let mut printed_k = StateFeedback::new(setup.goal.clone(), u_eq.clone(), printed)?;
    let long = MoveSetup {
        duration: PRINTED_K_RUN_FACTOR * setup.duration,
        ..setup.clone()
    };
    run_move(
        model,
        &long,
        PlantKind::Analytic,
        "printed-k",
        &mut printed_k,
        u_eq,
    )
}

/// Runs the paper's experiment on its arm with `setup`'s dt, duration and
/// options (start and goal are replaced by Table IV's).
pub fn paper_experiment(
    model: &ArmModel,
    base: &MoveSetup,
) -> Result<PaperExperiment, ExperimentError> {
    // Options that cannot work are refused before any of the 52 runs.
    if base.duration.is_nan() || base.duration < base.dt {
        return Err(ExperimentError::ShorterThanStep {
            duration: base.duration,
            dt: base.dt,
        });
    }
    base.recording
        .samples(base.dt, base.duration)
        .map_err(ScenarioError::from)?;
    let arm = SphericalArm::from_model(model)?;
    let start = table_iv_point(&arm, TABLE_IV_START, TABLE_IV_START_Q)?;
    let goal = table_iv_point(&arm, TABLE_IV_GOAL, TABLE_IV_GOAL_Q)?;
    // The paper's PID is one loop per joint ("three feedback loops" for its
    // 3 DoF): the per-joint rule, whatever the base's.
    let setup = MoveSetup {
        start: DVector::from_vec(start.q.clone()),
        goal: DVector::from_vec(goal.q.clone()),
        pid_tuning: PidTuning {
            rule: PidRule::PerJoint,
            ..base.pid_tuning
        },
        ..base.clone()
    };
    let design = design_lqr(model, &setup)?;
    let gain = compare_gain(model, &setup, &design)?;
    let u_eq = design.linearization.u_eq.clone();
    // The sweep, the moves and the printed gain's run are independent: they
    // run side by side (rayon), each run on its own plant.
    let (tradeoff, moves) = rayon::join(
        || tradeoff(model, &setup),
        || {
            rayon::join(
                || {
                    run_moves(
                        model,
                        &setup,
                        &[PlantKind::Analytic, PlantKind::Rapier],
                        &[ControllerKind::Lqr, ControllerKind::Pid],
                    )
                },
                || printed_k_run(model, &setup, &u_eq),
            )
        },
    );
    let (moves, printed_k) = moves;
    let mut runs = moves?;
    runs.push(printed_k?);
    let lqr_runs: Vec<&Run> = runs.iter().filter(|r| r.controller == "lqr").collect();
    let (eq41_item, eq41_outcomes, eq41_runs) = eq41(model, &setup, design.lqr.gain(), &lqr_runs)?;
    let checks = PrintedChecks {
        items: vec![
            eq36(
                model,
                &setup,
                &design.linearization,
                AuditOptions::default().tolerance,
            )?,
            eq41_item,
            printed_m_definite(model)?,
        ],
        eq41: eq41_outcomes,
    };
    runs.extend(eq41_runs);
    let tradeoff = tradeoff?;
    let claims = judge_claims(&runs, &tradeoff, &setup);
    Ok(PaperExperiment {
        start,
        goal,
        gain,
        runs,
        claims,
        checks,
        tradeoff,
        gains: Gains::of(model, &setup)?,
        setup,
    })
}
