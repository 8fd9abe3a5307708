//! Random arms of the same shape as a given one, for telling "holds" from
//! "holds only at these parameter values".
//!
//! Each body k gets a mass factor μₖ and a size factor sₖ in [½, 2]: its mass
//! is scaled by μₖ, its centre of mass and the offset to the next joint (or
//! the tip) by sₖ, its inertia by μₖ sₖ². A uniform rod stays a uniform rod,
//! so a derivation that assumes the link shapes is judged on its algebra, not
//! on the shapes.

use crate::audit::equations::Binding;
use crate::model::{ArmModel, ModelError};
use crate::rng::SplitMix64;

/// Reads one quantity of body k.
type BodyValue = fn(&ArmModel, usize) -> f64;

/// Scale factors, one mass and one size factor per body (base included).
#[derive(Debug, Clone, PartialEq)]
pub struct Family {
    mass: Vec<f64>,
    size: Vec<f64>,
}

/// The body whose frame is `link` (or into which `link` was merged), or,
/// for `body N`, the body at chain position N (0 = the base, 1 = the body
/// the first joint moves).
pub(crate) fn body_of(model: &ArmModel, link: &str) -> Option<usize> {
    if let Some(n) = link.strip_prefix("body ") {
        return n
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|&k| k < model.bodies().len());
    }
    model
        .bodies()
        .iter()
        .position(|b| b.name == link || b.merged.iter().any(|m| m == link))
}

/// Distance from body `k`'s joint to the next joint, or to the tip.
pub(crate) fn body_length(model: &ArmModel, k: usize) -> f64 {
    body_offset(model, k).norm()
}

/// Origin of the next joint (or the tip) in body `k`'s frame.
pub(crate) fn body_offset(model: &ArmModel, k: usize) -> nalgebra::Vector3<f64> {
    match model.joints().get(k) {
        Some(next) => next.origin.translation.vector,
        None => model.tool().translation.vector,
    }
}

impl Family {
    /// Random factors for every body.
    pub fn random(model: &ArmModel, rng: &mut SplitMix64) -> Self {
        let n = model.bodies().len();
        let mut factor = || 2f64.powf(rng.uniform(-1.0, 1.0));
        let mass = (0..n).map(|_| factor()).collect();
        let size = (0..n).map(|_| factor()).collect();
        Family { mass, size }
    }

    /// Adjusts the factors so that the two parameters come out equal;
    /// false when that cannot be imposed (other kinds, the same body).
    pub fn impose_equal(&mut self, model: &ArmModel, a: &Binding, b: &Binding) -> bool {
        let (factors, value): (&mut Vec<f64>, BodyValue) = match (a, b) {
            (Binding::Mass(_), Binding::Mass(_)) => {
                (&mut self.mass, |m, k| m.bodies()[k].inertial.mass)
            }
            (Binding::Length(_), Binding::Length(_)) => (&mut self.size, body_length),
            _ => return false,
        };
        let link = |x: &Binding| match x {
            Binding::Mass(l) | Binding::Length(l) => body_of(model, l),
            _ => None,
        };
        let (Some(ka), Some(kb)) = (link(a), link(b)) else {
            return false;
        };
        let (va, vb) = (value(model, ka), value(model, kb));
        if ka == kb || va <= 0.0 || vb <= 0.0 {
            return false;
        }
        factors[kb] = factors[ka] * va / vb;
        true
    }

    /// The scaled arm (an edit of `model`, validated again).
    pub fn apply(&self, model: &ArmModel) -> Result<ArmModel, ModelError> {
        let dof = model.dof();
        let mut edit = model.edit();
        for k in 0..model.bodies().len() {
            let (mu, s) = (self.mass[k], self.size[k]);
            edit = edit.body(k, |body| {
                body.inertial.mass *= mu;
                body.inertial.com *= s;
                body.inertial.inertia *= mu * s * s;
            });
            edit = if k < dof {
                edit.joint(k, |j| j.origin.translation.vector *= s)
            } else {
                edit.tool(|t| t.translation.vector *= s)
            };
        }
        edit.build()
    }
}
