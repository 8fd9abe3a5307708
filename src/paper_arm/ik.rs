//! The paper's closed-form inverse kinematics of the spherical arm, eqs (3)–(12).
//!
//! The arm faces the target (θ1 = atan2(y, x)); in the vertical plane through
//! the target, joint 2 at height a1 and the target form a triangle with the
//! two links. The two solutions are mirror images about the line from joint 2
//! to the target:
//!
//! * [`Branch::ElbowDown`]: θ2 = φ2 − φ1, θ3 = π − φ3 > 0. Link 2 is turned
//!   below the line to the target by φ1 and link 3 turns back up, so the
//!   elbow lies below that line. This is the solution of eqs (9) and (12) as
//!   printed and the one of Table IV, hence the default.
//! * [`Branch::ElbowUp`]: θ2 = φ2 + φ1, θ3 = −(π − φ3) < 0.
//!
//! Turned away from the target by π ([`Reach::Backward`]), link 2 leans back
//! over the shoulder (|θ2| > π/2 off the vertical) and the same two elbow
//! positions are reached with the signs of the formulas swapped;
//! [`spherical_ik_all`] gives all four solutions.
//!
//! Joint limits are not applied (the paper has none): check the returned
//! angles against [`crate::model::Limits`] where that matters.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use nalgebra::Vector3;
use thiserror::Error;

use crate::number::{Num, list, sig};
use crate::paper_arm::spherical::SphericalArm;

/// Which of the two forward-facing solutions to take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Branch {
    /// Elbow below the line from joint 2 to the target, θ3 ≥ 0 (Table IV).
    #[default]
    ElbowDown,
    /// Elbow above that line, θ3 ≤ 0.
    ElbowUp,
}

impl fmt::Display for Branch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Branch::ElbowDown => "elbow-down",
            Branch::ElbowUp => "elbow-up",
        })
    }
}

/// A branch name other than `elbow-down` or `elbow-up`.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("unknown branch '{0}': expected elbow-down or elbow-up")]
pub struct UnknownBranch(pub String);

impl FromStr for Branch {
    type Err = UnknownBranch;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "elbow-down" => Ok(Branch::ElbowDown),
            "elbow-up" => Ok(Branch::ElbowUp),
            other => Err(UnknownBranch(other.to_string())),
        }
    }
}

/// A target outside the arm's reachable shell around joint 2.
#[derive(Debug, Error, Clone, PartialEq)]
#[error(
    "target ({}) m is unreachable: it is {} m from joint 2, \
     {} m outside the reachable shell {} m ≤ r ≤ {} m",
    list(target), Num(*distance), Num(*outside_by), Num(*inner), Num(*outer)
)]
pub struct Unreachable {
    /// The target (m).
    pub target: [f64; 3],
    /// Its distance r3 from joint 2 (m).
    pub distance: f64,
    /// How far it lies outside the shell (m, > 0).
    pub outside_by: f64,
    /// Inner radius |a2 − a3| of the shell (m).
    pub inner: f64,
    /// Outer radius a2 + a3 of the shell (m).
    pub outer: f64,
}

/// Which way joint 1 turns the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reach {
    /// Facing the target: θ1 = atan2(y, x), eq. (3).
    #[default]
    Forward,
    /// Facing away: θ1 = atan2(y, x) ± π (kept in (−π, π]), reaching back over the shoulder.
    Backward,
}

/// Joint angles that put the tool of `arm` at `target` (m), eqs (3)–(12) on
/// the chosen `branch`, facing the target.
///
/// On the shoulder axis (x = y = 0) every θ1 works; `shoulder_hint` is used
/// there (pass 0 when there is no preference), and the result has no NaN.
/// With a2 = a3 and the target at joint 2 itself, θ2 = φ2 ∓ π/2 (eq. 8's limit).
pub fn spherical_ik(
    arm: &SphericalArm,
    target: &Vector3<f64>,
    branch: Branch,
    shoulder_hint: f64,
) -> Result<[f64; 3], Unreachable> {
    solve(arm, target, Reach::Forward, branch, shoulder_hint)
}

/// All four solutions for `target`: forward elbow-down, forward elbow-up,
/// backward elbow-down, backward elbow-up (see [`spherical_ik`] for `shoulder_hint`).
pub fn spherical_ik_all(
    arm: &SphericalArm,
    target: &Vector3<f64>,
    shoulder_hint: f64,
) -> Result<[(Reach, Branch, [f64; 3]); 4], Unreachable> {
    let one = |reach, branch| {
        solve(arm, target, reach, branch, shoulder_hint).map(|q| (reach, branch, q))
    };
    Ok([
        one(Reach::Forward, Branch::ElbowDown)?,
        one(Reach::Forward, Branch::ElbowUp)?,
        one(Reach::Backward, Branch::ElbowDown)?,
        one(Reach::Backward, Branch::ElbowUp)?,
    ])
}

fn solve(
    arm: &SphericalArm,
    target: &Vector3<f64>,
    reach: Reach,
    branch: Branch,
    shoulder_hint: f64,
) -> Result<[f64; 3], Unreachable> {
    let SphericalArm { a1, a2, a3 } = *arm;
    let (x, y, z) = (target.x, target.y, target.z);
    let facing = if x == 0.0 && y == 0.0 {
        shoulder_hint
    } else {
        y.atan2(x) // (3)
    };
    // Facing away, the target lies at −r1 along the arm's horizontal direction.
    let (theta1, r1) = match reach {
        Reach::Forward => (facing, x.hypot(y)), // (4)
        Reach::Backward => (
            if facing > 0.0 {
                facing - PI
            } else {
                facing + PI
            },
            -x.hypot(y),
        ),
    };
    let r2 = z - a1; // (5)
    let phi2 = r2.atan2(r1); // (6)
    let r3 = r1.hypot(r2); // (7)
    let (inner, outer) = ((a2 - a3).abs(), a2 + a3);
    let outside_by = (r3 - outer).max(inner - r3);
    if outside_by > 0.0 {
        return Err(Unreachable {
            target: [x, y, z],
            distance: r3,
            outside_by,
            inner,
            outer,
        });
    }
    // Law of cosines; the arguments are clamped against rounding at the shell's edges.
    let cos_phi1 = if r3 > 0.0 {
        (a2 * a2 + r3 * r3 - a3 * a3) / (2.0 * a2 * r3)
    } else {
        0.0
    };
    let phi1 = cos_phi1.clamp(-1.0, 1.0).acos(); // (8)
    let phi3 = ((a2 * a2 + a3 * a3 - r3 * r3) / (2.0 * a2 * a3))
        .clamp(-1.0, 1.0)
        .acos(); // (10), (11)
    // Facing away mirrors the vertical plane, so the elbow-down formula becomes elbow-up.
    let elbow_below_formula = (branch == Branch::ElbowDown) == (reach == Reach::Forward);
    Ok(if elbow_below_formula {
        [theta1, phi2 - phi1, PI - phi3] // (9), (12)
    } else {
        [theta1, phi2 + phi1, -(PI - phi3)]
    })
}

/// Why [`position_ik`] found no solution.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PositionIkError {
    /// The paper's arm cannot reach the point.
    #[error(transparent)]
    Unreachable(#[from] Unreachable),
    /// The numerical solver did not converge.
    #[error(transparent)]
    Numerical(#[from] crate::kinematics::IkError),
}

/// Joint positions that put the tool at `target`, as `armcheck ik` reports them.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PositionIk {
    /// The target (m).
    pub target: [f64; 3],
    /// How it was solved.
    pub method: &'static str,
    /// The elbow branch, for the closed form.
    pub branch: Option<Branch>,
    /// Joint positions.
    pub q: Vec<f64>,
    /// |tool position − target| (m).
    pub position_error: f64,
}

/// The one choice of inverse kinematics for a position target: the closed form
/// (3)–(12) with `branch` on the paper's arm form, else damped least squares
/// from `q0` (zeros when `None`).
pub fn position_ik(
    model: &crate::ArmModel,
    target: &Vector3<f64>,
    branch: Branch,
    q0: Option<&nalgebra::DVector<f64>>,
) -> Result<PositionIk, PositionIkError> {
    use crate::kinematics::{IkOptions, IkTarget, solve_ik, tool_pose};
    let (q, method, branch) = match SphericalArm::from_model(model) {
        Ok(arm) => (
            nalgebra::DVector::from_row_slice(&spherical_ik(&arm, target, branch, 0.0)?),
            "closed form, eqs (3)-(12)",
            Some(branch),
        ),
        Err(_) => {
            let zeros = nalgebra::DVector::zeros(model.dof());
            let start = q0.unwrap_or(&zeros);
            let options = IkOptions::default();
            let solution = solve_ik(model, &IkTarget::Position(*target), start, &options)?;
            (solution.q, "damped least squares", None)
        }
    };
    let reached = tool_pose(model, &q).translation.vector;
    Ok(PositionIk {
        target: [target.x, target.y, target.z],
        method,
        branch,
        q: q.iter().copied().collect(),
        position_error: (reached - target).norm(),
    })
}

/// The error `e` of a position target `p` named `what` (`--to`, …): a
/// target 100× or more beyond the arm's reach asks whether the numbers were
/// millimetres.
pub fn units_hint(
    model: &crate::ArmModel,
    p: &Vector3<f64>,
    what: &str,
    e: impl fmt::Display,
) -> String {
    let reach: f64 = model
        .joints()
        .iter()
        .map(|j| j.origin.translation.vector.norm())
        .sum::<f64>()
        + model.tool().translation.vector.norm();
    if p.norm() > 100.0 * reach {
        format!(
            "{what}: {e} (the target is {}× the arm's reach of {} m: positions are in metres; were these millimetres?)",
            sig(p.norm() / reach, 3),
            Num(reach)
        )
    } else {
        format!("{what}: {e}")
    }
}

/// Joint positions that put the tool at `p` ([`position_ik`] from zeros
/// with `branch`); a failure is named `what`, with [`units_hint`]'s hint.
pub fn joints_at(
    model: &crate::ArmModel,
    p: &Vector3<f64>,
    branch: Branch,
    what: &str,
) -> Result<nalgebra::DVector<f64>, String> {
    match position_ik(model, p, branch, None) {
        Ok(ik) => Ok(nalgebra::DVector::from_vec(ik.q)),
        Err(e) => Err(units_hint(model, p, what, e)),
    }
}
