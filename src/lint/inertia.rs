//! The declared inertia against the geometry's: how far apart, and which slip
//! explains the difference.

use nalgebra::{Matrix3, Vector3};

/// Declared and geometric inertias within this factor per axis agree
/// (hollow against solid parts justify about 2×).
pub const PASS_FACTOR: f64 = 3.0;
/// Beyond this factor a mismatch is an error, up to it a warning.
pub const ERROR_FACTOR: f64 = 10.0;
/// A slip is named alone only when the next candidate's fit factor is at
/// least this many times its own: within it, the hollow against solid
/// uncertainty of the geometry (about 2×, see [`PASS_FACTOR`]) could swap
/// them, and the diagnosis is "ambiguous: A or B".
pub const CAUSE_MARGIN: f64 = 2.0;

/// Units an inertia is often typed in, and the factor that turns them into kg·m².
pub const INERTIA_UNITS: [(&str, f64); 4] = [
    ("g·mm²", 1e-9),
    ("g·cm²", 1e-7),
    ("kg·mm²", 1e-6),
    ("kg·cm²", 1e-4),
];

/// The six independent entries of an inertia tensor, by URDF attribute.
pub const ENTRIES: [(&str, usize, usize); 6] = [
    ("ixx", 0, 0),
    ("iyy", 1, 1),
    ("izz", 2, 2),
    ("ixy", 0, 1),
    ("ixz", 0, 2),
    ("iyz", 1, 2),
];

/// Principal moments, smallest first.
pub(crate) fn principal_moments(inertia: &Matrix3<f64>) -> [f64; 3] {
    let e = inertia.symmetric_eigen().eigenvalues;
    let mut m = [e[0], e[1], e[2]];
    m.sort_by(f64::total_cmp);
    m
}

/// max(a/b, b/a) for positive a, b; +∞ otherwise.
fn factor(a: f64, b: f64) -> f64 {
    if a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite() {
        (a / b).max(b / a)
    } else {
        f64::INFINITY
    }
}

/// How far a declared inertia is from a reference, both in the same axes and about the same point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agreement {
    /// Largest factor between the sorted principal moments.
    pub moments: f64,
    /// Largest factor between the declared moment about each of the
    /// reference's principal axes and the reference's principal moment there
    /// (robust where principal axes are not unique: cylinders, cubes).
    pub axes: f64,
}

impl Agreement {
    /// Compares `declared` with `reference`.
    pub fn of(declared: &Matrix3<f64>, reference: &Matrix3<f64>) -> Agreement {
        let d = principal_moments(declared);
        let r = principal_moments(reference);
        let moments = (0..3).map(|k| factor(d[k], r[k])).fold(1.0, f64::max);
        let eig = reference.symmetric_eigen();
        let axes = (0..3)
            .map(|k| {
                let e: Vector3<f64> = eig.eigenvectors.column(k).into();
                factor((e.transpose() * declared * e)[0], eig.eigenvalues[k])
            })
            .fold(1.0, f64::max);
        Agreement { moments, axes }
    }

    /// The worse of the two factors.
    pub fn factor(&self) -> f64 {
        self.moments.max(self.axes)
    }

    /// Within [`PASS_FACTOR`] on moments and axes.
    pub fn passes(&self) -> bool {
        self.factor() <= PASS_FACTOR
    }
}

/// The most likely reason a declared inertia disagrees with its geometry.
#[derive(Debug, Clone, PartialEq)]
pub enum Slip {
    /// The declared value is the geometry's inertia about the link origin.
    AboutOrigin,
    /// The principal moments agree but the axes differ by a turn that is no axis permutation.
    RotationDropped,
    /// The declared diagonal is the geometry's with axes swapped; `order[i]` is
    /// the declared axis that holds the geometry's axis `i`.
    AxesPermuted {
        /// The permutation.
        order: [usize; 3],
    },
    /// The whole tensor is in other units.
    Units {
        /// The unit's name, e.g. `g·mm²`.
        unit: &'static str,
        /// What turns it into kg·m².
        scale: f64,
    },
    /// One entry is off by a power of ten.
    Entry {
        /// The attribute (`ixx` …).
        entry: &'static str,
        /// The power of ten that corrects it.
        correction: f64,
    },
    /// An identity-like tensor unrelated to the geometry.
    Placeholder,
    /// Two slips fit within [`CAUSE_MARGIN`] of each other.
    Ambiguous {
        /// The closer fit, and its factor.
        best: Box<(Slip, f64)>,
        /// The next, and its factor.
        next: Box<(Slip, f64)>,
    },
    /// None of the above.
    Unexplained,
}

/// What the diagnosis is given, all in link axes except `declared` and `rotation`.
pub struct Case<'a> {
    /// The declared tensor in its inertial frame.
    pub declared: &'a Matrix3<f64>,
    /// The inertial frame's rotation in the link frame.
    pub rotation: &'a Matrix3<f64>,
    /// The geometry's inertia at the declared mass, about its centroid.
    pub reference: &'a Matrix3<f64>,
    /// The same transported to the link origin.
    pub about_origin: &'a Matrix3<f64>,
}

impl Case<'_> {
    fn in_link(&self, declared_frame: &Matrix3<f64>) -> Matrix3<f64> {
        self.rotation * declared_frame * self.rotation.transpose()
    }

    /// Every slip that explains the difference (fit factor within
    /// [`PASS_FACTOR`]), with its factor, in the order they are tested.
    pub fn candidates(&self) -> Vec<(Slip, f64)> {
        let mut found = Vec::new();
        let declared = self.in_link(self.declared);
        let origin = Agreement::of(&declared, self.about_origin).factor();
        if origin <= PASS_FACTOR {
            found.push((Slip::AboutOrigin, origin));
        }
        let permuted = PERMUTATIONS
            .iter()
            .map(|order| {
                let p = Matrix3::from_fn(|i, j| self.declared[(order[i], order[j])]);
                (*order, self.fit(&p))
            })
            .filter(|(_, f)| *f <= PASS_FACTOR)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let moments = Agreement::of(&declared, self.reference).moments;
        match permuted {
            Some((order, f)) => found.push((Slip::AxesPermuted { order }, f)),
            // A turn that no axis order explains.
            None if moments <= PASS_FACTOR => found.push((Slip::RotationDropped, moments)),
            None => {}
        }
        if let Some((unit, scale, f)) = INERTIA_UNITS
            .iter()
            .map(|(unit, scale)| (*unit, *scale, self.fit(&(self.declared * *scale))))
            .filter(|(_, _, f)| *f <= PASS_FACTOR)
            .min_by(|a, b| a.2.total_cmp(&b.2))
        {
            found.push((Slip::Units { unit, scale }, f));
        }
        let mut best: Option<(f64, &'static str, f64)> = None;
        for (entry, i, j) in ENTRIES {
            for power in [-3, -2, -1, 1, 2, 3] {
                let correction = 10f64.powi(power);
                let mut fixed = *self.declared;
                fixed[(i, j)] *= correction;
                fixed[(j, i)] = fixed[(i, j)];
                if fixed == *self.declared || principal_moments(&fixed)[0] <= 0.0 {
                    continue;
                }
                let f = self.fit(&fixed);
                if f <= PASS_FACTOR && best.is_none_or(|(b, _, _)| f < b) {
                    best = Some((f, entry, correction));
                }
            }
        }
        if let Some((f, entry, correction)) = best {
            found.push((Slip::Entry { entry, correction }, f));
        }
        found
    }

    /// The slip that explains the difference: the candidate with the
    /// closest fit, when the next one's factor is at least [`CAUSE_MARGIN`]
    /// times its own; otherwise [`Slip::Ambiguous`] naming both. With no candidate, an
    /// identity-like tensor is a placeholder, anything else unexplained.
    pub fn diagnose(&self) -> Slip {
        let mut found = self.candidates();
        found.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut found = found.into_iter();
        match (found.next(), found.next()) {
            (Some(best), Some(next)) if clearly_closer(best.1, next.1) => best.0,
            (Some(best), Some(next)) => Slip::Ambiguous {
                best: Box::new(best),
                next: Box::new(next),
            },
            (Some(best), None) => best.0,
            (None, _) if identity_like(self.declared) => Slip::Placeholder,
            (None, _) => Slip::Unexplained,
        }
    }

    /// The fit factor of a declared-frame tensor against the geometry.
    fn fit(&self, declared_frame: &Matrix3<f64>) -> f64 {
        Agreement::of(&self.in_link(declared_frame), self.reference).factor()
    }
}

/// Whether a fit factor `best` (≥ 1) beats `next` by [`CAUSE_MARGIN`]:
/// `next` is at least that many times the factor of `best`.
fn clearly_closer(best: f64, next: f64) -> bool {
    next >= CAUSE_MARGIN * best
}

/// The five axis orders other than the identity.
const PERMUTATIONS: [[usize; 3]; 5] = [[0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];

/// Diagonal with three equal entries (relative 1e-9), as placeholders are.
pub(crate) fn identity_like(m: &Matrix3<f64>) -> bool {
    let d = m[(0, 0)];
    let tol = 1e-9 * d.abs();
    d > 0.0
        && (m[(1, 1)] - d).abs() <= tol
        && (m[(2, 2)] - d).abs() <= tol
        && [m[(0, 1)], m[(0, 2)], m[(1, 2)]]
            .iter()
            .all(|v| v.abs() <= tol)
}
