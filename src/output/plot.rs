//! SVG plots of recorded runs, in the layout of the paper's Figs 7–8: joint
//! angles above joint velocities against time, and joint torques.
//!
//! Colour tells the joint, line style tells the series (solid, dashed, thin,
//! long-dashed, then again), so two plants driven by the same controller
//! overlay in one figure. Goal angles are dotted horizontal lines.
//!
//! The figure is rendered in memory and written to a temporary file next to
//! the target, which is then renamed: an error never leaves a partial SVG.

use std::ops::Range;
use std::path::{Path, PathBuf};

use nalgebra::DVector;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::output::write_atomic;
use crate::sim::Trajectory;

/// Width and height of every figure (px).
pub(crate) const FIGURE_SIZE: (u32, u32) = (1000, 700);
/// Font size of a figure's title (px) when it fits.
const TITLE_SIZE: f64 = 24.0;
/// Average advance of a sans-serif glyph, in font sizes (measured on
/// DejaVu Sans: 0.55 for mixed text).
const GLYPH_WIDTH: f64 = 0.55;

/// The font size at which `title` fits across a figure with 20 px margins:
/// [`TITLE_SIZE`], smaller for long titles, never below 10 px.
pub(crate) fn title_size(title: &str) -> f64 {
    let room = f64::from(FIGURE_SIZE.0 - 40);
    let glyphs = title.chars().count().max(1) as f64;
    (room / (GLYPH_WIDTH * glyphs)).clamp(10.0, TITLE_SIZE)
}

/// Width of the legend strip at the right of a figure (px).
const LEGEND_WIDTH: u32 = 190;
/// One colour per joint, cycled for arms with more joints.
const JOINT_COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(127, 127, 127),
];
/// One look per series, cycled when there are more series.
const SERIES_LOOKS: [Look; 4] = [
    Look {
        width: 2,
        opacity: 1.0,
        dash: None,
    },
    Look {
        width: 2,
        opacity: 1.0,
        dash: Some((9, 5)),
    },
    Look {
        width: 1,
        opacity: 0.6,
        dash: None,
    },
    Look {
        width: 1,
        opacity: 1.0,
        dash: Some((14, 4)),
    },
];
/// The look of goal lines.
const GOAL_LOOK: Look = Look {
    width: 1,
    opacity: 0.8,
    dash: Some((2, 4)),
};

/// One named run to draw, e.g. `Series { label: "rapier", trajectory: &run }`.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Name shown in the legend after the joint symbol ("θ1 rapier").
    pub label: &'a str,
    /// The recorded run.
    pub trajectory: &'a Trajectory,
}

/// Why a figure could not be written; every variant names the target file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// No series were given.
    #[error("{}: no series to plot", path.display())]
    NoSeries {
        /// Target file.
        path: PathBuf,
    },
    /// A series has no samples.
    #[error("{}: series `{label}` has no samples", path.display())]
    EmptySeries {
        /// Target file.
        path: PathBuf,
        /// Label of the series.
        label: String,
    },
    /// A signal has a different number of samples than there are times.
    #[error("{}: series `{label}` has {times} times but {samples} {signal} samples", path.display())]
    LengthMismatch {
        /// Target file.
        path: PathBuf,
        /// Label of the series.
        label: String,
        /// Field of the trajectory: `q`, `qd` or `tau`.
        signal: &'static str,
        /// Number of sample times.
        times: usize,
        /// Number of samples of the signal.
        samples: usize,
    },
    /// A sample has a different number of joints than the first sample of the first series.
    #[error(
        "{}: series `{label}` {signal}[{index}] has {found} joints, expected {expected}",
        path.display()
    )]
    JointCount {
        /// Target file.
        path: PathBuf,
        /// Label of the series.
        label: String,
        /// Field of the trajectory: `q`, `qd` or `tau`.
        signal: &'static str,
        /// Sample index.
        index: usize,
        /// Joints in that sample.
        found: usize,
        /// Joints in the first sample of the first series (at least 1).
        expected: usize,
    },
    /// The goal has a different number of joints than the series.
    #[error("{}: goal has {found} joints, the series have {expected}", path.display())]
    GoalJointCount {
        /// Target file.
        path: PathBuf,
        /// Joints in the goal.
        found: usize,
        /// Joints in the series.
        expected: usize,
    },
    /// A time or sample value is NaN or infinite (e.g. a run that blew up).
    #[error("{}: series `{label}` {signal}[{index}] is not finite", path.display())]
    NotFinite {
        /// Target file.
        path: PathBuf,
        /// Label of the series, or `goal`.
        label: String,
        /// Field of the trajectory (`t`, `q`, `qd`, `tau`) or `goal`.
        signal: &'static str,
        /// Sample index (joint index for the goal).
        index: usize,
    },
    /// The drawing library failed.
    #[error("{}: drawing failed: {message}", path.display())]
    Draw {
        /// Target file.
        path: PathBuf,
        /// The library's message.
        message: String,
    },
    /// The file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// Target file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// Draws joint angles θ_i(t) (rad) above joint velocities θ̇_i(t) (rad/s) for
/// every series into the SVG file `path`, with dotted lines at the `goal`
/// angles when given.
pub fn plot_response(
    path: &Path,
    title: &str,
    series: &[Series],
    goal: Option<&[f64]>,
) -> Result<(), PlotError> {
    plot_joint_response(path, title, series, goal, &[])
}

/// [`plot_response`] for an arm whose joint `i` is prismatic where
/// `prismatic[i]` (missing entries: revolute): the prismatic joints'
/// positions (m) and velocities (m/s) get axes of their own, below the
/// angles and the angular velocities.
pub fn plot_joint_response(
    path: &Path,
    title: &str,
    series: &[Series],
    goal: Option<&[f64]>,
    prismatic: &[bool],
) -> Result<(), PlotError> {
    plot_panels(
        path,
        title,
        series,
        &[(Signal::Angle, goal), (Signal::Velocity, None)],
        prismatic,
    )
}

/// Draws joint torques τ_i(t) (N·m) for every series into the SVG file `path`.
pub fn plot_torques(path: &Path, title: &str, series: &[Series]) -> Result<(), PlotError> {
    plot_joint_torques(path, title, series, &[])
}

/// [`plot_torques`] with the prismatic joints' forces (N) on an axis of
/// their own (`prismatic` as in [`plot_joint_response`]).
pub fn plot_joint_torques(
    path: &Path,
    title: &str,
    series: &[Series],
    prismatic: &[bool],
) -> Result<(), PlotError> {
    plot_panels(path, title, series, &[(Signal::Torque, None)], prismatic)
}

/// Most points drawn per curve; longer runs are thinned evenly, which keeps
/// the SVG small without a visible change at the figure's resolution.
const MAX_POINTS: usize = 2000;

/// A field of a trajectory that can be drawn against time.
#[derive(Debug, Clone, Copy)]
enum Signal {
    Angle,
    Velocity,
    Torque,
}

impl Signal {
    fn samples(self, trajectory: &Trajectory) -> &[DVector<f64>] {
        match self {
            Signal::Angle => &trajectory.q,
            Signal::Velocity => &trajectory.qd,
            Signal::Torque => &trajectory.tau,
        }
    }

    /// Field name in `Trajectory`, for error messages.
    fn field(self) -> &'static str {
        match self {
            Signal::Angle => "q",
            Signal::Velocity => "qd",
            Signal::Torque => "tau",
        }
    }

    /// Legend symbol of `joint` (counted from 0): θ1, θ2, … or τ1, τ2, …,
    /// d and f for a prismatic joint.
    fn symbol(self, joint: usize, linear: bool) -> String {
        let letter = match (self, linear) {
            (Signal::Angle | Signal::Velocity, false) => "θ",
            (Signal::Angle | Signal::Velocity, true) => "d",
            (Signal::Torque, false) => "τ",
            (Signal::Torque, true) => "f",
        };
        format!("{letter}{}", joint + 1)
    }

    fn axis_label(self, linear: bool) -> &'static str {
        match (self, linear) {
            (Signal::Angle, false) => "joint angle θ (rad)",
            (Signal::Velocity, false) => "joint velocity θ̇ (rad/s)",
            (Signal::Torque, false) => "joint torque τ (N·m)",
            (Signal::Angle, true) => "joint position d (m)",
            (Signal::Velocity, true) => "joint velocity ḋ (m/s)",
            (Signal::Torque, true) => "joint force f (N)",
        }
    }
}

/// One chart of a figure: a signal of some joints against time, with
/// optional goal lines.
struct Panel<'g> {
    signal: Signal,
    goal: Option<&'g [f64]>,
    /// The joints drawn (counted from 0).
    joints: Vec<usize>,
    /// Prismatic joints (m, m/s, N) rather than revolute ones.
    linear: bool,
}

/// The panels of `signals`: for each, the revolute joints on one, then the
/// prismatic ones on their own (each only when there is one).
fn split_panels<'g>(
    signals: &[(Signal, Option<&'g [f64]>)],
    prismatic: &[bool],
    joints: usize,
) -> Vec<Panel<'g>> {
    let is_prismatic = |j: usize| prismatic.get(j).copied().unwrap_or(false);
    signals
        .iter()
        .flat_map(|&(signal, goal)| {
            [false, true].into_iter().filter_map(move |linear| {
                let joints: Vec<usize> =
                    (0..joints).filter(|&j| is_prismatic(j) == linear).collect();
                (!joints.is_empty()).then_some(Panel {
                    signal,
                    goal,
                    joints,
                    linear,
                })
            })
        })
        .collect()
}

/// Stroke of one line: width (px), opacity, and (dash, gap) lengths (px) if dashed.
#[derive(Debug, Clone, Copy)]
struct Look {
    width: u32,
    opacity: f64,
    dash: Option<(u32, u32)>,
}

impl Look {
    fn style(self, colour: RGBColor) -> ShapeStyle {
        colour.mix(self.opacity).stroke_width(self.width)
    }
}

type DrawResult<T> = Result<T, DrawingAreaErrorKind<std::io::Error>>;

fn plot_panels(
    path: &Path,
    title: &str,
    series: &[Series],
    signals: &[(Signal, Option<&[f64]>)],
    prismatic: &[bool],
) -> Result<(), PlotError> {
    let joints = check(path, series, signals)?;
    let panels = split_panels(signals, prismatic, joints);
    let mut svg = String::new();
    draw_figure(&mut svg, title, series, &panels, joints, prismatic).map_err(|e| {
        PlotError::Draw {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    })?;
    write_replacing(path, &svg)
}

/// Checks sizes and finiteness of everything `panels` will draw; returns the
/// number of joints, taken from the first sample of the first series.
fn check(
    path: &Path,
    series: &[Series],
    panels: &[(Signal, Option<&[f64]>)],
) -> Result<usize, PlotError> {
    let path = || path.to_path_buf();
    let first = series
        .first()
        .ok_or_else(|| PlotError::NoSeries { path: path() })?;
    let joints = panels[0]
        .0
        .samples(first.trajectory)
        .first()
        .map_or(1, |v| v.len().max(1));
    for s in series {
        let trajectory = s.trajectory;
        let label = || s.label.to_string();
        if trajectory.is_empty() {
            return Err(PlotError::EmptySeries {
                path: path(),
                label: label(),
            });
        }
        if let Some(index) = trajectory.t.iter().position(|t| !t.is_finite()) {
            return Err(PlotError::NotFinite {
                path: path(),
                label: label(),
                signal: "t",
                index,
            });
        }
        for (panel, _) in panels {
            let signal = panel.field();
            let samples = panel.samples(trajectory);
            if samples.len() != trajectory.len() {
                return Err(PlotError::LengthMismatch {
                    path: path(),
                    label: label(),
                    signal,
                    times: trajectory.len(),
                    samples: samples.len(),
                });
            }
            for (index, sample) in samples.iter().enumerate() {
                if sample.len() != joints {
                    return Err(PlotError::JointCount {
                        path: path(),
                        label: label(),
                        signal,
                        index,
                        found: sample.len(),
                        expected: joints,
                    });
                }
                if !sample.iter().all(|v| v.is_finite()) {
                    return Err(PlotError::NotFinite {
                        path: path(),
                        label: label(),
                        signal,
                        index,
                    });
                }
            }
        }
    }
    for goal in panels.iter().filter_map(|p| p.1) {
        if goal.len() != joints {
            return Err(PlotError::GoalJointCount {
                path: path(),
                found: goal.len(),
                expected: joints,
            });
        }
        if let Some(index) = goal.iter().position(|g| !g.is_finite()) {
            return Err(PlotError::NotFinite {
                path: path(),
                label: "goal".to_string(),
                signal: "goal",
                index,
            });
        }
    }
    Ok(joints)
}

/// Renders the whole figure as SVG text into `svg`.
fn draw_figure(
    svg: &mut String,
    title: &str,
    series: &[Series],
    panels: &[Panel],
    joints: usize,
    prismatic: &[bool],
) -> DrawResult<()> {
    let root = SVGBackend::with_string(svg, FIGURE_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let body = root.titled(title, ("sans-serif", title_size(title)))?;
    let (charts, legend) = body.split_horizontally(FIGURE_SIZE.0 - LEGEND_WIDTH);
    let time = padded(series.iter().flat_map(|s| s.trajectory.t.iter().copied()));
    // The panels share the time axis: only the bottom one names it.
    let bottom = panels.len() - 1;
    for (k, (panel, area)) in panels
        .iter()
        .zip(charts.split_evenly((panels.len(), 1)))
        .enumerate()
    {
        draw_panel(&area, panel, series, time.clone(), k == bottom)?;
    }
    draw_legend(
        &legend,
        panels[0].signal,
        series,
        joints,
        prismatic,
        panels.iter().any(|p| p.goal.is_some()),
    )?;
    root.present()
}

fn draw_panel(
    area: &DrawingArea<SVGBackend, Shift>,
    panel: &Panel,
    series: &[Series],
    time: Range<f64>,
    with_time_label: bool,
) -> DrawResult<()> {
    let signal = panel.signal;
    let joints = &panel.joints;
    let values = series
        .iter()
        .flat_map(|s| {
            signal
                .samples(s.trajectory)
                .iter()
                .flat_map(|v| joints.iter().map(|&j| v[j]))
        })
        .chain(
            panel
                .goal
                .into_iter()
                .flat_map(|g| joints.iter().map(|&j| g[j])),
        );
    let value_range = padded(values);
    let (time_ticks, value_ticks) = (tick_labels(&time), tick_labels(&value_range));
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(time.clone(), value_range)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(signal.axis_label(panel.linear))
        .x_label_formatter(&time_ticks)
        .y_label_formatter(&value_ticks)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16));
    if with_time_label {
        mesh.x_desc("time t (s)");
    }
    mesh.draw()?;
    if let Some(goal) = panel.goal {
        for &joint in joints {
            let g = goal[joint];
            let ends = [(time.start, g), (time.end, g)];
            chart.draw_series([line(ends, GOAL_LOOK, joint_colour(joint))])?;
        }
    }
    for (k, s) in series.iter().enumerate() {
        let samples = signal.samples(s.trajectory);
        // Every stride-th sample (and the last): a figure is about 800 px wide.
        let stride = samples.len().div_ceil(MAX_POINTS).max(1);
        let last = samples.len() - 1;
        for &joint in joints {
            let points = s
                .trajectory
                .t
                .iter()
                .zip(samples)
                .enumerate()
                .filter(|(i, _)| i % stride == 0 || *i == last)
                .map(|(_, (&t, v))| (t, v[joint]));
            chart.draw_series([line(points, series_look(k), joint_colour(joint))])?;
        }
    }
    Ok(())
}

/// The legend strip: one entry per joint and series, joint-major so that
/// the series of one joint sit together, then the goal entry if any. Rows
/// (and their text) shrink when there are too many entries for the height.
fn draw_legend(
    area: &DrawingArea<SVGBackend, Shift>,
    signal: Signal,
    series: &[Series],
    joints: usize,
    prismatic: &[bool],
    has_goal: bool,
) -> DrawResult<()> {
    const SAMPLE: i32 = 34;
    let mut entries: Vec<(String, Look, RGBColor)> = (0..joints)
        .flat_map(|joint| {
            let linear = prismatic.get(joint).copied().unwrap_or(false);
            series.iter().enumerate().map(move |(k, s)| {
                (
                    format!("{} {}", signal.symbol(joint, linear), s.label),
                    series_look(k),
                    joint_colour(joint),
                )
            })
        })
        .collect();
    if has_goal {
        entries.push(("goal".to_string(), GOAL_LOOK, BLACK));
    }
    let (left, top) = (6, 24);
    let height = area.dim_in_pixel().1 as i32;
    let row_height = ((height - 2 * top) / entries.len() as i32).clamp(6, 22);
    let font_size = f64::from(row_height) * 15.0 / 22.0;
    let text = TextStyle::from(("sans-serif", font_size).into_font())
        .pos(Pos::new(HPos::Left, VPos::Center));
    let bottom = top + row_height * entries.len() as i32;
    area.draw(&Rectangle::new(
        [
            (left, top - row_height / 2 - 4),
            (LEGEND_WIDTH as i32 - 10, bottom - row_height / 2 + 4),
        ],
        BLACK.mix(0.4),
    ))?;
    for (row, (label, look, colour)) in entries.iter().enumerate() {
        let y = top + row_height * row as i32;
        let x = left + 8;
        area.draw(&line([(x, y), (x + SAMPLE, y)], *look, *colour))?;
        area.draw(&Text::new(label.as_str(), (x + SAMPLE + 8, y), &text))?;
    }
    Ok(())
}

/// A polyline through `points` with `look`'s stroke in `colour`, solid or dashed.
fn line<DB, C>(
    points: impl IntoIterator<Item = C>,
    look: Look,
    colour: RGBColor,
) -> DynElement<'static, DB, C>
where
    DB: DrawingBackend,
    C: Clone + 'static,
{
    let points: Vec<C> = points.into_iter().collect();
    let style = look.style(colour);
    match look.dash {
        None => PathElement::new(points, style).into_dyn(),
        Some((dash, gap)) => DashedPathElement::new(points, dash, gap, style).into_dyn(),
    }
}

fn joint_colour(joint: usize) -> RGBColor {
    JOINT_COLOURS[joint % JOINT_COLOURS.len()]
}

fn series_look(index: usize) -> Look {
    SERIES_LOOKS[index % SERIES_LOOKS.len()]
}

/// The range of `values` widened by 5 % on each side (by 1 when all are equal).
fn padded(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad)..(hi + pad)
}

/// Tick labels for an axis spanning `range`, with the decimals its roughly ten
/// ticks need, and "0" rather than "-0" for a tick a rounding error below zero.
fn tick_labels(range: &Range<f64>) -> impl Fn(&f64) -> String + use<> {
    let decimals = (-((range.end - range.start) / 10.0).log10().floor()).max(0.0) as i32;
    let scale = 10f64.powi(decimals);
    move |v: &f64| {
        format!(
            "{:.*}",
            decimals as usize,
            (v * scale).round() / scale + 0.0
        )
    }
}

/// Writes `contents` to `path` atomically.
fn write_replacing(path: &Path, contents: &str) -> Result<(), PlotError> {
    write_atomic(path, contents.as_bytes()).map_err(|e| PlotError::Write {
        path: e.path,
        source: e.source,
    })
}
