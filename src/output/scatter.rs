//! SVG figure of y against x for labelled point sets, each drawn as markers
//! joined by a line, with labelled horizontal reference lines, on a
//! logarithmic x axis (e.g. settling time against peak torque).

use std::path::Path;

use plotters::prelude::*;

use crate::number::Num;
use crate::output::plot::{FIGURE_SIZE, PlotError, title_size};
use crate::output::write_atomic;

/// One labelled set of (x, y) points, drawn in order, and the points of the
/// set that have no y (e.g. runs that never settled), named so the figure
/// can say which they are.
#[derive(Debug, Clone)]
pub struct PointSet {
    /// Legend label.
    pub label: String,
    /// The points; x must be positive (log axis) and both finite to be drawn.
    pub points: Vec<(f64, f64)>,
    /// Names of the set's points that cannot be drawn (e.g. "ω = 2.73").
    pub missing: Vec<String>,
    /// Why the `missing` points have no y (e.g. "never settled").
    pub missing_why: String,
}

/// A labelled horizontal line at y.
#[derive(Debug, Clone)]
pub struct Level {
    /// Legend label.
    pub label: String,
    /// Its height.
    pub y: f64,
}

const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// Draws `sets` and `levels` into the SVG file `path` (x logarithmic, with
/// ticks at 1, 2 and 5 of every decade). Points that are not finite or have
/// x ≤ 0 are not drawn; they, and every set's `missing` points, are named in
/// a note under the title, so that a figure is written whatever the runs did.
pub fn plot_points(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    sets: &[PointSet],
    levels: &[Level],
) -> Result<(), PlotError> {
    let drawable = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && x > 0.0;
    let sets: Vec<PointSet> = sets
        .iter()
        .map(|s| {
            let mut missing = s.missing.clone();
            missing.extend(
                s.points
                    .iter()
                    .filter(|p| !drawable(p))
                    .map(|(x, y)| format!("({}, {}) off the axes", Num(*x), Num(*y))),
            );
            PointSet {
                label: s.label.clone(),
                points: s.points.iter().copied().filter(drawable).collect(),
                missing,
                missing_why: s.missing_why.clone(),
            }
        })
        .collect();
    let levels: Vec<&Level> = levels.iter().filter(|l| l.y.is_finite()).collect();
    let xs = || sets.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let (x0, x1) = xs().fold((f64::INFINITY, 0.0_f64), |(a, b), x| (a.min(x), b.max(x)));
    // With no point to draw, a decade around 1 holds the axes and the note.
    let (x0, x1) = if x0 <= x1 { (x0, x1) } else { (1.0, 10.0) };
    let y1 = sets
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(levels.iter().map(|l| l.y))
        .fold(0.0_f64, f64::max);
    let y1 = if y1 > 0.0 { 1.1 * y1 } else { 1.0 };
    let notes: Vec<String> = sets
        .iter()
        .filter(|s| !s.missing.is_empty())
        .flat_map(|s| {
            wrapped(
                &format!(
                    "not drawn ({}), {}: {}",
                    s.missing_why,
                    s.label,
                    s.missing.join(", ")
                ),
                NOTE_CHARS,
            )
        })
        .collect();
    let mut svg = String::new();
    draw(
        &mut svg,
        title,
        axes,
        &sets,
        &levels,
        &notes,
        (x0 / 1.2, x1 * 1.2),
        y1,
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

/// Most characters of a note's line (13 px text across a 1000 px figure).
const NOTE_CHARS: usize = 120;

/// `text` broken after ", " into lines of at most `width` characters (a
/// longer piece stays whole).
fn wrapped(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for piece in text.split_inclusive(", ") {
        let line = lines.last_mut().expect("starts with one line");
        if !line.is_empty() && line.chars().count() + piece.chars().count() > width {
            lines.push(piece.to_string());
        } else {
            line.push_str(piece);
        }
    }
    lines
}

/// Ticks of a logarithmic axis over `[x0, x1]`: 1, 2 and 5 times every power
/// of ten inside it (and the ends' decades when that leaves fewer than two).
fn log_ticks(x0: f64, x1: f64) -> Vec<f64> {
    let first = x0.log10().floor() as i32;
    let last = x1.log10().ceil() as i32;
    let ticks: Vec<f64> = (first..=last)
        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
        .filter(|t| (x0..=x1).contains(t))
        .collect();
    if ticks.len() >= 2 {
        ticks
    } else {
        vec![x0, x1]
    }
}

#[allow(clippy::too_many_arguments)]
fn draw(
    svg: &mut String,
    title: &str,
    (x_label, y_label): (&str, &str),
    sets: &[PointSet],
    levels: &[&Level],
    notes: &[String],
    (x0, x1): (f64, f64),
    y1: f64,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let root = SVGBackend::with_string(svg, FIGURE_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", title_size(title)))?;
    let note_style = ("sans-serif", 13).into_font();
    for (k, note) in notes.iter().enumerate() {
        root.draw_text(note, &note_style.clone().into(), (20, 4 + 16 * k as i32))?;
    }
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .margin_top(20 + 16 * notes.len() as u32)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (x0..x1).log_scale().with_key_points(log_ticks(x0, x1)),
            0.0..y1,
        )?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| Num(*v).to_string())
        .y_label_formatter(&|v| Num(*v).to_string())
        .draw()?;
    for (k, set) in sets.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                set.points.iter().copied(),
                colour.stroke_width(2),
            ))?
            .label(set.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart.draw_series(
            set.points
                .iter()
                .map(|&p| Circle::new(p, 4, colour.filled())),
        )?;
    }
    for (k, level) in levels.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()].mix(0.6);
        chart
            .draw_series(LineSeries::new(
                [(x0, level.y), (x1, level.y)],
                colour.stroke_width(1),
            ))?
            .label(level.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(1))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    root.present()
}
