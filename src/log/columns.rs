//! Which column of a log's header holds which quantity.
//!
//! Every quantity has a key: `t` for time, and for joint i of the chain
//! (1-based, root first) `q{i}` for its position, `qd{i}` its velocity and
//! `tau{i}` its torque. A key is found, in this order, by a `--columns
//! KEY=NAME` entry, by the key itself as a header name, or by the URDF's
//! joint name with a suffix: `_pos`/`_position`, `_vel`/`_velocity`,
//! `_tau`/`_eff`/`_effort` (ROS `JointState` field names); time also as
//! `time`. Two matching headers for one key are refused, not guessed.

use crate::log::LogError;
use crate::model::ArmModel;

/// What a joint column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ColumnKind {
    Position,
    Velocity,
    Torque,
}

impl ColumnKind {
    const ALL: [ColumnKind; 3] = [
        ColumnKind::Position,
        ColumnKind::Velocity,
        ColumnKind::Torque,
    ];

    fn key_prefix(self) -> &'static str {
        match self {
            ColumnKind::Position => "q",
            ColumnKind::Velocity => "qd",
            ColumnKind::Torque => "tau",
        }
    }

    fn suffixes(self) -> &'static [&'static str] {
        match self {
            ColumnKind::Position => &["_pos", "_position"],
            ColumnKind::Velocity => &["_vel", "_velocity"],
            ColumnKind::Torque => &["_tau", "_eff", "_effort"],
        }
    }

    fn word(self) -> &'static str {
        match self {
            ColumnKind::Position => "position",
            ColumnKind::Velocity => "velocity",
            ColumnKind::Torque => "torque",
        }
    }
}

/// The header's columns (0-based) of each quantity, in chain order.
#[derive(Debug, Clone)]
pub(crate) struct Columns {
    pub(crate) t: usize,
    pub(crate) q: Vec<usize>,
    /// `None` when the log has no velocities.
    pub(crate) qd: Option<Vec<usize>>,
    pub(crate) tau: Vec<usize>,
}

impl Columns {
    /// Each key and the header name it was read from, in key order.
    pub(crate) fn used(&self, header: &[String]) -> Vec<(String, String)> {
        let mut out = vec![("t".to_string(), header[self.t].clone())];
        let groups = [
            (ColumnKind::Position, Some(&self.q)),
            (ColumnKind::Velocity, self.qd.as_ref()),
            (ColumnKind::Torque, Some(&self.tau)),
        ];
        for (quantity, cols) in groups {
            for (i, &c) in cols.into_iter().flatten().enumerate() {
                out.push((
                    format!("{}{}", quantity.key_prefix(), i + 1),
                    header[c].clone(),
                ));
            }
        }
        out
    }
}

/// Finds every quantity's column in `header` for the chain of `arm`.
pub(crate) fn resolve(
    header: &[String],
    arm: &ArmModel,
    mapping: &[(String, String)],
    file: &str,
) -> Result<Columns, LogError> {
    for (j, name) in header.iter().enumerate() {
        if let Some(i) = header[..j].iter().position(|h| h == name) {
            return Err(LogError::DuplicateColumn {
                file: file.to_string(),
                name: name.clone(),
                first: i + 1,
                second: j + 1,
            });
        }
    }
    let n = arm.dof();
    let keys = all_keys(n);
    let mut mapped: Vec<(&str, usize)> = Vec::new();
    for (key, name) in mapping {
        let bad = |reason: String| LogError::BadMapping {
            file: file.to_string(),
            key: key.clone(),
            name: name.clone(),
            reason,
        };
        if !keys.contains(key) {
            return Err(bad(format!(
                "`{key}` is not a key: they are t, q1…q{n}, qd1…qd{n}, tau1…tau{n}"
            )));
        }
        if mapped.iter().any(|(k, _)| k == key) {
            return Err(bad(format!("`{key}` is mapped twice")));
        }
        let column = header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| bad(format!("the log has no column `{name}`")))?;
        mapped.push((key, column));
    }
    check_joints(header, arm, &mapped, file)?;
    let find = |key: &str, names: Vec<String>, what: String| -> Result<Option<usize>, LogError> {
        if let Some(&(_, c)) = mapped.iter().find(|(k, _)| *k == key) {
            return Ok(Some(c));
        }
        let mut found = names
            .iter()
            .filter_map(|name| header.iter().position(|h| h == name));
        let first = found.next();
        if let (Some(a), Some(b)) = (first, found.next()) {
            return Err(LogError::AmbiguousColumn {
                file: file.to_string(),
                what,
                first: header[a].clone(),
                second: header[b].clone(),
                key: key.to_string(),
            });
        }
        Ok(first)
    };
    let missing = |key: &str, names: &[String], what: String| LogError::MissingColumn {
        file: file.to_string(),
        what,
        tried: names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", "),
        key: key.to_string(),
    };
    let time_names = vec!["t".to_string(), "time".to_string()];
    let t = find("t", time_names.clone(), "time".into())?
        .ok_or_else(|| missing("t", &time_names, "time".into()))?;
    let mut per_quantity = Vec::new();
    for quantity in ColumnKind::ALL {
        let mut cols = Vec::with_capacity(n);
        for (i, joint) in arm.joints().iter().enumerate() {
            let key = format!("{}{}", quantity.key_prefix(), i + 1);
            let mut names = vec![key.clone()];
            names.extend(
                quantity
                    .suffixes()
                    .iter()
                    .map(|s| format!("{}{s}", joint.name)),
            );
            let what = format!(
                "the {} of joint {} ({})",
                quantity.word(),
                i + 1,
                joint.name
            );
            match find(&key, names.clone(), what.clone())? {
                Some(c) => cols.push(Some(c)),
                None if quantity == ColumnKind::Velocity => cols.push(None),
                None => return Err(missing(&key, &names, what)),
            }
        }
        per_quantity.push(cols);
    }
    let [q, qd, tau]: [Vec<Option<usize>>; 3] =
        per_quantity.try_into().expect("one list per quantity");
    let qd = velocities(qd, arm, file)?;
    let flat = |v: Vec<Option<usize>>| v.into_iter().flatten().collect();
    Ok(Columns {
        t,
        q: flat(q),
        qd,
        tau: flat(tau),
    })
}

/// All velocity columns, none, or an error naming the joints without one.
fn velocities(
    qd: Vec<Option<usize>>,
    arm: &ArmModel,
    file: &str,
) -> Result<Option<Vec<usize>>, LogError> {
    let names = |with: bool| {
        qd.iter()
            .zip(arm.joints())
            .filter(|(c, _)| c.is_some() == with)
            .map(|(_, j)| j.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match qd.iter().filter(|c| c.is_some()).count() {
        0 => Ok(None),
        k if k == qd.len() => Ok(Some(qd.into_iter().flatten().collect())),
        _ => Err(LogError::PartialVelocities {
            file: file.to_string(),
            found: names(true),
            missing: names(false),
        }),
    }
}

/// Every key of an arm of `n` joints.
fn all_keys(n: usize) -> Vec<String> {
    let mut keys = vec!["t".to_string()];
    for quantity in ColumnKind::ALL {
        keys.extend((1..=n).map(|i| format!("{}{i}", quantity.key_prefix())));
    }
    keys
}

/// Refuses a header that names joints the chain does not have: `q8` on a
/// 7-joint chain, or `finger_pos` where no chain joint is `finger`
/// (columns that `--columns` maps are exempt).
fn check_joints(
    header: &[String],
    arm: &ArmModel,
    mapped: &[(&str, usize)],
    file: &str,
) -> Result<(), LogError> {
    let n = arm.dof();
    let foreign = |name: &str| -> bool {
        for quantity in ColumnKind::ALL {
            if let Some(index) = name.strip_prefix(quantity.key_prefix())
                && !index.is_empty()
                && index.bytes().all(|b| b.is_ascii_digit())
            {
                // `qd1` also starts with `q`: only a pure index counts.
                return index.parse::<usize>().map_or(true, |i| i == 0 || i > n);
            }
        }
        ColumnKind::ALL
            .iter()
            .flat_map(|q| q.suffixes())
            .filter_map(|s| name.strip_suffix(s))
            .any(|joint| !joint.is_empty() && !arm.joints().iter().any(|j| j.name == joint))
    };
    match header
        .iter()
        .enumerate()
        .find(|(c, h)| !mapped.iter().any(|(_, m)| m == c) && foreign(h))
    {
        Some((c, name)) => Err(LogError::JointMismatch {
            file: file.to_string(),
            column: c + 1,
            name: name.clone(),
            dof: n,
            joints: arm
                .joints()
                .iter()
                .map(|j| j.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        }),
        None => Ok(()),
    }
}
