//! The arguments several commands share (the arm, `--json`, joint vectors,
//! the LQR design), their value parsers, and what they turn into (a model,
//! joint positions, a move's setup).

use std::path::PathBuf;

use clap::Args;
use nalgebra::{DVector, Vector3};

use armcheck::output::simulate::DesignOptions;
use armcheck::paper::{self, Branch};
use armcheck::registry::ModelBuilder;
use armcheck::scenario::MoveSetup;
use armcheck::{ArmModel, LoadOptions};

use super::Failure;

/// The arm: a URDF and how to read it.
#[derive(Args)]
pub(crate) struct Arm {
    /// The URDF file.
    pub(crate) urdf: PathBuf,
    /// Tip link: the chain is root → LINK (default: the leaf ending the longest chain of moving joints).
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
    /// Gravity in the root frame, m/s² (default 0,0,-9.81).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    gravity: Option<Vector3<f64>>,
    /// Lock a moving joint off the chain at a position, rad or m for a prismatic joint (repeatable), e.g. --lock finger_joint=0.02.
    #[arg(long = "lock", value_name = "JOINT=VALUE", value_parser = parse_lock)]
    locks: Vec<(String, f64)>,
    /// Give moving links without <inertial> a small default (1e-3 kg, 1e-6 kg·m²) instead of failing.
    #[arg(long)]
    allow_missing_inertial: bool,
}

impl Arm {
    /// The arm as these arguments read it.
    pub(crate) fn load(&self) -> Result<ArmModel, Failure> {
        Ok(ArmModel::from_urdf_file(&self.urdf, &self.options())?)
    }

    /// The URDF file.
    pub(crate) fn path(&self) -> &std::path::Path {
        &self.urdf
    }

    /// How the arm is loaded: tip, locks, gravity, missing inertials.
    pub(crate) fn options(&self) -> LoadOptions {
        let mut options = LoadOptions {
            tip: self.tip.clone(),
            allow_missing_inertial: self.allow_missing_inertial,
            locks: self.locks.clone(),
            ..LoadOptions::default()
        };
        if let Some(g) = self.gravity {
            options.gravity = g;
        }
        options
    }
}

/// `--json`.
#[derive(Args)]
pub(crate) struct Output {
    /// Print one JSON document on stdout instead of tables.
    #[arg(long)]
    pub(crate) json: bool,
}

/// How the LQR is designed.
#[derive(Args)]
pub(crate) struct Design {
    /// diag Q, 2n values: positions then velocities (default: the paper's for 3 joints).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    q_diag: Option<Joints>,
    /// diag R, n values (default: ones).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    r_diag: Option<Joints>,
    /// Dynamics model for the linearisation and the analytic plant.
    #[arg(long, default_value = "recursive")]
    model: String,
    /// Clamp torques at the URDF's effort limits.
    #[arg(long)]
    saturation: bool,
}

impl Design {
    /// The move's setup, its model found among `registry` (the registry
    /// with MuJoCo read as `--mujoco-compiler` says).
    pub(crate) fn setup(
        &self,
        model: &ArmModel,
        start: DVector<f64>,
        goal: DVector<f64>,
        registry: &[ModelBuilder],
    ) -> Result<MoveSetup, Failure> {
        let options = DesignOptions {
            q_diag: self.q_diag.as_ref().map(|v| v.0.clone()),
            r_diag: self.r_diag.as_ref().map(|v| v.0.clone()),
            model: self.model.clone(),
            saturation: self.saturation,
        };
        options
            .setup(model, start, goal, registry)
            .map_err(|e| e.into_source() as Failure)
    }
}

/// A comma-separated joint vector, e.g. `-0.3,0.5,1.2`.
#[derive(Clone, Debug)]
pub(crate) struct Joints(Vec<f64>);

impl Joints {
    /// The vector, checked to have one value per joint of `model` (`what`
    /// names the option in the error).
    pub(crate) fn vector(&self, model: &ArmModel, what: &str) -> Result<DVector<f64>, Failure> {
        model.check_len(what, self.0.len())?;
        Ok(DVector::from_vec(self.0.clone()))
    }

    /// A state (q, q̇): 2n values, positions then velocities (`what` names
    /// the option in the error).
    pub(crate) fn state(
        &self,
        model: &ArmModel,
        what: &str,
    ) -> Result<(DVector<f64>, DVector<f64>), Failure> {
        let n = model.dof();
        if self.0.len() != 2 * n {
            return Err(format!(
                "{what} has {} values; 2 × {n} are needed (positions, then velocities)",
                self.0.len()
            )
            .into());
        }
        Ok((
            DVector::from_column_slice(&self.0[..n]),
            DVector::from_column_slice(&self.0[n..]),
        ))
    }

    /// The values as given, however many.
    pub(crate) fn values(&self) -> &[f64] {
        &self.0
    }
}

/// Joint positions given as such, or solved by IK from a tool position (m);
/// a target far outside the arm's reach gets a hint about units.
pub(crate) fn joints_or_ik(
    model: &ArmModel,
    q: Option<&Joints>,
    xyz: Option<&Vector3<f64>>,
    branch: Branch,
    what: &str,
) -> Result<DVector<f64>, Failure> {
    match (q, xyz) {
        (Some(q), _) => q.vector(model, what),
        (None, Some(p)) => Ok(paper::joints_at(model, p, branch, what)?),
        (None, None) => Err(format!("give {what} or {what}-xyz").into()),
    }
}

/// A failed IK of `p` as an error naming `what` ([`paper::units_hint`]).
pub(crate) fn units_hint(
    model: &ArmModel,
    p: &Vector3<f64>,
    what: &str,
    e: impl std::fmt::Display,
) -> Failure {
    paper::units_hint(model, p, what, e).into()
}

/// The arm of a command whose URDF is optional: the file, or the paper's
/// arm compiled into the binary.
pub(crate) fn arm_or_paper(urdf: Option<&std::path::Path>) -> Result<ArmModel, Failure> {
    Ok(match urdf {
        Some(path) => ArmModel::from_urdf_file(path, &LoadOptions::default())?,
        None => ArmModel::from_urdf_str(
            paper::ARM_URDF,
            paper::ARM_URDF_NAME,
            &LoadOptions::default(),
        )?,
    })
}

/// A finite number greater than zero (an option such as `--dt`).
pub(crate) fn positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} must be positive and finite")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// The most random states a check may draw.
const MAX_STATES: usize = 1_000_000;

/// A number of random states, 1 to [`MAX_STATES`].
pub(crate) fn state_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.fract() == 0.0 && (1.0..=MAX_STATES as f64).contains(&v) => Ok(v as usize),
        Ok(v) => Err(format!(
            "{v} states: give a whole number from 1 to {MAX_STATES}"
        )),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// `--every`: a whole number of samples, at least 1.
pub(crate) fn sample_stride(s: &str) -> Result<usize, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.fract() == 0.0 && v >= 1.0 && v <= usize::MAX as f64 => Ok(v as usize),
        Ok(v) => Err(format!("{v}: give a whole number of samples, 1 or more")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|v| {
            let v = v.trim();
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("'{v}' is not a finite number"))
        })
        .collect()
}

/// A [`Joints`] vector.
pub(crate) fn parse_joints(s: &str) -> Result<Joints, String> {
    parse_list(s).map(Joints)
}

/// Three comma-separated numbers, e.g. a position `X,Y,Z`.
pub(crate) fn parse_vec3(s: &str) -> Result<Vector3<f64>, String> {
    match parse_list(s)?.as_slice() {
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        other => Err(format!(
            "expected 3 comma-separated values, got {}",
            other.len()
        )),
    }
}

fn parse_lock(s: &str) -> Result<(String, f64), String> {
    let (joint, value) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not JOINT=VALUE"))?;
    let value: f64 = value
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| format!("'{value}' is not a finite number (in --lock {s})"))?;
    Ok((joint.trim().to_string(), value))
}
