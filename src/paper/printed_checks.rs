//! The printed equations and claims that the equations language cannot state,
//! checked by computation: the state matrix A of (36) against the
//! linearisation, the law (41) as printed (without the equilibrium torque)
//! on both plants, and whether the printed M of (16)–(22) is positive definite.

use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;

use crate::audit::Verdict;
use crate::control::{Linearization, linearize_analytic, lqr::StateFeedback};
use crate::dynamics::DynamicsError;
use crate::model::ArmModel;
use crate::paper::printed::PaperPrinted;
use rayon::prelude::*;

use crate::scenario::{MoveSetup, PlantKind, Run, ScenarioError, run_move};

/// Largest overshoot (%) that still counts as "no overshoot": a twentieth of
/// a per cent of the step is far below what the paper's figures resolve.
pub const NO_OVERSHOOT_PCT: f64 = 0.5;

/// The label of runs driven by (41) as printed, u = −K(x − x*).
pub const PRINTED_LAW: &str = "eq41-printed";

/// Samples of θ3 over [−π, π) at which the printed M is tested (the 2–3
/// block depends on θ3 only); θ2 is sampled as often for M11.
pub const DEFINITENESS_SAMPLES: usize = 720;

/// One computed audit item.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComputedItem {
    /// The item id (as in the equations file's naming).
    pub id: String,
    /// What is checked.
    pub what: String,
    /// holds, holds-if or wrong.
    pub verdict: Verdict,
    /// The number the verdict rests on (see `value_means`).
    pub value: f64,
    /// What `value` is.
    pub value_means: String,
    /// For holds-if: the condition under which it holds.
    pub condition: Option<String>,
    /// What the computation found, in a sentence.
    pub note: String,
}

/// How a control law ends a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawOutcome {
    /// The law, as a formula.
    pub law: String,
    /// The run's controller label.
    pub controller: String,
    /// The plant.
    pub plant: &'static str,
    /// q(T) − q* per joint (rad).
    pub final_error_rad: Vec<f64>,
    /// Overshoot per joint (%).
    pub overshoot_pct: Vec<Option<f64>>,
    /// 2 % settling time per joint (None: never settles).
    pub settling_time_s: Vec<Option<f64>>,
}

impl LawOutcome {
    fn of(law: &str, run: &Run) -> Self {
        let j = &run.metrics.joints;
        LawOutcome {
            law: law.to_string(),
            controller: run.controller.clone(),
            plant: run.plant.name(),
            final_error_rad: j.iter().map(|m| m.steady_state_error).collect(),
            overshoot_pct: j.iter().map(|m| m.overshoot_pct).collect(),
            settling_time_s: j.iter().map(|m| m.settling_time_s).collect(),
        }
    }

    /// Every joint settles within the 2 % band and none overshoots by more
    /// than [`NO_OVERSHOOT_PCT`].
    pub fn settles_without_overshoot(&self) -> bool {
        self.settling_time_s.iter().all(Option::is_some)
            && self
                .overshoot_pct
                .iter()
                .all(|p| p.is_none_or(|p| p <= NO_OVERSHOOT_PCT))
    }
}

/// The computed items and the runs behind eq41.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PrintedChecks {
    /// `eq36`, `eq41`, `printed-M.positive-definite`.
    pub items: Vec<ComputedItem>,
    /// The law as printed and the law every LQR run uses, on both plants.
    pub eq41: Vec<LawOutcome>,
}

/// The law every LQR run of the reproduction uses.
pub const LAW_USED: &str = "u = G(q*) − K(x − x*)";
/// (41) as printed.
pub const LAW_PRINTED: &str = "u = −K(x − x*)";

/// (36)'s A read at the equilibrium: [[0, I], [0, 0]]. Its lower-right slot
/// holds the 3×1 vector −M⁻¹[V + G], which is no 3×3 block; at rest V = 0
/// and the linearisation's ∂q̈/∂q̇ vanishes (no damping), so 0 is the reading
/// most favourable to the print.
fn printed_a(n: usize) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a
}

/// Largest |A_lin − A₃₆| and that over the largest |A_lin| entry.
fn a_error(lin: &Linearization) -> (f64, f64) {
    let abs = (&lin.a - printed_a(lin.dof())).amax();
    (abs, abs / lin.a.amax())
}

/// `eq36`: the printed A against the linearisation about the goal, and
/// against the linearisation of the same arm without gravity.
pub fn eq36(
    model: &ArmModel,
    setup: &MoveSetup,
    lin: &Linearization,
    tolerance: f64,
) -> Result<ComputedItem, ScenarioError> {
    let (abs, rel) = a_error(lin);
    let weightless = model.edit().gravity(nalgebra::Vector3::zeros()).build()?;
    let mut dynamics = setup.model.build(&weightless)?;
    let free = linearize_analytic(&weightless, dynamics.as_mut(), &setup.goal)
        .map_err(ScenarioError::from)?;
    let (free_abs, _) = a_error(&free);
    let holds_free = free_abs <= tolerance * free.a.amax();
    let (verdict, condition) = if rel <= tolerance {
        (Verdict::Holds, None)
    } else if holds_free {
        (
            Verdict::HoldsIf,
            Some(format!(
                "there is no gravity (g = 0), which the paper's own G of (27)–(30) contradicts: then A₃₆ is the linearisation (error {free_abs:.1e})"
            )),
        )
    } else {
        (Verdict::Wrong, None)
    };
    Ok(ComputedItem {
        id: "eq36".into(),
        what: "(36)'s A = [[0, I], [0, −M⁻¹(V + G)]] against the linearisation about the goal"
            .into(),
        verdict,
        value: rel,
        value_means: "largest |A_lin − A₃₆| over the largest |A_lin| entry".into(),
        condition,
        note: format!(
            "A₃₆ puts the 3×1 vector −M⁻¹(V + G) in a 3×3 slot (read as 0: V = 0 at rest) and has a zero position block; the linearisation's position block −M⁻¹∂G/∂q has entries up to {abs:.3} /s²; B = [0; M⁻¹] is the linearisation's B"
        ),
    })
}

/// `eq41`: (41) as printed, u = −K(x − x*) with our K, run on both plants;
/// returns the item and the runs (labelled [`PRINTED_LAW`]).
pub fn eq41(
    model: &ArmModel,
    setup: &MoveSetup,
    k: &DMatrix<f64>,
    ours: &[&Run],
) -> Result<(ComputedItem, Vec<LawOutcome>, Vec<Run>), ScenarioError> {
    let n = model.dof();
    let zero = DVector::zeros(n);
    let runs: Vec<Run> = [PlantKind::Analytic, PlantKind::Rapier]
        .par_iter()
        .map(|&plant| {
            let mut law = StateFeedback::new(setup.goal.clone(), zero.clone(), k.clone())?;
            run_move(model, setup, plant, PRINTED_LAW, &mut law, &zero)
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<_, _>>()?;
    let mut outcomes: Vec<LawOutcome> = runs
        .iter()
        .map(|r| LawOutcome::of(LAW_PRINTED, r))
        .collect();
    outcomes.extend(ours.iter().map(|r| LawOutcome::of(LAW_USED, r)));
    let printed_ok = outcomes
        .iter()
        .filter(|o| o.law == LAW_PRINTED)
        .all(LawOutcome::settles_without_overshoot);
    let used_ok = outcomes
        .iter()
        .filter(|o| o.law == LAW_USED)
        .all(LawOutcome::settles_without_overshoot);
    let worst = outcomes
        .iter()
        .filter(|o| o.law == LAW_PRINTED)
        .flat_map(|o| o.final_error_rad.iter().map(|e| e.abs()))
        .fold(0.0, f64::max);
    let analytic = &outcomes[0];
    let (verdict, condition) = match (printed_ok, used_ok) {
        (true, _) => (Verdict::Holds, None),
        (false, true) => (
            Verdict::HoldsIf,
            Some(format!(
                "the equilibrium torque G(q*) is added: {LAW_USED} settles without overshoot on both plants"
            )),
        ),
        (false, false) => (Verdict::Wrong, None),
    };
    let item = ComputedItem {
        id: "eq41".into(),
        what: format!(
            "(41) as printed, {LAW_PRINTED}, brings the arm to the goal without overshoot"
        ),
        verdict,
        value: worst,
        value_means: "largest |q(T) − q*| under the printed law, both plants (rad)".into(),
        condition,
        note: format!(
            "under {LAW_PRINTED} (analytic plant) the final errors are [{}] rad and the overshoots [{}] %",
            analytic
                .final_error_rad
                .iter()
                .map(|e| format!("{e:.4}"))
                .collect::<Vec<_>>()
                .join(", "),
            analytic
                .overshoot_pct
                .iter()
                .map(|p| p.map_or("—".into(), |p| format!("{p:.2}")))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    Ok((item, outcomes, runs))
}

/// `printed-M.positive-definite`: the smallest M11 over (θ2, θ3) and the
/// smallest determinant of the 2–3 block over θ3 of the printed M.
pub fn printed_m_definite(model: &ArmModel) -> Result<ComputedItem, DynamicsError> {
    let printed = PaperPrinted::from_model(model)?;
    let angle = |k: usize| {
        -std::f64::consts::PI + std::f64::consts::TAU * k as f64 / DEFINITENESS_SAMPLES as f64
    };
    let (mut min_det, mut max_det, mut at) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    let mut min_m11 = f64::INFINITY;
    for i in 0..DEFINITENESS_SAMPLES {
        let m = printed.mass(&Vector3::new(0.0, 0.0, angle(i)));
        let det = m[(1, 1)] * m[(2, 2)] - m[(1, 2)] * m[(2, 1)];
        if det < min_det {
            (min_det, at) = (det, angle(i));
        }
        max_det = max_det.max(det);
        for j in 0..DEFINITENESS_SAMPLES {
            min_m11 = min_m11.min(printed.mass(&Vector3::new(0.0, angle(j), angle(i)))[(0, 0)]);
        }
    }
    let definite = min_det > 0.0 && min_m11 > 0.0;
    Ok(ComputedItem {
        id: "printed-M.positive-definite".into(),
        what: "the printed M of (16)–(22) is positive definite, as an inertia must be".into(),
        verdict: if definite {
            Verdict::Holds
        } else {
            Verdict::Wrong
        },
        value: min_det,
        value_means: "smallest det of the printed M's 2–3 block over θ3 (kg² m⁴)".into(),
        condition: None,
        note: format!(
            "over θ3 ∈ [−π, π) the 2–3 block's determinant M22·M33 − M23² lies in [{min_det:.4}, {max_det:.4}] (smallest at θ3 = {at:.2} rad); the smallest M11 over (θ2, θ3) is {min_m11:.4}"
        ),
    })
}
