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
use crate::input::{ReadError, read_bytes};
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
                if holder.exists() {
                    return Ok(holder);
                }
                if dir.file_name().is_some_and(|n| n == package) && dir.join(inner).exists() {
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
        // Whatever is there is read (and a directory, FIFO or device named as
        // such by the reader); only a path with nothing behind it is missing.
        if path.exists() {
            Ok(path)
        } else {
            Err(format!("no file {}", path.display()))
        }
    }
}

/// Why a mesh `filename` is refused before it is looked up: a `package://`
/// path whose `..` climbs out of its package.
fn outside_package(filename: &str) -> Option<String> {
    let rest = filename.strip_prefix("package://")?;
    let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
    let mut depth = 0usize;
    for part in inner.split('/') {
        match part {
            "" | "." => {}
            ".." if depth == 0 => {
                return Some(format!(
                    "'..' climbs out of package '{package}'; only files inside the package are read"
                ));
            }
            ".." => depth -= 1,
            _ => depth += 1,
        }
    }
    None
}

/// What a mesh contributed, beyond its mass properties.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshRemark {
    /// The mesh is not closed (or not consistently oriented): its convex hull was used.
    ConvexHull {
        /// The mesh file.
        file: PathBuf,
    },
    /// The mesh is named by an absolute path: the URDF reads it from this machine only.
    AbsolutePath {
        /// The `filename` attribute.
        filename: String,
    },
    /// An open mesh above [`HULL_VERTEX_BUDGET`] vertices: its hull was taken over a sample.
    Sampled {
        /// The mesh file.
        file: PathBuf,
        /// Its triangles.
        triangles: usize,
        /// Its distinct vertices.
        vertices: usize,
        /// The vertices the hull was taken over (every k-th).
        used: usize,
        /// Estimated relative error of the hull's volume (see [`HULL_VERTEX_BUDGET`]).
        volume_error: f64,
    },
    /// A material file the OBJ names could not be read (the mesh was read without it).
    MaterialSkipped {
        /// The mesh file.
        file: PathBuf,
        /// The material file and why.
        reason: String,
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
    /// The mesh path is refused without being read (it leaves its package).
    RefusedMesh {
        /// The `filename` attribute.
        filename: String,
        /// Why.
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
    cache: &mut MeshCache,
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
            // (A `file://` URI says on purpose that the file is on this machine.)
            if Path::new(filename).is_absolute() {
                remarks.push(MeshRemark::AbsolutePath {
                    filename: filename.clone(),
                });
            }
            let local = cache.get(&locate(filename, paths)?, scale)?;
            Ok(mesh_part(&local, pose, remarks))
        }
        Shape::Other(tag) => Err(GeometryProblem::Invalid {
            reason: format!("<{tag}> is not a shape lint can measure"),
        }),
    }
}

/// The file a mesh `filename` names: refused when it climbs out of its
/// package, missing when nothing is there.
pub(crate) fn locate(filename: &str, paths: &MeshPaths) -> Result<PathBuf, GeometryProblem> {
    if let Some(reason) = outside_package(filename) {
        return Err(GeometryProblem::RefusedMesh {
            filename: filename.to_string(),
            reason,
        });
    }
    paths
        .resolve(filename)
        .map_err(|reason| GeometryProblem::MissingMesh {
            filename: filename.to_string(),
            reason,
        })
}

/// Largest material (`.mtl`) file an OBJ may name (bytes).
pub const MAX_MATERIAL_BYTES: u64 = 16 << 20;

/// What a [`ReadError`] says, without the path (the finding names the file).
fn read_reason(e: &ReadError) -> String {
    match e {
        ReadError::Io { source, .. } => source.to_string(),
        ReadError::NotAFile { kind, .. } => format!("it is {kind}, not a regular file"),
        ReadError::TooLarge { size, limit, .. } => {
            format!("{size} bytes, more than the {limit} lint reads")
        }
        ReadError::NotText { at, .. } => format!("not UTF-8 text (byte {at})"),
    }
}

/// The text of a panic's payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_string())
}

/// Reads a mesh file through [`crate::input`] and parses it by its extension
/// (or, without one, by its first bytes). COLLADA is checked first
/// ([`super::collada::check`]); a panic in the reader is caught and reported.
/// Material files an OBJ names go through the same reader; those that
/// cannot be read are listed in `skipped`.
fn load(file: &Path, skipped: &mut Vec<String>) -> Result<mesh_loader::Scene, String> {
    let bytes = read_bytes(file, MAX_MESH_BYTES).map_err(|e| read_reason(&e))?;
    let ext = file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let head = &bytes[..bytes.len().min(1024)];
    let has = |needle: &[u8]| head.windows(needle.len()).any(|w| w == needle);
    let kind = match ext.as_deref() {
        Some(k @ ("stl" | "obj" | "dae")) => k,
        _ if head.trim_ascii_start().starts_with(b"solid") => "stl",
        _ if has(b"<COLLADA") => "dae",
        _ => {
            return Err(
                "not an STL, OBJ or COLLADA file (neither its extension nor its first bytes say so)"
                    .to_string(),
            );
        }
    };
    if kind == "dae" {
        super::collada::check(&bytes).map_err(|e| format!("COLLADA: {e}"))?;
    }
    let loader = mesh_loader::Loader::default().merge_meshes(true);
    let read_material = |path: &Path| {
        read_bytes(path, MAX_MATERIAL_BYTES).map_err(|e| {
            skipped.push(format!("{}: {}", path.display(), read_reason(&e)));
            std::io::Error::other(read_reason(&e))
        })
    };
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match kind {
        "stl" => loader.load_stl_from_slice(&bytes, file),
        "obj" => loader.load_obj_from_slice_with_reader(&bytes, file, read_material),
        _ => loader.load_collada_from_slice(&bytes, file),
    }));
    match parsed {
        Ok(scene) => scene.map_err(|e| e.to_string()),
        Err(payload) => Err(format!(
            "the mesh reader (mesh-loader) failed on it: {}",
            panic_text(payload.as_ref())
        )),
    }
}

/// Checks a mesh scale: every factor finite and non-zero.
fn check_scale(scale: &[f64; 3]) -> Result<(), GeometryProblem> {
    if scale.iter().all(|s| s.is_finite() && *s != 0.0) {
        Ok(())
    } else {
        Err(GeometryProblem::Invalid {
            reason: format!(
                "mesh scale {} {} {} has a zero or non-finite factor",
                scale[0], scale[1], scale[2]
            ),
        })
    }
}

/// Largest number of vertices whose convex hull is computed in full; an open
/// mesh with more has its hull taken over an evenly strided sample of them.
/// (Closed meshes are measured exactly at any size: that sum is linear.)
pub const HULL_VERTEX_BUDGET: usize = 20_000;

/// A convex hull: its vertices and triangles.
type Hull = (Vec<PVector>, Vec<[u32; 3]>);

/// The convex hull of `points`, from a strided sample of at most
/// [`HULL_VERTEX_BUDGET`] points when there are more (then also the remark
/// saying so, with the volume it misses estimated by [`missed_fraction`]).
fn convex_hull(
    file: &Path,
    points: &[PVector],
    triangles: usize,
) -> Result<(Hull, Option<MeshRemark>), String> {
    let hull = |p: &[PVector]| {
        parry3d_f64::transformation::try_convex_hull(p).map_err(|e| match e {
            parry3d_f64::transformation::ConvexHullError::IncompleteInput => {
                "it is not closed and has fewer than 3 distinct vertices".to_string()
            }
            _ => "it is not closed and has no convex hull (its vertices are flat or degenerate)"
                .to_string(),
        })
    };
    if points.len() <= HULL_VERTEX_BUDGET {
        return Ok((hull(points)?, None));
    }
    let stride = points.len().div_ceil(HULL_VERTEX_BUDGET);
    let sample: Vec<PVector> = points.iter().step_by(stride).copied().collect();
    let full = hull(&sample)?;
    let error = missed_fraction(&full, points, stride);
    Ok((
        full,
        Some(MeshRemark::Sampled {
            file: file.to_path_buf(),
            triangles,
            vertices: points.len(),
            used: sample.len(),
            volume_error: error,
        }),
    ))
}

/// Estimated fraction of the true hull's volume that the hull of a sample
/// misses: about 1,000 of the vertices left out of the sample are tested
/// against the hull's faces; their mean distance outside it, times the
/// hull's area, is the volume outside (taking the vertices as spread over
/// the surface by area). An estimate, not a bound.
fn missed_fraction(hull: &Hull, points: &[PVector], stride: usize) -> f64 {
    let (p, t) = hull;
    let unit = trimesh_unit(p, t);
    let centre = PVector::new(unit.com.x, unit.com.y, unit.com.z);
    let mut area = 0.0;
    let planes: Vec<(PVector, f64)> = t
        .iter()
        .filter_map(|f| {
            let [a, b, c] = f.map(|i| p[i as usize]);
            let n = (b - a).cross(c - a);
            let len = n.length();
            area += len / 2.0;
            let mut n = n / len;
            if n.dot(a - centre) < 0.0 {
                n = -n;
            }
            (len > 0.0).then_some((n, n.dot(a)))
        })
        .collect();
    let step = (points.len() / 1000).max(1);
    let tested: Vec<f64> = points
        .iter()
        .enumerate()
        .skip(stride / 2)
        .step_by(step)
        .filter(|(k, _)| !k.is_multiple_of(stride))
        .map(|(_, q)| {
            planes
                .iter()
                .map(|(n, d)| n.dot(*q) - d)
                .fold(0.0, f64::max)
        })
        .collect();
    if tested.is_empty() || unit.mass <= 0.0 {
        return 0.0;
    }
    let mean = tested.iter().sum::<f64>() / tested.len() as f64;
    let outside = mean * area;
    outside / (unit.mass + outside)
}

/// A mesh measured once in its own frame, scaled: reused by every reference
/// to the same file at the same scale.
#[derive(Debug)]
struct LocalMesh {
    /// Unit-density mass properties in the mesh frame.
    unit: Inertial,
    /// Points whose bounding box under any pose is the mesh's (the hull's vertices, or all).
    points: Vec<Point3<f64>>,
    /// What was done to measure it.
    remarks: Vec<MeshRemark>,
}

/// Meshes measured so far, by (file, scale): a mesh referenced many times is read and measured once.
#[derive(Debug, Default)]
pub struct MeshCache {
    meshes: HashMap<(PathBuf, [u64; 3]), Result<std::sync::Arc<LocalMesh>, GeometryProblem>>,
}

impl MeshCache {
    fn get(
        &mut self,
        file: &Path,
        scale: &[f64; 3],
    ) -> Result<std::sync::Arc<LocalMesh>, GeometryProblem> {
        let key = (
            std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf()),
            scale.map(f64::to_bits),
        );
        self.meshes
            .entry(key)
            .or_insert_with(|| measure_mesh(file, scale).map(std::sync::Arc::new))
            .clone()
    }
}

/// A mesh file's welded triangles, its vertices times `scale` (each checked
/// finite), and the material files skipped on the way.
pub(crate) struct ScaledMesh {
    /// Vertices in the mesh frame (m).
    pub points: Vec<PVector>,
    /// Non-degenerate triangles, as indices into `points`.
    pub triangles: Vec<[u32; 3]>,
    /// Material files that could not be read.
    pub remarks: Vec<MeshRemark>,
}

/// Reads `file` through the mesh loader lint measures with and scales it.
pub(crate) fn read_scaled(file: &Path, scale: &[f64; 3]) -> Result<ScaledMesh, GeometryProblem> {
    let unreadable = |reason: String| GeometryProblem::UnreadableMesh {
        file: file.to_path_buf(),
        reason,
    };
    check_scale(scale)?;
    let mut skipped = Vec::new();
    let scene = load(file, &mut skipped).map_err(unreadable)?;
    let remarks: Vec<MeshRemark> = skipped
        .into_iter()
        .map(|reason| MeshRemark::MaterialSkipped {
            file: file.to_path_buf(),
            reason,
        })
        .collect();
    let (vertices, triangles) = weld(&scene.meshes);
    let mut points = Vec::with_capacity(vertices.len());
    for (k, v) in vertices.iter().enumerate() {
        let p = PVector::new(
            f64::from(v[0]) * scale[0],
            f64::from(v[1]) * scale[1],
            f64::from(v[2]) * scale[2],
        );
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(unreadable(format!(
                "vertex {k} ({} {} {}) times the scale is not finite",
                v[0], v[1], v[2]
            )));
        }
        points.push(p);
    }
    Ok(ScaledMesh {
        points,
        triangles,
        remarks,
    })
}

fn measure_mesh(file: &Path, scale: &[f64; 3]) -> Result<LocalMesh, GeometryProblem> {
    let unreadable = |reason: String| GeometryProblem::UnreadableMesh {
        file: file.to_path_buf(),
        reason,
    };
    let ScaledMesh {
        points,
        triangles,
        mut remarks,
    } = read_scaled(file, scale)?;
    let (points, triangles) = if is_closed(&triangles) {
        (points, triangles)
    } else {
        remarks.push(MeshRemark::ConvexHull {
            file: file.to_path_buf(),
        });
        let (hull, sampled) = convex_hull(file, &points, triangles.len()).map_err(unreadable)?;
        remarks.extend(sampled);
        hull
    };
    let unit = trimesh_unit(&points, &triangles);
    if !unit.mass.is_finite() || !unit.inertia.iter().all(|v| v.is_finite()) {
        return Err(unreadable(format!(
            "its volume or inertia at scale {} {} {} overflows",
            scale[0], scale[1], scale[2]
        )));
    }
    if unit.mass <= 0.0 {
        return Err(unreadable("the mesh encloses no volume".to_string()));
    }
    Ok(LocalMesh {
        unit,
        points: points.iter().map(|p| Point3::new(p.x, p.y, p.z)).collect(),
        remarks,
    })
}

fn mesh_part(local: &LocalMesh, pose: &Isometry3<f64>, remarks: &mut Vec<MeshRemark>) -> Part {
    remarks.extend(local.remarks.iter().cloned());
    let mut min = Vector3::repeat(f64::INFINITY);
    let mut max = Vector3::repeat(f64::NEG_INFINITY);
    for p in &local.points {
        let p = (pose * p).coords;
        min = min.inf(&p);
        max = max.sup(&p);
    }
    Part {
        unit: local.unit.transformed(pose),
        min,
        max,
    }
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
pub(crate) fn measure(
    geometries: &[Geometry],
    paths: &MeshPaths,
    cache: &mut MeshCache,
) -> Measured {
    let mut remarks = Vec::new();
    let mut problems = Vec::new();
    let mut total: Option<Part> = None;
    let mut has_mesh = false;
    for g in geometries {
        has_mesh |= matches!(g.shape, Shape::Mesh { .. });
        match part(g, paths, cache, &mut remarks) {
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
