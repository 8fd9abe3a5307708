//! Inverse kinematics of any chain by damped least squares
//! (Levenberg–Marquardt with adaptive damping).
//!
//! Each iteration solves `Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e` for the tool error `e`
//! ([`pose_error`]; the first three rows only for a position target), clamps
//! `q + Δq` into finite joint limits, and keeps the step only if it lowers
//! `|e|²`: then λ shrinks (×1/3, down to `min_damping`) towards Gauss–Newton;
//! otherwise λ grows (×4) towards a short gradient step. The search stops
//! when the tolerances are met, at `max_iterations` linear solves, or when λ
//! exceeds `max_damping` (no step lowers the error any more).

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Point3, Vector3, Vector6};
use thiserror::Error;

use super::{body_poses, point_jacobian};
use crate::model::ArmModel;
use crate::model::WrongLength;
use crate::number::{Num, list};

/// What the tool frame should reach (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkTarget {
    /// Tool origin position only (m).
    Position(Vector3<f64>),
    /// Tool position and orientation (needs 6 or more joints in general).
    Pose(Isometry3<f64>),
}

impl IkTarget {
    /// Rows of the error vector this target constrains.
    fn rows(&self) -> usize {
        match self {
            IkTarget::Position(_) => 3,
            IkTarget::Pose(_) => 6,
        }
    }

    /// The error `[Δp; Δθ]` of `tool` with respect to this target (Δθ = 0 for a position).
    fn error(&self, tool: &Isometry3<f64>) -> Vector6<f64> {
        match self {
            IkTarget::Position(p) => {
                let dp = p - tool.translation.vector;
                Vector6::new(dp.x, dp.y, dp.z, 0.0, 0.0, 0.0)
            }
            IkTarget::Pose(pose) => pose_error(pose, tool),
        }
    }
}

/// Pose error `[p_target − p; log(R_target Rᵀ)]` (m; rad, rotation vector in world axes).
pub(crate) fn pose_error(target: &Isometry3<f64>, current: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dtheta = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dtheta.x, dtheta.y, dtheta.z)
}

/// Settings of [`solve_ik`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Largest number of damped least-squares solves (default 200).
    pub max_iterations: usize,
    /// Position error that counts as reached (m, default 1e-10).
    pub position_tolerance: f64,
    /// Orientation error that counts as reached, pose targets only (rad, default 1e-10).
    pub orientation_tolerance: f64,
    /// Starting damping λ (m, default 1e-2, about 5 % of a bench-top link).
    pub initial_damping: f64,
    /// Smallest damping (default 1e-12: pure Gauss–Newton near a regular solution).
    pub min_damping: f64,
    /// Damping at which the search gives up as stalled (default 1e6).
    pub max_damping: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            max_iterations: 200,
            position_tolerance: 1e-10,
            orientation_tolerance: 1e-10,
            initial_damping: 1e-2,
            min_damping: 1e-12,
            max_damping: 1e6,
        }
    }
}

/// A converged inverse kinematics solution.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Joint positions, chain order.
    pub q: DVector<f64>,
    /// Damped least-squares solves used.
    pub iterations: usize,
    /// Final tool position error (m).
    pub position_error: f64,
    /// Final tool orientation error (rad; 0 for a position target).
    pub orientation_error: f64,
}

/// Why [`solve_ik`] gave no solution.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum IkError {
    /// The tolerances were not met (target out of reach, or blocked by joint limits).
    #[error(
        "inverse kinematics did not reach the target after {iterations} iterations: \
         best position error {} m, orientation error {} rad, at q = [{}]",
        Num(*position_error),
        Num(*orientation_error),
        list(best_q)
    )]
    NotConverged {
        /// Damped least-squares solves used.
        iterations: usize,
        /// Best position error reached (m).
        position_error: f64,
        /// Orientation error there (rad; 0 for a position target).
        orientation_error: f64,
        /// Joint positions of the best point.
        best_q: Vec<f64>,
    },
    /// The starting joint vector has the wrong length.
    #[error(transparent)]
    WrongLength(#[from] WrongLength),
}

/// Joint positions that bring the tool frame of `model` to `target`, starting from `q0`.
pub fn solve_ik(
    model: &ArmModel,
    target: &IkTarget,
    q0: &DVector<f64>,
    options: &IkOptions,
) -> Result<IkSolution, IkError> {
    model.check_len("the IK start q0", q0.len())?;
    let n = model.dof();
    let m = target.rows();
    let mut poses = vec![Isometry3::identity(); n + 1];
    let mut trial_poses = poses.clone();
    let mut jac = Matrix6xX::zeros(n);
    let tool_point = Point3::from(model.tool().translation.vector);
    let error_at = |q: &DVector<f64>, poses: &mut [Isometry3<f64>]| {
        body_poses(model, q, poses);
        target.error(&(poses[n] * model.tool()))
    };
    let clamp = |q: &mut DVector<f64>| {
        for (qi, joint) in q.iter_mut().zip(model.joints()) {
            *qi = qi.clamp(joint.limits.lower, joint.limits.upper);
        }
    };
    let reached = |e: &Vector6<f64>| {
        e.fixed_rows::<3>(0).norm() <= options.position_tolerance
            && e.fixed_rows::<3>(3).norm() <= options.orientation_tolerance
    };

    let mut q = q0.clone();
    clamp(&mut q);
    let mut e = error_at(&q, &mut poses);
    let mut lambda = options.initial_damping;
    let mut iterations = 0;
    while !reached(&e) && iterations < options.max_iterations && lambda <= options.max_damping {
        iterations += 1;
        point_jacobian(model, &poses, n, &tool_point, &mut jac);
        let j = jac.rows(0, m);
        let jjt = j * j.transpose() + DMatrix::identity(m, m) * (lambda * lambda);
        let step = jjt
            .cholesky()
            .map(|c| j.transpose() * c.solve(&e.rows(0, m).into_owned()));
        let mut trial = match step {
            Some(dq) => &q + dq,
            None => {
                lambda *= 4.0;
                continue;
            }
        };
        clamp(&mut trial);
        let e_trial = error_at(&trial, &mut trial_poses);
        if e_trial.norm_squared() < e.norm_squared() {
            q = trial;
            e = e_trial;
            std::mem::swap(&mut poses, &mut trial_poses);
            lambda = (lambda / 3.0).max(options.min_damping);
        } else {
            lambda *= 4.0;
        }
    }
    let position_error = e.fixed_rows::<3>(0).norm();
    let orientation_error = e.fixed_rows::<3>(3).norm();
    if reached(&e) {
        Ok(IkSolution {
            q,
            iterations,
            position_error,
            orientation_error,
        })
    } else {
        Err(IkError::NotConverged {
            iterations,
            position_error,
            orientation_error,
            best_q: q.iter().copied().collect(),
        })
    }
}
