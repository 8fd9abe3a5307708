//! The reproduction report: the paper's experiment and the audit of its
//! printed equations as JSON, Markdown, CSV runs and SVG figures.

use std::path::PathBuf;

use serde_json::{Value, json};
use thiserror::Error;

use crate::audit::{AuditReport, Verdict};
use crate::number::sig;
use crate::output::plot::{PlotError, Series, plot_response, plot_torques};
use crate::output::runs::{WriteError, run_csvs};
use crate::output::scatter::{Level, PointSet, plot_points};
use crate::output::{OutputDir, OutputError, write_atomic};
use crate::paper::experiment::{
    CLAIM_READING, CLAIMED_LQR_SETTLING, CLAIMED_PID_SETTLING, PaperExperiment, TABLE_IV_GOAL_Q,
};
use crate::paper::printed_checks::{LAW_PRINTED, LAW_USED, PrintedChecks};
use crate::paper::tradeoff::{LQR_SCALE_RANGE, PID_OMEGA_RANGE, SWEEP_POINTS, Tradeoff};
use crate::scenario::{MetricsTable, PlantKind, Run};

/// Why the report could not be written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A file or the folder could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A run's CSV failed.
    #[error(transparent)]
    Runs(#[from] WriteError),
    /// JSON encoding failed.
    #[error("report.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Relative distance below which a printed gain counts as the LQR gain of a
/// linearisation (the grid's spacing moves K by about this much).
pub const NEAREST_GAIN_TOLERANCE: f64 = 0.05;

fn find<'a>(e: &'a PaperExperiment, plant: PlantKind, controller: &str) -> Option<&'a Run> {
    e.runs
        .iter()
        .find(|r| r.plant == plant && r.controller == controller)
}

fn seconds(v: Option<f64>) -> String {
    v.map_or("—".into(), |t| format!("{t:.2}"))
}

fn percent(v: Option<f64>) -> String {
    v.map_or("—".into(), |p| format!("{p:.1}"))
}

fn matrix_md(rows: &[Vec<f64>], digits: usize) -> String {
    let lines: Vec<String> = rows
        .iter()
        .map(|r| {
            let cells: Vec<String> = r.iter().map(|x| format!("{x:.digits$}")).collect();
            format!("    [{}]", cells.join(", "))
        })
        .collect();
    lines.join("\n")
}

/// The side-by-side table of settling times and overshoot: the paper's claims and ours.
pub fn metrics_markdown(e: &PaperExperiment) -> String {
    let mut t = String::from(
        "| joint | LQR claimed | LQR analytic | LQR Rapier | PID claimed | PID analytic | PID Rapier | printed K (44), analytic |\n|---|---|---|---|---|---|---|---|\n",
    );
    let cell = |plant, controller: &str, j: usize| {
        find(e, plant, controller).map_or("—".to_string(), |r| {
            let m = &r.metrics.joints[j];
            format!(
                "{} s, {} %",
                seconds(m.settling_time_s),
                percent(m.overshoot_pct)
            )
        })
    };
    for j in 0..3 {
        t += &format!(
            "| θ{} | {:.1} s, none | {} | {} | {:.1} s, overshoots | {} | {} | {} |\n",
            j + 1,
            CLAIMED_LQR_SETTLING[j],
            cell(PlantKind::Analytic, "lqr", j),
            cell(PlantKind::Rapier, "lqr", j),
            CLAIMED_PID_SETTLING[j],
            cell(PlantKind::Analytic, "pid", j),
            cell(PlantKind::Rapier, "pid", j),
            cell(PlantKind::Analytic, "printed-k", j),
        );
    }
    t + "\nEach cell: 2 % settling time, overshoot.\n"
}

/// The printed items checked by computation, and (41) as printed beside the
/// law we use.
pub fn checks_markdown(c: &PrintedChecks) -> String {
    let mut t = String::from(
        "\n## Printed items checked by computation\n\nItems the equations language cannot state.\n\n| item | verdict | value | what the value is | condition / note |\n|---|---|---|---|---|\n",
    );
    for i in &c.items {
        t += &format!(
            "| {} | {} | {:.4e} | {} | {} |\n",
            i.id,
            i.verdict.word(),
            i.value,
            i.value_means,
            match &i.condition {
                Some(cond) => format!("holds if {cond}; {}", i.note),
                None => i.note.clone(),
            }
        );
    }
    t += "\n(41) as printed and as used, Table IV move:\n\n| law | plant | final error θ1, θ2, θ3 (rad) | overshoot θ1, θ2, θ3 (%) | settling θ1, θ2, θ3 (s) |\n|---|---|---|---|---|\n";
    for o in &c.eq41 {
        let errors: Vec<String> = o
            .final_error_rad
            .iter()
            .map(|e| format!("{e:.4}"))
            .collect();
        let over: Vec<String> = o.overshoot_pct.iter().map(|p| percent(*p)).collect();
        let settle: Vec<String> = o.settling_time_s.iter().map(|s| seconds(*s)).collect();
        t += &format!(
            "| {} | {} | {} | {} | {} |\n",
            o.law,
            o.plant,
            errors.join(", "),
            over.join(", "),
            settle.join(", ")
        );
    }
    t
}

/// The LQR and PID sweeps and the claim judged from their fronts.
pub fn tradeoff_markdown(tr: &Tradeoff) -> String {
    let mut t = format!(
        "\n## LQR against PID: the trade-off\n\nThe LQR swept over s·Q (R = I, s log-spaced over [{}, {}]) and the PID's tuning rule over ω (log-spaced over [{}, {}] rad/s), {} points each, the Table IV move on both plants. Per point: the slowest joint's 2 % settling time, the largest overshoot, the largest peak torque and the effort ∫τᵀτ dt.\n\n| controller | parameter | plant | settling (s) | overshoot (%) | peak torque (N m) | effort (N² m² s) |\n|---|---|---|---|---|---|---|\n",
        LQR_SCALE_RANGE[0],
        LQR_SCALE_RANGE[1],
        PID_OMEGA_RANGE[0],
        PID_OMEGA_RANGE[1],
        SWEEP_POINTS
    );
    for (name, points) in [("LQR, s", &tr.lqr), ("PID, ω", &tr.pid)] {
        for p in points {
            let over = p
                .overshoot_pct
                .iter()
                .flatten()
                .copied()
                .fold(0.0, f64::max);
            t += &format!(
                "| {name} | {:.3} | {} | {} | {over:.1} | {:.2} | {:.3} |\n",
                p.parameter,
                p.plant,
                seconds(p.slowest_settling()),
                p.peak_torque(),
                p.effort
            );
        }
    }
    t += "\n| plant | claim | verdict | condition | who settles first, by peak torque |\n|---|---|---|---|---|\n";
    for v in &tr.verdict {
        let ranges: Vec<String> = v
            .ranges
            .iter()
            .map(|r| {
                format!(
                    "{:.2}–{:.2} N m: {} ({} s vs {} s)",
                    r.torque_nm[0],
                    r.torque_nm[1],
                    r.first,
                    seconds(r.lqr_settling_s),
                    seconds(r.pid_settling_s)
                )
            })
            .collect();
        t += &format!(
            "| {} | {} | {} | {} | {} |\n",
            v.plant,
            v.claim,
            v.verdict.word(),
            v.condition.as_deref().unwrap_or(""),
            ranges.join("; ")
        );
    }
    t + "\nEach range starts at a sweep point's peak torque; a front's value there is its fastest point at no more than that torque (LQR s, PID ω).\n"
}

/// The file of the trade-off figure.
pub const FRONTS_FILE: &str = "tradeoff.svg";

/// Settling time of the slowest joint against peak torque for both sweeps
/// on the analytic plant, with the paper's claimed settling times as levels
/// (it prints no torques); the figure names the sweep points whose runs
/// never settled (they have no settling time to draw).
fn plot_fronts(path: &std::path::Path, tr: &Tradeoff) -> Result<(), PlotError> {
    let set = |label: &str, symbol: &str, points: &[crate::paper::tradeoff::TradeoffPoint]| {
        let analytic = || {
            points
                .iter()
                .filter(|p| p.plant == PlantKind::Analytic.name())
        };
        PointSet {
            label: label.to_string(),
            points: analytic()
                .filter_map(|p| Some((p.peak_torque(), p.slowest_settling()?)))
                .collect(),
            missing: analytic()
                .filter(|p| p.slowest_settling().is_none())
                .map(|p| format!("{symbol} = {}", sig(p.parameter, 3)))
                .collect(),
            missing_why: "never settled within the run".into(),
        }
    };
    let slowest = |c: &[f64; 3]| c.iter().copied().fold(0.0, f64::max);
    plot_points(
        path,
        "Slowest joint's settling time against peak torque (analytic plant)",
        (
            "largest peak torque (N m)",
            "2 % settling time of the slowest joint (s)",
        ),
        &[
            set("LQR, s·Q, s = 0.1 … 10", "s", &tr.lqr),
            set("PID, ω = 2 … 60 rad/s", "ω", &tr.pid),
        ],
        &[
            Level {
                label: format!("paper's LQR claim ({} s)", slowest(&CLAIMED_LQR_SETTLING)),
                y: slowest(&CLAIMED_LQR_SETTLING),
            },
            Level {
                label: format!("paper's PID claim ({} s)", slowest(&CLAIMED_PID_SETTLING)),
                y: slowest(&CLAIMED_PID_SETTLING),
            },
        ],
    )
}

/// The whole Markdown report.
pub fn markdown(e: &PaperExperiment, audit: &AuditReport, figures: &[(&str, String)]) -> String {
    let g = &e.gain;
    let mut t = String::from("# Reproduction of Saraf & Ponnalagu's spherical-arm experiment\n\n");
    t += &format!(
        "Arm: `{}`. Dynamics for design and analytic plant: `{}`; analytic plant RK4, Rapier plant rapier3d-f64, both at dt = {} s for {} s. Q = diag{:?}, R = diag{:?}, torque saturation {}.\n\n",
        audit.urdf,
        e.setup.model.name(),
        e.setup.dt,
        e.setup.duration,
        g.q_diagonal,
        g.r_diagonal,
        if g.saturation {
            "on (URDF effort limits)"
        } else {
            "off, as in the paper"
        }
    );
    t += &format!(
        "Control laws: every LQR run, and the printed K's, uses {LAW_USED}, i.e. (41) with the equilibrium torque G(q*) that the paper does not print; the PID {}. (41) as printed, {LAW_PRINTED}, is run beside it below (item eq41).\n\n",
        if e.setup.gravity_compensation {
            "adds the gravity torque G(q) to its PID terms"
        } else {
            "has no gravity compensation"
        }
    );
    t += &format!(
        "Gains of the LQR and PID runs:\n\n```\n{}```\n\n",
        e.gains.text()
    );
    t += "## Table IV by inverse kinematics\n\n| point | target (m) | ours (rad) | printed (rad) | largest difference |\n|---|---|---|---|---|\n";
    for (name, p) in [("start", &e.start), ("goal", &e.goal)] {
        t += &format!(
            "| {name} | {:?} | [{:.4}, {:.4}, {:.4}] | {:?} | {:.1e} rad |\n",
            p.target, p.q[0], p.q[1], p.q[2], p.printed_q, p.max_difference
        );
    }
    t += "\n## Settling time and overshoot\n\n";
    t += &metrics_markdown(e);
    t += "\n## The gain K\n\nOurs, about the goal (from `recursive`; `closed-form` gives the same to ";
    t += &format!(
        "{:.1e}):\n\n{}\n\nPrinted (44):\n\n{}\n\nRelative difference ‖K − K₄₄‖/‖K₄₄‖ = {:.3}. Closed-loop poles: {}. CARE residual {:.1e} (relative {:.1e}).\n\n",
        g.k_closed_form_difference,
        matrix_md(&g.k, 3),
        matrix_md(
            &g.printed_k.iter().map(|r| r.to_vec()).collect::<Vec<_>>(),
            2
        ),
        g.relative_difference,
        g.poles
            .iter()
            .map(|p| format!("{:.1}", p[0]))
            .collect::<Vec<_>>()
            .join(", "),
        g.care_residual,
        g.care_relative_residual
    );
    let implied_ratio: Vec<String> = (0..3)
        .map(|i| format!("{:.0}", g.implied_inertia[i][i] / g.inertia_at_goal[i][i]))
        .collect();
    t += &format!(
        "What (44) implies: its position block satisfies Kpᵀ R Kp = Qp (residual {:.1e}), as the LQR gain of a gravity-free double integrator does whenever the velocity weight commutes with M (then Kp = √q_p·I for any inertia); this arm's own Kp, with gravity, has the diagonal [{}]. Read as such a gain, (44)'s velocity block corresponds to the inertia\n\n{}\n\nwhich is {} times this arm's M(q*) on the diagonal, for θ1, θ2, θ3 (θ1's ratio depends on link 1's inertia, which the paper does not give; this URDF's is a choice):\n\n{}\n\nThe LQR gain closest to (44) over all equilibria (θ2, θ3) on a 24 × 24 grid is at ({:.2}, {:.2}) rad, {:.4} away (relative; over the grid the distance ranges from {:.4} to {:.4}): {}. ",
        g.printed_position_block_residual,
        (0..g.k.len())
            .map(|i| format!("{:.3}", g.k[i][i]))
            .collect::<Vec<_>>()
            .join(", "),
        matrix_md(&g.implied_inertia, 2),
        implied_ratio.join(", "),
        matrix_md(&g.inertia_at_goal, 4),
        g.nearest_equilibrium[0],
        g.nearest_equilibrium[1],
        g.nearest_relative_difference,
        g.nearest_relative_difference,
        g.farthest_relative_difference,
        if g.nearest_relative_difference > NEAREST_GAIN_TOLERANCE {
            "(44) is not the LQR gain of any linearisation of this arm with the paper's Q and R"
        } else {
            "(44) is, to that tolerance, the LQR gain of a linearisation of this arm"
        }
    );
    if let Some(r) = find(e, PlantKind::Analytic, "printed-k") {
        let times: Vec<String> = r
            .metrics
            .joints
            .iter()
            .map(|m| seconds(m.settling_time_s))
            .collect();
        t += &format!(
            "Driving this arm with the printed K gives settling times of {} s for θ1..θ3 (claimed for it: {:?} s).\n\n",
            times.join(", "),
            CLAIMED_LQR_SETTLING
        );
    }
    t += "## The paper's claims\n\n| claim | claimed | ours | verdict | why |\n|---|---|---|---|---|\n";
    for c in &e.claims {
        t += &format!(
            "| {} | {} | {} | {} | {} |\n",
            c.what,
            c.claimed,
            c.ours.map_or("—".into(), |v| format!("{v:.3}")),
            c.verdict.word(),
            c.condition.as_deref().unwrap_or("")
        );
    }
    t += &format!(
        "\nSettling times are judged within ±{} s, the resolution at which the paper reads them off its figures.\n\n",
        CLAIM_READING
    );
    t += &format!(
        "## Audit of the printed equations\n\n{} items against `{}` at {} states each and {} random arms of the same shape, tolerance {:e} of each term's scale: {} hold, {} hold only under a condition, {} are wrong.\n\n| item | verdict | max rel. error | condition / note |\n|---|---|---|---|\n",
        audit.items.len(),
        audit.reference,
        audit.states,
        audit.families,
        audit.tolerance,
        audit.count(Verdict::Holds),
        audit.count(Verdict::HoldsIf),
        audit.count(Verdict::Wrong)
    );
    for i in &audit.items {
        t += &format!(
            "| {} | {} | {:.2e} | {} |\n",
            i.id,
            i.verdict.word(),
            i.max_rel_error,
            i.condition.as_deref().or(i.note.as_deref()).unwrap_or("")
        );
    }
    let split = audit.wrong_split();
    t += &format!(
        "\nOf the {} wrong, {} are misprints (no reading of the print holds: {}) and {} are alternative readings of ambiguous print ({}).\n",
        audit.count(Verdict::Wrong),
        split.misprints.len(),
        split.misprints.join(", "),
        split.alternative_readings.len(),
        split
            .alternative_readings
            .iter()
            .map(|r| format!(
                "{}, whose other reading {} {}",
                r.item,
                r.other_reading,
                r.other_verdict.word()
            ))
            .collect::<Vec<_>>()
            .join("; ")
    );
    t += &checks_markdown(&e.checks);
    t += &tradeoff_markdown(&e.tradeoff);
    t += "\n## Figures\n\n";
    for (caption, file) in figures {
        t += &format!("![{caption}]({file})\n\n");
    }
    t
}

/// Writes the figures, the runs, report.md and report.json into `dir`, a
/// staged folder: nothing reaches its target until every file is written.
/// Returns the JSON document (keys `ik`, `lqr`, `pid`, `metrics`, `claims`,
/// `audit`, `audit_wrong`, `audit_computed`, `control_law`, `tradeoff`, `gains`, `files`).
pub fn write_reproduction(
    dir: OutputDir,
    e: &PaperExperiment,
    audit: &AuditReport,
) -> Result<Value, ReportError> {
    let mut files: Vec<PathBuf> = Vec::new();
    let goal = TABLE_IV_GOAL_Q;
    let series = |controller: &str| -> Vec<Series> {
        [PlantKind::Analytic, PlantKind::Rapier]
            .into_iter()
            .filter_map(|p| find(e, p, controller))
            .map(|r| Series {
                label: r.plant.name(),
                trajectory: &r.trajectory,
            })
            .collect()
    };
    let figures = [
        ("LQR, Table IV move (cf. Fig. 7)", "lqr_response.svg", "lqr"),
        ("PID, Table IV move (cf. Fig. 8)", "pid_response.svg", "pid"),
        (
            "The printed K (44) on this arm",
            "printed_k_response.svg",
            "printed-k",
        ),
    ];
    let mut embedded = Vec::new();
    for (title, file, controller) in figures {
        plot_response(&dir.file(file), title, &series(controller), Some(&goal))?;
        files.push(dir.final_path(file));
        embedded.push((title, file.to_string()));
    }
    plot_fronts(&dir.file(FRONTS_FILE), &e.tradeoff)?;
    files.push(dir.final_path(FRONTS_FILE));
    embedded.push((
        "Settling time against peak torque, LQR and PID sweeps",
        FRONTS_FILE.to_string(),
    ));
    plot_torques(
        &dir.file("lqr_torques.svg"),
        "LQR torques, Table IV move",
        &series("lqr"),
    )?;
    files.push(dir.final_path("lqr_torques.svg"));
    embedded.push(("LQR torques", "lqr_torques.svg".to_string()));
    for name in run_csvs(&dir, &e.runs)? {
        files.push(dir.final_path(&name));
    }
    let md = dir.file("report.md");
    let refs: Vec<(&str, String)> = embedded.iter().map(|(c, f)| (*c, f.clone())).collect();
    write_atomic(&md, markdown(e, audit, &refs).as_bytes())?;
    files.push(dir.final_path("report.md"));
    let json_path = dir.file("report.json");
    files.push(dir.final_path("report.json"));
    let metrics = serde_json::to_value(MetricsTable(&e.runs))?;
    let document = json!({
        "ik": {"start": e.start, "goal": e.goal},
        "lqr": {
            "gain": e.gain,
            "metrics": {
                "analytic": metrics["analytic"]["lqr"],
                "rapier": metrics["rapier"]["lqr"],
                "printed_k_analytic": metrics["analytic"]["printed-k"],
            },
            "claimed_settling_time_s": CLAIMED_LQR_SETTLING,
        },
        "pid": {
            "tuning": {
                "omega": e.setup.pid_tuning.omega,
                "zeta": e.setup.pid_tuning.zeta,
                "integral_ratio": e.setup.pid_tuning.integral_ratio,
                "gravity_compensation": e.setup.gravity_compensation,
            },
            "metrics": {
                "analytic": metrics["analytic"]["pid"],
                "rapier": metrics["rapier"]["pid"],
            },
            "claimed_settling_time_s": CLAIMED_PID_SETTLING,
        },
        "metrics": metrics,
        "claims": e.claims,
        "setup": {
            "dt": e.setup.dt,
            "duration": e.setup.duration,
            "model": e.setup.model.name(),
            "saturation": e.setup.saturation,
        },
        "audit": audit,
        "audit_wrong": audit.wrong_split(),
        "audit_computed": e.checks,
        "tradeoff": e.tradeoff,
        "gains": e.gains,
        "control_law": {"lqr": LAW_USED, "printed": LAW_PRINTED},
        "files": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
    });
    write_atomic(
        &json_path,
        serde_json::to_string_pretty(&document)?.as_bytes(),
    )?;
    dir.finish()?;
    Ok(document)
}
