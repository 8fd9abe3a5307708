//! The page: the scene and what a check adds to it, as JSON inside one HTML
//! file with the renderer's script and style; the initial camera, fixed by
//! the scene's bounds, so that a test can project a point as the page does.

use serde::Serialize;

use super::mesh::PageMesh;
use super::scene::{ArmScene, SceneBuilder};
use super::{ViewError, finite};

const RENDER_JS: &str = include_str!("js/render.js");
const APP_JS: &str = include_str!("js/app.js");
const STYLE: &str = include_str!("js/page.css");

/// Forbids every request: a page that tried one would log a violation.
const POLICY: &str =
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:";

/// Which check made the page (what the side panel shows).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PageKind {
    /// `armcheck view`: the arm alone.
    View,
    /// `lint --html`: findings on their links.
    Lint,
    /// `diff --html`: two readings of one robot.
    Diff,
    /// `simulate`/`crosscheck --html`: a motion, plots, a ghost plant.
    Motion,
    /// `reproduce --html`: the report, and the move in 3-D.
    Report,
    /// `log-check --html`: the arm along a measured log, measured and model torques.
    Log,
    /// `identify --html`: the log, the fits' torques and the fit's bodies beside the URDF's.
    Identify,
}

/// The initial view: looking at `target` from `distance` along the
/// direction of azimuth `yaw` and elevation `pitch` (rad) about world z,
/// with world z up, vertical field of view `fovy` (rad), clip planes
/// `near`/`far`. The page's eye is
/// `target + distance (cos pitch cos yaw, cos pitch sin yaw, sin pitch)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Camera {
    /// The point looked at (m).
    pub target: [f64; 3],
    /// Eye distance (m).
    pub distance: f64,
    /// Azimuth (rad).
    pub yaw: f64,
    /// Elevation (rad).
    pub pitch: f64,
    /// Vertical field of view (rad).
    pub fovy: f64,
    /// Near clip distance (m).
    pub near: f64,
    /// Far clip distance (m).
    pub far: f64,
}

impl Camera {
    /// The camera that shows the first arm whole at rest, and the body
    /// origins of its motion throughout.
    fn framing(arm: Option<&ArmScene>) -> Camera {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for link in arm.map_or(&[][..], |a| &a.links) {
            let Some(body) = arm.and_then(|a| a.poses.get(link.body)) else {
                continue;
            };
            let mut add = |p: [f64; 3], r: f64| {
                let w = apply(body, p);
                for k in 0..3 {
                    lo[k] = lo[k].min(w[k] - r);
                    hi[k] = hi[k].max(w[k] + r);
                }
            };
            add([link.frame[0], link.frame[1], link.frame[2]], 0.0);
            add(link.com, 0.0);
            for s in &link.solids {
                let r = if s.kind == "mesh" {
                    0.0
                } else {
                    s.size.iter().fold(0.0, |a: f64, b| a.max(*b))
                };
                add([s.pose[0], s.pose[1], s.pose[2]], r);
            }
        }
        // A motion's whole reach, not only its first pose.
        if let Some(m) = arm.and_then(|a| a.motion.as_ref()) {
            for k in 0..3 {
                lo[k] = lo[k].min(m.reach.0[k]);
                hi[k] = hi[k].max(m.reach.1[k]);
            }
        }
        let (target, radius) = if lo[0].is_finite() {
            let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
            let r = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt() / 2.0;
            (c, r.max(0.1))
        } else {
            ([0.0; 3], 1.0)
        };
        let fovy = 45f64.to_radians();
        let distance = 1.15 * radius / (fovy / 2.0).sin();
        Camera {
            target,
            distance,
            yaw: 40f64.to_radians(),
            pitch: 25f64.to_radians(),
            fovy,
            near: distance / 100.0,
            far: distance * 20.0,
        }
    }
}

/// `pose` applied to point `p`.
fn apply(pose: &[f64; 7], p: [f64; 3]) -> [f64; 3] {
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        pose[6], pose[3], pose[4], pose[5],
    ));
    let w = q * nalgebra::Vector3::from(p);
    [w.x + pose[0], w.y + pose[1], w.z + pose[2]]
}

/// A finding as the page lists it.
#[derive(Debug, Clone, Serialize)]
pub struct PageFinding {
    /// `error`, `warning` or `note`.
    pub severity: String,
    /// The finding's code.
    pub code: String,
    /// The link it colours.
    pub link: Option<String>,
    /// The joint it concerns.
    pub joint: Option<String>,
    /// What is wrong.
    pub message: String,
    /// The `<inertial>` to paste instead.
    pub suggestion: Option<String>,
}

/// One body compared in a diff.
#[derive(Debug, Clone, Serialize)]
pub struct DiffBody {
    /// The body (as the first reading names it).
    pub name: String,
    /// The quantities that differ, with both values (e.g. `mass: 1.2 vs 0.9`).
    pub differences: Vec<String>,
    /// The likely cause, when the diff names one.
    pub cause: Option<String>,
}

/// One named curve of a plot.
#[derive(Debug, Clone, Serialize)]
pub struct Series {
    /// Its name (a joint, a plant).
    pub name: String,
    /// One value per plot time.
    pub values: Vec<f64>,
}

/// A plot beside the view, with a cursor at the slider's time.
#[derive(Debug, Clone, Serialize)]
pub struct Plot {
    /// Its title, with the unit.
    pub title: String,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// The curves.
    pub series: Vec<Series>,
}

impl Plot {
    /// A plot whose every number is checked finite.
    pub fn new(title: &str, t: Vec<f64>, series: Vec<Series>) -> Result<Plot, ViewError> {
        for (k, v) in t.iter().enumerate() {
            finite(|| format!("{title}: time of sample {k}"), *v)?;
        }
        for s in &series {
            for (k, v) in s.values.iter().enumerate() {
                finite(
                    || {
                        format!(
                            "{title}: {} at t = {} s",
                            s.name,
                            t.get(k).copied().unwrap_or(f64::NAN)
                        )
                    },
                    *v,
                )?;
            }
        }
        Ok(Plot {
            title: title.to_string(),
            t,
            series,
        })
    }
}

/// Everything one page shows.
#[derive(Debug, Clone, Serialize)]
pub struct Page {
    /// Which check made it.
    pub kind: PageKind,
    /// The page title.
    pub title: String,
    /// The arms (the second of a diff or a motion is the ghost).
    pub arms: Vec<ArmScene>,
    /// Meshes the arms' solids index.
    pub meshes: Vec<PageMesh>,
    /// What could not be drawn as written.
    pub warnings: Vec<String>,
    /// The initial camera.
    pub camera: Camera,
    /// Lint findings.
    pub findings: Vec<PageFinding>,
    /// Diff: the bodies that differ.
    pub diff: Vec<DiffBody>,
    /// Plots beside the view.
    pub plots: Vec<Plot>,
    /// A report as HTML (from Markdown).
    pub report: Option<String>,
}

impl Page {
    /// A page of `arms` with the meshes and warnings `scenes` collected.
    pub fn new(kind: PageKind, title: &str, scenes: SceneBuilder, arms: Vec<ArmScene>) -> Page {
        Page {
            kind,
            title: title.to_string(),
            camera: Camera::framing(arms.first()),
            arms,
            meshes: scenes.meshes,
            warnings: scenes.warnings,
            findings: Vec::new(),
            diff: Vec::new(),
            plots: Vec::new(),
            report: None,
        }
    }

    /// Sets the report from its Markdown text.
    pub fn with_report(mut self, markdown_text: &str) -> Page {
        self.report = Some(markdown(markdown_text));
        self
    }

    /// The HTML file's text.
    pub fn html(&self) -> Result<String, ViewError> {
        // `<` escaped: no `</script>` in the data can end its element.
        let data = serde_json::to_string(self)?.replace('<', "\\u003c");
        Ok(format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n\
             <meta http-equiv=\"Content-Security-Policy\" content=\"{POLICY}\">\n\
             <title>{}</title>\n<style>\n{STYLE}</style></head>\n\
             <body><canvas id=\"view\"></canvas><aside id=\"side\"></aside>\n\
             <script type=\"application/json\" id=\"armcheck-data\">{data}</script>\n\
             <script>\n{RENDER_JS}\n{APP_JS}</script>\n</body></html>\n",
            escape(&self.title)
        ))
    }
}

/// Text as HTML text.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Inline Markdown: escaped text, `code` spans; links keep their text only
/// (the page opens nothing).
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (k, part) in escape(s).split('`').enumerate() {
        if k % 2 == 1 {
            out.push_str("<code>");
            out.push_str(part);
            out.push_str("</code>");
        } else {
            out.push_str(&strip_links(part));
        }
    }
    out
}

/// `[text](target)` → `text`; `![alt](image)` → `alt`.
fn strip_links(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(open) = rest.find('[') {
        let Some(close) = rest[open..].find("](").map(|c| open + c) else {
            break;
        };
        let Some(end) = rest[close..].find(')').map(|e| close + e) else {
            break;
        };
        out.push_str(rest[..open].trim_end_matches('!'));
        out.push_str(&rest[open + 1..close]);
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    out
}

/// The Markdown a report uses (headings, paragraphs, lists, tables, code
/// blocks) as HTML.
fn markdown(text: &str) -> String {
    let mut out = String::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let t = line.trim_end();
        if t.starts_with("```") {
            out.push_str("<pre>");
            for l in lines.by_ref() {
                if l.trim_end().starts_with("```") {
                    break;
                }
                out.push_str(&escape(l));
                out.push('\n');
            }
            out.push_str("</pre>\n");
        } else if let Some(level) = (1..=4).find(|n| t.starts_with(&format!("{} ", "#".repeat(*n))))
        {
            out.push_str(&format!(
                "<h{level}>{}</h{level}>\n",
                inline(&t[level + 1..])
            ));
        } else if t.starts_with('|') {
            out.push_str("<table>");
            let mut row = Some(t.to_string());
            let mut first = true;
            while let Some(r) = row {
                let cells: Vec<&str> = r.trim().trim_matches('|').split('|').collect();
                if !cells
                    .iter()
                    .all(|c| c.trim().chars().all(|ch| ch == '-' || ch == ':'))
                {
                    let tag = if first { "th" } else { "td" };
                    out.push_str("<tr>");
                    for c in cells {
                        out.push_str(&format!("<{tag}>{}</{tag}>", inline(c.trim())));
                    }
                    out.push_str("</tr>");
                    first = false;
                }
                row = lines
                    .next_if(|l| l.trim_start().starts_with('|'))
                    .map(str::to_string);
            }
            out.push_str("</table>\n");
        } else if let Some(item) = t.strip_prefix("- ") {
            out.push_str(&format!("<ul><li>{}", inline(item)));
            while let Some(l) =
                lines.next_if(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
            {
                match l.strip_prefix("- ") {
                    Some(i) => out.push_str(&format!("</li><li>{}", inline(i))),
                    None => out.push_str(&format!(" {}", inline(l.trim()))),
                }
            }
            out.push_str("</li></ul>\n");
        } else if !t.trim().is_empty() && !t.starts_with("<!--") {
            out.push_str(&format!("<p>{}", inline(t)));
            while let Some(l) = lines.next_if(|l| {
                let l = l.trim();
                !l.is_empty() && !l.starts_with('#') && !l.starts_with('|') && !l.starts_with("```")
            }) {
                out.push(' ');
                out.push_str(&inline(l.trim()));
            }
            out.push_str("</p>\n");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_of_a_report_is_escaped_html() {
        let html = markdown(
            "# Title <x>\n\nA `q<1` line\nwrapped, [see](http://a).\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n- one\n- two\n",
        );
        assert_eq!(
            html,
            "<h1>Title &lt;x&gt;</h1>\n<p>A <code>q&lt;1</code> line wrapped, see.</p>\n\
             <table><tr><th>a</th><th>b</th></tr><tr><td>1</td><td>2</td></tr></table>\n\
             <ul><li>one</li><li>two</li></ul>\n"
        );
    }
}
