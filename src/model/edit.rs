//! [`ArmEdit`]: the one way to change an arm. An edit works on a copy of a
//! model; [`ArmEdit::build`] checks the copy again, as the loader checks a
//! URDF, and only then returns it as a new [`ArmModel`].

use std::collections::HashSet;

use nalgebra::{Isometry3, Vector3};

use super::{ArmModel, Body, Joint, MAX_DOF, ModelError, inertia_rule};

/// Rounding allowed on a unit axis's norm and on an inertia tensor's
/// symmetry (relative to its largest entry): a rotation applied in f64 (the
/// loader's own transforms) leaves about 1e-16; anything past 1e-9 is an
/// edit that broke the invariant, not rounding.
const ROUNDING: f64 = 1e-9;

/// An edit of a copy of an arm, from [`ArmModel::edit`]. Each method changes
/// the copy; [`ArmEdit::build`] validates the result and returns the new
/// model. The original is never changed.
///
/// ```
/// # use armcheck::{ArmModel, LoadOptions};
/// # use armcheck::nalgebra::Vector3;
/// let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
/// let on_the_moon = arm
///     .edit()
///     .gravity(Vector3::new(0.0, 0.0, -1.62))
///     .joint(0, |j| j.damping = 0.1)
///     .build()?;
/// assert_eq!(on_the_moon.gravity().z, -1.62);
/// assert_eq!(arm.joints()[0].damping, 0.0);
/// # Ok::<(), armcheck::ModelError>(())
/// ```
#[derive(Debug, Clone)]
#[must_use = "an edit does nothing until build() makes the new model"]
pub struct ArmEdit {
    arm: ArmModel,
    /// The first edit that named something the arm does not have.
    missing: Option<String>,
}

impl ArmEdit {
    pub(super) fn new(arm: ArmModel) -> Self {
        ArmEdit { arm, missing: None }
    }

    /// Changes chain joint `i` (0 = the first moving joint).
    pub fn joint(mut self, i: usize, change: impl FnOnce(&mut Joint)) -> Self {
        match self.arm.joints.get_mut(i) {
            Some(joint) => change(joint),
            None => self.note_missing(format!("joint {i}")),
        }
        self
    }

    /// Changes body `k` (0 = the base, `k` = the body joint `k - 1` carries).
    pub fn body(mut self, k: usize, change: impl FnOnce(&mut Body)) -> Self {
        match self.arm.bodies.get_mut(k) {
            Some(body) => change(body),
            None => self.note_missing(format!("body {k}")),
        }
        self
    }

    /// Changes the pose of the tip link frame in the last body's frame.
    pub fn tool(mut self, change: impl FnOnce(&mut Isometry3<f64>)) -> Self {
        change(&mut self.arm.tool);
        self
    }

    /// Sets gravity in the root frame (m/s²).
    pub fn gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.arm.gravity = gravity;
        self
    }

    fn note_missing(&mut self, what: String) {
        self.missing.get_or_insert(what);
    }

    /// The edited arm, checked as a loaded one is: every number finite, unit
    /// axes, limits in order, damping and friction not negative, positive
    /// masses on moving bodies, physical inertia tensors (semi-definite, so
    /// point masses and ideal rods are arms), unique names.
    pub fn build(self) -> Result<ArmModel, ModelError> {
        let arm = self.arm;
        let bad = |part: String, reason: String| ModelError::BadEdit {
            file: arm.source.clone(),
            part,
            reason,
        };
        if let Some(what) = self.missing {
            let reason = format!(
                "the arm has {} joints and {} bodies",
                arm.joints.len(),
                arm.bodies.len()
            );
            return Err(bad(what, format!("no such part: {reason}")));
        }
        if !arm.gravity.iter().all(|v| v.is_finite()) {
            return Err(bad(
                "gravity".into(),
                format!("{:?} is not finite", arm.gravity.as_slice()),
            ));
        }
        if !pose_is_finite(&arm.tool) {
            return Err(bad("the tool pose".into(), "is not finite".into()));
        }
        if arm.joints.len() > MAX_DOF {
            return Err(bad(
                "the chain".into(),
                format!("more than {MAX_DOF} joints"),
            ));
        }
        let mut names = HashSet::new();
        for joint in &arm.joints {
            let part = format!("joint '{}'", joint.name);
            check_joint(joint).map_err(|reason| bad(part.clone(), reason))?;
            if !names.insert(joint.name.as_str()) {
                return Err(bad(part, "the name is used twice".into()));
            }
        }
        names.clear();
        for (k, body) in arm.bodies.iter().enumerate() {
            let part = format!("body '{}'", body.name);
            check_body(body, k > 0).map_err(|reason| bad(part.clone(), reason))?;
            if !names.insert(body.name.as_str()) {
                return Err(bad(part, "the name is used twice".into()));
            }
        }
        Ok(arm)
    }
}

fn pose_is_finite(pose: &Isometry3<f64>) -> bool {
    pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite())
        && (pose.rotation.coords.norm() - 1.0).abs() <= ROUNDING
}

fn check_joint(joint: &Joint) -> Result<(), String> {
    if joint.name.is_empty() {
        return Err("the name is empty".into());
    }
    if !pose_is_finite(&joint.origin) {
        return Err("the origin is not a finite rigid pose".into());
    }
    let axis = joint.axis.as_ref();
    if !(axis.iter().all(|v| v.is_finite()) && (axis.norm() - 1.0).abs() <= ROUNDING) {
        return Err(format!(
            "the axis {:?} is not a unit vector",
            axis.as_slice()
        ));
    }
    let l = &joint.limits;
    if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
        return Err(format!(
            "the limits {} .. {} are not in order",
            l.lower, l.upper
        ));
    }
    for (what, value) in [("velocity limit", l.velocity), ("effort limit", l.effort)] {
        // NaN is refused too.
        if value.is_nan() || value <= 0.0 {
            return Err(format!("the {what} {value} is not positive"));
        }
    }
    for (what, value) in [("damping", joint.damping), ("friction", joint.friction)] {
        if !(value >= 0.0 && value.is_finite()) {
            return Err(format!("the {what} {value} is not a finite number ≥ 0"));
        }
    }
    Ok(())
}

fn check_body(body: &Body, moves: bool) -> Result<(), String> {
    if body.name.is_empty() {
        return Err("the name is empty".into());
    }
    let i = &body.inertial;
    let least = if moves { "> 0" } else { "≥ 0" };
    if !(i.mass.is_finite() && (i.mass > 0.0 || (!moves && i.mass == 0.0))) {
        return Err(format!(
            "the mass {} is not a finite number {least}",
            i.mass
        ));
    }
    if !i.com.iter().all(|v| v.is_finite()) {
        return Err("the centre of mass is not finite".into());
    }
    let t = &i.inertia;
    if !t.iter().all(|v| v.is_finite()) {
        return Err("the inertia is not finite".into());
    }
    if (t - t.transpose()).amax() > ROUNDING * t.amax() {
        return Err("the inertia is not symmetric".into());
    }
    // The rule of a link's own tensor: semi-definite, triangle inequality.
    if let inertia_rule::Verdict::Error(v) = inertia_rule::judge_link(t, t) {
        return Err(format!("the inertia {}", v.describe()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Unit};

    fn arm() -> ArmModel {
        ArmModel::from_urdf_str(
            include_str!("../../urdf/spherical_arm.urdf"),
            "spherical_arm.urdf",
            &crate::model::LoadOptions::default(),
        )
        .unwrap()
    }

    /// The part and reason of a refused edit.
    fn refused(edit: ArmEdit) -> (String, String) {
        match edit.build() {
            Err(ModelError::BadEdit { part, reason, .. }) => (part, reason),
            other => panic!("expected BadEdit, got {other:?}"),
        }
    }

    #[test]
    fn an_edit_is_a_new_model_and_leaves_the_original() {
        let arm = arm();
        let m = arm.bodies()[3].inertial.mass;
        let edited = arm
            .edit()
            .body(3, |b| b.inertial.mass *= 3.0)
            .build()
            .unwrap();
        assert_eq!(edited.bodies()[3].inertial.mass, 3.0 * m);
        assert_eq!(arm.bodies()[3].inertial.mass, m);
        // Ideal limits are arms: a point mass and a rod with no moment about its axis.
        let ideal = arm
            .edit()
            .body(1, |b| b.inertial.inertia = Matrix3::zeros())
            .body(2, |b| {
                b.inertial.inertia = Matrix3::from_diagonal(&Vector3::new(0.0, 1.0, 1.0))
            })
            .build();
        assert!(ideal.is_ok(), "{ideal:?}");
    }

    #[test]
    fn every_broken_invariant_is_refused_and_named() {
        let arm = arm();
        let cases: Vec<(ArmEdit, &str, &str)> = vec![
            (arm.edit().body(9, |_| {}), "body 9", "no such part"),
            (arm.edit().joint(3, |_| {}), "joint 3", "no such part"),
            (
                arm.edit().gravity(Vector3::new(0.0, f64::NAN, 0.0)),
                "gravity",
                "not finite",
            ),
            (
                arm.edit().body(2, |b| b.inertial.mass = 0.0),
                "body",
                "mass 0",
            ),
            (
                arm.edit().body(2, |b| b.inertial.com.x = f64::INFINITY),
                "body",
                "centre of mass",
            ),
            (
                arm.edit().body(2, |b| b.inertial.inertia[(0, 1)] += 1e-3),
                "body",
                "symmetric",
            ),
            (
                arm.edit().body(2, |b| b.inertial.inertia[(0, 0)] = -1.0),
                "body",
                "inertia",
            ),
            (
                arm.edit().joint(1, |j| {
                    j.axis = Unit::new_unchecked(Vector3::new(0.0, 0.0, 2.0))
                }),
                "joint",
                "unit vector",
            ),
            (
                arm.edit().joint(1, |j| j.damping = -0.1),
                "joint",
                "damping",
            ),
            (
                arm.edit().joint(1, |j| j.limits.lower = 4.0),
                "joint",
                "not in order",
            ),
            (
                arm.edit().joint(1, |j| j.limits.effort = 0.0),
                "joint",
                "effort limit",
            ),
            (
                arm.edit().tool(|t| t.translation.x = f64::NAN),
                "the tool pose",
                "not finite",
            ),
            (
                arm.edit()
                    .joint(1, |j| j.name = arm.joints()[0].name.clone()),
                "joint",
                "used twice",
            ),
        ];
        for (edit, part, reason) in cases {
            let (p, r) = refused(edit);
            assert!(p.contains(part) && r.contains(reason), "{p}: {r}");
        }
    }
}
