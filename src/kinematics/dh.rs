//! The Denavit–Hartenberg convention (standard form, as in the paper's Fig. 3).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// One row of a DH table: ⁱ⁻¹Tᵢ = Rz(θ + offset) · Tz(d) · Tx(a) · Rx(α).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DhRow {
    /// Length of the common normal (m).
    pub a: f64,
    /// Twist about the common normal (rad).
    pub alpha: f64,
    /// Offset along the previous z axis (m).
    pub d: f64,
    /// Constant added to the joint angle (rad).
    pub theta_offset: f64,
}

impl DhRow {
    /// The transform ⁱ⁻¹Tᵢ at joint angle `theta`.
    pub fn transform(&self, theta: f64) -> Isometry3<f64> {
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta + self.theta_offset);
        let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha);
        Isometry3::from_parts(Translation3::from(Vector3::new(0.0, 0.0, self.d)), rz)
            * Isometry3::from_parts(Translation3::new(self.a, 0.0, 0.0), rx)
    }
}

/// The frames ⁰T₀ = I, ⁰T₁, …, ⁰Tₙ of a DH chain, eq. (1) of the paper for n = 3.
pub fn dh_frames(rows: &[DhRow], theta: &[f64]) -> Vec<Isometry3<f64>> {
    let mut frames = Vec::with_capacity(rows.len() + 1);
    frames.push(Isometry3::identity());
    for (row, &t) in rows.iter().zip(theta) {
        let last = frames[frames.len() - 1];
        frames.push(last * row.transform(t));
    }
    frames
}
