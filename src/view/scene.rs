//! The arm as the page draws it: per link its solids (the collision
//! geometry, or the visual when there is none), its centre of mass and
//! mass, its equivalent-inertia box, its frame; per body its world pose
//! from the chain's forward kinematics, at rest and per frame of a motion.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{DVector, Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::Serialize;

use super::ViewError;
use super::mesh::{PageMesh, TRIANGLE_BUDGET, base64};
use crate::kinematics::body_poses;
use crate::lint::document::{self, Geometry, RawJoint, RawLink, Shape};
use crate::lint::geometry::{self, GeometryProblem, MeshCache, MeshPaths};
use crate::model::{ArmModel, Inertial, UrdfDocument};

/// A pose as `[x, y, z, qx, qy, qz, qw]` (m; unit quaternion).
pub type Pose = [f64; 7];

fn pose_of(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.coords;
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

/// A primitive or mesh of a link, in its body's frame.
#[derive(Debug, Clone, Serialize)]
pub struct Solid {
    /// `box`, `cylinder` (along its z), `sphere` or `mesh`.
    pub kind: &'static str,
    /// Pose in the body frame.
    pub pose: Pose,
    /// Box: edge lengths; cylinder: radius, radius, length; sphere: radius ×3; mesh: 1, 1, 1 (scale is applied).
    pub size: [f64; 3],
    /// Index into the page's meshes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh: Option<usize>,
}

/// The uniform box of a body's mass and principal moments, in its
/// principal axes: half-extents a, b, c with I₁ = m(b² + c²)/3, and so on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InertiaBox {
    /// Centre (the centre of mass), body frame (m).
    pub centre: [f64; 3],
    /// The principal axes' rotation in the body frame, `[qx, qy, qz, qw]`.
    pub rotation: [f64; 4],
    /// Half-extents along the principal axes (m); 0 where the moments
    /// break the triangle inequality.
    pub half: [f64; 3],
}

impl InertiaBox {
    /// The box of `inertial` (body frame); `None` for a massless body.
    pub fn of(inertial: &Inertial) -> Option<InertiaBox> {
        if inertial.mass <= 0.0 {
            return None;
        }
        let eig = inertial.inertia.symmetric_eigen();
        let mut axes = eig.eigenvectors;
        if axes.determinant() < 0.0 {
            axes.column_mut(2).neg_mut();
        }
        let e = eig.eigenvalues;
        let m = inertial.mass;
        let half = [0, 1, 2].map(|k| {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            (1.5 * (e[i] + e[j] - e[k]) / m).max(0.0).sqrt()
        });
        let r = UnitQuaternion::from_matrix(&axes).coords;
        Some(InertiaBox {
            centre: [inertial.com.x, inertial.com.y, inertial.com.z],
            rotation: [r.x, r.y, r.z, r.w],
            half,
        })
    }
}

/// One URDF link as drawn.
#[derive(Debug, Clone, Serialize)]
pub struct ViewLink {
    /// The link name.
    pub name: String,
    /// The chain body it is part of (index into the arm's bodies).
    pub body: usize,
    /// The link frame in the body frame.
    pub frame: Pose,
    /// Its solids, body frame.
    pub solids: Vec<Solid>,
    /// Declared mass (kg), 0 without `<inertial>`.
    pub mass: f64,
    /// Declared centre of mass, body frame (m).
    pub com: [f64; 3],
    /// Equivalent-inertia box of the declared inertial.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia: Option<InertiaBox>,
    /// Equivalent-inertia box of the geometry at the declared mass and
    /// uniform density (lint pages only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geometry_inertia: Option<InertiaBox>,
    /// True when a mesh could not be read and its solids are the
    /// bounding primitive (the declared equivalent-inertia box).
    pub bounding: bool,
}

/// A moving joint: its axis at the origin of the body it carries.
#[derive(Debug, Clone, Serialize)]
pub struct ViewJoint {
    /// The joint name.
    pub name: String,
    /// The body it carries.
    pub body: usize,
    /// Unit axis in that body's frame.
    pub axis: [f64; 3],
}

/// Body poses over time, for the time slider.
#[derive(Debug, Clone, Serialize)]
pub struct Motion {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// base64 float32: per sample, per body, a [`Pose`].
    pub poses: String,
    /// The box (lowest, highest corner; world, m) of the body origins and
    /// the tool point over the samples, which the initial camera frames (not in the page).
    #[serde(skip)]
    pub reach: ([f64; 3], [f64; 3]),
}

/// One arm in the page (a diff or a motion page has two).
#[derive(Debug, Clone, Serialize)]
pub struct ArmScene {
    /// What this arm is (the file, the reading, the plant).
    pub label: String,
    /// Body names, base first.
    pub bodies: Vec<String>,
    /// Every URDF link drawn.
    pub links: Vec<ViewLink>,
    /// The moving joints.
    pub joints: Vec<ViewJoint>,
    /// The tool point: body index and position in its frame.
    pub tool: (usize, [f64; 3]),
    /// World pose of each body at the page's configuration.
    pub poses: Vec<Pose>,
    /// Drawn as a translucent ghost.
    pub ghost: bool,
    /// Body poses over time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion: Option<Motion>,
}

/// A URDF's text, its name in messages, and the folder its relative meshes are in.
#[derive(Debug, Clone)]
pub struct UrdfText {
    /// The text.
    pub text: String,
    /// The file name (or what names the text).
    pub source: String,
    /// The folder of relative mesh paths.
    pub base: PathBuf,
}

impl UrdfText {
    /// The paper's arm as armcheck ships it (`urdf/spherical_arm.urdf`, no
    /// meshes): the pages of the reproduction when no URDF is given.
    pub fn paper_arm() -> UrdfText {
        UrdfText {
            text: crate::paper_arm::ARM_URDF.to_string(),
            source: crate::paper_arm::ARM_URDF_NAME.to_string(),
            base: PathBuf::new(),
        }
    }

    /// Reads the URDF file `path` (bounded, as every input).
    pub fn read(path: &Path) -> Result<UrdfText, ViewError> {
        let source = path.display().to_string();
        Ok(UrdfText {
            text: crate::model::read_bounded(path, &source)?,
            source,
            base: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        })
    }
}

/// Builds arms, sharing meshes read once, and collects warnings.
#[derive(Debug, Default)]
pub struct SceneBuilder {
    packages: Vec<PathBuf>,
    /// Meshes read so far.
    pub meshes: Vec<PageMesh>,
    /// What could not be drawn as written (also printed on stderr by the CLI).
    pub warnings: Vec<String>,
    read: HashMap<(PathBuf, [u64; 3]), Result<usize, GeometryProblem>>,
    measured: MeshCache,
}

impl SceneBuilder {
    /// A builder looking up `package://` meshes in `packages` (in order).
    pub fn new(packages: Vec<PathBuf>) -> Self {
        SceneBuilder {
            packages,
            ..SceneBuilder::default()
        }
    }

    /// The arm of `urdf` as `model` reads it, posed at `q`; with
    /// `derived`, each link also gets its geometry's equivalent-inertia box.
    pub fn arm(
        &mut self,
        urdf: &UrdfText,
        model: &ArmModel,
        q: &DVector<f64>,
        derived: bool,
    ) -> Result<ArmScene, ViewError> {
        model.check_len("q", q.len())?;
        let source = urdf.source.as_str();
        let doc = UrdfDocument::parse(&urdf.text, source)?;
        let robot = document::read(doc.xml(), doc.text());
        let paths = MeshPaths {
            base: urdf.base.clone(),
            packages: self.packages.clone(),
        };
        let offsets = link_offsets(&robot.links, &robot.joints, model);
        let mut links = Vec::new();
        for link in &robot.links {
            let Some((body, offset)) = offsets.get(link.name.as_str()) else {
                continue;
            };
            links.push(self.link(link, *body, offset, &paths, derived, source));
        }
        let joints = model
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| ViewJoint {
                name: j.name.clone(),
                body: i + 1,
                axis: [j.axis.x, j.axis.y, j.axis.z],
            })
            .collect();
        let t = model.tool().translation.vector;
        Ok(ArmScene {
            label: source.to_string(),
            bodies: model.bodies().iter().map(|b| b.name.clone()).collect(),
            links,
            joints,
            tool: (model.dof(), [t.x, t.y, t.z]),
            poses: poses_at(model, q, "q")?,
            ghost: false,
            motion: None,
        })
    }

    fn link(
        &mut self,
        link: &RawLink,
        body: usize,
        offset: &Isometry3<f64>,
        paths: &MeshPaths,
        derived: bool,
        source: &str,
    ) -> ViewLink {
        let declared = declared_inertial(link).transformed(offset);
        let elements = if link.collisions.is_empty() {
            &link.visuals
        } else {
            &link.collisions
        };
        let mut solids = Vec::new();
        let mut bounding = false;
        for g in elements {
            match self.solid(g, offset, paths) {
                Ok(s) => solids.push(s),
                Err(why) => {
                    self.warnings.push(format!(
                        "{source}: link '{}': {why}; drawn as its bounding primitive",
                        link.name
                    ));
                    bounding = true;
                }
            }
        }
        if bounding {
            solids = bounding_primitive(&declared);
        }
        let geometry_inertia = if derived && declared.mass > 0.0 {
            let measured = geometry::measure(elements, paths, &mut self.measured);
            measured.props.and_then(|p| {
                InertiaBox::of(
                    &Inertial {
                        mass: declared.mass,
                        com: p.unit.com,
                        inertia: p.inertia_at(declared.mass),
                    }
                    .transformed(offset),
                )
            })
        } else {
            None
        };
        ViewLink {
            name: link.name.clone(),
            body,
            frame: pose_of(offset),
            solids,
            mass: declared.mass,
            com: [declared.com.x, declared.com.y, declared.com.z],
            inertia: InertiaBox::of(&declared),
            geometry_inertia,
            bounding,
        }
    }

    /// One geometry element as a solid in the body frame, or why it cannot be drawn.
    fn solid(
        &mut self,
        g: &Geometry,
        offset: &Isometry3<f64>,
        paths: &MeshPaths,
    ) -> Result<Solid, String> {
        let pose = pose_of(&(offset * g.origin));
        let (kind, size, mesh) = match &g.shape {
            Shape::Box(s) => ("box", *s, None),
            Shape::Cylinder { radius, length } => ("cylinder", [*radius, *radius, *length], None),
            Shape::Sphere(r) => ("sphere", [*r; 3], None),
            Shape::Mesh { filename, scale } => {
                let file = geometry::locate(filename, paths).map_err(|e| describe(&e))?;
                let key = (file.clone(), scale.map(f64::to_bits));
                let meshes = &mut self.meshes;
                let id = self
                    .read
                    .entry(key)
                    .or_insert_with(|| {
                        let read = geometry::read_scaled(&file, scale)?;
                        let points: Vec<[f64; 3]> =
                            read.points.iter().map(|p| [p.x, p.y, p.z]).collect();
                        meshes.push(PageMesh::new(
                            file.display().to_string(),
                            &points,
                            &read.triangles,
                            TRIANGLE_BUDGET,
                        ));
                        Ok(meshes.len() - 1)
                    })
                    .clone()
                    .map_err(|e| describe(&e))?;
                ("mesh", [1.0; 3], Some(id))
            }
            Shape::Other(tag) => return Err(format!("<{tag}> is not a shape the page draws")),
        };
        if size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(format!("{kind} size {size:?} is not positive"));
        }
        Ok(Solid {
            kind,
            pose,
            size,
            mesh,
        })
    }
}

/// What a geometry problem says, for a warning.
fn describe(e: &GeometryProblem) -> String {
    match e {
        GeometryProblem::MissingMesh { filename, reason }
        | GeometryProblem::RefusedMesh { filename, reason } => {
            format!("mesh '{filename}': {reason}")
        }
        GeometryProblem::UnreadableMesh { file, reason } => {
            format!("mesh {}: {reason}", file.display())
        }
        GeometryProblem::Invalid { reason } => reason.clone(),
    }
}

/// The solid drawn for a link whose mesh cannot be read: its declared
/// equivalent-inertia box, or a 2 cm sphere at its centre of mass when it is massless or flat.
fn bounding_primitive(declared: &Inertial) -> Vec<Solid> {
    match InertiaBox::of(declared) {
        Some(b) if b.half.iter().all(|h| *h > 0.0) => {
            let [x, y, z] = b.centre;
            let [qx, qy, qz, qw] = b.rotation;
            vec![Solid {
                kind: "box",
                pose: [x, y, z, qx, qy, qz, qw],
                size: b.half.map(|h| 2.0 * h),
                mesh: None,
            }]
        }
        _ => {
            let c = declared.com;
            vec![Solid {
                kind: "sphere",
                pose: [c.x, c.y, c.z, 0.0, 0.0, 0.0, 1.0],
                size: [0.02; 3],
                mesh: None,
            }]
        }
    }
}

/// A link's `<inertial>` in its link frame (zero without one).
fn declared_inertial(link: &RawLink) -> Inertial {
    let Some(raw) = &link.inertial else {
        return Inertial::zero();
    };
    let r = raw.rotation().to_rotation_matrix();
    let inertia = raw.inertia.unwrap_or_else(Matrix3::zeros);
    Inertial {
        mass: raw.mass.unwrap_or(0.0),
        com: raw.com,
        inertia: r.matrix() * inertia * r.matrix().transpose(),
    }
}

/// Each link that hangs from a chain body, with that body's index and the
/// link frame in the body frame: through fixed joints, and through moving
/// joints off the chain at their lock position (0 unless locked).
fn link_offsets(
    links: &[RawLink],
    joints: &[RawJoint],
    model: &ArmModel,
) -> HashMap<String, (usize, Isometry3<f64>)> {
    let mut found: HashMap<String, (usize, Isometry3<f64>)> = HashMap::new();
    for (i, b) in model.bodies().iter().enumerate() {
        found.insert(b.name.clone(), (i, Isometry3::identity()));
    }
    let parent: HashMap<&str, &RawJoint> = joints.iter().map(|j| (j.child.as_str(), j)).collect();
    for link in links {
        // Walk up to a known link; at most one step per joint (no cycles).
        let mut chain = Vec::new();
        let mut at = link.name.as_str();
        while !found.contains_key(at) && chain.len() <= joints.len() {
            let Some(j) = parent.get(at) else { break };
            chain.push((at, *j));
            at = j.parent.as_str();
        }
        let Some(&(body, mut pose)) = found.get(at) else {
            continue;
        };
        for (name, j) in chain.iter().rev() {
            pose *= j.origin * joint_motion(j, model);
            found.insert((*name).to_string(), (body, pose));
        }
    }
    found
}

/// A joint off the chain at its lock position (or 0).
fn joint_motion(j: &RawJoint, model: &ArmModel) -> Isometry3<f64> {
    let q = model
        .locks()
        .iter()
        .find(|(n, _)| *n == j.name)
        .map_or(0.0, |(_, v)| *v);
    let axis = Vector3::from(j.axis);
    match (j.kind.as_str(), Unit::try_new(axis, 1e-12)) {
        ("prismatic", Some(a)) => Isometry3::from_parts(
            Translation3::from(a.into_inner() * q),
            UnitQuaternion::identity(),
        ),
        ("revolute" | "continuous", Some(a)) => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&a, q),
        ),
        _ => Isometry3::identity(),
    }
}

/// World body poses at `q` (`what` names q in the error).
pub fn poses_at(model: &ArmModel, q: &DVector<f64>, what: &str) -> Result<Vec<Pose>, ViewError> {
    let mut poses = vec![Isometry3::identity(); model.dof() + 1];
    body_poses(model, q, &mut poses);
    let out: Vec<Pose> = poses.iter().map(pose_of).collect();
    for (i, p) in out.iter().enumerate() {
        if let Some(v) = p.iter().find(|v| !v.is_finite()) {
            return Err(ViewError::NotFinite {
                what: format!("{what}: pose of body {}", model.bodies()[i].name),
                value: *v,
            });
        }
    }
    Ok(out)
}

/// The motion of `q(t)` samples: body poses from FK at every `stride`-th
/// sample (so that at most `frames` remain). Every time and position is
/// checked finite.
pub fn motion(
    model: &ArmModel,
    t: &[f64],
    q: &[DVector<f64>],
    frames: usize,
) -> Result<Motion, ViewError> {
    let stride = q.len().div_ceil(frames.max(1)).max(1);
    let mut times = Vec::new();
    let mut bytes = Vec::new();
    let mut reach = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (k, (ti, qi)) in t.iter().zip(q).enumerate().step_by(stride) {
        if !ti.is_finite() {
            return Err(ViewError::NotFinite {
                what: format!("time of sample {k}"),
                value: *ti,
            });
        }
        if let Some(v) = qi.iter().find(|v| !v.is_finite()) {
            return Err(ViewError::NotFinite {
                what: format!("q at t = {ti} s"),
                value: *v,
            });
        }
        times.push(*ti);
        let tool = crate::kinematics::tool_pose(model, qi).translation.vector;
        let mut add = |p: [f64; 3]| {
            for (k, v) in p.iter().enumerate() {
                reach.0[k] = reach.0[k].min(*v);
                reach.1[k] = reach.1[k].max(*v);
            }
        };
        add([tool.x, tool.y, tool.z]);
        for p in poses_at(model, qi, &format!("q at t = {ti} s"))? {
            add([p[0], p[1], p[2]]);
            for c in p {
                bytes.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
    }
    Ok(Motion {
        t: times,
        poses: base64(&bytes),
        reach,
    })
}

/// An arm as another reader built it (a diff's B: an MJCF, an engine's
/// importer): per body its COM and equivalent-inertia box, no solids, at q = 0.
pub fn reading_scene(reading: &crate::diff::Reading) -> Result<ArmScene, ViewError> {
    let mut links = Vec::new();
    let mut poses = Vec::new();
    for (k, b) in reading.bodies.iter().enumerate() {
        let pose = pose_of(&b.pose);
        let numbers = pose
            .iter()
            .chain(b.com.coords.iter())
            .chain(b.inertia.iter())
            .chain(std::iter::once(&b.mass));
        for v in numbers {
            super::finite(|| format!("{}: body {}", reading.source, b.name), *v)?;
        }
        let inverse = b.pose.inverse();
        let inertial = Inertial {
            mass: b.mass,
            com: b.com.coords,
            inertia: b.inertia,
        }
        .transformed(&inverse);
        links.push(ViewLink {
            name: b.name.clone(),
            body: k,
            frame: pose_of(&Isometry3::identity()),
            solids: Vec::new(),
            mass: b.mass,
            com: [inertial.com.x, inertial.com.y, inertial.com.z],
            inertia: InertiaBox::of(&inertial),
            geometry_inertia: None,
            bounding: false,
        });
        poses.push(pose);
    }
    Ok(ArmScene {
        label: reading.source.clone(),
        bodies: reading.bodies.iter().map(|b| b.name.clone()).collect(),
        links,
        joints: Vec::new(),
        tool: (0, [0.0; 3]),
        poses,
        ghost: true,
        motion: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inertia_box_of_a_uniform_box_is_that_box() {
        // A 0.2 × 0.4 × 0.6 m box of 3 kg turned about (1, 2, 3): I = m/12 (b² + c²), …
        let (m, size) = (3.0, [0.2, 0.4, 0.6]);
        let local = Matrix3::from_diagonal(&Vector3::new(
            m / 12.0 * (size[1] * size[1] + size[2] * size[2]),
            m / 12.0 * (size[0] * size[0] + size[2] * size[2]),
            m / 12.0 * (size[0] * size[0] + size[1] * size[1]),
        ));
        let turn =
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)), 0.7);
        let r = turn.to_rotation_matrix();
        let inertial = Inertial {
            mass: m,
            com: Vector3::new(0.1, -0.2, 0.3),
            inertia: r.matrix() * local * r.matrix().transpose(),
        };
        let b = InertiaBox::of(&inertial).unwrap();
        let mut half = b.half;
        half.sort_by(f64::total_cmp);
        // Eigen-decomposition of a 3×3 to ~1e-15 relative; 1e-12 m leaves room.
        for (h, want) in half.iter().zip([0.1, 0.2, 0.3]) {
            assert!((h - want).abs() < 1e-12, "{half:?}");
        }
        assert_eq!(b.centre, [0.1, -0.2, 0.3]);
        // The box's axes are the body's: its longest half-extent lies along the turned z.
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            b.rotation[3],
            b.rotation[0],
            b.rotation[1],
            b.rotation[2],
        ));
        let k = (0..3)
            .max_by(|i, j| b.half[*i].total_cmp(&b.half[*j]))
            .unwrap();
        let axis = q * Vector3::ith(k, 1.0);
        assert!((axis.dot(&(turn * Vector3::z())).abs() - 1.0).abs() < 1e-12);
        assert_eq!(InertiaBox::of(&Inertial::zero()), None);
    }

    #[test]
    fn a_motion_with_a_nan_is_refused() {
        let arm =
            ArmModel::from_urdf_str(crate::paper::ARM_URDF, "arm", &Default::default()).unwrap();
        let t = [0.0, 0.1];
        let q = [
            DVector::zeros(3),
            DVector::from_vec(vec![0.0, f64::NAN, 0.0]),
        ];
        match motion(&arm, &t, &q, 10) {
            Err(ViewError::NotFinite { what, value }) => {
                assert!(what.contains("t = 0.1 s") && value.is_nan(), "{what}");
            }
            other => panic!("{other:?}"),
        }
        assert!(motion(&arm, &t, &q[..1], 10).is_ok());
    }
}
