//! The SVG figure of one joint of a measured log against models: measured
//! and predicted torque against time above, the residual τ_measured −
//! τ_model against the joint velocity below (Coulomb friction shows there
//! as a step at zero velocity, viscous friction as a slope).
//!
//! Written like [`crate::output::plot`]'s figures: rendered in memory, then
//! written atomically, so an error never leaves a partial SVG.

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;

use crate::output::plot::PlotError;
use crate::output::write_atomic;

/// Width and height of the figure (px).
const SIZE: (u32, u32) = (1000, 800);
/// Most points drawn per curve or cloud; longer logs are thinned evenly.
const MAX_POINTS: usize = 1500;
/// Measured first, then one colour per model.
const COLOURS: [RGBColor; 5] = [
    RGBColor(40, 40, 40),
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// A labelled sequence of values, one per sample.
#[derive(Debug, Clone, Copy)]
pub struct Curve<'a> {
    /// Legend label.
    pub label: &'a str,
    /// The values.
    pub values: &'a [f64],
}

/// Draws joint `joint` into the SVG file `path`: `measured` and each of
/// `predicted` against `t` above; each model's residual against `velocity`
/// below. Every sequence must have one value per time, all finite.
pub fn plot_log_joint(
    path: &Path,
    title: &str,
    t: &[f64],
    measured: &[f64],
    predicted: &[Curve],
    velocity: &[f64],
) -> Result<(), PlotError> {
    let not_finite = |label: &str, signal, index| PlotError::NotFinite {
        path: path.to_path_buf(),
        label: label.to_string(),
        signal,
        index,
    };
    if t.is_empty() {
        return Err(PlotError::EmptySeries {
            path: path.to_path_buf(),
            label: "measured".into(),
        });
    }
    let sequences = [
        ("t", "t", t),
        ("measured", "tau", measured),
        ("velocity", "qd", velocity),
    ]
    .into_iter()
    .chain(predicted.iter().map(|c| (c.label, "tau", c.values)));
    for (label, signal, values) in sequences {
        if values.len() != t.len() {
            return Err(PlotError::LengthMismatch {
                path: path.to_path_buf(),
                label: label.to_string(),
                signal,
                times: t.len(),
                samples: values.len(),
            });
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(not_finite(label, signal, i));
        }
    }
    let residuals: Vec<Vec<f64>> = predicted
        .iter()
        .map(|c| measured.iter().zip(c.values).map(|(m, p)| m - p).collect())
        .collect();
    let mut svg = String::new();
    draw(
        &mut svg, title, t, measured, predicted, velocity, &residuals,
    )
    .map_err(|e| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, svg.as_bytes()).map_err(|e| PlotError::Write {
        path: e.path,
        source: e.source,
    })
}

type DrawResult = Result<(), DrawingAreaErrorKind<std::io::Error>>;

fn draw(
    svg: &mut String,
    title: &str,
    t: &[f64],
    measured: &[f64],
    predicted: &[Curve],
    velocity: &[f64],
    residuals: &[Vec<f64>],
) -> DrawResult {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let body = root.titled(title, ("sans-serif", 22))?;
    let (top, bottom) = body.split_vertically(SIZE.1 / 2);
    let stride = t.len().div_ceil(MAX_POINTS).max(1);
    let every = |i: &usize| i.is_multiple_of(stride);

    let torque = padded(
        measured
            .iter()
            .chain(predicted.iter().flat_map(|c| c.values))
            .copied(),
    );
    let mut chart = ChartBuilder::on(&top)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(padded(t.iter().copied()), torque)?;
    chart
        .configure_mesh()
        .x_desc("time t (s)")
        .y_desc("joint torque τ (N·m)")
        .label_style(("sans-serif", 14))
        .draw()?;
    let curves = std::iter::once(("measured", measured))
        .chain(predicted.iter().map(|c| (c.label, c.values)));
    for (k, (label, values)) in curves.enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let points = t
            .iter()
            .zip(values)
            .enumerate()
            .filter(|(i, _)| every(i))
            .map(|(_, (&x, &y))| (x, y));
        chart
            .draw_series(LineSeries::new(
                points,
                colour.stroke_width(if k == 0 { 1 } else { 2 }),
            ))?
            .label(label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;

    let residual_range = padded(residuals.iter().flatten().copied());
    let mut chart = ChartBuilder::on(&bottom)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(padded(velocity.iter().copied()), residual_range)?;
    chart
        .configure_mesh()
        .x_desc("joint velocity q̇ (rad/s)")
        .y_desc("residual τ − τ_model (N·m)")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (k, (curve, residual)) in predicted.iter().zip(residuals).enumerate() {
        let colour = COLOURS[(k + 1) % COLOURS.len()];
        let points = velocity
            .iter()
            .zip(residual)
            .enumerate()
            .filter(|(i, _)| every(i))
            .map(|(_, (&x, &y))| Circle::new((x, y), 1, colour.mix(0.5).filled()));
        chart
            .draw_series(points)?
            .label(curve.label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()
}

/// The values' range with 5 % margins (a unit range around a constant).
fn padded(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    let margin = if hi > lo { 0.05 * (hi - lo) } else { 0.5 };
    lo - margin..hi + margin
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mismatched_or_non_finite_input_is_refused_and_nothing_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("j.svg");
        let t = [0.0, 1.0, 2.0];
        let good = [1.0, 2.0, 3.0];
        let short = Curve {
            label: "recursive",
            values: &[1.0, 2.0],
        };
        let e = plot_log_joint(&path, "j", &t, &good, &[short], &good).unwrap_err();
        assert!(matches!(
            e,
            PlotError::LengthMismatch {
                samples: 2,
                times: 3,
                ..
            }
        ));
        let nan = Curve {
            label: "recursive",
            values: &[1.0, f64::NAN, 3.0],
        };
        let e = plot_log_joint(&path, "j", &t, &good, &[nan], &good).unwrap_err();
        assert!(matches!(e, PlotError::NotFinite { index: 1, .. }));
        assert!(!path.exists());
        let fine = Curve {
            label: "recursive",
            values: &[1.5, 2.5, 2.5],
        };
        plot_log_joint(&path, "j", &t, &good, &[fine], &good).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("recursive") && svg.contains("measured"));
    }
}
