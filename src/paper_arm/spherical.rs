//! The paper's arm form: a 3-DoF spherical articulated manipulator whose
//! chain is exactly the DH chain of Table II (vertical joint 1 at the root,
//! joint 2 at height a1 with a horizontal axis, link lengths a2 and a3, and no
//! joint-angle offsets). The closed-form kinematics and dynamics apply only to
//! chains of this form.

use nalgebra::{DVector, Isometry3, UnitQuaternion, Vector3};
use thiserror::Error;

use crate::kinematics::body_poses;
use crate::kinematics::dh::{DhRow, dh_frames};
use crate::model::ArmModel;

/// How far (m or rad) a URDF frame may sit from the DH frame it should be.
/// Loose enough for a URDF that prints π/2 with 16 digits, tight enough that
/// the closed forms then agree with the chain models to about 1e-6.
pub const FORM_TOLERANCE: f64 = 1e-6;

/// The chain is not the paper's spherical arm.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{file}: not the paper's 3-DoF spherical arm (Table II): {reason}")]
pub struct NotSpherical {
    /// The URDF.
    pub file: String,
    /// What does not fit.
    pub reason: String,
}

/// Link lengths of the paper's arm (Table I), recognised from an [`ArmModel`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SphericalArm {
    /// Height of joint 2 above joint 1 (m).
    pub a1: f64,
    /// Length of link 2, joint 2 to joint 3 (m).
    pub a2: f64,
    /// Length of link 3, joint 3 to the tool (m).
    pub a3: f64,
}

impl SphericalArm {
    /// Recognises the form, or says what does not fit.
    pub fn from_model(model: &ArmModel) -> Result<Self, NotSpherical> {
        let fail = |reason: String| NotSpherical {
            file: model.source().to_string(),
            reason,
        };
        if model.dof() != 3 {
            return Err(fail(format!("it has {} moving joints, not 3", model.dof())));
        }
        if let Some(j) = model.joints().iter().find(|j| !j.kind.is_rotational()) {
            return Err(fail(format!("joint '{}' is prismatic", j.name)));
        }
        let zero = DVector::zeros(3);
        let mut poses = [Isometry3::identity(); 4];
        body_poses(model, &zero, &mut poses);
        let tool = poses[3] * model.tool();
        let arm = SphericalArm {
            a1: poses[2].translation.vector.z,
            a2: (poses[3].translation.vector - poses[2].translation.vector).norm(),
            a3: (tool.translation.vector - poses[3].translation.vector).norm(),
        };
        // Fixed, spread-out configurations: a wrong axis, origin or offset shows at some of them.
        let samples = [
            [0.0, 0.0, 0.0],
            [0.7, -1.1, 0.4],
            [-2.3, 0.9, -1.7],
            [1.9, 2.6, 2.2],
            [-0.4, -2.8, 3.0],
        ];
        let names = [
            "base",
            "link of joint 1",
            "link of joint 2",
            "link of joint 3",
        ];
        for q in samples {
            body_poses(model, &DVector::from_row_slice(&q), &mut poses);
            let dh = arm.dh_frames(&q);
            for k in 1..4 {
                // URDF body k is DH frame k-1 turned by θk about its z axis.
                let expected =
                    dh[k - 1] * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[k - 1]);
                let gap = pose_gap(&poses[k], &expected);
                if gap > FORM_TOLERANCE {
                    return Err(fail(format!(
                        "the {} ('{}') is {gap:.3e} from DH frame {} turned by θ{k} at q = {q:?}",
                        names[k],
                        model.bodies()[k].name,
                        k - 1
                    )));
                }
            }
            let gap = pose_gap(&(poses[3] * model.tool()), &dh[3]);
            if gap > FORM_TOLERANCE {
                return Err(fail(format!(
                    "the tip '{}' is {gap:.3e} from DH frame 3 at q = {q:?}",
                    model.tip()
                )));
            }
        }
        Ok(arm)
    }

    /// Table II with these lengths.
    pub fn dh_table(&self) -> [DhRow; 3] {
        [
            DhRow {
                a: 0.0,
                alpha: std::f64::consts::FRAC_PI_2,
                d: self.a1,
                theta_offset: 0.0,
            },
            DhRow {
                a: self.a2,
                alpha: 0.0,
                d: 0.0,
                theta_offset: 0.0,
            },
            DhRow {
                a: self.a3,
                alpha: 0.0,
                d: 0.0,
                theta_offset: 0.0,
            },
        ]
    }

    /// DH frames 0..3 at joint angles `q` (frame 3 is the tool, eq. 2).
    pub fn dh_frames(&self, q: &[f64; 3]) -> Vec<Isometry3<f64>> {
        dh_frames(&self.dh_table(), q)
    }

    /// The tool position of eq. (2): (C1 r, S1 r, a3 S23 + a2 S2 + a1) with r = a3 C23 + a2 C2.
    pub fn tool_position(&self, q: &[f64; 3]) -> Vector3<f64> {
        let [t1, t2, t3] = *q;
        let r = self.a3 * (t2 + t3).cos() + self.a2 * t2.cos();
        Vector3::new(
            t1.cos() * r,
            t1.sin() * r,
            self.a3 * (t2 + t3).sin() + self.a2 * t2.sin() + self.a1,
        )
    }
}

/// Distance between two poses: translation gap plus rotation angle.
fn pose_gap(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    (a.translation.vector - b.translation.vector).norm() + a.rotation.angle_to(&b.rotation)
}
