//! The figure of the cross-check's closed loop: the joint-angle gap of each
//! engine plant (Rapier; MuJoCo with the feature) to the analytic plant,
//! max over joints of |q_plant − q_analytic|, against time on a logarithmic
//! axis, at the smallest time step of the convergence study.
//!
//! Both plants start from the same state, so the gap is exactly 0 at t = 0
//! (and an exact plant, MuJoCo's RK4, can stay at 0 for a while): such values
//! are drawn at [`GAP_FLOOR`], which the axis label states, so that the log
//! axis never sees 0.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::crosscheck::{CrosscheckReport, TrajectoryAgreement};
use crate::output::plot::{PlotError, title_size};
use crate::output::{create_folder, write_atomic};

/// Gaps below this (rad or m) are drawn at it: below the rounding of an
/// angle of order 1 in f64 (ε ≈ 2.2e-16), so no real gap is hidden.
pub const GAP_FLOOR: f64 = 1e-16;

/// The file [`write_gap_figure`] writes in its folder.
pub const GAP_FIGURE: &str = "closed_loop_gap.svg";

/// Rapier's colour, then MuJoCo's.
const COLOURS: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];

/// One plant's gap curve: legend label and (t, gap) points.
struct Curve {
    label: String,
    points: Vec<(f64, f64)>,
}

fn curve(name: &str, agreement: &TrajectoryAgreement) -> Curve {
    let dt = agreement.dt.last().copied().unwrap_or(f64::NAN);
    Curve {
        label: format!("{name}, dt = {dt:.3e} s"),
        points: agreement
            .gap
            .iter()
            // Not `max`, which would turn a NaN into the floor.
            .map(|&(t, g)| (t, if g < GAP_FLOOR { GAP_FLOOR } else { g }))
            .collect(),
    }
}

/// Writes [`GAP_FIGURE`] into `dir` (created if missing) from the report's
/// closed loops, and returns its path.
pub fn write_gap_figure(dir: &Path, report: &CrosscheckReport) -> Result<PathBuf, PlotError> {
    let path = dir.join(GAP_FIGURE);
    create_folder(dir).map_err(|e| PlotError::Write {
        path: e.path,
        source: e.source,
    })?;
    let mut curves = vec![curve("Rapier", &report.trajectory)];
    if let (Some(m), Some(integrator)) = (&report.trajectory_mujoco, report.mujoco_integrator) {
        curves.push(curve(&format!("MuJoCo ({integrator})"), m));
    }
    for c in &curves {
        if c.points.is_empty() {
            return Err(PlotError::EmptySeries {
                path,
                label: c.label.clone(),
            });
        }
        if let Some(index) = c
            .points
            .iter()
            .position(|(t, g)| !t.is_finite() || !g.is_finite())
        {
            return Err(PlotError::NotFinite {
                path,
                label: c.label.clone(),
                signal: "gap",
                index,
            });
        }
    }
    let points = || curves.iter().flat_map(|c| c.points.iter());
    let t1 = points()
        .map(|p| p.0)
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let g1 = points().map(|p| p.1).fold(GAP_FLOOR, f64::max) * 10.0;
    // The file's name, not its path: the title must fit the figure.
    let name = Path::new(&report.urdf)
        .file_name()
        .map_or(report.urdf.as_str(), |n| n.to_str().unwrap_or(&report.urdf));
    let title = format!(
        "{name}: closed-loop gap to the analytic plant (LQR, ω = {:.1} rad/s)",
        report.trajectory.omega
    );
    let mut svg = String::new();
    draw(&mut svg, &title, &curves, t1, g1).map_err(|e| PlotError::Draw {
        path: path.clone(),
        message: e.to_string(),
    })?;
    write_atomic(&path, svg.as_bytes()).map_err(|e| PlotError::Write {
        path: e.path,
        source: e.source,
    })?;
    Ok(path)
}

fn draw(
    svg: &mut String,
    title: &str,
    curves: &[Curve],
    t1: f64,
    g1: f64,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let root = SVGBackend::with_string(svg, (1000, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", title_size(title).min(20.0)))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..t1, (GAP_FLOOR..g1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("time t (s)")
        .y_desc(format!(
            "max over joints |q − q_analytic| (rad; below {GAP_FLOOR:e} drawn at it)"
        ))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    // Rapier wide and pale, MuJoCo dashed on top: where the two first-order
    // plants give the same gap, both stay visible.
    for (k, c) in curves.iter().enumerate() {
        let (colour, width) = if k == 0 {
            (COLOURS[0].mix(0.5), 5)
        } else {
            (COLOURS[1].mix(1.0), 2)
        };
        let points = c.points.iter().copied();
        let drawn = if k == 0 {
            chart.draw_series(LineSeries::new(points, colour.stroke_width(width)))?
        } else {
            chart.draw_series(DashedLineSeries::new(
                points,
                8,
                5,
                colour.stroke_width(width),
            ))?
        };
        drawn.label(c.label.as_str()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
        });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::MiddleRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    root.present()
}
