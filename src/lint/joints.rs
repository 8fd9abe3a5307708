//! Check 8: the joints' conventions (axis, limits, damping, mimic).

use super::document::RawJoint;
use super::{Finding, Severity};

fn on(joint: &RawJoint, code: &'static str, severity: Severity, message: String) -> Finding {
    let mut f = Finding::new(code, severity, message);
    f.joint = Some(joint.name.clone());
    f
}

/// Every finding on one joint; `all` is every joint of the file (mimic targets).
pub(crate) fn check(joint: &RawJoint, all: &[RawJoint]) -> Vec<Finding> {
    let mut out = Vec::new();
    let kind = joint.kind.as_str();
    match kind {
        "revolute" | "continuous" | "prismatic" => {}
        "fixed" => return out,
        "floating" | "planar" => {
            out.push(on(
                joint,
                "joint.unsupported",
                Severity::Note,
                format!("a {kind} joint: armcheck's models take revolute, continuous, prismatic and fixed joints only"),
            ));
            return out;
        }
        other => {
            out.push(on(
                joint,
                "joint.type",
                Severity::Error,
                format!("type \"{other}\" is no URDF joint type"),
            ));
            return out;
        }
    }
    let [x, y, z] = joint.axis;
    // Scaled so that an axis like (0, 1e300, 1e300) does not overflow.
    let largest = x.abs().max(y.abs()).max(z.abs());
    let norm = if largest > 0.0 {
        largest * ((x / largest).powi(2) + (y / largest).powi(2) + (z / largest).powi(2)).sqrt()
    } else {
        0.0
    };
    if norm <= 1e-12 {
        out.push(on(
            joint,
            "joint.axis-zero",
            Severity::Error,
            format!("axis ({x}, {y}, {z}) has no direction"),
        ));
    } else if (norm - 1.0).abs() > 1e-9 {
        out.push(on(
            joint,
            "joint.axis-not-unit",
            Severity::Note,
            format!(
                "axis ({x}, {y}, {z}) has length {norm}; armcheck uses ({}, {}, {})",
                x / norm,
                y / norm,
                z / norm
            ),
        ));
    }
    let limit = joint.limit.clone().unwrap_or_default();
    if kind == "continuous" {
        if limit.lower.is_some() || limit.upper.is_some() {
            out.push(on(
                joint,
                "joint.continuous-limits",
                Severity::Warning,
                format!(
                    "a continuous joint with position limits [{}, {}]: they are ignored (a revolute joint was meant?)",
                    limit.lower.unwrap_or(0.0),
                    limit.upper.unwrap_or(0.0)
                ),
            ));
        }
    } else if joint.limit.is_none() {
        out.push(on(
            joint,
            "joint.limits-unset",
            Severity::Warning,
            format!("a {kind} joint without <limit>: probably unset; treated as no limit"),
        ));
    } else if limit.lower.unwrap_or(0.0) == 0.0 && limit.upper.unwrap_or(0.0) == 0.0 {
        out.push(on(
            joint,
            "joint.limits-unset",
            Severity::Warning,
            "position limits lower = upper = 0: probably unset; treated as no limit".to_string(),
        ));
    }
    for (code, what, value) in [
        ("joint.effort-zero", "effort", limit.effort),
        ("joint.velocity-zero", "velocity", limit.velocity),
    ] {
        if value == Some(0.0) {
            out.push(on(
                joint,
                code,
                Severity::Warning,
                format!("{what} limit 0: the joint could not move; treated as unlimited"),
            ));
        }
    }
    if !joint.damping.is_some_and(|d| d != 0.0) {
        out.push(on(
            joint,
            "joint.no-damping",
            Severity::Note,
            "no <dynamics damping>: simulated with none (Rapier's default 0.1 is overridden to 0)"
                .to_string(),
        ));
    }
    if let Some((target, multiplier, offset)) = &joint.mimic {
        let known = all.iter().any(|j| &j.name == target);
        out.push(on(
            joint,
            "joint.mimic",
            if known {
                Severity::Note
            } else {
                Severity::Warning
            },
            if known {
                format!(
                    "mimics '{target}' (× {multiplier} + {offset}): armcheck ignores <mimic> and moves this joint independently"
                )
            } else {
                format!("mimics '{target}', which is no joint of this file; armcheck ignores <mimic>")
            },
        ));
    }
    out
}
