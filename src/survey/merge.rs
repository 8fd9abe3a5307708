//! Shards' rows joined into one survey: every description once (a second
//! row of one file is refused), the descriptions no shard has named, and a
//! summary table (robot, DoF, status, the verdict of each check, the first
//! finding) with totals, as Markdown, HTML or JSON.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use super::corpus::discover;
use super::isolate::read_rows;
use super::{Check, Row, Status, SurveyError};

/// One description the shards lack.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Gap {
    /// Its place in the corpus's order.
    pub index: usize,
    /// Its file, when the corpus can still be read where the rows say it was.
    pub file: Option<String>,
}

/// One line of the summary table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Line {
    /// The description.
    pub file: String,
    /// The robot's name.
    pub robot: Option<String>,
    /// Moving joints of the chain surveyed.
    pub dof: Option<u64>,
    /// How its survey ended.
    pub status: Status,
    /// Check name → verdict (`lint`, `crosscheck`, `diff_mujoco`, `base_parameters`).
    pub verdicts: BTreeMap<String, String>,
    /// The number of base parameters.
    pub base_parameters: Option<u64>,
    /// The first thing wrong: the refusal or failure, the worst lint
    /// finding, the first disagreeing model, the first divergence from MuJoCo.
    pub first_finding: Option<String>,
}

/// The merged survey.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Survey {
    /// Descriptions in the corpus.
    pub total: usize,
    /// One line per row, corpus order.
    pub lines: Vec<Line>,
    /// The descriptions no shard has.
    pub gaps: Vec<Gap>,
    /// Counts: rows per status, and per check and verdict.
    pub totals: BTreeMap<String, BTreeMap<String, usize>>,
    /// The longest wall time of one description, seconds, and its file.
    pub slowest: Option<(f64, String)>,
}

/// The rows of `files` joined; a description in two rows (or two files) is refused.
pub fn merge_rows(files: &[PathBuf]) -> Result<Vec<Row>, SurveyError> {
    let mut by_file: BTreeMap<String, (PathBuf, Row)> = BTreeMap::new();
    for path in files {
        for row in read_rows(path)? {
            if let Some((first, _)) = by_file.get(&row.file) {
                return Err(SurveyError::Duplicate {
                    file: row.file,
                    first: first.clone(),
                    second: path.clone(),
                });
            }
            by_file.insert(row.file.clone(), (path.clone(), row));
        }
    }
    let mut rows: Vec<Row> = by_file.into_values().map(|(_, r)| r).collect();
    rows.sort_by_key(|r| r.index);
    if let Some(first) = rows.first()
        && let Some(other) = rows.iter().find(|r| r.total != first.total)
    {
        return Err(SurveyError::Corpora {
            first: (first.file.clone(), first.total),
            second: (other.file.clone(), other.total),
        });
    }
    Ok(rows)
}

/// The folder a row's file was found under: its path less its `file`.
fn root_of(row: &Row) -> Option<PathBuf> {
    let mut root = row.path.clone();
    for _ in row.file.split('/') {
        root = root.parent()?.to_path_buf();
    }
    Some(root)
}

/// The descriptions of the corpus that `rows` lack, named from the corpus
/// when it can be read again where the rows were found.
fn gaps(rows: &[Row]) -> Vec<Gap> {
    let total = rows.first().map_or(0, |r| r.total);
    let have: std::collections::BTreeSet<usize> = rows.iter().map(|r| r.index).collect();
    let mut roots: Vec<PathBuf> = Vec::new();
    for r in rows.iter().filter_map(root_of) {
        if !roots.contains(&r) {
            roots.push(r);
        }
    }
    let found = discover(&roots)
        .ok()
        .filter(|c| c.len() == total && rows.iter().all(|r| c[r.index].file == r.file));
    (0..total)
        .filter(|i| !have.contains(i))
        .map(|index| Gap {
            index,
            file: found.as_ref().map(|c| c[index].file.clone()),
        })
        .collect()
}

fn shorten(s: &str) -> String {
    const MAX: usize = 160;
    let s = s.replace('\n', " ");
    if s.chars().count() <= MAX {
        s
    } else {
        s.chars().take(MAX - 1).collect::<String>() + "…"
    }
}

/// The first thing wrong in a row.
fn first_finding(row: &Row) -> Option<String> {
    if row.status != Status::Ok {
        // The message names the file as found; the table names it as `file`.
        let found = row.path.display().to_string();
        return row
            .message
            .as_deref()
            .map(|m| shorten(&m.replacen(&found, &row.file, 1)));
    }
    let report = |c: &Option<Check>| c.as_ref().and_then(|c| c.report.clone());
    if let Some(f) = report(&row.checks.lint).and_then(|r| {
        r.get("findings")?
            .as_array()?
            .iter()
            .find(|f| f.get("severity").and_then(Value::as_str) != Some("note"))
            .cloned()
    }) {
        let text = |k: &str| f.get(k).and_then(Value::as_str).unwrap_or("");
        let subject = match (text("link"), text("joint")) {
            ("", "") => "file".to_string(),
            ("", joint) => format!("joint {joint}"),
            (link, _) => format!("link {link}"),
        };
        return Some(shorten(&format!(
            "lint {} {} ({subject}): {}",
            text("severity"),
            text("code"),
            text("message")
        )));
    }
    if let Some(r) = report(&row.checks.crosscheck) {
        let terms = r.get("terms").and_then(Value::as_array);
        if let Some(t) = terms
            .into_iter()
            .flatten()
            .find(|t| t.get("agrees") == Some(&Value::Bool(false)))
        {
            return Some(format!(
                "crosscheck: model {} disagrees with {}",
                t.get("model").and_then(Value::as_str).unwrap_or("?"),
                r.get("reference").and_then(Value::as_str).unwrap_or("?")
            ));
        }
        for key in ["trajectory", "trajectory_mujoco"] {
            if r.get(key).and_then(|t| t.get("converges")) == Some(&Value::Bool(false)) {
                return Some(format!("crosscheck: {key} does not converge at order 1"));
            }
        }
    }
    if let Some(d) =
        report(&row.checks.diff_mujoco).and_then(|r| r.get("first_divergence").cloned())
        && !d.is_null()
    {
        let text = |k: &str| match d.get(k) {
            Some(Value::String(s)) => s.clone(),
            Some(v) => v.to_string(),
            None => String::new(),
        };
        return Some(shorten(&format!(
            "MuJoCo: body {} {} differs (cause {})",
            text("body"),
            text("quantity"),
            text("cause")
        )));
    }
    None
}

/// The summary of merged rows.
pub fn summarise(rows: &[Row]) -> Survey {
    let mut totals: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let mut count = |group: &str, key: &str| {
        *totals
            .entry(group.to_string())
            .or_default()
            .entry(key.to_string())
            .or_default() += 1;
    };
    let mut lines = Vec::with_capacity(rows.len());
    for row in rows {
        count("status", &row.status.to_string());
        let mut verdicts = BTreeMap::new();
        for (name, c) in row.checks.named() {
            count(name, &c.verdict);
            verdicts.insert(name.to_string(), c.verdict.clone());
        }
        let info = |k: &str| row.info.as_ref().and_then(|i| i.get(k)).cloned();
        lines.push(Line {
            file: row.file.clone(),
            robot: info("name").and_then(|v| v.as_str().map(str::to_string)),
            dof: row.dof(),
            status: row.status,
            verdicts,
            base_parameters: row
                .checks
                .base_parameters
                .as_ref()
                .and_then(|c| c.report.as_ref()?.get("count")?.as_u64()),
            first_finding: first_finding(row),
        });
    }
    let slowest = rows
        .iter()
        .max_by(|a, b| a.seconds.total_cmp(&b.seconds))
        .map(|r| (r.seconds, r.file.clone()));
    Survey {
        total: rows.first().map_or(0, |r| r.total),
        lines,
        gaps: gaps(rows),
        totals,
        slowest,
    }
}

/// The checks, in the table's order.
const CHECKS: [&str; 3] = ["lint", "crosscheck", "diff_mujoco"];

fn cells(l: &Line) -> Vec<String> {
    let mut c = vec![
        l.file.clone(),
        l.robot.clone().unwrap_or_default(),
        l.dof.map_or("-".into(), |d| d.to_string()),
        l.status.to_string(),
    ];
    for check in CHECKS {
        c.push(l.verdicts.get(check).cloned().unwrap_or("-".into()));
    }
    c.push(l.base_parameters.map_or("-".into(), |b| b.to_string()));
    c.push(l.first_finding.clone().unwrap_or_default());
    c
}

const HEADER: [&str; 9] = [
    "file",
    "robot",
    "DoF",
    "status",
    "lint",
    "crosscheck",
    "MuJoCo import",
    "base parameters",
    "first finding",
];

fn totals_lines(s: &Survey) -> Vec<String> {
    let mut out = vec![format!(
        "{} of {} descriptions surveyed",
        s.lines.len(),
        s.total
    )];
    for (group, counts) in &s.totals {
        let list: Vec<String> = counts.iter().map(|(k, n)| format!("{n} {k}")).collect();
        out.push(format!("{group}: {}", list.join(", ")));
    }
    if let Some((secs, file)) = &s.slowest {
        out.push(format!("slowest: {file}, {secs:.1} s"));
    }
    if !s.gaps.is_empty() {
        let named: Vec<String> = s
            .gaps
            .iter()
            .map(|g| match &g.file {
                Some(f) => format!("#{} {f}", g.index),
                None => format!("#{}", g.index),
            })
            .collect();
        out.push(format!("missing ({}): {}", s.gaps.len(), named.join(", ")));
    }
    out
}

/// The survey as a Markdown table and its totals.
pub fn markdown(s: &Survey) -> String {
    let esc = |t: &str| t.replace('|', "\\|");
    let mut t = format!("| {} |\n", HEADER.join(" | "));
    t += &format!("|{}\n", "---|".repeat(HEADER.len()));
    for l in &s.lines {
        let c: Vec<String> = cells(l).iter().map(|c| esc(c)).collect();
        t += &format!("| {} |\n", c.join(" | "));
    }
    t += "\n";
    for line in totals_lines(s) {
        t += &format!("- {line}\n");
    }
    t
}

/// The survey as one HTML page (no scripts, no outside resources).
pub fn html(s: &Survey) -> String {
    let esc = |t: &str| {
        t.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
    };
    let mut t = String::from(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>armcheck survey</title>\n<style>table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}</style></head><body>\n<table>\n<tr>",
    );
    for h in HEADER {
        t += &format!("<th>{}</th>", esc(h));
    }
    t += "</tr>\n";
    for l in &s.lines {
        t += "<tr>";
        for c in cells(l) {
            t += &format!("<td>{}</td>", esc(&c));
        }
        t += "</tr>\n";
    }
    t += "</table>\n<ul>\n";
    for line in totals_lines(s) {
        t += &format!("<li>{}</li>\n", esc(&line));
    }
    t + "</ul>\n</body></html>\n"
}

/// The survey in the format `out`'s extension names (`.md`, `.html`, `.json`).
pub fn render(s: &Survey, out: &Path) -> Result<String, SurveyError> {
    match out.extension().and_then(|e| e.to_str()) {
        Some("md") => Ok(markdown(s)),
        Some("html") | Some("htm") => Ok(html(s)),
        Some("json") => serde_json::to_string_pretty(s)
            .map(|t| t + "\n")
            .map_err(|e| SurveyError::Write {
                path: out.to_path_buf(),
                message: e.to_string(),
            }),
        _ => Err(SurveyError::Format(out.to_path_buf())),
    }
}
