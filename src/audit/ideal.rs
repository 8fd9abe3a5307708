//! Textbook idealisations of an arm's links, for finding out whether an item
//! that fails at the URDF's parameters holds when links are idealised:
//!
//! - slender rod: the centre of mass at mid-length along the link (from its
//!   joint to the next joint, or to the tip), no moment about the rod's axis
//!   and m L²/12 across it;
//! - point mass: the centre of mass kept, no inertia about it.

use nalgebra::Matrix3;

use crate::audit::family::body_length;
use crate::model::{ArmModel, ModelError};

/// An idealisation of one link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Idealisation {
    /// A uniform slender rod from the joint to the next joint.
    SlenderRod,
    /// All the mass at the centre of mass.
    PointMass,
}

impl Idealisation {
    /// Both idealisations, in the order they are tried.
    pub const ALL: [Idealisation; 2] = [Idealisation::SlenderRod, Idealisation::PointMass];

    /// The plural noun of conditions ("link 2 and link 3 are slender rods").
    pub fn plural(self) -> &'static str {
        match self {
            Idealisation::SlenderRod => "slender rods",
            Idealisation::PointMass => "point masses",
        }
    }

    /// The singular noun ("link 3 is a slender rod").
    pub fn singular(self) -> &'static str {
        match self {
            Idealisation::SlenderRod => "a slender rod",
            Idealisation::PointMass => "a point mass",
        }
    }
}

/// The vector from body `k`'s joint to the next joint (or the tip), in
/// body k's frame.
fn link_vector(model: &ArmModel, k: usize) -> nalgebra::Vector3<f64> {
    match model.joints().get(k) {
        Some(next) => next.origin.translation.vector,
        None => model.tool().translation.vector,
    }
}

/// `model` with the bodies in `bodies` (chain positions, 1 = the first
/// moving body) idealised as `how` (an edit of `model`, validated again);
/// `None` when a rod has no length.
pub fn idealise(
    model: &ArmModel,
    bodies: &[usize],
    how: Idealisation,
) -> Result<Option<ArmModel>, ModelError> {
    let mut edit = model.edit();
    for &k in bodies {
        let axis = link_vector(model, k);
        let length = body_length(model, k);
        if how == Idealisation::SlenderRod && length <= 0.0 {
            return Ok(None);
        }
        edit = edit.body(k, |body| {
            let inertial = &mut body.inertial;
            match how {
                Idealisation::SlenderRod => {
                    let u = axis / length;
                    inertial.com = axis / 2.0;
                    inertial.inertia = (Matrix3::identity() - u * u.transpose())
                        * (inertial.mass * length * length / 12.0);
                }
                Idealisation::PointMass => inertial.inertia = Matrix3::zeros(),
            }
        });
    }
    edit.build().map(Some)
}

/// The non-empty subsets of the moving bodies 1..=dof, smallest first.
pub fn subsets(dof: usize) -> Vec<Vec<usize>> {
    let mut all: Vec<Vec<usize>> = (1u32..(1 << dof))
        .map(|mask| {
            (0..dof)
                .filter(|b| mask & (1 << b) != 0)
                .map(|b| b + 1)
                .collect()
        })
        .collect();
    all.sort_by_key(Vec::len);
    all
}

/// "link 2 and link 3 are slender rods", naming bodies by their URDF links.
pub fn describe(model: &ArmModel, bodies: &[usize], how: Idealisation) -> String {
    let names: Vec<String> = bodies
        .iter()
        .map(|&k| model.bodies()[k].name.clone())
        .collect();
    match names.as_slice() {
        [one] => format!("{one} is {}", how.singular()),
        [init @ .., last] => format!("{} and {last} are {}", init.join(", "), how.plural()),
        [] => String::new(),
    }
}
