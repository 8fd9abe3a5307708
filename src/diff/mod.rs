//! `armcheck diff`: two readings of one robot, body by body.
//!
//! A [`Reading`] is what one reader builds from a description: per moving
//! body of the chain its world pose, mass, centre of mass and inertia at
//! q = 0 and its pose at sampled q; per joint its world axis at q = 0,
//! limits, damping, friction and armature; and M(q), G(q), b(q, q̇) at
//! sampled states. [`read_urdf`] is armcheck's own reader (terms from the
//! recursive model); `mujoco` adds MuJoCo's reading with that feature.
//!
//! [`diff`] matches bodies and joints by name (or a map), walks the chain
//! from the root and names the first body where the readings part, which
//! quantity parts, and the likely cause. Each candidate cause of
//! [`Cause`] is *tested*: applied to A's URDF at that body (see
//! [`causes`]), A is read again, and the cause is kept only if the
//! edited A then agrees with B at that body.

pub mod causes;
#[cfg(feature = "mujoco")]
pub mod mujoco;
#[cfg(feature = "rapier3d-urdf")]
pub mod rapier3d_urdf;

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Point3, Vector3};
use serde::Serialize;
use serde_json::{Value, json};
use thiserror::Error;

use crate::crosscheck::NEIGHBOUR_FLOOR;
use crate::dynamics::recursive::Recursive;
use crate::dynamics::{Dynamics, DynamicsError};
use crate::kinematics::body_poses;
use crate::model::{ArmModel, LoadOptions, UrdfDocument, UrdfRobot};
use crate::rng::SplitMix64;

pub use causes::Cause;

/// Why a diff could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DiffError {
    /// A description could not be read.
    #[error(transparent)]
    Model(#[from] crate::ModelError),
    /// A reader's dynamics failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// A body or joint of A has no counterpart in B.
    #[error("{what} '{name}' of A has no counterpart '{mapped}' in B ({source_b})")]
    Unmatched {
        /// `body` or `joint`.
        what: &'static str,
        /// A's name.
        name: String,
        /// The name looked for in B.
        mapped: String,
        /// B's source.
        source_b: String,
    },
    /// A file could not be read.
    #[error("{file}: {message}")]
    Io {
        /// The file.
        file: String,
        /// The system's message.
        message: String,
    },
    /// A reader that this build lacks, or another usage problem.
    #[error("{0}")]
    Usage(String),
    /// MuJoCo failed.
    #[cfg(feature = "mujoco")]
    #[error(transparent)]
    Mujoco(#[from] crate::engine::mujoco::MujocoError),
}

/// One moving body as a reader builds it (world frame, q = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyReading {
    /// The body (its defining link's) name.
    pub name: String,
    /// Body frame in the world at q = 0.
    pub pose: Isometry3<f64>,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the world at q = 0 (m).
    pub com: Point3<f64>,
    /// Inertia about the centre of mass, world axes, q = 0 (kg·m²).
    pub inertia: Matrix3<f64>,
}

/// One chain joint as a reader builds it.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReading {
    /// The joint name.
    pub name: String,
    /// Unit axis in the world at q = 0.
    pub axis: Vector3<f64>,
    /// Lower and upper position limits (±∞ when unlimited).
    pub limits: [f64; 2],
    /// Viscous damping.
    pub damping: f64,
    /// Coulomb friction.
    pub friction: f64,
    /// Armature (rotor inertia added to M's diagonal).
    pub armature: f64,
}

/// M, G and b at one state.
#[derive(Debug, Clone, PartialEq)]
pub struct StateTerms {
    /// M(q).
    pub m: DMatrix<f64>,
    /// G(q).
    pub g: DVector<f64>,
    /// b(q, q̇) = C q̇.
    pub b: DVector<f64>,
}

/// Everything one reader builds from one description.
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// Which reader read which file, e.g. `armcheck:ur5.urdf`.
    pub source: String,
    /// The fixed body the chain hangs from (the root link; MuJoCo's `world`).
    pub base: String,
    /// Moving bodies in chain order.
    pub bodies: Vec<BodyReading>,
    /// Chain joints in chain order (joint i carries body i).
    pub joints: Vec<JointReading>,
    /// Body poses at each sampled state's q.
    pub poses: Vec<Vec<Isometry3<f64>>>,
    /// Terms at each sampled state.
    pub terms: Vec<StateTerms>,
}

impl Reading {
    /// The same reading with every pose, centre of mass, inertia and axis
    /// carried by `x` (world′ = x · world); the terms are unchanged.
    pub fn in_frame(&self, x: &Isometry3<f64>) -> Reading {
        let r = x.rotation.to_rotation_matrix();
        Reading {
            bodies: self
                .bodies
                .iter()
                .map(|b| BodyReading {
                    pose: x * b.pose,
                    com: x * b.com,
                    inertia: r * b.inertia * r.transpose(),
                    ..b.clone()
                })
                .collect(),
            joints: self
                .joints
                .iter()
                .map(|j| JointReading {
                    axis: r * j.axis,
                    ..j.clone()
                })
                .collect(),
            poses: self
                .poses
                .iter()
                .map(|at| at.iter().map(|p| x * p).collect())
                .collect(),
            ..self.clone()
        }
    }
}

/// The sampled states: q in each joint's range (±π where unlimited), q̇ in ±1.
#[derive(Debug, Clone, PartialEq)]
pub struct States {
    /// Joint names, chain order of A.
    pub joints: Vec<String>,
    /// (q, q̇) pairs.
    pub states: Vec<(DVector<f64>, DVector<f64>)>,
}

impl States {
    /// `count` states of A's chain from `seed`.
    pub fn sample(model: &ArmModel, count: usize, seed: u64) -> Self {
        let mut rng = SplitMix64::new(seed);
        let n = model.dof();
        let states = (0..count)
            .map(|_| {
                let q = DVector::from_iterator(
                    n,
                    model.joints().iter().map(|j| {
                        let lo = j.limits.lower.max(-std::f64::consts::PI);
                        let hi = j.limits.upper.min(std::f64::consts::PI);
                        rng.uniform(lo, hi)
                    }),
                );
                let qd = DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0));
                (q, qd)
            })
            .collect();
        States {
            joints: model.joints().iter().map(|j| j.name.clone()).collect(),
            states,
        }
    }

    /// The states reordered for a chain whose joints are `names`, each the
    /// mapped name of one of A's joints.
    fn reordered(
        &self,
        names: &[String],
        map: &NameMap,
    ) -> Option<Vec<(DVector<f64>, DVector<f64>)>> {
        let index: Option<Vec<usize>> = names
            .iter()
            .map(|nb| self.joints.iter().position(|na| map.to_b(na) == *nb))
            .collect();
        let index = index?;
        Some(
            self.states
                .iter()
                .map(|(q, qd)| {
                    let pick = |v: &DVector<f64>| {
                        DVector::from_iterator(index.len(), index.iter().map(|&k| v[k]))
                    };
                    (pick(q), pick(qd))
                })
                .collect(),
        )
    }
}

/// Names in A mapped to names in B (`--map A=B`); unmapped names stay. A
/// pair whose two sides each hold one `*` is a rule for renamed joints and
/// links: `panda_*=fr3_*` maps `panda_joint1` to `fr3_joint1` (exact pairs first).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NameMap(pub Vec<(String, String)>);

/// `name` through the rule `from=to` (one `*` on each side), if it matches.
fn through_rule(name: &str, from: &str, to: &str) -> Option<String> {
    let (prefix, suffix) = from.split_once('*')?;
    let (to_prefix, to_suffix) = to.split_once('*')?;
    if suffix.contains('*') || to_suffix.contains('*') || name.len() < prefix.len() + suffix.len() {
        return None;
    }
    let middle = name.strip_prefix(prefix)?.strip_suffix(suffix)?;
    Some(format!("{to_prefix}{middle}{to_suffix}"))
}

impl NameMap {
    /// B's name for A's `name`.
    pub fn to_b(&self, name: &str) -> String {
        self.0
            .iter()
            .find(|(a, _)| a == name)
            .map(|(_, b)| b.clone())
            .or_else(|| self.0.iter().find_map(|(a, b)| through_rule(name, a, b)))
            .unwrap_or_else(|| name.to_string())
    }

    /// Refuses a pair with an empty side, and one (or a rule) that names no
    /// joint or link of A: a misspelt map would otherwise be silently unused.
    pub fn check(&self, a: &ArmModel) -> Result<(), DiffError> {
        let names: Vec<&str> = a
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .chain(
                a.bodies()
                    .iter()
                    .flat_map(|b| std::iter::once(&b.name).chain(&b.merged))
                    .map(String::as_str),
            )
            .chain(std::iter::once(a.tip()))
            .collect();
        for (from, to) in &self.0 {
            if from.is_empty() || to.is_empty() {
                return Err(DiffError::Usage(format!(
                    "--map {from}={to}: give NAME_A=NAME_B (or a rule PREFIX_A*=PREFIX_B*), both sides non-empty"
                )));
            }
            let used = names
                .iter()
                .any(|n| n == from || through_rule(n, from, to).is_some());
            if !used {
                return Err(DiffError::Usage(format!(
                    "--map {from}={to}: A ({}) has no joint or link '{from}'{}",
                    a.source(),
                    if from.contains('*') {
                        " matching the rule"
                    } else {
                        ""
                    }
                )));
            }
        }
        Ok(())
    }
}

/// armcheck's own reading of a URDF: the [`ArmModel`], its forward
/// kinematics, and the recursive model's terms.
pub fn read_urdf(
    model: &ArmModel,
    states: &[(DVector<f64>, DVector<f64>)],
) -> Result<Reading, DiffError> {
    let n = model.dof();
    let mut poses = vec![Isometry3::identity(); n + 1];
    body_poses(model, &DVector::zeros(n), &mut poses);
    let bodies = model.bodies()[1..]
        .iter()
        .zip(&poses[1..])
        .map(|(b, pose)| {
            let world = b.inertial.transformed(pose);
            BodyReading {
                name: b.name.clone(),
                pose: *pose,
                mass: world.mass,
                com: Point3::from(world.com),
                inertia: world.inertia,
            }
        })
        .collect();
    // Joint i's frame at q = 0 is body i's frame.
    let joints = model
        .joints()
        .iter()
        .zip(&poses[1..])
        .map(|(j, pose)| JointReading {
            name: j.name.clone(),
            axis: pose.rotation * j.axis.into_inner(),
            limits: [j.limits.lower, j.limits.upper],
            damping: j.damping,
            friction: j.friction,
            armature: 0.0,
        })
        .collect();
    let mut rec = Recursive::new(model);
    let mut sampled = Vec::with_capacity(states.len());
    let mut terms = Vec::with_capacity(states.len());
    for (q, qd) in states {
        body_poses(model, q, &mut poses);
        sampled.push(poses[1..].to_vec());
        let mut t = StateTerms {
            m: DMatrix::zeros(n, n),
            g: DVector::zeros(n),
            b: DVector::zeros(n),
        };
        rec.mass_matrix(q, &mut t.m)?;
        rec.gravity(q, &mut t.g)?;
        rec.bias(q, qd, &mut t.b)?;
        terms.push(t);
    }
    Ok(Reading {
        source: format!("armcheck:{}", model.source()),
        base: model.bodies()[0].name.clone(),
        bodies,
        joints,
        poses: sampled,
        terms,
    })
}

/// One quantity of one body or joint in both readings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparedQuantity {
    /// Its name: `pose`, `mass`, `com`, `inertia`, `pose-at-q`, `axis`, `limits`, `damping`, `friction`, `armature`.
    pub quantity: &'static str,
    /// A's value.
    pub a: Value,
    /// B's value.
    pub b: Value,
    /// The size of the difference (m, rad, kg, kg·m², … as the quantity).
    pub difference: f64,
    /// Whether it exceeds the tolerance.
    pub differs: bool,
}

/// A body (or a joint) and its compared quantities.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Compared {
    /// A's name.
    pub name: String,
    /// B's name.
    pub name_b: String,
    /// Each quantity.
    pub quantities: Vec<ComparedQuantity>,
}

/// Largest relative difference of one term over the states.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TermDifference {
    /// max over states of max|A − B| / max|A|; |A| floored at 1e-12, and
    /// for G and b at 1e-6 of the state's largest torque (M's at a unit
    /// acceleration, G's, b's).
    pub max_rel: f64,
}

/// The terms compared.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TermDifferences {
    /// M(q).
    #[serde(rename = "M")]
    pub m: TermDifference,
    /// G(q).
    #[serde(rename = "G")]
    pub g: TermDifference,
    /// b(q, q̇).
    pub b: TermDifference,
}

/// Where the readings first part.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    /// The first body (A's name) along the chain that differs.
    pub body: String,
    /// The first differing quantity there.
    pub quantity: &'static str,
    /// The likely cause (tested by applying it to A).
    pub cause: Cause,
    /// A's value.
    pub a: Value,
    /// B's value.
    pub b: Value,
    /// The candidate causes tried, and whether each reproduced B at this body.
    pub tried: Vec<(Cause, bool)>,
}

/// The whole comparison, as `armcheck diff --json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiffReport {
    /// A's reading.
    pub a: String,
    /// B's reading.
    pub b: String,
    /// No quantity and no term differs beyond the tolerance.
    pub agree: bool,
    /// B's base (the frame the chain hangs from) in A's: where B's first
    /// body sits relative to A's, at q = 0. When it differs it is one
    /// divergence, the base's, and B's bodies and joints are compared in
    /// its frame, so that an offset of the whole robot is not repeated at
    /// every body below.
    pub base: ComparedQuantity,
    /// The first body where they part.
    pub first_divergence: Option<Divergence>,
    /// Every body and quantity where they part, chain order (the first is `first_divergence`).
    pub divergences: Vec<Divergence>,
    /// Per body (chain order).
    pub bodies: Vec<Compared>,
    /// Per joint (chain order).
    pub joints: Vec<Compared>,
    /// Per term.
    pub terms: TermDifferences,
    /// The tolerance used.
    pub tol: f64,
    /// Number of sampled states.
    pub states: usize,
}

fn vec3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn mat3(m: &Matrix3<f64>) -> Value {
    json!(
        (0..3)
            .map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])
            .collect::<Vec<_>>()
    )
}

fn pose_json(p: &Isometry3<f64>) -> Value {
    let q = p.rotation;
    json!({"position": vec3(&p.translation.vector), "quaternion_wxyz": [q.w, q.i, q.j, q.k]})
}

/// Distance of two poses: position (m) plus rotation angle (rad).
fn pose_gap(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    (a.translation.vector - b.translation.vector).norm() + a.rotation.angle_to(&b.rotation)
}

fn quantity(
    quantity: &'static str,
    a: Value,
    b: Value,
    difference: f64,
    tol: f64,
) -> ComparedQuantity {
    ComparedQuantity {
        quantity,
        a,
        b,
        difference,
        // NaN (a reader gave no number) counts as differing.
        differs: difference.is_nan() || difference > tol,
    }
}

fn compare_bodies(a: &Reading, b: &Reading, order: &[usize], tol: f64) -> Vec<Compared> {
    a.bodies
        .iter()
        .zip(order)
        .enumerate()
        .map(|(i, (ba, &k))| {
            let bb = &b.bodies[k];
            let mass_scale = ba.mass.abs().max(bb.mass.abs()).max(1e-12);
            let inertia_scale = ba.inertia.amax().max(bb.inertia.amax()).max(1e-12);
            let at_q = a
                .poses
                .iter()
                .zip(&b.poses)
                .map(|(pa, pb)| pose_gap(&pa[i], &pb[k]))
                .fold(0.0, f64::max);
            let worst = a.poses.iter().zip(&b.poses).max_by(|(pa, pb), (qa, qb)| {
                pose_gap(&pa[i], &pb[k]).total_cmp(&pose_gap(&qa[i], &qb[k]))
            });
            let (qa, qb) = worst.map_or((Value::Null, Value::Null), |(pa, pb)| {
                (pose_json(&pa[i]), pose_json(&pb[k]))
            });
            Compared {
                name: ba.name.clone(),
                name_b: bb.name.clone(),
                quantities: vec![
                    quantity(
                        "pose",
                        pose_json(&ba.pose),
                        pose_json(&bb.pose),
                        pose_gap(&ba.pose, &bb.pose),
                        tol,
                    ),
                    quantity(
                        "mass",
                        json!(ba.mass),
                        json!(bb.mass),
                        (ba.mass - bb.mass).abs() / mass_scale,
                        tol,
                    ),
                    quantity(
                        "com",
                        vec3(&ba.com.coords),
                        vec3(&bb.com.coords),
                        (ba.com - bb.com).norm(),
                        tol,
                    ),
                    quantity(
                        "inertia",
                        mat3(&ba.inertia),
                        mat3(&bb.inertia),
                        (ba.inertia - bb.inertia).amax() / inertia_scale,
                        tol,
                    ),
                    quantity("pose-at-q", qa, qb, at_q, tol),
                ],
            }
        })
        .collect()
}

fn limit_gap(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs()).max(1.0)
    }
}

fn compare_joints(a: &Reading, b: &Reading, order: &[usize], tol: f64) -> Vec<Compared> {
    a.joints
        .iter()
        .zip(order)
        .map(|(ja, &k)| {
            let jb = &b.joints[k];
            let limits =
                limit_gap(ja.limits[0], jb.limits[0]).max(limit_gap(ja.limits[1], jb.limits[1]));
            let finite = |l: [f64; 2]| json!(l.map(|v| if v.is_finite() { Some(v) } else { None }));
            Compared {
                name: ja.name.clone(),
                name_b: jb.name.clone(),
                quantities: vec![
                    quantity(
                        "axis",
                        vec3(&ja.axis),
                        vec3(&jb.axis),
                        (ja.axis - jb.axis).norm(),
                        tol,
                    ),
                    quantity("limits", finite(ja.limits), finite(jb.limits), limits, tol),
                    quantity(
                        "damping",
                        json!(ja.damping),
                        json!(jb.damping),
                        (ja.damping - jb.damping).abs(),
                        tol,
                    ),
                    quantity(
                        "friction",
                        json!(ja.friction),
                        json!(jb.friction),
                        (ja.friction - jb.friction).abs(),
                        tol,
                    ),
                    quantity(
                        "armature",
                        json!(ja.armature),
                        json!(jb.armature),
                        (ja.armature - jb.armature).abs(),
                        tol,
                    ),
                ],
            }
        })
        .collect()
}

/// max over states of max|A − B| / max(max|A|, floor), B's entries taken
/// in A's order; `floor` gives the floor of a state's terms.
fn permuted_rel<F, L>(a: &Reading, b: &Reading, order: &[usize], pick: F, floor: L) -> f64
where
    F: Fn(&StateTerms, usize, usize) -> f64,
    L: Fn(&StateTerms) -> f64,
{
    let n = order.len();
    a.terms
        .iter()
        .zip(&b.terms)
        .map(|(ta, tb)| {
            let mut diff: f64 = 0.0;
            let mut scale: f64 = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let va = pick(ta, i, j);
                    let vb = pick(tb, order[i], order[j]);
                    if va.is_nan() {
                        continue;
                    }
                    diff = diff.max((va - vb).abs());
                    scale = scale.max(va.abs());
                }
            }
            diff / scale.max(floor(ta)).max(ABSOLUTE_FLOOR)
        })
        .fold(0.0, f64::max)
}

/// The floor of every term's scale (kg·m², N·m), for a term that is
/// identically zero in both readings and in every unit.
const ABSOLUTE_FLOOR: f64 = 1e-12;

/// The torque floor of A's G and b at one state: [`NEIGHBOUR_FLOOR`] of
/// the largest torque the state's terms hold, M's at a unit acceleration
/// (the states' |q̇| are at most 1, so M's scale also bounds the
/// centrifugal torques ∂M/∂q q̇² of links about a metre long) and G's and
/// b's own. A term zero by symmetry (b of a one-joint arm, G of an arm
/// whose axes are parallel to gravity) is read as rounding of the others:
/// a one-joint arm's b, 1e-17 N·m apart in armcheck and MuJoCo, read
/// 1.4e-5 against the absolute floor, a disagreement at the 1e-6 tolerance.
fn torque_floor(t: &StateTerms) -> f64 {
    NEIGHBOUR_FLOOR * t.m.amax().max(t.g.amax()).max(t.b.amax())
}

fn compare_terms(a: &Reading, b: &Reading, order: &[usize]) -> TermDifferences {
    // Vectors are read at column 0 only (other columns give NaN, skipped).
    let vector = |v: &DVector<f64>, i: usize, j: usize| if j == 0 { v[i] } else { f64::NAN };
    TermDifferences {
        m: TermDifference {
            max_rel: permuted_rel(a, b, order, |t, i, j| t.m[(i, j)], |_| 0.0),
        },
        g: TermDifference {
            max_rel: permuted_rel(a, b, order, |t, i, j| vector(&t.g, i, j), torque_floor),
        },
        b: TermDifference {
            max_rel: permuted_rel(a, b, order, |t, i, j| vector(&t.b, i, j), torque_floor),
        },
    }
}

/// B's index of each of A's joints (and so bodies) by mapped name.
fn matching(a: &Reading, b: &Reading, map: &NameMap) -> Result<Vec<usize>, DiffError> {
    a.joints
        .iter()
        .map(|ja| {
            let want = map.to_b(&ja.name);
            b.joints
                .iter()
                .position(|jb| jb.name == want)
                .ok_or_else(|| DiffError::Unmatched {
                    what: "joint",
                    name: ja.name.clone(),
                    mapped: want,
                    source_b: b.source.clone(),
                })
        })
        .collect()
}

/// Every differing quantity, chain order: joint i's quantities, then body i's.
fn differing(bodies: &[Compared], joints: &[Compared]) -> Vec<Divergence> {
    bodies
        .iter()
        .zip(joints)
        .flat_map(|(body, joint)| {
            joint
                .quantities
                .iter()
                .chain(&body.quantities)
                .filter(|q| q.differs)
                .map(|q| Divergence {
                    body: body.name.clone(),
                    quantity: q.quantity,
                    cause: Cause::Unknown,
                    a: q.a.clone(),
                    b: q.b.clone(),
                    tried: Vec::new(),
                })
        })
        .collect()
}

/// Compares two readings without looking for causes.
pub fn compare(a: &Reading, b: &Reading, map: &NameMap, tol: f64) -> Result<DiffReport, DiffError> {
    let order = matching(a, b, map)?;
    // B's base in A's frame, from the first body (a rigid offset of
    // everything the first joint carries is the base's).
    let offset = match (a.bodies.first(), order.first()) {
        (Some(first), Some(&k)) => b.bodies[k].pose * first.pose.inverse(),
        _ => Isometry3::identity(),
    };
    let identity = Isometry3::identity();
    let base = quantity(
        "pose",
        pose_json(&identity),
        pose_json(&offset),
        pose_gap(&identity, &offset),
        tol,
    );
    let in_base;
    let b_frame = if base.differs {
        in_base = b.in_frame(&offset.inverse());
        &in_base
    } else {
        b
    };
    let bodies = compare_bodies(a, b_frame, &order, tol);
    let joints = compare_joints(a, b_frame, &order, tol);
    let terms = compare_terms(a, b, &order);
    let term_tol = tol;
    let terms_agree = [terms.m.max_rel, terms.g.max_rel, terms.b.max_rel]
        .iter()
        .all(|r| *r <= term_tol);
    let base_divergence = base.differs.then(|| Divergence {
        body: a.base.clone(),
        quantity: base.quantity,
        cause: Cause::Unknown,
        a: base.a.clone(),
        b: base.b.clone(),
        tried: Vec::new(),
    });
    let divergences: Vec<Divergence> = base_divergence
        .into_iter()
        .chain(differing(&bodies, &joints))
        .collect();
    Ok(DiffReport {
        a: a.source.clone(),
        b: b.source.clone(),
        agree: divergences.is_empty() && terms_agree,
        base,
        first_divergence: divergences.first().cloned(),
        divergences,
        bodies,
        joints,
        terms,
        tol,
        states: a.terms.len(),
    })
}

/// Where A comes from, so that causes can be applied to it.
pub struct Described<'a> {
    /// A's URDF, read once ([`UrdfDocument::robot`]).
    pub urdf: &'a UrdfRobot,
    /// A's model.
    pub model: &'a ArmModel,
    /// How A was loaded (tip, gravity, locks).
    pub options: &'a LoadOptions,
}

/// `diff`'s default number of sampled states.
pub const DEFAULT_STATES: usize = 20;
/// `diff`'s default seed of the sampled states.
pub const DEFAULT_SEED: u64 = 14;
/// `diff`'s default tolerance (m and rad; relative for masses, inertias, limits, terms).
pub const DEFAULT_TOL: f64 = 1e-6;

/// Compares A (a URDF, with its text) with B's reading and classifies the
/// first divergence by testing each candidate cause on A.
pub fn diff(
    a: &Described,
    b: &Reading,
    states: &States,
    map: &NameMap,
    tol: f64,
) -> Result<DiffReport, DiffError> {
    let reading_a = read_urdf(a.model, &states.states)?;
    let mut report = compare(&reading_a, b, map, tol)?;
    let order = matching(&reading_a, b, map)?;
    for d in &mut report.divergences {
        // The base's divergence is tried at the first body, whose edits
        // include the base's fixed links.
        let index = reading_a
            .bodies
            .iter()
            .position(|x| x.name == d.body)
            .unwrap_or(0);
        for cause in Cause::candidates(d.quantity) {
            let target = (index, d.body.as_str(), d.quantity);
            let reproduces =
                causes::reproduces(*cause, a, &reading_a, b, &order, target, states, map, tol)?;
            d.tried.push((*cause, reproduces));
            if reproduces {
                d.cause = *cause;
                break;
            }
        }
    }
    report.first_divergence = report.divergences.first().cloned();
    Ok(report)
}

/// Reads the description file `path` as B: a URDF (its chain ends at A's
/// tip, mapped, with A's locks, mapped), or an MJCF (root `<mujoco>`) through MuJoCo (feature
/// `mujoco`; without it an MJCF is a [`DiffError::Usage`] naming the feature).
/// The file is parsed once: its root decides, and a URDF is read from that parse.
pub fn read_description_file(
    path: &std::path::Path,
    a: &ArmModel,
    options: &LoadOptions,
    states: &States,
    map: &NameMap,
) -> Result<Reading, DiffError> {
    let file = path.display().to_string();
    let text = crate::model::read_bounded(path, &file)?;
    let doc = UrdfDocument::parse(&text, &file)?;
    if !doc.xml().root_element().has_tag_name("mujoco") {
        return read_urdf_b(&doc.robot()?, a, options, states, map);
    }
    #[cfg(feature = "mujoco")]
    {
        mujoco::read_mjcf(&text, &file, a, states, map)
    }
    #[cfg(not(feature = "mujoco"))]
    {
        Err(DiffError::Usage(format!(
            "{}: an MJCF file (root <mujoco>) is read through MuJoCo: this armcheck was built without the 'mujoco' feature; build with `--features mujoco` (needs `pip install mujoco`)",
            path.display()
        )))
    }
}

/// Reads the URDF `urdf` as B (its chain ends at A's tip, mapped).
fn read_urdf_b(
    urdf: &UrdfRobot,
    a: &ArmModel,
    options: &LoadOptions,
    states: &States,
    map: &NameMap,
) -> Result<Reading, DiffError> {
    let file = urdf.source();
    let mut options_b = LoadOptions {
        tip: Some(map.to_b(a.tip())),
        locks: options
            .locks
            .iter()
            .map(|(n, v)| (map.to_b(n), *v))
            .collect(),
        ..options.clone()
    };
    // A's tip is B's only when B has a link of that name; else B's default.
    let model_b = match ArmModel::from_urdf(urdf, &options_b) {
        Err(crate::ModelError::UnknownTip { .. }) => {
            options_b.tip = None;
            ArmModel::from_urdf(urdf, &options_b)?
        }
        other => other?,
    };
    let names: Vec<String> = model_b.joints().iter().map(|j| j.name.clone()).collect();
    let reordered = states.reordered(&names, map).ok_or_else(|| {
        let mapped: Vec<String> = states.joints.iter().map(|n| map.to_b(n)).collect();
        // Two of A's joints mapped onto one name of B: say which, lists once.
        let collision = mapped.iter().enumerate().find_map(|(k, m)| {
            mapped[..k]
                .iter()
                .position(|e| e == m)
                .map(|first| (&states.joints[first], &states.joints[k], m))
        });
        DiffError::Usage(match collision {
            Some((x, y, m)) => format!(
                "{file}: --map makes A's joints '{x}' and '{y}' both '{m}'; B's chain joints are {names:?}"
            ),
            None => format!(
                "{file}: its chain's joints {names:?} are not A's joints mapped with --map, {mapped:?}"
            ),
        })
    })?;
    read_urdf(&model_b, &reordered)
}

/// What A is compared with: B's reading.
pub enum Against<'a> {
    /// A second description file, read by [`read_description_file`].
    File(&'a std::path::Path),
    /// MuJoCo's importer reading A's URDF, with these plant options.
    #[cfg(feature = "mujoco")]
    Mujoco(crate::engine::mujoco::MujocoOptions),
    /// rapier3d-urdf's importer reading A's URDF text.
    #[cfg(feature = "rapier3d-urdf")]
    Rapier3dUrdf,
}

/// How [`diff_file`] reads A and samples the states.
#[derive(Debug, Clone)]
pub struct DiffOptions {
    /// Tip link of A's chain (B's is its mapped name).
    pub tip: Option<String>,
    /// A's names and their names in B.
    pub map: NameMap,
    /// Sampled states for poses and terms, 1..=100000.
    pub states: usize,
    /// Seed of the sampled states.
    pub seed: u64,
    /// Tolerance (see [`compare`]), positive.
    pub tol: f64,
}

/// Largest [`DiffOptions::states`].
pub const MAX_STATES: usize = 100_000;

/// What [`diff_file`] read and found.
pub struct FileDiff {
    /// A's model.
    pub model: ArmModel,
    /// B's reading.
    pub b: Reading,
    /// The comparison.
    pub report: DiffReport,
}

/// `armcheck diff`: reads the URDF file `a` once (its checked reading gives
/// the model, the causes' edits and an engine's importer), reads B as
/// `against` says, and compares them ([`diff`]).
pub fn diff_file(
    a: &std::path::Path,
    against: &Against,
    options: &DiffOptions,
) -> Result<FileDiff, DiffError> {
    if !(options.tol > 0.0 && options.tol.is_finite()) {
        return Err(DiffError::Usage(format!(
            "tolerance {} is not a positive number",
            options.tol
        )));
    }
    if options.states == 0 || options.states > MAX_STATES {
        return Err(DiffError::Usage(format!(
            "states {} is not in 1..={MAX_STATES}",
            options.states
        )));
    }
    let load = LoadOptions {
        tip: options.tip.clone(),
        ..LoadOptions::default()
    };
    let file = a.display().to_string();
    let text = crate::model::read_bounded(a, &file)?;
    let urdf = UrdfDocument::parse(&text, &file)?.robot()?;
    let model = ArmModel::from_urdf(&urdf, &load)?;
    let states = States::sample(&model, options.states, options.seed);
    options.map.check(&model)?;
    let b = match against {
        Against::File(path) => read_description_file(path, &model, &load, &states, &options.map)?,
        #[cfg(feature = "mujoco")]
        Against::Mujoco(plant) => mujoco::read_mujoco(&urdf, &model, plant, &states)?,
        #[cfg(feature = "rapier3d-urdf")]
        Against::Rapier3dUrdf => rapier3d_urdf::read_rapier3d_urdf(&text, &model, &states)?,
    };
    let a = Described {
        urdf: &urdf,
        model: &model,
        options: &load,
    };
    let report = diff(&a, &b, &states, &options.map, options.tol)?;
    Ok(FileDiff { model, b, report })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-joint reading whose only state has M = [m], G = [0], b = [b].
    fn one_joint(m: f64, b: f64) -> Reading {
        Reading {
            source: String::new(),
            base: String::new(),
            bodies: Vec::new(),
            joints: Vec::new(),
            poses: Vec::new(),
            terms: vec![StateTerms {
                m: DMatrix::from_element(1, 1, m),
                g: DVector::zeros(1),
                b: DVector::from_element(1, b),
            }],
        }
    }

    #[test]
    fn a_zero_torque_is_judged_against_the_states_torques() {
        // b's rounding, 3e-17 N·m apart: 3e-17 / (1e-6 × 0.24) = 1.25e-10
        // (against the absolute floor alone it read 3e-5).
        let rel = compare_terms(&one_joint(0.24, 1e-17), &one_joint(0.24, -2e-17), &[0]);
        assert_eq!(rel.b.max_rel, 3e-17 / (NEIGHBOUR_FLOOR * 0.24));
        assert_eq!(rel.g.max_rel, 0.0);
        // A real b of 1e-3 N·m where A has none is 4e3 of the floor.
        let rel = compare_terms(&one_joint(0.24, 0.0), &one_joint(0.24, 1e-3), &[0]);
        assert!(rel.b.max_rel > 4e3, "{rel:?}");
        // M keeps its own scale: 1 % apart is 1e-2.
        let rel = compare_terms(&one_joint(1.0, 0.0), &one_joint(1.01, 0.0), &[0]);
        assert!((rel.m.max_rel - 1e-2).abs() < 1e-15, "{rel:?}");
    }
}
