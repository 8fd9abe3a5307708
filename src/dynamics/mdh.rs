//! Modified Denavit–Hartenberg frames (Craig's convention) of a serial chain:
//! frame k is fixed in body k, its z axis on joint k's axis and its x axis
//! along the common normal from axis k to axis k + 1. The pose of frame k in
//! frame k − 1 is then `Rx(α) Dx(a) Rz(θ) Dz(d)`, with θ = q + θ₀ for a
//! revolute joint and d = q + d₀ for a prismatic one.
//!
//! Every factor turns about or slides along one coordinate axis, so carrying
//! a force to the parent frame costs 32 flops and a rigid inertia 77,
//! against 42 and 135 through a general [`Transform`];
//! a joint's motion subspace is a unit coordinate vector, so `I S` and `Sᵀ f`
//! are reads. The frames are found from the URDF's geometry at q = 0 and
//! kept only when every pose comes out in that form to 1e-12 and every
//! origin lies near its joint.

use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::model::{ArmModel, JointKind};
use crate::spatial::{Force, Motion, RigidInertia, Transform, sin_cos};

/// Below this |z₁ × z₂|, two joint axes count as parallel; below this
/// distance (m) between them, as intersecting. Either way the pose check of
/// [`MdhFrames::new`] decides whether the frames are kept.
const DEGENERATE: f64 = 1e-9;

/// How far (in multiples of the chain's reach, the summed lengths of its
/// joint offsets) an MDH origin may lie from its joint's URDF origin. Nearly
/// parallel axes put their common normal far away, where carrying an inertia
/// out and back would cancel ~(distance / reach)² of its digits.
const MAX_EXCURSION: f64 = 10.0;

/// Largest deviation of a pose from the MDH form (rotation entries; metres
/// relative to 1 + |t|) for the frames to be kept.
const POSE_TOLERANCE: f64 = 1e-12;

/// Joint k of the chain in MDH form: its link parameters and body k's inertia.
#[derive(Debug, Clone, Copy)]
struct MdhLink {
    revolute: bool,
    /// cos α, sin α (α: from z_{k−1} to z_k about x_{k−1}).
    cos_alpha: f64,
    sin_alpha: f64,
    /// cos 2α, sin 2α (for carrying inertias).
    cos_2alpha: f64,
    sin_2alpha: f64,
    /// a: from z_{k−1} to z_k along x_{k−1} (m).
    a: f64,
    /// θ at q = 0 (rad).
    theta0: f64,
    /// cos θ, sin θ of a prismatic joint (constant).
    cos_theta: f64,
    sin_theta: f64,
    /// d at q = 0: from x_{k−1} to x_k along z_k (m).
    d0: f64,
    /// Body k's spatial inertia in frame k.
    inertia: RigidInertia,
}

/// The MDH frames of a chain (built once; read-only).
#[derive(Debug, Clone)]
pub struct MdhFrames {
    links: Vec<MdhLink>,
}

/// The pose of frame k in frame k − 1 at one joint position: what carrying a
/// force or an inertia to the parent frame reads.
#[derive(Debug, Clone, Copy, Default)]
pub struct MdhStep {
    cos_alpha: f64,
    sin_alpha: f64,
    cos_2alpha: f64,
    sin_2alpha: f64,
    a: f64,
    cos_theta: f64,
    sin_theta: f64,
    d: f64,
}

impl MdhFrames {
    /// The MDH frames of `model`'s chain, or `None` when some pose between
    /// consecutive frames does not come out in MDH form to 1e-12 or some
    /// origin lies more than 10 reaches (the summed lengths of the joint
    /// offsets) from its joint: nearly parallel or nearly intersecting axes,
    /// whose common normal is far away or lost in rounding.
    pub fn new(model: &ArmModel) -> Option<Self> {
        let n = model.joints().len();
        // Joint frames in the base at q = 0 (there the child frame is the
        // joint frame).
        let mut joint_frames = Vec::with_capacity(n);
        let mut parent = Isometry3::identity();
        for joint in model.joints() {
            let frame = parent * joint.origin;
            joint_frames.push(frame);
            parent = frame;
        }
        let axes: Vec<(Point3<f64>, Vector3<f64>)> = joint_frames
            .iter()
            .zip(model.joints())
            .map(|(frame, joint)| {
                (
                    Point3::from(frame.translation.vector),
                    frame.rotation * joint.axis.into_inner(),
                )
            })
            .collect();
        let frames = mdh_frames(&axes);
        let reach: f64 = model
            .joints()
            .iter()
            .map(|j| j.origin.translation.vector.norm())
            .sum();
        let far = frames.iter().zip(&axes).any(|(frame, (point, _))| {
            (frame.translation.vector - point.coords).norm() > MAX_EXCURSION * reach + DEGENERATE
        });
        if far {
            return None;
        }
        let mut links = Vec::with_capacity(n);
        for k in 0..n {
            let revolute = model.joints()[k].kind != JointKind::Prismatic;
            let parent = if k == 0 { frames[0] } else { frames[k - 1] };
            let link = link_parameters(&(parent.inverse() * frames[k]), revolute)?;
            let link_in_frame = frames[k].inverse() * joint_frames[k];
            let inertia = RigidInertia::from_inertial(&model.bodies()[k + 1].inertial)
                .transpose_transform(&Transform::from_pose(&link_in_frame));
            links.push(MdhLink { inertia, ..link });
        }
        Some(MdhFrames { links })
    }

    /// Body `k`'s spatial inertia in frame `k`.
    #[inline]
    pub fn inertia(&self, k: usize) -> &RigidInertia {
        &self.links[k].inertia
    }

    /// The pose of frame `k` in frame `k − 1` at joint position `q`.
    #[inline(always)]
    pub fn step(&self, k: usize, q: f64) -> MdhStep {
        let link = &self.links[k];
        let (sin_theta, cos_theta, d) = if link.revolute {
            let (s, c) = sin_cos(q + link.theta0);
            (s, c, link.d0)
        } else {
            (link.sin_theta, link.cos_theta, link.d0 + q)
        };
        MdhStep {
            cos_alpha: link.cos_alpha,
            sin_alpha: link.sin_alpha,
            cos_2alpha: link.cos_2alpha,
            sin_2alpha: link.sin_2alpha,
            a: link.a,
            cos_theta,
            sin_theta,
            d,
        }
    }

    /// `I S`: the momentum of a body of inertia `inertia` (in frame `k`)
    /// moving along joint `k` at unit speed.
    #[inline]
    pub fn momentum(&self, k: usize, inertia: &RigidInertia) -> Force {
        let (h, i) = (&inertia.first_moment, &inertia.rotational);
        if self.links[k].revolute {
            Force::new(
                Vector3::new(i.m13, i.m23, i.m33),
                Vector3::new(-h.y, h.x, 0.0),
            )
        } else {
            Force::new(
                Vector3::new(h.y, -h.x, 0.0),
                Vector3::new(0.0, 0.0, inertia.mass),
            )
        }
    }

    /// Joint `k`'s motion subspace in base coordinates, from frame `k`'s pose
    /// `ᵏX_0`: its z axis through its origin.
    #[inline]
    pub fn subspace_in_base(&self, k: usize, pose: &Transform) -> Motion {
        let e = &pose.rot;
        let z = Vector3::new(e.m31, e.m32, e.m33);
        if self.links[k].revolute {
            Motion::new(z, pose.trans.cross(&z))
        } else {
            Motion::new(Vector3::zeros(), z)
        }
    }

    /// `Sᵀ f`: the component along joint `k` of a force in frame `k`.
    #[inline]
    pub fn project(&self, k: usize, f: &Force) -> f64 {
        if self.links[k].revolute {
            f.ang.z
        } else {
            f.lin.z
        }
    }
}

impl MdhStep {
    /// A force in frame k, in frame k − 1 coordinates: through Dz(d), Rz(θ),
    /// Dx(a) and Rx(α) in turn (20 multiplications, 12 additions).
    #[inline]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let (c, s) = (self.cos_theta, self.sin_theta);
        let (ca, sa) = (self.cos_alpha, self.sin_alpha);
        let (fx, fy, fz) = (f.lin.x, f.lin.y, f.lin.z);
        // Dz(d): n += d ẑ × f.
        let (nx, ny, nz) = (f.ang.x - self.d * fy, f.ang.y + self.d * fx, f.ang.z);
        // Rz(θ).
        let (fx, fy) = (c * fx - s * fy, s * fx + c * fy);
        let (nx, ny) = (c * nx - s * ny, s * nx + c * ny);
        // Dx(a): n += a x̂ × f.
        let (ny, nz) = (ny - self.a * fz, nz + self.a * fy);
        // Rx(α).
        Force::new(
            Vector3::new(nx, ca * ny - sa * nz, sa * ny + ca * nz),
            Vector3::new(fx, ca * fy - sa * fz, sa * fy + ca * fz),
        )
    }

    /// A rigid inertia in frame k, in frame k − 1 coordinates (`Xᵀ I X`):
    /// through Dz(d), Rz(θ), Dx(a) and Rx(α) in turn (77 flops: 12 for each
    /// slide, 29 and 24 for the turns).
    #[inline]
    pub fn inertia_to_parent(&self, inertia: &RigidInertia) -> RigidInertia {
        let m = inertia.mass;
        let (mut hx, mut hy, mut hz) = (
            inertia.first_moment.x,
            inertia.first_moment.y,
            inertia.first_moment.z,
        );
        let i = &inertia.rotational;
        let (mut xx, mut yy, mut zz) = (i.m11, i.m22, i.m33);
        let (mut xy, mut xz, mut yz) = (i.m12, i.m13, i.m23);
        // Dz(d): the frame slides by d along z (parallel axes).
        let d = self.d;
        let t = d * (2.0 * hz + m * d);
        (xx, yy, xz, yz, hz) = (xx + t, yy + t, xz - d * hx, yz - d * hy, hz + m * d);
        // Rz(θ): the (x, y) block turns by θ.
        let (c, s) = (self.cos_theta, self.sin_theta);
        let (c2, s2) = (c * c - s * s, 2.0 * c * s);
        (xx, yy, xy) = turn_block(xx, yy, xy, c2, s2);
        (xz, yz) = (c * xz - s * yz, s * xz + c * yz);
        (hx, hy) = (c * hx - s * hy, s * hx + c * hy);
        // Dx(a).
        let a = self.a;
        let t = a * (2.0 * hx + m * a);
        (yy, zz, xy, xz, hx) = (yy + t, zz + t, xy - a * hy, xz - a * hz, hx + m * a);
        // Rx(α): the (y, z) block turns by α.
        let (c, s) = (self.cos_alpha, self.sin_alpha);
        (yy, zz, yz) = turn_block(yy, zz, yz, self.cos_2alpha, self.sin_2alpha);
        (xy, xz) = (c * xy - s * xz, s * xy + c * xz);
        (hy, hz) = (c * hy - s * hz, s * hy + c * hz);
        RigidInertia {
            mass: m,
            first_moment: Vector3::new(hx, hy, hz),
            rotational: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }
}

impl MdhStep {
    /// `ᵏX_0` from `ᵏ⁻¹X_0`: frame k's pose in the base from frame k − 1's
    /// (`E_k = Rz(θ)ᵀ Rx(α)ᵀ E_{k−1}` row by row, and the origin moved by
    /// a along x_{k−1} and d along z_k; 48 flops).
    #[inline]
    pub fn compose_base(&self, parent: &Transform) -> Transform {
        let e = &parent.rot;
        let (ca, sa) = (self.cos_alpha, self.sin_alpha);
        let (c, s) = (self.cos_theta, self.sin_theta);
        // Rx(α)ᵀ on rows y and z, then Rz(θ)ᵀ on rows x and y.
        let y = [
            ca * e.m21 + sa * e.m31,
            ca * e.m22 + sa * e.m32,
            ca * e.m23 + sa * e.m33,
        ];
        let z = [
            ca * e.m31 - sa * e.m21,
            ca * e.m32 - sa * e.m22,
            ca * e.m33 - sa * e.m23,
        ];
        let x = [e.m11, e.m12, e.m13];
        let (a, d) = (self.a, self.d);
        let o = &parent.trans;
        Transform {
            rot: Matrix3::new(
                c * x[0] + s * y[0],
                c * x[1] + s * y[1],
                c * x[2] + s * y[2],
                c * y[0] - s * x[0],
                c * y[1] - s * x[1],
                c * y[2] - s * x[2],
                z[0],
                z[1],
                z[2],
            ),
            trans: Vector3::new(
                o.x + a * x[0] + d * z[0],
                o.y + a * x[1] + d * z[1],
                o.z + a * x[2] + d * z[2],
            ),
        }
    }
}

/// `R B Rᵀ` for the symmetric 2×2 block `B = [[p, r], [r, q]]` and the
/// rotation R by angle φ, given cos 2φ and sin 2φ.
#[inline(always)]
fn turn_block(p: f64, q: f64, r: f64, c2: f64, s2: f64) -> (f64, f64, f64) {
    let mean = 0.5 * (p + q);
    let half = 0.5 * (p - q);
    let u = half * c2 - r * s2;
    (mean + u, mean - u, half * s2 + r * c2)
}

/// The MDH frame of every joint, as poses in the base at q = 0, from the joint
/// axes (a point on each and its direction, in the base). Frame 0 is the
/// base-fixed frame that coincides with joint 0's frame at q = 0.
fn mdh_frames(axes: &[(Point3<f64>, Vector3<f64>)]) -> Vec<Isometry3<f64>> {
    let n = axes.len();
    let mut frames = Vec::with_capacity(n);
    // The point of axis k where the previous common normal meets it (d = 0
    // there), and the previous x axis.
    let mut foot = axes.first().map_or(Point3::origin(), |a| a.0);
    let mut previous_x: Option<Vector3<f64>> = None;
    for k in 0..n {
        let (point, z) = axes[k];
        let (origin, x) = match axes.get(k + 1) {
            Some(&(next_point, next_z)) => {
                let (origin, x, next_foot) = common_normal(point, z, foot, next_point, next_z);
                let x = x.unwrap_or_else(|| perpendicular(&z, previous_x.as_ref()));
                foot = next_foot;
                (origin, x)
            }
            None => (foot, perpendicular(&z, previous_x.as_ref())),
        };
        frames.push(frame_pose(origin, x, z));
        previous_x = Some(x);
    }
    frames
}

/// The common normal of axis (p₁, z₁) and axis (p₂, z₂): its foot on the
/// first axis, its unit direction towards the second (`None` when the axes
/// coincide) and its foot on the second. Parallel axes take the normal
/// through `foot`, the point of the first axis where the previous normal
/// meets it.
fn common_normal(
    p1: Point3<f64>,
    z1: Vector3<f64>,
    foot: Point3<f64>,
    p2: Point3<f64>,
    z2: Vector3<f64>,
) -> (Point3<f64>, Option<Vector3<f64>>, Point3<f64>) {
    let w = z1.cross(&z2);
    let s2 = w.norm_squared();
    if s2.sqrt() > DEGENERATE {
        let between = p2 - p1;
        let t = between.cross(&z2).dot(&w) / s2;
        let u = between.cross(&z1).dot(&w) / s2;
        let (on1, on2) = (p1 + z1 * t, p2 + z2 * u);
        let gap = on2 - on1;
        let x = if gap.norm() > DEGENERATE {
            gap.normalize()
        } else {
            w / s2.sqrt()
        };
        (on1, Some(x), on2)
    } else {
        // Parallel: the normal through `foot`.
        let between = p2 - foot;
        let gap = between - z1 * between.dot(&z1);
        let on2 = foot + gap;
        if gap.norm() > DEGENERATE {
            (foot, Some(gap.normalize()), on2)
        } else {
            (foot, None, on2)
        }
    }
}

/// A unit vector normal to `z`: the part of `hint` normal to it, or else of
/// the coordinate axis least aligned with `z`.
fn perpendicular(z: &Vector3<f64>, hint: Option<&Vector3<f64>>) -> Vector3<f64> {
    let normal_part = |v: &Vector3<f64>| v - z * v.dot(z);
    if let Some(v) = hint.map(normal_part).filter(|v| v.norm() > 1e-6) {
        return v.normalize();
    }
    let axis = z.iamin();
    normal_part(&Vector3::ith(axis, 1.0)).normalize()
}

/// The pose with origin `origin` and axes x, z (y = z × x).
fn frame_pose(origin: Point3<f64>, x: Vector3<f64>, z: Vector3<f64>) -> Isometry3<f64> {
    let y = z.cross(&x);
    let rotation = nalgebra::Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(
        Translation3::from(origin.coords),
        UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

/// The MDH parameters of `pose` (frame k in frame k − 1 at q = 0), or `None`
/// when it is not `Rx(α) Dx(a) Rz(θ) Dz(d)` to [`POSE_TOLERANCE`].
fn link_parameters(pose: &Isometry3<f64>, revolute: bool) -> Option<MdhLink> {
    let r = pose.rotation.to_rotation_matrix().into_inner();
    let t = pose.translation.vector;
    let alpha = (-r.m23).atan2(r.m33);
    let theta = (-r.m12).atan2(r.m11);
    let (sa, ca) = alpha.sin_cos();
    let (st, ct) = theta.sin_cos();
    let a = t.x;
    let d = -sa * t.y + ca * t.z;
    let rebuilt = Matrix3::new(ct, -st, 0.0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca);
    let rebuilt_t = Vector3::new(a, -sa * d, ca * d);
    // Written so that a NaN anywhere refuses the frames.
    let fits = (r - rebuilt).amax() <= POSE_TOLERANCE
        && (t - rebuilt_t).amax() <= POSE_TOLERANCE * (1.0 + t.amax());
    if !fits {
        return None;
    }
    Some(MdhLink {
        revolute,
        cos_alpha: ca,
        sin_alpha: sa,
        cos_2alpha: ca * ca - sa * sa,
        sin_2alpha: 2.0 * ca * sa,
        a,
        theta0: theta,
        cos_theta: ct,
        sin_theta: st,
        d0: d,
        inertia: RigidInertia {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        },
    })
}
