//! The LQR-versus-PID trade-off, computed instead of judged by one tuning:
//! the LQR swept over a scale s on the paper's Q (R = I), the PID tuning rule
//! swept over its natural frequency ω (ζ and the integral ratio as set), the
//! Table IV move run for every point on both plants in parallel, and the
//! paper's claim "the LQR settles faster than the PID, without overshoot"
//! judged from the two fronts of settling time against peak torque.

use rayon::prelude::*;
use serde::Serialize;

use crate::audit::Verdict;
use crate::paper::printed_checks::NO_OVERSHOOT_PCT;
use crate::scenario::{
    MoveSetup, PlantKind, Recording, Run, ScenarioError, design_lqr, pid, run_move,
};

/// Points of each sweep.
pub const SWEEP_POINTS: usize = 12;
/// The LQR's scale s on Q spans [0.1, 10], two decades, log-spaced.
pub const LQR_SCALE_RANGE: [f64; 2] = [0.1, 10.0];
/// The PID's ω spans [2, 60] rad/s, log-spaced.
pub const PID_OMEGA_RANGE: [f64; 2] = [2.0, 60.0];

/// One point of a sweep on one plant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TradeoffPoint {
    /// s (LQR) or ω in rad/s (PID).
    pub parameter: f64,
    /// The plant.
    pub plant: &'static str,
    /// 2 % settling time per joint (None: not within the run).
    pub settling_time_s: Vec<Option<f64>>,
    /// Overshoot per joint (%).
    pub overshoot_pct: Vec<Option<f64>>,
    /// Peak |τ| per joint (N m).
    pub peak_torque_nm: Vec<f64>,
    /// ∫ τᵀτ dt (N² m² s).
    pub effort: f64,
}

impl TradeoffPoint {
    fn of(parameter: f64, run: &Run) -> Self {
        let j = &run.metrics.joints;
        TradeoffPoint {
            parameter,
            plant: run.plant.name(),
            settling_time_s: j.iter().map(|m| m.settling_time_s).collect(),
            overshoot_pct: j.iter().map(|m| m.overshoot_pct).collect(),
            peak_torque_nm: j.iter().map(|m| m.peak_torque_nm).collect(),
            effort: run.metrics.effort,
        }
    }

    /// The largest peak torque over the joints (N m).
    pub fn peak_torque(&self) -> f64 {
        self.peak_torque_nm.iter().copied().fold(0.0, f64::max)
    }

    /// The slowest joint's settling time (None when one never settles).
    pub fn slowest_settling(&self) -> Option<f64> {
        self.settling_time_s
            .iter()
            .try_fold(0.0, |m: f64, t| t.map(|t| m.max(t)))
    }

    /// Whether no joint overshoots by more than [`NO_OVERSHOOT_PCT`].
    pub fn overshoot_free(&self) -> bool {
        self.overshoot_pct
            .iter()
            .all(|p| p.is_none_or(|p| p <= NO_OVERSHOOT_PCT))
    }
}

/// Which controller settles first over a range of peak torque.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TorqueRange {
    /// Lower and upper peak torque (N m).
    pub torque_nm: [f64; 2],
    /// "lqr", "pid" or "neither" (neither front settles there).
    pub first: &'static str,
    /// The fronts' slowest-joint settling times at the range's lower end (s).
    pub lqr_settling_s: Option<f64>,
    /// See `lqr_settling_s`.
    pub pid_settling_s: Option<f64>,
}

/// The claim judged from the fronts on one plant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontVerdict {
    /// The plant.
    pub plant: &'static str,
    /// The claim.
    pub claim: String,
    /// holds, holds-if or wrong.
    pub verdict: Verdict,
    /// For holds-if: the torque ranges where it holds.
    pub condition: Option<String>,
    /// The peak torques both sweeps reach (N m).
    pub compared_torque_nm: [f64; 2],
    /// Who settles first, range by range.
    pub ranges: Vec<TorqueRange>,
    /// Whether every LQR point on its front is free of overshoot.
    pub lqr_front_overshoot_free: bool,
}

/// The whole trade-off.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tradeoff {
    /// The LQR sweep, every s on both plants.
    pub lqr: Vec<TradeoffPoint>,
    /// The PID sweep, every ω on both plants.
    pub pid: Vec<TradeoffPoint>,
    /// The claim judged on each plant.
    pub verdict: Vec<FrontVerdict>,
}

/// `SWEEP_POINTS` log-spaced values over `[lo, hi]`.
pub(crate) fn log_spaced([lo, hi]: [f64; 2]) -> Vec<f64> {
    let last = (SWEEP_POINTS - 1) as f64;
    (0..SWEEP_POINTS)
        .map(|k| lo * (hi / lo).powf(k as f64 / last))
        .collect()
}

#[derive(Clone, Copy)]
enum Job {
    Lqr(f64),
    Pid(f64),
}

fn run_job(
    model: &crate::model::ArmModel,
    setup: &MoveSetup,
    job: Job,
    plant: PlantKind,
) -> Result<(bool, TradeoffPoint), ScenarioError> {
    match job {
        Job::Lqr(s) => {
            let mut scaled = setup.clone();
            scaled.weights.q *= s;
            let mut design = design_lqr(model, &scaled)?;
            let u_eq = design.linearization.u_eq.clone();
            let run = run_move(model, &scaled, plant, "lqr", &mut design.lqr, &u_eq)?;
            Ok((true, TradeoffPoint::of(s, &run)))
        }
        Job::Pid(w) => {
            let mut tuned = setup.clone();
            tuned.pid_tuning.omega = w;
            tuned.pid_gains = None;
            let design = design_lqr(model, &tuned)?;
            let mut controller = pid(model, &tuned)?;
            let run = run_move(
                model,
                &tuned,
                plant,
                "pid",
                controller.as_mut(),
                &design.linearization.u_eq,
            )?;
            Ok((false, TradeoffPoint::of(w, &run)))
        }
    }
}

/// The front's slowest-joint settling time at peak torque `p`: the fastest
/// point whose peak torque is at most `p`.
fn front_at(points: &[&TradeoffPoint], p: f64) -> Option<f64> {
    points
        .iter()
        .filter(|x| x.peak_torque() <= p)
        .filter_map(|x| x.slowest_settling())
        .reduce(f64::min)
}

/// Judges the claim on one plant's points.
pub fn judge(plant: &'static str, lqr: &[&TradeoffPoint], pid: &[&TradeoffPoint]) -> FrontVerdict {
    let span = |v: &[&TradeoffPoint]| {
        v.iter()
            .map(|x| x.peak_torque())
            .fold([f64::INFINITY, 0.0], |[a, b], p| [a.min(p), b.max(p)])
    };
    let ([l0, l1], [p0, p1]) = (span(lqr), span(pid));
    let (lo, hi) = (l0.max(p0), l1.min(p1));
    let mut cuts: Vec<f64> = lqr
        .iter()
        .chain(pid)
        .map(|x| x.peak_torque())
        .filter(|&p| p >= lo && p <= hi)
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut ranges: Vec<TorqueRange> = Vec::new();
    for (k, &p) in cuts.iter().enumerate() {
        let end = cuts.get(k + 1).copied().unwrap_or(hi);
        let (tl, tp) = (front_at(lqr, p), front_at(pid, p));
        let first = match (tl, tp) {
            (Some(a), Some(b)) if a < b => "lqr",
            (Some(_), Some(_)) => "pid",
            (Some(_), None) => "lqr",
            (None, Some(_)) => "pid",
            (None, None) => "neither",
        };
        match ranges.last_mut() {
            Some(r) if r.first == first => r.torque_nm[1] = end,
            _ => ranges.push(TorqueRange {
                torque_nm: [p, end],
                first,
                lqr_settling_s: tl,
                pid_settling_s: tp,
            }),
        }
    }
    let on_front = |x: &&&TradeoffPoint| {
        x.slowest_settling()
            .is_some_and(|t| front_at(lqr, x.peak_torque()) == Some(t))
    };
    let lqr_front_overshoot_free = lqr.iter().filter(on_front).all(|x| x.overshoot_free());
    let lqr_wins: Vec<&TorqueRange> = ranges.iter().filter(|r| r.first == "lqr").collect();
    let contested = ranges.iter().filter(|r| r.first != "neither").count();
    let (verdict, condition) =
        if contested > 0 && lqr_wins.len() == contested && lqr_front_overshoot_free {
            (Verdict::Holds, None)
        } else if lqr_wins.is_empty() {
            (Verdict::Wrong, None)
        } else {
            let spans: Vec<String> = lqr_wins
                .iter()
                .map(|r| format!("{:.2}–{:.2} N m", r.torque_nm[0], r.torque_nm[1]))
                .collect();
            (
                Verdict::HoldsIf,
                Some(format!(
                    "the peak torque lies in {}{}",
                    spans.join(" or "),
                    if lqr_front_overshoot_free {
                        ""
                    } else {
                        " (and the LQR's front overshoots somewhere)"
                    }
                )),
            )
        };
    FrontVerdict {
        plant,
        claim: "the LQR settles faster than the PID, without overshoot (at equal peak torque)"
            .into(),
        verdict,
        condition,
        compared_torque_nm: [lo, hi],
        ranges,
        lqr_front_overshoot_free,
    }
}

/// Runs both sweeps on both plants in parallel and judges the claim.
pub fn tradeoff(
    model: &crate::model::ArmModel,
    setup: &MoveSetup,
) -> Result<Tradeoff, ScenarioError> {
    let jobs: Vec<(Job, PlantKind)> = log_spaced(LQR_SCALE_RANGE)
        .into_iter()
        .map(Job::Lqr)
        .chain(log_spaced(PID_OMEGA_RANGE).into_iter().map(Job::Pid))
        .flat_map(|j| [(j, PlantKind::Analytic), (j, PlantKind::Rapier)])
        .collect();
    // The sweep needs each run's metrics only: no files, no progress, and
    // the figure decimation rather than every sample.
    let setup = &MoveSetup {
        recording: Recording {
            decimate: true,
            ..Recording::default()
        },
        ..setup.clone()
    };
    let results: Vec<(bool, TradeoffPoint)> = jobs
        .par_iter()
        .map(|&(job, plant)| run_job(model, setup, job, plant))
        .collect::<Result<_, _>>()?;
    let (lqr, pid): (Vec<_>, Vec<_>) = results.into_iter().partition(|(is_lqr, _)| *is_lqr);
    let lqr: Vec<TradeoffPoint> = lqr.into_iter().map(|(_, p)| p).collect();
    let pid: Vec<TradeoffPoint> = pid.into_iter().map(|(_, p)| p).collect();
    let verdict = [PlantKind::Analytic, PlantKind::Rapier]
        .into_iter()
        .map(|plant| {
            let name = plant.name();
            let l: Vec<&TradeoffPoint> = lqr.iter().filter(|x| x.plant == name).collect();
            let p: Vec<&TradeoffPoint> = pid.iter().filter(|x| x.plant == name).collect();
            judge(name, &l, &p)
        })
        .collect();
    Ok(Tradeoff { lqr, pid, verdict })
}
