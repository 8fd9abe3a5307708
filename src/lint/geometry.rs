//! Mass properties of a link's geometry at unit density, through parry3d:
//! boxes, cylinders (along their z), spheres and triangle meshes (STL, OBJ,
//! COLLADA read by `mesh-loader`; a mesh that is not closed is replaced by its
//! convex hull). Several shapes on one link are combined at a common density.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};
use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::math::Vector as PVector;

use super::document::{Geometry, Shape};
use crate::model::Inertial;

/// Largest mesh file read (bytes); larger ones are skipped with a note.
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// Where `package://` and relative mesh paths are looked up.
#[derive(Debug, Clone, Default)]
pub struct MeshPaths {
    /// The URDF's folder (relative paths).
    pub base: PathBuf,
    /// Folders that hold package folders, or package folders themselves, in search order.
    pub packages: Vec<PathBuf>,
}

impl MeshPaths {
    /// The file a mesh `filename` names, or why it cannot be found.
    pub fn resolve(&self, filename: &str) -> Result<PathBuf, String> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
            for dir in &self.packages {
                let holder = dir.join(package).join(inner);
                if holder.is_file() {
                    return Ok(holder);
                }
                if dir.file_name().is_some_and(|n| n == package) && dir.join(inner).is_file() {
                    return Ok(dir.join(inner));
                }
            }
            return Err(if self.packages.is_empty() {
                format!(
                    "package '{package}' is not found: no --package-path given and ROS_PACKAGE_PATH is unset"
                )
            } else {
                format!(
                    "package '{package}' holds no '{inner}' in {}",
                    self.packages
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            });
        }
        let path = match filename.strip_prefix("file://") {
            Some(p) => PathBuf::from(p),
            None => self.base.join(filename),
        };
        if path.is_file() {
            Ok(path)
        } else {
            Err(format!("no file {}", path.display()))
        }
    }
}

/// What a mesh contributed, beyond its mass properties.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshRemark {
    /// The mesh is not closed (or not consistently oriented): its convex hull was used.
    ConvexHull {
        /// The mesh file.
        file: PathBuf,
    },
}

/// Why one geometry element gave no mass properties.
#[derive(Debug, Clone, PartialEq)]
pub enum GeometryProblem {
    /// The mesh file is not there.
    MissingMesh {
        /// The `filename` attribute.
        filename: String,
        /// Why it was not found.
        reason: String,
    },
    /// The mesh file is there but could not be read, or encloses no volume.
    UnreadableMesh {
        /// The file.
        file: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A size that no solid has (zero, negative), or a shape lint does not know.
    Invalid {
        /// What is wrong.
        reason: String,
    },
}

/// The combined geometry of one link, in the link frame.
#[derive(Debug, Clone)]
pub struct GeometryProps {
    /// At density 1 kg/m³: `mass` is the volume (m³), `com` the centroid (m),
    /// `inertia` the inertia per unit density about the centroid (m⁵).
    pub unit: Inertial,
    /// Corner of the axis-aligned bounding box with the smallest coordinates (m).
    pub min: Vector3<f64>,
    /// Corner with the largest coordinates (m).
    pub max: Vector3<f64>,
    /// True when at least one shape is a mesh.
    pub has_mesh: bool,
}

impl GeometryProps {
    /// Distance from a point to the bounding box (0 inside).
    pub fn distance_outside(&self, p: &Vector3<f64>) -> f64 {
        let below = self.min - p;
        let above = p - self.max;
        below.zip_map(&above, |a, b| a.max(b).max(0.0)).norm()
    }

    /// Inertia of the geometry at uniform density and total `mass`, about its centroid, link axes.
    pub fn inertia_at(&self, mass: f64) -> Matrix3<f64> {
        self.unit.inertia * (mass / self.unit.mass)
    }
}

fn to_inertial(mp: &MassProperties) -> Inertial {
    let c = mp.local_com;
    Inertial {
        mass: mp.mass(),
        com: Vector3::new(c.x, c.y, c.z),
        inertia: Matrix3::from_column_slice(&mp.reconstruct_inertia_matrix().to_cols_array()),
    }
}

/// Mass properties and bounding box of one shape in the link frame.
struct Part {
    unit: Inertial,
    min: Vector3<f64>,
    max: Vector3<f64>,
}

impl Part {
    /// A primitive whose local mass properties are `local`, local box `half`, at `pose`.
    fn primitive(local: Inertial, half: Vector3<f64>, pose: &Isometry3<f64>) -> Part {
        let mut min = Vector3::repeat(f64::INFINITY);
        let mut max = Vector3::repeat(f64::NEG_INFINITY);
        for corner in 0..8 {
            let sign = |bit: u32| if corner & (1 << bit) == 0 { -1.0 } else { 1.0 };
            let p = pose * Point3::new(sign(0) * half.x, sign(1) * half.y, sign(2) * half.z);
            min = min.inf(&p.coords);
            max = max.sup(&p.coords);
        }
        Part {
            unit: local.transformed(pose),
            min,
            max,
        }
    }
}

fn positive(what: &str, v: f64) -> Result<f64, GeometryProblem> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(GeometryProblem::Invalid {
            reason: format!("{what} {v} is not positive"),
        })
    }
}

fn part(
    geometry: &Geometry,
    paths: &MeshPaths,
    remarks: &mut Vec<MeshRemark>,
) -> Result<Part, GeometryProblem> {
    let pose = &geometry.origin;
    match &geometry.shape {
        Shape::Box(size) => {
            let half = Vector3::new(
                positive("box size x", size[0])?,
                positive("box size y", size[1])?,
                positive("box size z", size[2])?,
            ) / 2.0;
            let mp = MassProperties::from_cuboid(1.0, PVector::new(half.x, half.y, half.z));
            Ok(Part::primitive(to_inertial(&mp), half, pose))
        }
        Shape::Cylinder { radius, length } => {
            let r = positive("cylinder radius", *radius)?;
            let h = positive("cylinder length", *length)? / 2.0;
            // parry's cylinder runs along y; URDF's along z: turn y onto z.
            let y_to_z = Isometry3::from_parts(
                nalgebra::Translation3::identity(),
                UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
            );
            let local = to_inertial(&MassProperties::from_cylinder(1.0, h, r)).transformed(&y_to_z);
            Ok(Part::primitive(local, Vector3::new(r, r, h), pose))
        }
        Shape::Sphere(radius) => {
            let r = positive("sphere radius", *radius)?;
            let local = to_inertial(&MassProperties::from_ball(1.0, r));
            Ok(Part::primitive(local, Vector3::repeat(r), pose))
        }
        Shape::Mesh { filename, scale } => {
            let file = paths
                .resolve(filename)
                .map_err(|reason| GeometryProblem::MissingMesh {
                    filename: filename.clone(),
                    reason,
                })?;
            mesh_part(&file, scale, pose, remarks)
        }
        Shape::Other(tag) => Err(GeometryProblem::Invalid {
            reason: format!("<{tag}> is not a shape lint can measure"),
        }),
    }
}

fn mesh_part(
    file: &Path,
    scale: &[f64; 3],
    pose: &Isometry3<f64>,
    remarks: &mut Vec<MeshRemark>,
) -> Result<Part, GeometryProblem> {
    let unreadable = |reason: String| GeometryProblem::UnreadableMesh {
        file: file.to_path_buf(),
        reason,
    };
    let size = std::fs::metadata(file)
        .map_err(|e| unreadable(e.to_string()))?
        .len();
    if size > MAX_MESH_BYTES {
        return Err(unreadable(format!(
            "{size} bytes, more than the {MAX_MESH_BYTES} lint reads"
        )));
    }
    if scale.contains(&0.0) {
        return Err(GeometryProblem::Invalid {
            reason: format!("mesh scale {scale:?} has a zero factor"),
        });
    }
    let scene = mesh_loader::Loader::default()
        .merge_meshes(true)
        .load(file)
        .map_err(|e| unreadable(e.to_string()))?;
    let (vertices, triangles) = weld(&scene.meshes);
    let points: Vec<PVector> = vertices
        .iter()
        .map(|v| {
            let p = pose
                * Point3::new(
                    f64::from(v[0]) * scale[0],
                    f64::from(v[1]) * scale[1],
                    f64::from(v[2]) * scale[2],
                );
            PVector::new(p.x, p.y, p.z)
        })
        .collect();
    let (points, triangles) = if is_closed(&triangles) {
        (points, triangles)
    } else {
        remarks.push(MeshRemark::ConvexHull {
            file: file.to_path_buf(),
        });
        parry3d_f64::transformation::try_convex_hull(&points)
            .map_err(|e| unreadable(format!("no convex hull: {e:?}")))?
    };
    let unit = trimesh_unit(&points, &triangles);
    if !(unit.mass > 0.0 && unit.mass.is_finite()) {
        return Err(unreadable("the mesh encloses no volume".to_string()));
    }
    let mut min = Vector3::repeat(f64::INFINITY);
    let mut max = Vector3::repeat(f64::NEG_INFINITY);
    for p in &points {
        let p = Vector3::new(p.x, p.y, p.z);
        min = min.inf(&p);
        max = max.sup(&p);
    }
    Ok(Part { unit, min, max })
}

/// Volume, centroid and unit-density inertia of a closed triangle mesh, from
/// parry's tetrahedron sums. (parry3d-f64 0.31.1's `MassProperties::from_trimesh`
/// stores the tensor as principal moments and axes, and its
/// `reconstruct_inertia_matrix` then permutes a diagonal tensor's moments; the
/// raw sum below is what that function diagonalises.)
fn trimesh_unit(points: &[PVector], triangles: &[[u32; 3]]) -> Inertial {
    use parry3d_f64::mass_properties::details::{
        tetrahedron_unit_inertia_tensor_wrt_point, trimesh_signed_volume_and_center_of_mass,
    };
    let (volume, com) = trimesh_signed_volume_and_center_of_mass(points, triangles);
    let mut sum = Matrix3::zeros();
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let v = parry3d_f64::shape::Tetrahedron::new(com, a, b, c).signed_volume();
        let unit = tetrahedron_unit_inertia_tensor_wrt_point(com, com, a, b, c);
        sum += Matrix3::from_column_slice(&unit.to_cols_array()) * v;
    }
    let sign = volume.signum();
    Inertial {
        mass: volume.abs(),
        com: Vector3::new(com.x, com.y, com.z),
        inertia: sum * sign,
    }
}

/// Vertices shared by position (exact f32 bits, -0 = +0) and the non-degenerate triangles.
fn weld(meshes: &[mesh_loader::Mesh]) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for mesh in meshes {
        let mut ids = Vec::with_capacity(mesh.vertices.len());
        for v in &mesh.vertices {
            let key = v.map(|c| (c + 0.0).to_bits());
            let next = u32::try_from(vertices.len()).unwrap_or(u32::MAX);
            ids.push(*index.entry(key).or_insert_with(|| {
                vertices.push(*v);
                next
            }));
        }
        for face in &mesh.faces {
            let Some(t) = face
                .iter()
                .map(|&i| ids.get(i as usize).copied())
                .collect::<Option<Vec<u32>>>()
            else {
                continue;
            };
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                triangles.push([t[0], t[1], t[2]]);
            }
        }
    }
    (vertices, triangles)
}

/// Closed and consistently oriented: every directed edge once, and its reverse once.
fn is_closed(triangles: &[[u32; 3]]) -> bool {
    if triangles.is_empty() {
        return false;
    }
    let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 3);
    for t in triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    edges
        .iter()
        .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
}

/// The link's measured geometry, what each mesh needed, and the elements that gave nothing.
pub struct Measured {
    /// The combined geometry; `None` when any element failed or there is none.
    pub props: Option<GeometryProps>,
    /// Convex hulls used.
    pub remarks: Vec<MeshRemark>,
    /// Elements that could not be measured.
    pub problems: Vec<GeometryProblem>,
}

/// Measures a set of geometry elements (a link's collisions, or its visuals).
pub(crate) fn measure(geometries: &[Geometry], paths: &MeshPaths) -> Measured {
    let mut remarks = Vec::new();
    let mut problems = Vec::new();
    let mut total: Option<Part> = None;
    let mut has_mesh = false;
    for g in geometries {
        has_mesh |= matches!(g.shape, Shape::Mesh { .. });
        match part(g, paths, &mut remarks) {
            Ok(p) => {
                total = Some(match total {
                    None => p,
                    Some(t) => Part {
                        unit: t.unit.combined(&p.unit),
                        min: t.min.inf(&p.min),
                        max: t.max.sup(&p.max),
                    },
                });
            }
            Err(e) => problems.push(e),
        }
    }
    let props = total
        .filter(|_| problems.is_empty())
        .map(|t| GeometryProps {
            unit: t.unit,
            min: t.min,
            max: t.max,
            has_mesh,
        });
    Measured {
        props,
        remarks,
        problems,
    }
}
