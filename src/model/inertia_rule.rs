//! The one rule on inertia tensors, applied by the loader and by `lint`:
//! each link's tensor is judged inside the rigid body it is merged into, as
//! the dynamics sees it.
//!
//! * The merged tensor of a body that moves is what the dynamics uses: it
//!   must be positive definite and keep the triangle inequality.
//! * A link's own tensor may be semi-definite (a point mass, an ideal rod).
//!   One that is not physical (a negative principal moment, a broken
//!   triangle inequality) by `v` kg·m² becomes physical when `v` is added to
//!   each principal moment, which changes the merged body's tensor by `v`.
//!   When `v` is at most [`TINY_VIOLATION`] of the merged body's largest
//!   principal moment, the link carries no dynamics that any term can show:
//!   a warning. Otherwise it is an error.

use nalgebra::Matrix3;

/// Largest violation, relative to the merged body's largest principal
/// moment, that is a warning and not an error: `armcheck diff`'s default
/// relative tolerance on inertia, so that no default comparison of the
/// dynamics can tell the tensor from its physical neighbour.
pub const TINY_VIOLATION: f64 = 1e-6;

/// Rounding allowed on positive semi-definiteness, relative to the largest moment.
const DEFINITE_ROUNDING: f64 = 1e-12;
/// Rounding allowed on the triangle inequality, relative to the largest
/// moment: printed values of a thin rod or disc can miss by a hair.
const TRIANGLE_ROUNDING: f64 = 1e-9;

/// Principal moments, smallest first, without overflow (the tensor is
/// scaled by its largest entry) and with a bounded iteration; NaN when the
/// tensor is not finite or the iteration does not converge.
pub fn principal_moments(inertia: &Matrix3<f64>) -> [f64; 3] {
    let largest = inertia.amax();
    if !inertia.iter().all(|v| v.is_finite()) {
        return [f64::NAN; 3];
    }
    if largest == 0.0 {
        return [0.0; 3];
    }
    let e = (inertia / largest)
        .try_symmetric_eigen(f64::EPSILON, 1000)
        .map_or([f64::NAN; 3], |e| {
            [e.eigenvalues[0], e.eigenvalues[1], e.eigenvalues[2]].map(|v| v * largest)
        });
    let mut m = e;
    m.sort_by(f64::total_cmp);
    m
}

/// Which rule a tensor breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flaw {
    /// A principal moment is negative (or, for a moving body, not positive), or not finite.
    NotDefinite,
    /// The two smaller principal moments sum to less than the largest.
    Triangle,
}

/// A tensor that breaks a rule, and by how much.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// The rule broken.
    pub flaw: Flaw,
    /// The tensor's principal moments, smallest first (kg·m²).
    pub moments: [f64; 3],
    /// What must be added to each principal moment to keep the rule (kg·m²).
    pub size: f64,
    /// `size` over the merged body's largest principal moment.
    pub relative: f64,
}

impl Violation {
    /// What is wrong, in words, with the moments (6 significant digits).
    pub fn describe(&self) -> String {
        let m = self.moments;
        match self.flaw {
            Flaw::NotDefinite => format!(
                "not positive definite: principal moments {:.6e}, {:.6e}, {:.6e}",
                m[0], m[1], m[2]
            ),
            Flaw::Triangle => format!(
                "principal moments {:.6e} + {:.6e} < {:.6e} break the triangle inequality",
                m[0], m[1], m[2]
            ),
        }
    }

    /// Why it is only a warning: its size against the merged body's.
    pub fn why_tiny(&self, body: &str) -> String {
        format!(
            "the violation {:.3e} kg·m² is {:.3e} of the largest principal moment of body '{body}' it is merged into (at most {TINY_VIOLATION:e}: the dynamics cannot show it)",
            self.size, self.relative
        )
    }
}

/// The judgement of one tensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Physical (within rounding).
    Holds,
    /// Not physical, by a violation too small for the dynamics to show.
    Warning(Violation),
    /// Not physical.
    Error(Violation),
}

/// The first rule the moments break, and by how much; `strict` asks for
/// positive (not merely non-negative) moments.
fn broken(m: [f64; 3], strict: bool) -> Option<(Flaw, f64)> {
    let scale = m[2].abs();
    if m.iter().any(|v| !v.is_finite()) {
        return Some((Flaw::NotDefinite, f64::INFINITY));
    }
    let definite = if strict {
        m[0] > 0.0
    } else {
        m[0] >= -DEFINITE_ROUNDING * scale
    };
    if !definite {
        return Some((Flaw::NotDefinite, -m[0]));
    }
    let slack = m[2] - m[0] - m[1];
    (slack > TRIANGLE_ROUNDING * scale).then_some((Flaw::Triangle, slack))
}

/// A link's own tensor (about its centre of mass), in a body whose merged
/// tensor (about the body's centre of mass) is `body`.
pub fn judge_link(own: &Matrix3<f64>, body: &Matrix3<f64>) -> Verdict {
    let moments = principal_moments(own);
    let Some((flaw, size)) = broken(moments, false) else {
        return Verdict::Holds;
    };
    let scale = principal_moments(body)[2];
    let relative = if scale > 0.0 {
        size / scale
    } else {
        f64::INFINITY
    };
    let v = Violation {
        flaw,
        moments,
        size,
        relative,
    };
    if relative <= TINY_VIOLATION {
        Verdict::Warning(v)
    } else {
        Verdict::Error(v)
    }
}

/// The merged tensor of a body that moves: positive definite, triangle inequality.
pub fn judge_moving_body(merged: &Matrix3<f64>) -> Verdict {
    let moments = principal_moments(merged);
    match broken(moments, true) {
        None => Verdict::Holds,
        Some((flaw, size)) => Verdict::Error(Violation {
            flaw,
            moments,
            size,
            relative: if moments[2] > 0.0 {
                size / moments[2]
            } else {
                f64::INFINITY
            },
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_mass_holds_and_a_tiny_flaw_in_a_large_body_warns() {
        let body = Matrix3::from_diagonal_element(0.5);
        assert_eq!(judge_link(&Matrix3::zeros(), &body), Verdict::Holds);
        // Eigenvalues of [[1, 2], [2, 1]]·1e-8: −1e-8 and 3e-8; −1e-8 is 2e-8 of 0.5.
        let bad = Matrix3::new(1e-8, 2e-8, 0.0, 2e-8, 1e-8, 0.0, 0.0, 0.0, 1e-8);
        let Verdict::Warning(v) = judge_link(&bad, &body) else {
            panic!("{:?}", judge_link(&bad, &body));
        };
        assert_eq!(v.flaw, Flaw::NotDefinite);
        assert!((v.relative - 2e-8).abs() < 1e-20, "{}", v.relative);
        // The same flaw is an error in a body of its own size.
        assert!(matches!(judge_link(&bad, &bad), Verdict::Error(_)));
        // A moving body must be positive definite, not only semi-definite.
        assert!(matches!(
            judge_moving_body(&Matrix3::from_diagonal(&nalgebra::Vector3::new(
                0.0, 1.0, 1.0
            ))),
            Verdict::Error(Violation {
                flaw: Flaw::NotDefinite,
                ..
            })
        ));
    }
}
