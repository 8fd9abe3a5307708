//! SVG figure of y against x for labelled point sets, each drawn as markers
//! joined by a line, with labelled horizontal reference lines, on a
//! logarithmic x axis (e.g. settling time against peak torque).

use std::path::Path;

use plotters::prelude::*;

use crate::sim::output::write_atomic;
use crate::sim::plot::PlotError;

/// One labelled set of (x, y) points, drawn in order.
#[derive(Debug, Clone)]
pub struct PointSet {
    /// Legend label.
    pub label: String,
    /// The points; x must be positive (log axis).
    pub points: Vec<(f64, f64)>,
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

/// Draws `sets` and `levels` into the SVG file `path` (x logarithmic).
pub fn plot_points(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    sets: &[PointSet],
    levels: &[Level],
) -> Result<(), PlotError> {
    let xs = sets.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = sets
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(levels.iter().map(|l| l.y));
    let all_finite = xs.clone().chain(ys.clone()).all(f64::is_finite);
    let (x0, x1) = xs.fold((f64::INFINITY, 0.0_f64), |(a, b), x| (a.min(x), b.max(x)));
    let y1 = ys.fold(0.0_f64, f64::max);
    if !all_finite || x0 <= 0.0 || x0 > x1 {
        return Err(PlotError::NotFinite {
            path: path.to_path_buf(),
            label: title.to_string(),
            signal: "x",
            index: 0,
        });
    }
    let mut svg = String::new();
    draw(
        &mut svg,
        title,
        axes,
        sets,
        levels,
        (x0 / 1.2, x1 * 1.2),
        1.1 * y1,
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

fn draw(
    svg: &mut String,
    title: &str,
    (x_label, y_label): (&str, &str),
    sets: &[PointSet],
    levels: &[Level],
    (x0, x1): (f64, f64),
    y1: f64,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let root = SVGBackend::with_string(svg, (1000, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d((x0..x1).log_scale(), 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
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
