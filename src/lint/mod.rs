//! `armcheck lint`: is this URDF physically right?
//!
//! Compares what each link declares (mass, centre of mass, inertia) with what
//! its own geometry implies (collision, else visual; parry3d mass properties),
//! names the slip that best explains a difference (grams, g·mm², inertia about
//! the origin, a dropped rotation, permuted axes, one entry off by a power of
//! ten, a placeholder), and checks the joints' conventions. Every problem is
//! reported at once, each with a stable code (listed in
//! `docs/guide/lint.md`); [`LintReport::fixed`] pastes the geometry-derived inertials in.
//!
//! # Example
//!
//! ```
//! use armcheck::lint::{lint_str, LintOptions, Severity};
//! let urdf = r#"<robot name="r">
//!   <link name="base"/>
//!   <link name="arm">
//!     <inertial><mass value="2700"/>
//!       <inertia ixx="450" ixy="0" ixz="0" iyy="450" iyz="0" izz="450"/></inertial>
//!     <collision><geometry><box size="1 1 1"/></geometry></collision>
//!   </link>
//!   <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
//!     <limit lower="-1" upper="1" effort="10" velocity="1"/><dynamics damping="0.1"/></joint>
//! </robot>"#;
//! let report = lint_str(urdf, "r.urdf", &LintOptions::default()).unwrap();
//! assert_eq!(report.summary.errors, 0);
//! assert!(report.findings.is_empty());
//! ```

mod collada;
pub(crate) mod document;
pub mod geometry;
pub mod inertia;
mod joints;

use std::collections::{HashMap, HashSet};
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, Vector3};
use serde::Serialize;
use thiserror::Error;

use crate::model::inertia_rule::{self, Flaw, Verdict};
use crate::model::{Inertial, ModelError, UrdfDocument};
use crate::number::sig;

use document::{RawInertial, RawLink, RawRobot};
use geometry::{GeometryProblem, GeometryProps, MeshCache, MeshPaths, MeshRemark};
use inertia::{Agreement, CAUSE_MARGIN, Case, ERROR_FACTOR, PASS_FACTOR, Slip};

/// Default plausible density range (kg/m³): from foams and plastics to tungsten.
pub const DEFAULT_DENSITY: (f64, f64) = (100.0, 25_000.0);

/// Above this conditioning κ of a link's inertia, Rapier's κ²ε floor is worth a warning.
pub const CONDITIONING_WARNING: f64 = 1e6;

/// How bad a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The file is physically wrong; exit status 4.
    Error,
    /// Probably wrong, or costly; exit status 4 under `--deny warnings`.
    Warning,
    /// Worth knowing; never changes the exit status.
    Note,
}

/// A number, pair, vector or matrix attached to a finding (SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum FindingValue {
    /// One number.
    Number(f64),
    /// A range, lowest first.
    Pair([f64; 2]),
    /// A 3-vector.
    Vector([f64; 3]),
    /// A 3×3 matrix, rows.
    Matrix([[f64; 3]; 3]),
}

impl From<&Matrix3<f64>> for FindingValue {
    fn from(m: &Matrix3<f64>) -> Self {
        FindingValue::Matrix([0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]]))
    }
}

impl From<&Vector3<f64>> for FindingValue {
    fn from(v: &Vector3<f64>) -> Self {
        FindingValue::Vector([v.x, v.y, v.z])
    }
}

/// One problem found in the file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// Stable code, e.g. `inertia.about-origin`.
    pub code: &'static str,
    /// Error, warning or note.
    pub severity: Severity,
    /// The link concerned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub link: Option<String>,
    /// The joint concerned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint: Option<String>,
    /// What is wrong, and the likely cause.
    pub message: String,
    /// The value found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<FindingValue>,
    /// The value expected.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected: Option<FindingValue>,
    /// The geometry-derived `<inertial>` block to paste in place of the link's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suggestion: Option<String>,
}

impl Finding {
    /// A finding with only code, severity and message.
    pub fn new(code: &'static str, severity: Severity, message: String) -> Finding {
        Finding {
            code,
            severity,
            link: None,
            joint: None,
            message,
            value: None,
            expected: None,
            suggestion: None,
        }
    }

    fn on_link(mut self, link: &str) -> Finding {
        self.link = Some(link.to_string());
        self
    }

    fn values(mut self, value: FindingValue, expected: FindingValue) -> Finding {
        self.value = Some(value);
        self.expected = Some(expected);
        self
    }
}

/// Counts by severity.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Summary {
    /// Errors.
    pub errors: usize,
    /// Warnings.
    pub warnings: usize,
    /// Notes.
    pub notes: usize,
}

/// Which geometry a link was measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GeometrySource {
    /// `<collision>` elements.
    Collision,
    /// `<visual>` elements (the link has no collision).
    Visual,
    /// Neither.
    None,
}

/// One link as lint saw it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkSummary {
    /// The link name.
    pub name: String,
    /// Declared mass (kg); 0 without `<inertial>`.
    pub mass: f64,
    /// The geometry used.
    pub geometry: GeometrySource,
    /// Volume of that geometry (m³), when every element of it could be measured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume: Option<f64>,
    /// mass / volume (kg/m³).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// κ: largest / smallest principal moment of the declared inertia.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia_ratio: Option<f64>,
}

/// Replacement of one `<inertial>` element's bytes.
#[derive(Debug, Clone, PartialEq)]
struct Edit {
    range: Range<usize>,
    text: String,
}

/// Everything lint found in one file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LintReport {
    /// Findings, worst first, in document order within a severity.
    pub findings: Vec<Finding>,
    /// Counts by severity.
    pub summary: Summary,
    /// Every link checked, in document order.
    pub links: Vec<LinkSummary>,
    #[serde(skip)]
    edits: Vec<Edit>,
}

impl LintReport {
    /// True when there is an error, or a warning and `deny_warnings`.
    pub fn fails(&self, deny_warnings: bool) -> bool {
        self.summary.errors > 0 || (deny_warnings && self.summary.warnings > 0)
    }

    /// Number of `<inertial>` elements [`LintReport::fixed`] replaces.
    pub fn fix_count(&self) -> usize {
        self.edits.len()
    }

    /// `text` (the linted file's text) with every flagged `<inertial>`
    /// replaced by its suggestion; every other byte unchanged.
    pub fn fixed(&self, text: &str) -> String {
        let mut out = String::with_capacity(text.len());
        let mut at = 0;
        for edit in &self.edits {
            out.push_str(&text[at..edit.range.start]);
            out.push_str(&edit.text);
            at = edit.range.end;
        }
        out.push_str(&text[at..]);
        out
    }
}

/// How to lint.
#[derive(Debug, Clone)]
pub struct LintOptions {
    /// Check only the chain root → this link and the links fixed to it.
    pub tip: Option<String>,
    /// `--package-path` folders, then `ROS_PACKAGE_PATH`'s, in search order.
    pub package_paths: Vec<PathBuf>,
    /// Plausible density range (kg/m³).
    pub density: (f64, f64),
}

impl Default for LintOptions {
    fn default() -> Self {
        LintOptions {
            tip: None,
            package_paths: Vec::new(),
            density: DEFAULT_DENSITY,
        }
    }
}

/// The folders `package://` meshes are searched in: `given` (the
/// `--package-path` folders), then those of `ROS_PACKAGE_PATH`.
pub fn package_search_path(given: &[PathBuf]) -> Vec<PathBuf> {
    let mut paths = given.to_vec();
    if let Some(ros) = std::env::var_os("ROS_PACKAGE_PATH") {
        paths.extend(std::env::split_paths(&ros).filter(|p| !p.as_os_str().is_empty()));
    }
    paths
}

/// Why a file could not be linted at all (exit status 1).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LintError {
    /// The file could not be read, or is not well-formed XML.
    #[error(transparent)]
    Read(#[from] ModelError),
    /// The top element is not `<robot>`.
    #[error("{file}: the top element is <{tag}>, not <robot>")]
    NotUrdf {
        /// The file.
        file: String,
        /// The tag found.
        tag: String,
    },
    /// `--tip` names no link.
    #[error("{file}: no link named '{tip}' (--tip)")]
    UnknownTip {
        /// The file.
        file: String,
        /// The name given.
        tip: String,
    },
    /// `--density` is not a positive, finite, ordered range.
    #[error("--density {lo},{hi}: need 0 < LO < HI, both finite")]
    BadDensity {
        /// Low end.
        lo: f64,
        /// High end.
        hi: f64,
    },
    /// `--fix` names the linted file itself.
    #[error("{file}: --fix would overwrite the input; name another file")]
    FixOverInput {
        /// The file.
        file: String,
    },
    /// The `--fix` target may not be replaced (a device, FIFO, directory,
    /// dangling link or read-only file); nothing was written.
    #[error("{file}: --fix refused: {reason}")]
    FixRefused {
        /// The output file.
        file: String,
        /// Why.
        reason: String,
    },
    /// The fixed copy could not be written.
    #[error("{file}: cannot write the fixed copy: {source}")]
    FixWrite {
        /// The output file.
        file: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// Lints a URDF file; meshes are looked up relative to its folder.
pub fn lint_file(path: &Path, options: &LintOptions) -> Result<(LintReport, String), LintError> {
    let file = path.display().to_string();
    let text = crate::model::read_bounded(path, &file)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let report = lint_document(&UrdfDocument::parse(&text, &file)?, &base, options)?;
    Ok((report, text))
}

/// Lints URDF text; `source` names it in errors, relative meshes are looked up in the working folder.
pub fn lint_str(text: &str, source: &str, options: &LintOptions) -> Result<LintReport, LintError> {
    lint_document(&UrdfDocument::parse(text, source)?, Path::new(""), options)
}

/// Writes `report.fixed(text)` to `out` atomically (a temporary file in the
/// same folder, then a rename), refusing to write over `input`.
pub fn write_fixed(
    report: &LintReport,
    text: &str,
    input: &Path,
    out: &Path,
) -> Result<(), LintError> {
    let same = match (input.canonicalize(), out.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        return Err(LintError::FixOverInput {
            file: out.display().to_string(),
        });
    }
    let file = out.display().to_string();
    let refused = |reason: String| LintError::FixRefused {
        file: file.clone(),
        reason,
    };
    // A symlink is written through (its target is replaced, the link stays).
    let (target, existing) = match std::fs::symlink_metadata(out) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => (out.to_path_buf(), None),
        Err(e) => return Err(refused(e.to_string())),
        Ok(meta) if meta.file_type().is_symlink() => {
            let target = out.canonicalize().map_err(|_| {
                refused("a symbolic link to nothing; --fix writes a link's target, and this one has none".to_string())
            })?;
            let meta = std::fs::metadata(&target).map_err(|e| refused(e.to_string()))?;
            (target, Some(meta))
        }
        Ok(meta) => (out.to_path_buf(), Some(meta)),
    };
    if let Some(meta) = &existing {
        check_replaceable(&target, meta).map_err(refused)?;
    }
    // Errors never name the temporary file: only what went wrong.
    let failed = |what: &str, e: std::io::Error| LintError::FixWrite {
        file: file.clone(),
        source: std::io::Error::new(e.kind(), format!("{what}: {}", e.kind())),
    };
    let folder = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // Dropped on any failure below, the temporary file is removed.
    let mut tmp = tempfile::Builder::new()
        .prefix(".armcheck-fix-")
        .tempfile_in(folder)
        .map_err(|e| failed("cannot create a file in its folder", e))?;
    tmp.write_all(report.fixed(text).as_bytes())
        .map_err(|e| failed("cannot write", e))?;
    if let Some(meta) = &existing {
        keep_mode_and_owner(tmp.as_file(), meta)
            .map_err(|e| failed("cannot keep its mode and owner", e))?;
    }
    tmp.as_file()
        .sync_all()
        .map_err(|e| failed("cannot flush to disk", e))?;
    tmp.persist(&target)
        .map_err(|e| failed("cannot move the new copy into place", e.error))?;
    std::fs::File::open(folder)
        .and_then(|d| d.sync_all())
        .map_err(|e| failed("cannot flush its folder", e))?;
    Ok(())
}

/// Why an existing `--fix` target may not be replaced: not a regular file,
/// read-only, or not writable by this user.
fn check_replaceable(path: &Path, meta: &std::fs::Metadata) -> Result<(), String> {
    if !meta.is_file() {
        let kind = crate::input::FileKind::of(meta.file_type());
        return Err(format!("it is {kind}; --fix writes only regular files"));
    }
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        use std::os::unix::fs::PermissionsExt;
        if meta.permissions().mode() & 0o222 == 0 {
            return Err("the file is read-only; --fix does not replace it".to_string());
        }
        let c = std::ffi::CString::new(path.as_os_str().as_bytes())
            .map_err(|_| "the path holds a NUL byte".to_string())?;
        // SAFETY: `c` is a valid NUL-terminated string for the call's duration.
        if unsafe { libc::access(c.as_ptr(), libc::W_OK) } != 0 {
            return Err(format!(
                "you may not write it ({}); --fix does not replace it",
                std::io::Error::last_os_error().kind()
            ));
        }
    }
    Ok(())
}

/// Gives the replacement the mode and owner of the file it replaces.
fn keep_mode_and_owner(file: &std::fs::File, meta: &std::fs::Metadata) -> std::io::Result<()> {
    file.set_permissions(meta.permissions())?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let now = file.metadata()?;
        if now.uid() != meta.uid() || now.gid() != meta.gid() {
            std::os::unix::fs::fchown(file, Some(meta.uid()), Some(meta.gid()))?;
        }
    }
    Ok(())
}

/// Lints a parsed URDF (the same [`UrdfDocument`] an [`crate::ArmModel`]
/// can be read from); relative meshes are looked up in `base`.
pub fn lint_document(
    doc: &UrdfDocument,
    base: &Path,
    options: &LintOptions,
) -> Result<LintReport, LintError> {
    let (lo, hi) = options.density;
    if !(lo > 0.0 && lo < hi && hi.is_finite()) {
        return Err(LintError::BadDensity { lo, hi });
    }
    let tag = doc.xml().root_element().tag_name().name();
    if tag != "robot" {
        return Err(LintError::NotUrdf {
            file: doc.source().to_string(),
            tag: tag.to_string(),
        });
    }
    let source = doc.source();
    let robot = document::read(doc.xml(), doc.text());
    let tree = Tree::new(&robot);
    let scope = match &options.tip {
        None => None,
        Some(tip) => Some(
            tree.scope(&robot, tip)
                .ok_or_else(|| LintError::UnknownTip {
                    file: source.to_string(),
                    tip: tip.clone(),
                })?,
        ),
    };
    let in_scope = |link: &str| scope.as_ref().is_none_or(|s| s.contains(link));
    let paths = MeshPaths {
        base: base.to_path_buf(),
        packages: options.package_paths.clone(),
    };
    let mut linter = Linter {
        density: options.density,
        paths,
        meshes: MeshCache::default(),
        findings: robot.findings.clone(),
        links: Vec::new(),
        edits: Vec::new(),
    };
    linter.findings.extend(tree.problems.iter().cloned());
    let checked: Vec<&RawLink> = robot.links.iter().filter(|l| in_scope(&l.name)).collect();
    let placeholders = shared_placeholders(&checked, &tree);
    let judged = judge_inertias(&robot, &tree);
    for link in &checked {
        let moves = tree.moves(&link.name);
        let rigid = tree
            .parent
            .get(link.name.as_str())
            .is_some_and(|j| !robot.joints[*j].moves());
        let verdict = judged.get(link.name.as_str());
        linter.link(
            link,
            moves,
            rigid,
            placeholders.get(link.name.as_str()),
            verdict,
        );
    }
    for joint in robot
        .joints
        .iter()
        .filter(|j| in_scope(&j.child) && in_scope(&j.parent))
    {
        linter.findings.extend(joints::check(joint, &robot.joints));
    }
    Ok(linter.finish())
}

/// The link tree: who is whose parent, and which links move.
struct Tree<'r> {
    /// Child link → index of its joint.
    parent: HashMap<&'r str, usize>,
    joints: &'r [document::RawJoint],
    problems: Vec<Finding>,
}

impl<'r> Tree<'r> {
    fn new(robot: &'r RawRobot) -> Tree<'r> {
        let names: HashSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        let mut parent = HashMap::new();
        let mut problems = Vec::new();
        for (i, j) in robot.joints.iter().enumerate() {
            for (role, link) in [("parent", &j.parent), ("child", &j.child)] {
                if !names.contains(link.as_str()) {
                    let mut f = Finding::new(
                        "urdf.structure",
                        Severity::Error,
                        format!("joint names {role} link '{link}', which is not defined"),
                    );
                    f.joint = Some(j.name.clone());
                    problems.push(f);
                }
            }
            if parent.insert(j.child.as_str(), i).is_some() {
                problems.push(
                    Finding::new(
                        "urdf.structure",
                        Severity::Error,
                        "the link is the child of several joints".to_string(),
                    )
                    .on_link(&j.child),
                );
            }
        }
        Tree {
            parent,
            joints: &robot.joints,
            problems,
        }
    }

    /// The joints from `link` up to the root, nearest first (stops on a cycle).
    fn ancestry(&self, link: &'r str) -> Vec<usize> {
        let mut seen = HashSet::new();
        let mut path = Vec::new();
        let mut at = link;
        while let Some(&j) = self.parent.get(at) {
            if !seen.insert(j) {
                break;
            }
            path.push(j);
            at = self.joints[j].parent.as_str();
        }
        path
    }

    /// A moving joint lies between the root and `link`.
    fn moves(&self, link: &'r str) -> bool {
        self.ancestry(link).iter().any(|&j| self.joints[j].moves())
    }

    /// The rigid body `link` belongs to: the link at the head of its chain of
    /// fixed joints (the child of a moving joint, or the root), and `link`'s
    /// pose in the head's frame.
    fn rigid_head(&self, link: &'r str) -> (&'r str, Isometry3<f64>) {
        let mut pose = Isometry3::identity();
        let mut at = link;
        let mut seen = HashSet::new();
        while let Some(&j) = self.parent.get(at) {
            let joint = &self.joints[j];
            if joint.moves() || !seen.insert(j) {
                break;
            }
            pose = joint.origin * pose;
            at = joint.parent.as_str();
        }
        (at, pose)
    }

    /// The links on the chain root → `tip`, and every link fixed to one of them.
    fn scope(&self, robot: &'r RawRobot, tip: &str) -> Option<HashSet<String>> {
        let tip = robot.links.iter().find(|l| l.name == tip)?;
        let mut set: HashSet<String> = HashSet::from([tip.name.clone()]);
        for j in self.ancestry(&tip.name) {
            set.insert(self.joints[j].parent.clone());
        }
        // Grow through fixed joints until nothing changes (bounded by the joint count).
        for _ in 0..=robot.joints.len() {
            let before = set.len();
            for j in robot.joints.iter().filter(|j| !j.moves()) {
                if set.contains(&j.parent) {
                    set.insert(j.child.clone());
                }
            }
            if set.len() == before {
                break;
            }
        }
        Some(set)
    }
}

/// How one link's inertia was judged by the loader's rule ([`inertia_rule`]).
struct Judged<'r> {
    /// Its own tensor, inside its rigid body.
    own: Verdict,
    /// The head link of its rigid body.
    body: &'r str,
    /// The links merged with the head, when the link is a moving head.
    merged: Vec<&'r str>,
    /// The merged tensor, when the link is a moving head whose parts all hold
    /// (else the parts' verdicts already say what is wrong).
    whole: Verdict,
}

/// Every link's tensor judged inside its rigid body (the links joined to it
/// by fixed joints, merged as the dynamics sees them), and each moving
/// body's merged tensor: the rule the loader applies.
fn judge_inertias<'r>(robot: &'r RawRobot, tree: &Tree<'r>) -> HashMap<&'r str, Judged<'r>> {
    let mut parts: HashMap<&str, Vec<(&str, Matrix3<f64>)>> = HashMap::new();
    let mut merged: HashMap<&str, Inertial> = HashMap::new();
    for link in &robot.links {
        let Some(raw) = &link.inertial else { continue };
        let (Some(mass), Some(inertia)) = (raw.mass, raw.inertia) else {
            continue;
        };
        if mass < 0.0 {
            continue;
        }
        let (head, pose) = tree.rigid_head(&link.name);
        let frame = Isometry3::from_parts(Translation3::from(raw.com), raw.rotation());
        let part = Inertial {
            mass,
            com: Vector3::zeros(),
            inertia,
        }
        .transformed(&(pose * frame));
        let body = merged.entry(head).or_insert_with(Inertial::zero);
        *body = body.combined(&part);
        parts.entry(head).or_default().push((&link.name, inertia));
    }
    let mut out = HashMap::new();
    for (head, links) in parts {
        let body = merged[head].inertia;
        let verdicts: Vec<(&str, Verdict)> = links
            .iter()
            .map(|(name, own)| (*name, inertia_rule::judge_link(own, &body)))
            .collect();
        let parts_hold = verdicts
            .iter()
            .all(|(_, v)| !matches!(v, Verdict::Error(_)));
        for (name, own) in verdicts {
            let is_head = name == head;
            let whole = if is_head && parts_hold && tree.moves(head) {
                inertia_rule::judge_moving_body(&body)
            } else {
                Verdict::Holds
            };
            let others = if is_head {
                links.iter().map(|l| l.0).filter(|l| *l != head).collect()
            } else {
                Vec::new()
            };
            out.insert(
                name,
                Judged {
                    own,
                    body: head,
                    merged: others,
                    whole,
                },
            );
        }
    }
    out
}

/// Identity-like inertias declared identically on several moving links: link → the others.
fn shared_placeholders<'r>(
    links: &[&'r RawLink],
    tree: &Tree<'r>,
) -> HashMap<&'r str, Vec<&'r str>> {
    let candidates: Vec<(&str, Matrix3<f64>)> = links
        .iter()
        .filter(|l| tree.moves(&l.name))
        .filter_map(|l| {
            let i = l.inertial.as_ref()?.inertia?;
            inertia::identity_like(&i).then_some((l.name.as_str(), i))
        })
        .collect();
    let mut out = HashMap::new();
    for (name, i) in &candidates {
        let others: Vec<&str> = candidates
            .iter()
            .filter(|(n, j)| n != name && j == i)
            .map(|(n, _)| *n)
            .collect();
        if !others.is_empty() {
            out.insert(*name, others);
        }
    }
    out
}

/// A number with 9 significant digits, as short as it prints.
fn short(v: f64) -> String {
    let rounded: f64 = format!("{v:.8e}").parse().unwrap_or(v);
    let clean = if rounded == 0.0 { 0.0 } else { rounded };
    format!("{clean}")
}

/// The `<inertial>` block of a geometry at `mass`, indented like the element it replaces.
fn inertial_block(geometry: &GeometryProps, mass: f64, indent: &str) -> String {
    let c = geometry.unit.com;
    let mut i = geometry.inertia_at(mass);
    // Products of inertia that are rounding noise (of f32 mesh vertices, of turns) print as 0.
    let scale = i.diagonal().amax();
    i.iter_mut()
        .filter(|v| v.abs() <= 1e-12 * scale)
        .for_each(|v| *v = 0.0);
    format!(
        "<inertial>\n{indent}  <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n{indent}  <mass value=\"{}\"/>\n{indent}  <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n{indent}</inertial>",
        short(c.x),
        short(c.y),
        short(c.z),
        short(mass),
        short(i[(0, 0)]),
        short(i[(0, 1)]),
        short(i[(0, 2)]),
        short(i[(1, 1)]),
        short(i[(1, 2)]),
        short(i[(2, 2)]),
    )
}

struct Linter {
    density: (f64, f64),
    paths: MeshPaths,
    meshes: MeshCache,
    findings: Vec<Finding>,
    links: Vec<LinkSummary>,
    edits: Vec<Edit>,
}

/// A link's declared inertial, with the values that passed check 1.
struct Declared<'a> {
    raw: &'a RawInertial,
    mass: f64,
    inertia: Matrix3<f64>,
    /// Positive definite: the comparisons make sense.
    definite: bool,
}

impl Linter {
    fn push(&mut self, f: Finding) {
        self.findings.push(f);
    }

    fn geometry(&mut self, link: &RawLink) -> (GeometrySource, Option<GeometryProps>) {
        let (source, elements) = if !link.collisions.is_empty() {
            (GeometrySource::Collision, &link.collisions)
        } else if !link.visuals.is_empty() {
            (GeometrySource::Visual, &link.visuals)
        } else {
            return (GeometrySource::None, None);
        };
        let measured = geometry::measure(elements, &self.paths, &mut self.meshes);
        let skipped = "; density, inertia and centre-of-mass checks skipped on this link";
        for remark in &measured.remarks {
            let f = match remark {
                MeshRemark::ConvexHull { file } => Finding::new(
                    "geometry.mesh-open",
                    Severity::Note,
                    format!(
                        "mesh {} is not closed (or not consistently oriented): its convex hull is used",
                        file.display()
                    ),
                ),
                MeshRemark::Sampled {
                    file,
                    triangles,
                    vertices,
                    used,
                    volume_error,
                } => Finding::new(
                    "geometry.mesh-sampled",
                    Severity::Note,
                    format!(
                        "mesh {} is open and has {triangles} triangles and {vertices} vertices: its convex hull is taken over {used} of the vertices (evenly strided), so its volume is low by an estimated {:.2} % (from the distance of 1000 of the other vertices outside that hull)",
                        file.display(),
                        volume_error * 100.0
                    ),
                ),
                MeshRemark::AbsolutePath { filename } => Finding::new(
                    "geometry.mesh-absolute",
                    Severity::Warning,
                    format!(
                        "mesh '{filename}' is named by an absolute path: it is read from this machine, and the URDF will not find it elsewhere (use package://)"
                    ),
                ),
                MeshRemark::MaterialSkipped { file, reason } => Finding::new(
                    "geometry.mesh-material",
                    Severity::Note,
                    format!(
                        "mesh {}: material file {reason}; read without it (materials do not change mass properties)",
                        file.display()
                    ),
                ),
            };
            self.push(f.on_link(&link.name));
        }
        for problem in &measured.problems {
            let f = match problem {
                GeometryProblem::MissingMesh { filename, reason } => Finding::new(
                    "geometry.mesh-missing",
                    Severity::Note,
                    format!("mesh '{filename}' not found ({reason}){skipped}"),
                ),
                GeometryProblem::RefusedMesh { filename, reason } => Finding::new(
                    "geometry.mesh-refused",
                    Severity::Warning,
                    format!("mesh '{filename}' refused: {reason}{skipped}"),
                ),
                GeometryProblem::UnreadableMesh { file, reason } => Finding::new(
                    "geometry.mesh-unreadable",
                    Severity::Warning,
                    format!("mesh {} unreadable: {reason}{skipped}", file.display()),
                ),
                GeometryProblem::Invalid { reason } => Finding::new(
                    "geometry.invalid",
                    Severity::Warning,
                    format!("{reason}{skipped}"),
                ),
            };
            self.push(f.on_link(&link.name));
        }
        (source, measured.props)
    }

    fn link(
        &mut self,
        link: &RawLink,
        moves: bool,
        rigid: bool,
        shared: Option<&Vec<&str>>,
        judged: Option<&Judged>,
    ) {
        let name = link.name.as_str();
        let (source, geometry) = self.geometry(link);
        let mut summary = LinkSummary {
            name: name.to_string(),
            mass: link.inertial.as_ref().and_then(|i| i.mass).unwrap_or(0.0),
            geometry: source,
            volume: geometry.as_ref().map(|g| g.unit.mass),
            density: None,
            inertia_ratio: None,
        };
        let declared_mass = summary.mass;
        if declared_mass <= 0.0 {
            let unreadable = link.inertial.as_ref().is_some_and(|i| i.mass.is_none());
            if declared_mass < 0.0 || (moves && !rigid) {
                let why = if link.inertial.is_none() {
                    "moves but has no <inertial>".to_string()
                } else if unreadable {
                    "<inertial> has no readable <mass>".to_string()
                } else {
                    format!("mass {declared_mass} kg; a moving link needs a positive mass")
                };
                self.push(Finding::new("mass.invalid", Severity::Error, why).on_link(name));
            } else if moves && !link.collisions.is_empty() {
                self.push(
                    Finding::new(
                        "mass.zero-with-collision",
                        Severity::Warning,
                        "no mass, but collision geometry, on a link fixed to a moving link: was its <inertial> forgotten? Engines that take masses from geometry will disagree with this file".to_string(),
                    )
                    .on_link(name),
                );
            }
            self.links.push(summary);
            return;
        }
        let Some(raw) = &link.inertial else {
            self.links.push(summary);
            return;
        };
        if !moves {
            // Fixed to the root: no geometry checks, but the loader's rule.
            if let Some(j) = judged {
                self.inertia_rule(name, j);
            }
            self.links.push(summary);
            return;
        }
        let Some(inertia) = raw.inertia else {
            self.push(
                Finding::new(
                    "inertia.missing",
                    Severity::Error,
                    "<inertial> has a mass but no readable <inertia>".to_string(),
                )
                .on_link(name),
            );
            self.links.push(summary);
            return;
        };
        if let Some(j) = judged {
            self.inertia_rule(name, j);
        }
        let definite = self.check_tensor(name, &inertia, &mut summary);
        let declared = Declared {
            raw,
            mass: declared_mass,
            inertia,
            definite,
        };
        if let Some(g) = &geometry {
            self.against_geometry(name, &declared, g, &mut summary);
        } else if let Some(others) = shared {
            self.push(
                Finding::new(
                    "inertia.placeholder",
                    Severity::Warning,
                    format!(
                        "identity-like inertia {:e}·I declared identically on link(s) {}: a placeholder? The link has no geometry to derive one from",
                        inertia[(0, 0)],
                        others.join(", ")
                    ),
                )
                .on_link(name),
            );
        }
        self.links.push(summary);
    }

    /// Check 1: the loader's rule ([`inertia_rule`]) on the link's own
    /// tensor inside its rigid body, and on a moving body's merged tensor.
    fn inertia_rule(&mut self, name: &str, judged: &Judged) {
        let code = |flaw| match flaw {
            Flaw::NotDefinite => "inertia.not-positive-definite",
            Flaw::Triangle => "inertia.triangle",
        };
        let finding = |v: &inertia_rule::Violation, severity, message: String| {
            let m = v.moments;
            let mut f = Finding::new(code(v.flaw), severity, message).on_link(name);
            if v.flaw == Flaw::Triangle {
                f.value = Some(FindingValue::Number((m[0] + m[1] - m[2]) / m[2]));
            }
            f
        };
        match judged.own {
            Verdict::Holds => {}
            Verdict::Warning(v) => {
                let why = format!("{}; {}", v.describe(), v.why_tiny(judged.body));
                self.push(finding(&v, Severity::Warning, why));
            }
            Verdict::Error(v) => {
                let why = format!("{}: no rigid body has them", v.describe());
                self.push(finding(&v, Severity::Error, why));
            }
        }
        if let Verdict::Error(v) | Verdict::Warning(v) = judged.whole {
            let why = if judged.merged.is_empty() {
                format!(
                    "{}: a moving body needs positive principal moments that keep the triangle inequality",
                    v.describe()
                )
            } else {
                format!(
                    "merged with links {:?}, as the dynamics sees it, is {}",
                    judged.merged,
                    v.describe()
                )
            };
            self.push(finding(&v, Severity::Error, why));
        }
    }

    /// Check 2 (conditioning); true when the link's own tensor is positive
    /// definite (its comparisons with the geometry make sense).
    fn check_tensor(
        &mut self,
        name: &str,
        inertia: &Matrix3<f64>,
        summary: &mut LinkSummary,
    ) -> bool {
        let m = inertia_rule::principal_moments(inertia);
        if m[0].is_nan() || m[0] <= 0.0 {
            return false;
        }
        let kappa = m[2] / m[0];
        summary.inertia_ratio = Some(kappa);
        if kappa > CONDITIONING_WARNING {
            let mut f = Finding::new(
                "inertia.ill-conditioned",
                Severity::Warning,
                format!(
                    "κ = {kappa:.3e} (largest / smallest principal moment): Rapier's accuracy floor on this link is κ²ε = {:.1e} (a bound: it inverts the inertia from principal moments)",
                    kappa * kappa * f64::EPSILON
                ),
            )
            .on_link(name);
            f.value = Some(FindingValue::Number(kappa));
            self.push(f);
        }
        true
    }

    /// Checks 3, 4 and 5.
    fn against_geometry(
        &mut self,
        name: &str,
        declared: &Declared,
        g: &GeometryProps,
        summary: &mut LinkSummary,
    ) {
        let volume = g.unit.mass;
        let rho = declared.mass / volume;
        summary.density = Some(rho);
        let (lo, hi) = self.density;
        let within = |scale: f64| (lo..=hi).contains(&(rho * scale));
        let range = FindingValue::Pair([lo, hi]);
        let mut fix_mass = declared.mass;
        if !within(1.0) {
            let (code, severity, why, geometry_trusted) = if within(1e-3) {
                fix_mass = declared.mass * 1e-3;
                ("mass.units", Severity::Error, "the mass in grams?", true)
            } else if within(1e3) {
                fix_mass = declared.mass * 1e3;
                ("mass.units", Severity::Error, "the mass in tonnes?", true)
            } else if g.has_mesh && within(1e9) {
                (
                    "geometry.units",
                    Severity::Warning,
                    "a mesh in millimetres without scale=\"0.001 0.001 0.001\"? Inertia and centre-of-mass checks skipped",
                    false,
                )
            } else {
                (
                    "density.implausible",
                    Severity::Warning,
                    "check the mass and the geometry",
                    true,
                )
            };
            let mut f = Finding::new(
                code,
                severity,
                format!(
                    "density {rho:.4e} kg/m³ (mass {} kg / volume {volume:.4e} m³) is outside {lo}–{hi}: {why}",
                    declared.mass
                ),
            )
            .on_link(name)
            .values(FindingValue::Number(rho), range);
            if code == "mass.units" {
                f.suggestion = Some(inertial_block(g, fix_mass, &declared.raw.indent));
            }
            self.push(f);
            if !geometry_trusted {
                return;
            }
        }
        let suggestion = inertial_block(g, fix_mass, &declared.raw.indent);
        let mut flagged = fix_mass != declared.mass;
        if declared.definite {
            flagged |= self.compare_inertia(name, declared, g, &suggestion);
        }
        let outside = g.distance_outside(&declared.raw.com);
        let size = (g.max - g.min).norm();
        if outside > 1e-9 * size.max(1e-3) {
            let mut f = Finding::new(
                "com.outside-geometry",
                Severity::Warning,
                format!(
                    "the centre of mass ({}, {}, {}) lies {outside:.4e} m outside the geometry's bounding box; the geometry's centroid is ({}, {}, {})",
                    short(declared.raw.com.x),
                    short(declared.raw.com.y),
                    short(declared.raw.com.z),
                    short(g.unit.com.x),
                    short(g.unit.com.y),
                    short(g.unit.com.z)
                ),
            )
            .on_link(name)
            .values((&declared.raw.com).into(), (&g.unit.com).into());
            f.suggestion = Some(suggestion.clone());
            self.push(f);
            flagged = true;
        }
        if flagged {
            self.edits.push(Edit {
                range: declared.raw.range.clone(),
                text: suggestion,
            });
        }
    }

    /// Check 4; true when the inertia is flagged.
    fn compare_inertia(
        &mut self,
        name: &str,
        declared: &Declared,
        g: &GeometryProps,
        suggestion: &str,
    ) -> bool {
        let rotation = declared.raw.rotation().to_rotation_matrix().into_inner();
        let reference = g.inertia_at(declared.mass);
        let c = g.unit.com;
        let about_origin =
            reference + declared.mass * (Matrix3::identity() * c.dot(&c) - c * c.transpose());
        let in_link = rotation * declared.inertia * rotation.transpose();
        let agreement = Agreement::of(&in_link, &reference);
        if agreement.passes() {
            return false;
        }
        let factor = agreement.factor();
        let severity = if factor > ERROR_FACTOR {
            Severity::Error
        } else {
            Severity::Warning
        };
        let case = Case {
            declared: &declared.inertia,
            rotation: &rotation,
            reference: &reference,
            about_origin: &about_origin,
        };
        let (code, why) = slip_text(&case.diagnose(), declared);
        let expected = rotation.transpose() * reference * rotation;
        let mut f = Finding::new(
            code,
            severity,
            format!(
                "declared inertia differs from the geometry's at the declared mass by a factor {} (moments {}, axes {}; within {PASS_FACTOR} passes): {why}",
                sig(factor, 4),
                sig(agreement.moments, 4),
                sig(agreement.axes, 4)
            ),
        )
        .on_link(name)
        .values((&declared.inertia).into(), (&expected).into());
        f.suggestion = Some(suggestion.to_string());
        self.push(f);
        true
    }

    fn finish(mut self) -> LintReport {
        // Stable sort: worst first, document order within a severity.
        self.findings.sort_by_key(|f| f.severity);
        self.edits.sort_by_key(|e| e.range.start);
        self.edits.dedup_by_key(|e| e.range.start);
        let count = |s| self.findings.iter().filter(|f| f.severity == s).count();
        let summary = Summary {
            errors: count(Severity::Error),
            warnings: count(Severity::Warning),
            notes: count(Severity::Note),
        };
        LintReport {
            findings: self.findings,
            summary,
            links: self.links,
            edits: self.edits,
        }
    }
}

/// The finding code and the reason for a slip; an ambiguous one names both
/// candidates and their fits.
fn slip_text(slip: &Slip, declared: &Declared) -> (&'static str, String) {
    match slip {
        Slip::AboutOrigin => (
            "inertia.about-origin",
            "it matches the geometry's inertia about the link origin: given about the origin instead of the centre of mass?".to_string(),
        ),
        Slip::RotationDropped => (
            "inertia.rotation-dropped",
            if declared.raw.rpy == Vector3::zeros() {
                "the principal moments match the geometry's but the axes differ: an <inertial><origin rpy> dropped?".to_string()
            } else {
                "the principal moments match the geometry's but the axes differ: the <inertial><origin rpy> is wrong?".to_string()
            },
        ),
        &Slip::AxesPermuted { order } => (
            "inertia.axes-permuted",
            format!(
                "the diagonal matches the geometry's with the axes taken in the order {}: ixx, iyy, izz swapped?",
                order.map(|k| ["x", "y", "z"][k]).join("")
            ),
        ),
        &Slip::Units { unit, scale } => (
            "inertia.units",
            format!("times {scale:e} it matches the geometry: the inertia in {unit}?"),
        ),
        &Slip::Entry { entry, correction } => (
            "inertia.entry-power-of-ten",
            format!("with {entry} times {correction:e} it matches the geometry: a slipped decimal point in {entry}?"),
        ),
        Slip::Placeholder => (
            "inertia.placeholder",
            "an identity-like tensor unrelated to the link's size: a placeholder?".to_string(),
        ),
        Slip::Unexplained => (
            "inertia.mismatch",
            "no common slip explains it: check the CAD export".to_string(),
        ),
            Slip::Ambiguous { best, next } => {
            let (_, first) = slip_text(&best.0, declared);
            let (_, second) = slip_text(&next.0, declared);
            (
                "inertia.ambiguous",
                format!(
                    "ambiguous: {} or {second} (fit factors {} and {}: a single cause is named only when the next one's factor is {CAUSE_MARGIN} times its own or more)",
                    first.trim_end_matches('?'),
                    sig(best.1, 4),
                    sig(next.1, 4)
                ),
            )
        }
    }
}
