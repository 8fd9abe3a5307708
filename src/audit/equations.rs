//! The equations file: a user's derived terms, bound to a URDF.
//!
//! ```toml
//! title = "My arm"
//!
//! [parameters]            # symbol = where its value comes from
//! m2 = "mass(link2)"      # a body's mass (kg)
//! a2 = "length(link2)"    # distance from the body's joint to the next joint or the tip (m)
//! a2x = "offset(link2).x" # a coordinate of that next joint (or tip) in the body frame (m)
//! c2 = "com(link2).x"     # centre of mass in the body frame (m)
//! I2 = "inertia(link2).zz"        # about the centre of mass, body axes (kg·m²)
//! J1 = "inertia_origin(link1).zz" # about the body-frame origin
//! g  = "gravity"          # |gravity| (m/s²)
//! k  = 0.5                # a plain number
//!
//! [ik]                    # only for ik and relation items
//! target = ["X", "Y", "Z"]        # names of the target position
//! frame = "tool"                   # whose position the target is
//! q_lower = [-3.1, -3.1, 0.01]     # where to sample reachable configurations
//! q_upper = [3.1, 3.1, 3.1]
//! require = "a2*cos(q2) + a3*cos(q2 + q3)"  # keep samples where this is > 0 (a branch)
//!
//! [[definition]]          # intermediate quantities of the IK, in order
//! name = "r1"
//! expr = "sqrt(X^2 + Y^2)"
//!
//! [[item]]
//! id = "eq21"
//! term = "M[2,3]"         # M[i,j], C[i,j] (a Coriolis matrix), b[i] (C(q,q̇)q̇), G[i], fk[LINK].x|y|z, fk[LINK].R[i,j], ik[j], relation
//! expr = "1/3*a3^2*m3 + 1/2*a2*a3*m3*cos(q3)"
//! ```
//!
//! Terms are expressions (see [`super::expr`]) over the parameters, the joint
//! positions `q1…qn` and velocities `qd1…qdn` (dynamics terms), `q1…qn`
//! (fk), or the target names and definitions (ik). A relation item is
//! `expr = "lhs = rhs"` over the ik names and the sampled `q1…qn`. Indices
//! are 1-based, as in papers.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use thiserror::Error;

use super::expr::{Expr, ExprError, Program};

/// Largest equations file read (bytes).
pub const MAX_EQUATIONS_BYTES: u64 = 16 << 20;

/// Why an equations file could not be used.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EquationsError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        #[source]
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not a regular file of bounded size, or not text.
    #[error(transparent)]
    Read(crate::input::ReadError),
    /// Not valid TOML of the documented shape.
    #[error("{file}: {message}")]
    Format {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// An expression of an item, definition or requirement is wrong.
    #[error("{file}: {place}: {source}")]
    Expression {
        /// The file.
        file: String,
        /// Where in the file (item and key).
        place: String,
        #[source]
        /// The underlying error.
        source: ExprError,
    },
    /// A term or binding that does not parse.
    #[error("{file}: {place}: {message}")]
    Term {
        /// The file.
        file: String,
        /// Where in the file (item and key).
        place: String,
        /// What is wrong.
        message: String,
    },
}

/// Whether `name` is `q` or `qd` followed by a joint number.
fn is_joint_variable(name: &str) -> bool {
    let digits = name
        .strip_prefix("qd")
        .or_else(|| name.strip_prefix('q'))
        .unwrap_or("");
    !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    title: Option<String>,
    source: Option<String>,
    #[serde(default)]
    parameters: BTreeMap<String, toml::Value>,
    ik: Option<IkSpec>,
    #[serde(default)]
    definition: Vec<NamedExpr>,
    #[serde(default)]
    item: Vec<ItemSpec>,
    /// `armcheck derive --terms regressor`'s Y and base parameters: left aside, not judged.
    #[serde(default, rename = "regressor")]
    _regressor: Option<toml::Table>,
    #[serde(default, rename = "base")]
    _base: Option<toml::Table>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct IkSpec {
    target: [String; 3],
    frame: String,
    q_lower: Vec<f64>,
    q_upper: Vec<f64>,
    require: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NamedExpr {
    name: String,
    expr: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ItemSpec {
    id: String,
    term: String,
    expr: String,
    note: Option<String>,
}

/// Where a parameter's value comes from.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Binding {
    /// A plain number.
    Value(f64),
    /// The mass of the body with this link.
    Mass(String),
    /// The distance from the body's joint to the next joint (or the tip).
    Length(String),
    /// A coordinate (0, 1, 2) of the next joint's (or the tip's) origin in the body frame.
    Offset(String, usize),
    /// A coordinate (0, 1, 2) of the body's centre of mass.
    Com(String, usize),
    /// An entry of the inertia about the centre of mass.
    Inertia(String, usize, usize),
    /// An entry of the inertia about the body-frame origin.
    InertiaOrigin(String, usize, usize),
    /// The magnitude of gravity.
    Gravity,
}

impl Binding {
    /// The kind of quantity, for conditions of the form "p = p'".
    pub fn kind(&self) -> &'static str {
        match self {
            Binding::Value(_) => "number",
            Binding::Mass(_) => "mass",
            Binding::Length(_) | Binding::Offset(..) => "length",
            Binding::Com(..) => "com",
            Binding::Inertia(..) | Binding::InertiaOrigin(..) => "inertia",
            Binding::Gravity => "gravity",
        }
    }

    fn parse(text: &str) -> Result<Binding, String> {
        let text = text.trim();
        if text == "gravity" {
            return Ok(Binding::Gravity);
        }
        let quoted = crate::quote::Shown(text);
        let (head, rest) = text
            .split_once('(')
            .ok_or_else(|| format!("'{quoted}' is not a binding"))?;
        let (link, field) = rest
            .split_once(')')
            .ok_or_else(|| format!("'{quoted}': missing ')'"))?;
        let link = link.trim().to_string();
        let field = field.trim().trim_start_matches('.');
        let axis = |c: char| {
            "xyz"
                .find(c)
                .ok_or_else(|| format!("'{quoted}': '{c}' is not x, y or z"))
        };
        let pair = |f: &str| -> Result<(usize, usize), String> {
            let cs: Vec<char> = f.chars().collect();
            match cs.as_slice() {
                [a, b] => Ok((axis(*a)?, axis(*b)?)),
                _ => Err(format!("'{quoted}': expected an entry such as .zz")),
            }
        };
        match (head.trim(), field) {
            ("mass", "") => Ok(Binding::Mass(link)),
            ("length", "") => Ok(Binding::Length(link)),
            ("offset", f) if f.len() == 1 => Ok(Binding::Offset(
                link,
                axis(f.chars().next().unwrap_or(' '))?,
            )),
            ("com", f) if f.len() == 1 => {
                Ok(Binding::Com(link, axis(f.chars().next().unwrap_or(' '))?))
            }
            ("inertia", f) => pair(f).map(|(r, c)| Binding::Inertia(link, r, c)),
            ("inertia_origin", f) => pair(f).map(|(r, c)| Binding::InertiaOrigin(link, r, c)),
            _ => Err(format!(
                "'{quoted}' is not one of mass(L), length(L), offset(L).x, com(L).x, inertia(L).xy, inertia_origin(L).zz, gravity"
            )),
        }
    }
}

/// What an item claims to equal.
#[derive(Debug, Clone, PartialEq)]
pub enum Term {
    /// M[i, j] (0-based here).
    Mass(usize, usize),
    /// `C[i, j]` of a Coriolis matrix (0-based here); the file's C items together are the matrix.
    Coriolis(usize, usize),
    /// `b[i] = (C(q, q̇) q̇)[i]`.
    Bias(usize),
    /// `G[i]`.
    Gravity(usize),
    /// Coordinate of a frame's origin.
    Position(String, usize),
    /// Entry of a frame's rotation.
    Rotation(String, usize, usize),
    /// Joint value from the target position.
    Ik(usize),
    /// lhs = rhs over the ik names.
    Relation,
}

impl Term {
    fn parse(text: &str) -> Result<Term, String> {
        let t: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        let quoted = crate::quote::Shown(text);
        let index = |s: &str| -> Result<usize, String> {
            s.parse::<usize>()
                .ok()
                .filter(|i| *i >= 1)
                .map(|i| i - 1)
                .ok_or_else(|| {
                    format!(
                        "'{}' is not a 1-based index in term '{quoted}'",
                        crate::quote::Shown(s)
                    )
                })
        };
        let inside = |s: &str, open: &str| -> Option<String> {
            s.strip_prefix(open)?.strip_suffix(']').map(str::to_string)
        };
        if t == "relation" {
            return Ok(Term::Relation);
        }
        for (open, make) in [
            ("M[", Term::Mass as fn(usize, usize) -> Term),
            ("C[", Term::Coriolis),
        ] {
            if let Some(ij) = inside(&t, open) {
                let (i, j) = ij
                    .split_once(',')
                    .ok_or_else(|| format!("'{quoted}': {open}i,j] needs two indices"))?;
                return Ok(make(index(i)?, index(j)?));
            }
        }
        for (open, make) in [
            ("b[", Term::Bias as fn(usize) -> Term),
            ("G[", Term::Gravity),
            ("ik[", Term::Ik),
        ] {
            if let Some(i) = inside(&t, open) {
                return Ok(make(index(&i)?));
            }
        }
        if let Some(rest) = t.strip_prefix("fk[") {
            let (link, field) = rest
                .split_once(']')
                .ok_or_else(|| format!("'{quoted}': missing ']'"))?;
            let link = link.to_string();
            return match field {
                ".x" => Ok(Term::Position(link, 0)),
                ".y" => Ok(Term::Position(link, 1)),
                ".z" => Ok(Term::Position(link, 2)),
                f => {
                    let ij = inside(f, ".R[")
                        .ok_or_else(|| format!("'{quoted}': expected .x, .y, .z or .R[i,j]"))?;
                    let (i, j) = ij
                        .split_once(',')
                        .ok_or_else(|| format!("'{quoted}': R needs [i,j]"))?;
                    Ok(Term::Rotation(link, index(i)?, index(j)?))
                }
            };
        }
        Err(format!(
            "'{quoted}' is not a term: M[i,j], C[i,j], b[i], G[i], fk[LINK].x, fk[LINK].R[i,j], ik[j] or relation"
        ))
    }

    /// True for M, C, b and G.
    pub fn is_dynamics(&self) -> bool {
        matches!(
            self,
            Term::Mass(..) | Term::Coriolis(..) | Term::Bias(_) | Term::Gravity(_)
        )
    }

    /// True for ik items and relations, which are sampled through the IK section.
    pub fn is_inverse_kinematics(&self) -> bool {
        matches!(self, Term::Ik(_) | Term::Relation)
    }
}

/// The value table an expression reads: parameters, then q, q̇, the target
/// and the definitions, each at a fixed slot.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Parameter symbols, in slot order from 0.
    pub parameters: Vec<String>,
    /// Number of joints.
    pub dof: usize,
    /// Target names (ik), if any.
    pub target: Vec<String>,
    /// Definition names (ik), in order.
    pub definitions: Vec<String>,
}

/// Which names an expression may use.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scope {
    Dynamics,
    Kinematics,
    Ik,
    Relation,
}

impl Layout {
    /// First slot of q1…qn.
    pub fn q_slot(&self) -> usize {
        self.parameters.len()
    }
    /// First slot of q̇1…q̇n.
    pub fn qd_slot(&self) -> usize {
        self.q_slot() + self.dof
    }
    /// First slot of the target names.
    pub fn target_slot(&self) -> usize {
        self.qd_slot() + self.dof
    }
    /// First slot of the definitions.
    pub fn definition_slot(&self) -> usize {
        self.target_slot() + self.target.len()
    }
    /// Size of the table.
    pub fn len(&self) -> usize {
        self.definition_slot() + self.definitions.len()
    }
    /// True when the table has no slot.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn slot(&self, name: &str, scope: Scope, definitions_known: usize) -> Option<usize> {
        if let Some(i) = self.parameters.iter().position(|p| p == name) {
            return Some(i);
        }
        let joint = |prefix: &str| -> Option<usize> {
            let i: usize = name.strip_prefix(prefix)?.parse().ok()?;
            (1..=self.dof).contains(&i).then(|| i - 1)
        };
        let uses_q = matches!(scope, Scope::Dynamics | Scope::Kinematics | Scope::Relation);
        if let Some(i) = joint("qd").filter(|_| scope == Scope::Dynamics) {
            return Some(self.qd_slot() + i);
        }
        if let Some(i) = joint("q").filter(|_| uses_q) {
            return Some(self.q_slot() + i);
        }
        if matches!(scope, Scope::Ik | Scope::Relation) {
            if let Some(i) = self.target.iter().position(|t| t == name) {
                return Some(self.target_slot() + i);
            }
            if let Some(i) = self.definitions[..definitions_known]
                .iter()
                .position(|d| d == name)
            {
                return Some(self.definition_slot() + i);
            }
        }
        None
    }
}

/// The sampling of reachable configurations for ik items.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSampling {
    /// The frame whose origin is the target.
    pub frame: String,
    /// Lower bounds of the sampled q.
    pub q_lower: Vec<f64>,
    /// Upper bounds of the sampled q.
    pub q_upper: Vec<f64>,
    /// Samples are kept where this is positive.
    pub require: Option<Expr>,
    /// The definitions, in order, each filling its slot.
    pub definitions: Vec<Expr>,
}

/// One claim of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// The id (the paper's label).
    pub id: String,
    /// What it claims to equal.
    pub term: Term,
    /// The claimed value (the left side, for relations).
    pub expr: Expr,
    /// `expr` compiled, for evaluation at every state.
    pub program: Program,
    /// The right side of a relation.
    pub rhs: Option<Expr>,
    /// The expression as written.
    pub text: String,
    /// A note from the file.
    pub note: Option<String>,
}

/// A parsed equations file.
#[derive(Debug, Clone, PartialEq)]
pub struct Equations {
    /// Where it came from.
    pub file: String,
    /// Its title.
    pub title: Option<String>,
    /// Its source (a citation).
    pub source: Option<String>,
    /// Parameter symbols and their bindings, in slot order.
    pub bindings: Vec<(String, Binding)>,
    /// The value-table layout.
    pub layout: Layout,
    /// The ik sampling, when the file has ik items.
    pub ik: Option<IkSampling>,
    /// The claims.
    pub items: Vec<Item>,
}

/// A TOML error as a message: its line and column, then what is wrong,
/// with no copy of the line (toml's own display repeats the line and a
/// caret under it, each as long as the line).
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let what = crate::quote::Shown(e.message().trim_end());
    match e.span() {
        Some(span) => {
            let (line, column) = crate::quote::position_at(text, span.start);
            format!("TOML parse error at line {line}, column {column}: {what}")
        }
        None => format!("TOML parse error: {what}"),
    }
}

impl Equations {
    /// Reads a file for an arm with `dof` joints.
    pub fn from_file(path: &Path, dof: usize) -> Result<Self, EquationsError> {
        let file = path.display().to_string();
        let text = crate::input::read_text(path, MAX_EQUATIONS_BYTES).map_err(|e| match e {
            crate::input::ReadError::Io { source, .. } => EquationsError::Io {
                file: file.clone(),
                source,
            },
            other => EquationsError::Read(other),
        })?;
        Self::from_str(&text, &file, dof)
    }

    /// Parses file text; `file` names it in errors.
    pub fn from_str(text: &str, file: &str, dof: usize) -> Result<Self, EquationsError> {
        let spec: FileSpec = toml::from_str(text).map_err(|e| EquationsError::Format {
            file: file.to_string(),
            message: toml_message(text, &e),
        })?;
        let term_error = |place: String, message: String| EquationsError::Term {
            file: file.to_string(),
            place,
            message,
        };
        let mut bindings = Vec::new();
        for (name, value) in &spec.parameters {
            if is_joint_variable(name) {
                return Err(term_error(
                    format!("parameter '{}'", crate::quote::Shown(name)),
                    "is named like a joint variable (q1…qn, qd1…qdn): choose another name".into(),
                ));
            }
            let binding = match value {
                toml::Value::Float(v) => Binding::Value(*v),
                toml::Value::Integer(v) => Binding::Value(*v as f64),
                toml::Value::String(s) => Binding::parse(s).map_err(|m| {
                    term_error(format!("parameter '{}'", crate::quote::Shown(name)), m)
                })?,
                other => {
                    return Err(term_error(
                        format!("parameter '{}'", crate::quote::Shown(name)),
                        format!(
                            "{} is neither a number nor a binding string",
                            crate::quote::Shown(&other.to_string())
                        ),
                    ));
                }
            };
            bindings.push((name.clone(), binding));
        }
        let layout = Layout {
            parameters: bindings.iter().map(|(n, _)| n.clone()).collect(),
            dof,
            target: spec
                .ik
                .as_ref()
                .map(|ik| ik.target.to_vec())
                .unwrap_or_default(),
            definitions: spec.definition.iter().map(|d| d.name.clone()).collect(),
        };
        let compile = |text: &str, scope: Scope, known: usize, place: String| {
            Expr::parse(text, &|n| layout.slot(n, scope, known)).map_err(|source| {
                EquationsError::Expression {
                    file: file.to_string(),
                    place,
                    source,
                }
            })
        };
        let definitions = spec
            .definition
            .iter()
            .enumerate()
            .map(|(k, d)| {
                compile(
                    &d.expr,
                    Scope::Ik,
                    k,
                    format!("definition '{}'", crate::quote::Shown(&d.name)),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let ik = match &spec.ik {
            None => None,
            Some(s) => {
                if s.q_lower.len() != dof || s.q_upper.len() != dof {
                    return Err(term_error(
                        "[ik]".into(),
                        format!("q_lower and q_upper need {dof} values, one per joint"),
                    ));
                }
                let require = s
                    .require
                    .as_deref()
                    .map(|r| compile(r, Scope::Kinematics, 0, "[ik] require".into()))
                    .transpose()?;
                Some(IkSampling {
                    frame: s.frame.clone(),
                    q_lower: s.q_lower.clone(),
                    q_upper: s.q_upper.clone(),
                    require,
                    definitions,
                })
            }
        };
        let all = layout.definitions.len();
        let mut items = Vec::new();
        for (k, spec_item) in spec.item.iter().enumerate() {
            let place = format!("item '{}'", crate::quote::Shown(&spec_item.id));
            if spec.item[..k].iter().any(|i| i.id == spec_item.id) {
                return Err(term_error(
                    place,
                    "the id is used by an earlier item".into(),
                ));
            }
            let term = Term::parse(&spec_item.term).map_err(|m| term_error(place.clone(), m))?;
            if term.is_inverse_kinematics() && ik.is_none() {
                return Err(term_error(
                    place,
                    "ik and relation items need an [ik] section".into(),
                ));
            }
            if let Term::Mass(i, j) | Term::Coriolis(i, j) = term
                && i.max(j) >= dof
            {
                return Err(term_error(place, format!("M has {dof} rows")));
            }
            if let Term::Rotation(_, i, j) = &term
                && (*i).max(*j) >= 3
            {
                return Err(term_error(
                    place,
                    format!(
                        "'{}': R is 3×3, its indices run from 1 to 3",
                        crate::quote::Shown(&spec_item.term)
                    ),
                ));
            }
            if let Term::Bias(i) | Term::Gravity(i) | Term::Ik(i) = term
                && i >= dof
            {
                return Err(term_error(place, format!("the arm has {dof} joints")));
            }
            let scope = match term {
                _ if term.is_dynamics() => Scope::Dynamics,
                Term::Ik(_) => Scope::Ik,
                Term::Relation => Scope::Relation,
                _ => Scope::Kinematics,
            };
            let (expr, rhs) = if term == Term::Relation {
                let (l, r) = spec_item.expr.split_once('=').ok_or_else(|| {
                    term_error(place.clone(), "a relation is written 'lhs = rhs'".into())
                })?;
                (
                    compile(l, scope, all, place.clone())?,
                    Some(compile(r, scope, all, place.clone())?),
                )
            } else {
                (compile(&spec_item.expr, scope, all, place.clone())?, None)
            };
            items.push(Item {
                id: spec_item.id.clone(),
                term,
                program: expr.compile(),
                expr,
                rhs,
                text: spec_item.expr.clone(),
                note: spec_item.note.clone(),
            });
        }
        Ok(Equations {
            file: file.to_string(),
            title: spec.title,
            source: spec.source,
            bindings,
            layout,
            ik,
            items,
        })
    }
}
