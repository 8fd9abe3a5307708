//! Spatial (6D) algebra in Featherstone's convention (spatial_v2, *Rigid Body
//! Dynamics Algorithms*, ch. 2), in structured form: every 6D quantity is a
//! pair of 3-vectors or 3x3 blocks, so no 6x6 product is ever formed.
//!
//! * A [`Motion`] is `[ω; v]` (angular first), a [`Force`] is `[n; f]`.
//! * A [`Transform`] `X = ᴮX_A` maps motion coordinates from frame A to frame
//!   B: `X = [E 0; −E r× E]`, with `E` rotating A coordinates into B and `r`
//!   the position of B's origin in A coordinates.
//! * A [`RigidInertia`] is `(m, h = m c, Ī)` with `Ī` the rotational inertia
//!   about the frame origin; an [`ArticulatedInertia`] is a general symmetric
//!   6x6 operator `[A B; Bᵀ D]`.
//!
//! The module depends on nothing else of the crate: the model builds these
//! from its bodies and joints (`RigidInertia::from_inertial`,
//! `JointMotion::from_joint`, in `model`).

use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use nalgebra::{Isometry3, Matrix3, Vector3};

/// The skew matrix `[x]×` with `[x]× y = x × y`.
#[inline]
pub fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// Below this |x|, [`sin_cos`] reduces by its own three-part π/2 (exact
/// products for |k| < 2²⁰, where k = round(2x/π)); above, or for NaN, it calls
/// the C library.
const SIN_COS_REDUCTION_LIMIT: f64 = 1.0e5;

/// `(sin x, cos x)` within about one ulp, without a library call for
/// |x| ≤ 10⁵.
///
/// The std `f64::sin_cos` is two libm calls (a quarter of RNEA's time, as
/// measured in `docs/guide/speed.md`); this is Cody–Waite reduction to r = x − k π/2,
/// |r| ≤ π/4, with π/2 split into 33 + 33 + 53 bits (fdlibm's `pio2_1`,
/// `pio2_2`, `pio2_2t`), and fdlibm's minimax kernels `__kernel_sin`,
/// `__kernel_cos` (FreeBSD `k_sin.c`, `k_cos.c`, error < 1 ulp on
/// [−π/4, π/4]); the quadrant k mod 4 swaps and negates them. About 35 flops
/// and no branch that depends on x for |x| ≤ 10⁵.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
    // Adding 1.5·2⁵² rounds to an integer (ties to even) in the low mantissa bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    const PIO2_1: f64 = 1.5707963267341256;
    const PIO2_2: f64 = 6.077100506303966e-11;
    const PIO2_2T: f64 = 2.0222662487959506e-21;
    const S1: f64 = -0.16666666666666632;
    const S2: f64 = 0.00833333333332249;
    const S3: f64 = -0.0001984126982985795;
    const S4: f64 = 2.7557313707070068e-06;
    const S5: f64 = -2.5050760253406863e-08;
    const S6: f64 = 1.58969099521155e-10;
    const C1: f64 = 0.0416666666666666;
    const C2: f64 = -0.001388888888887411;
    const C3: f64 = 2.480158728947673e-05;
    const C4: f64 = -2.7557314351390663e-07;
    const C5: f64 = 2.087572321298175e-09;
    const C6: f64 = -1.1359647557788195e-11;
    if x.is_nan() || x.abs() > SIN_COS_REDUCTION_LIMIT {
        return x.sin_cos();
    }
    let shifted = x * FRAC_2_PI + ROUND;
    let quadrant = shifted.to_bits();
    let k = shifted - ROUND;
    // x − k·PIO2_1 is exact (k·PIO2_1 has at most 53 bits, Sterbenz), so
    // is k·PIO2_2; the last term carries π/2's remaining bits.
    let r = (x - k * PIO2_1) - k * PIO2_2 - k * PIO2_2T;
    let z = r * r;
    let w = z * z;
    let sp = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let sin = r + z * r * (S1 + z * sp);
    let cp = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let half = 0.5 * z;
    let one_minus = 1.0 - half;
    let cos = one_minus + (((1.0 - one_minus) - half) + z * cp);
    // Quadrant q: (sin, cos) of x is (s, c), (c, −s), (−s, −c), (−c, s).
    let (s, c) = if quadrant & 1 == 0 {
        (sin, cos)
    } else {
        (cos, sin)
    };
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(s.to_bits() ^ sin_sign),
        f64::from_bits(c.to_bits() ^ cos_sign),
    )
}

/// `Eᵀ v` written out entry by entry (nalgebra's `tr_mul` vectorises it with
/// more shuffles than arithmetic).
#[inline(always)]
fn tr_mul(e: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        e.m11 * v.x + e.m21 * v.y + e.m31 * v.z,
        e.m12 * v.x + e.m22 * v.y + e.m32 * v.z,
        e.m13 * v.x + e.m23 * v.y + e.m33 * v.z,
    )
}

/// `[r]× M`, column by column.
#[inline]
fn cross_columns(r: &Vector3<f64>, m: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::from_columns(&[
        r.cross(&m.column(0)),
        r.cross(&m.column(1)),
        r.cross(&m.column(2)),
    ])
}

/// A spatial motion vector `[ω; v]`: angular velocity and the linear velocity
/// of the body-fixed point at the frame origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Angular part ω.
    pub ang: Vector3<f64>,
    /// Linear part v.
    pub lin: Vector3<f64>,
}

/// A spatial force vector `[n; f]`: moment about the frame origin and force.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Moment n about the frame origin.
    pub ang: Vector3<f64>,
    /// Force f.
    pub lin: Vector3<f64>,
}

macro_rules! vector_ops {
    ($t:ident) => {
        impl $t {
            /// The zero vector.
            #[inline]
            pub fn zero() -> Self {
                $t {
                    ang: Vector3::zeros(),
                    lin: Vector3::zeros(),
                }
            }

            /// From angular and linear parts.
            #[inline]
            pub fn new(ang: Vector3<f64>, lin: Vector3<f64>) -> Self {
                $t { ang, lin }
            }
        }

        impl Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t::new(self.ang + o.ang, self.lin + o.lin)
            }
        }

        impl Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t::new(self.ang - o.ang, self.lin - o.lin)
            }
        }

        impl Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t::new(-self.ang, -self.lin)
            }
        }

        impl Mul<f64> for $t {
            type Output = $t;
            #[inline]
            fn mul(self, s: f64) -> $t {
                $t::new(self.ang * s, self.lin * s)
            }
        }

        impl AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.ang += o.ang;
                self.lin += o.lin;
            }
        }

        impl SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.ang -= o.ang;
                self.lin -= o.lin;
            }
        }
    };
}

vector_ops!(Motion);
vector_ops!(Force);

impl Motion {
    /// The power pairing `mᵀ f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }

    /// Motion cross product `self × m` (spatial_v2 `crm(self) * m`).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion::new(
            self.ang.cross(&m.ang),
            self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        )
    }

    /// Force cross product `self ×* f` (spatial_v2 `crf(self) * f`).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force::new(
            self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            self.ang.cross(&f.lin),
        )
    }
}

/// A Plücker transform `ᴮX_A` in structured form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// `E`: rotates A coordinates into B coordinates.
    pub rot: Matrix3<f64>,
    /// `r`: B's origin in A coordinates.
    pub trans: Vector3<f64>,
}

impl Transform {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Transform {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }

    /// `ᴮX_A` from the pose of frame B in frame A (e.g. a child in its parent).
    pub fn from_pose(pose: &Isometry3<f64>) -> Self {
        Transform {
            rot: pose.rotation.to_rotation_matrix().matrix().transpose(),
            trans: pose.translation.vector,
        }
    }

    /// `X m`: motion from A to B coordinates.
    #[inline]
    pub fn apply_motion(&self, m: &Motion) -> Motion {
        Motion::new(
            self.rot * m.ang,
            self.rot * (m.lin - self.trans.cross(&m.ang)),
        )
    }

    /// `X⁻¹ m`: motion from B back to A coordinates.
    #[inline]
    pub fn inverse_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot.tr_mul(&m.ang);
        Motion::new(ang, self.rot.tr_mul(&m.lin) + self.trans.cross(&ang))
    }

    /// `Xᵀ f`: force from B back to A coordinates (`ᴬX*_B f`).
    #[inline]
    pub fn transpose_force(&self, f: &Force) -> Force {
        let lin = tr_mul(&self.rot, &f.lin);
        let ang = tr_mul(&self.rot, &f.ang);
        let r = &self.trans;
        Force::new(
            Vector3::new(
                ang.x + (r.y * lin.z - r.z * lin.y),
                ang.y + (r.z * lin.x - r.x * lin.z),
                ang.z + (r.x * lin.y - r.y * lin.x),
            ),
            lin,
        )
    }

    /// The composition `self * inner` (`ᶜX_B ᴮX_A = ᶜX_A`).
    #[inline]
    pub fn compose(&self, inner: &Transform) -> Transform {
        Transform {
            rot: self.rot * inner.rot,
            trans: inner.trans + inner.rot.tr_mul(&self.trans),
        }
    }
}

/// The mass properties of a rigid body in one frame: mass `m`, first moment
/// `h = m c` and rotational inertia `Ī` about the frame origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// Mass m (kg).
    pub mass: f64,
    /// First moment h = m c (kg·m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin (kg·m²).
    pub rotational: Matrix3<f64>,
}

impl RigidInertia {
    /// `I v`: the momentum of the body moving with `v`.
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        let h = &self.first_moment;
        Force::new(
            self.rotational * v.ang + h.cross(&v.lin),
            v.lin * self.mass - h.cross(&v.ang),
        )
    }

    /// `Xᵀ I X`: the same body seen from frame A, where `X = ᴮX_A` and self is in B.
    #[inline(always)]
    pub fn transpose_transform(&self, x: &Transform) -> RigidInertia {
        // Ī_A = Eᵀ Ī E − [r]×[h']× − [h']×[r]× − m [r]×[r]×, h' = Eᵀ h, which
        // with w = h' + m r / 2 is Eᵀ Ī E − r wᵀ − w rᵀ + 2 (r·w) 1. All of it
        // is symmetric: entry (j, k) is e_jᵀ (Ī e_k) − r_j w_k − w_j r_k with
        // e_k the columns of E, so only the upper triangle is computed.
        let r = &x.trans;
        let e = &x.rot;
        let h = e.tr_mul(&self.first_moment);
        let w = h + r * (0.5 * self.mass);
        let ie = self.rotational * e;
        let diagonal = 2.0 * r.dot(&w);
        let entry = |j: usize, k: usize| e.column(j).dot(&ie.column(k)) - r[j] * w[k] - w[j] * r[k];
        let (a01, a02, a12) = (entry(0, 1), entry(0, 2), entry(1, 2));
        let rotational = Matrix3::new(
            entry(0, 0) + diagonal,
            a01,
            a02,
            a01,
            entry(1, 1) + diagonal,
            a12,
            a02,
            a12,
            entry(2, 2) + diagonal,
        );
        RigidInertia {
            mass: self.mass,
            first_moment: h + r * self.mass,
            rotational,
        }
    }
}

impl AddAssign for RigidInertia {
    #[inline]
    fn add_assign(&mut self, o: RigidInertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// A symmetric spatial operator `[A B; Bᵀ D]` from motion to force, such as
/// the articulated-body inertia of the ABA.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArticulatedInertia {
    /// Angular–angular block A (symmetric).
    pub ang: Matrix3<f64>,
    /// Angular–linear block B.
    pub cross: Matrix3<f64>,
    /// Linear–linear block D (symmetric).
    pub lin: Matrix3<f64>,
}

impl ArticulatedInertia {
    /// The rigid body `inertia` as a general operator.
    #[inline]
    pub fn from_rigid(inertia: &RigidInertia) -> Self {
        ArticulatedInertia {
            ang: inertia.rotational,
            cross: skew(&inertia.first_moment),
            lin: Matrix3::identity() * inertia.mass,
        }
    }

    /// `I v`.
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        Force::new(
            self.ang * v.ang + self.cross * v.lin,
            self.cross.tr_mul(&v.ang) + self.lin * v.lin,
        )
    }

    /// `I − u uᵀ / d` for a force `u` (the ABA's projection across a joint).
    #[inline]
    pub fn minus_outer(&self, u: &Force, d: f64) -> Self {
        let a = u.ang / d;
        let l = u.lin / d;
        ArticulatedInertia {
            ang: self.ang - a * u.ang.transpose(),
            cross: self.cross - a * u.lin.transpose(),
            lin: self.lin - l * u.lin.transpose(),
        }
    }

    /// `Xᵀ I X`: the operator seen from frame A, where `X = ᴮX_A` and self is in B.
    #[inline]
    pub fn transpose_transform(&self, x: &Transform) -> Self {
        let e = &x.rot;
        let a = e.tr_mul(&self.ang) * e;
        let b = e.tr_mul(&self.cross) * e;
        let d = e.tr_mul(&self.lin) * e;
        // [r]× M by columns; M [r]× = −([r]× Mᵀ)ᵀ.
        let r = &x.trans;
        let p = cross_columns(r, &b.transpose());
        let rd = cross_columns(r, &d);
        ArticulatedInertia {
            ang: a + p + p.transpose() + cross_columns(r, &rd.transpose()).transpose(),
            cross: b + rd,
            lin: d,
        }
    }
}

impl AddAssign for ArticulatedInertia {
    #[inline]
    fn add_assign(&mut self, o: ArticulatedInertia) {
        self.ang += o.ang;
        self.cross += o.cross;
        self.lin += o.lin;
    }
}

/// The motion subspace `S` of a 1-DoF joint in the child body's frame, and its
/// transform as a function of the joint position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointMotion {
    /// Rotation (revolute, continuous) or translation (prismatic).
    pub rotational: bool,
    /// Unit axis, the same in the joint frame and the child frame.
    pub axis: Vector3<f64>,
    /// `ᴶX_P`: the joint frame (origin) seen from the parent body.
    pub origin: Transform,
    /// The rotation of `ᶜX_P(q)` is `fixed + cos q · cosine + sin q · sine`
    /// (Rodrigues' formula with the origin folded in; rotational joints).
    fixed: Matrix3<f64>,
    cosine: Matrix3<f64>,
    sine: Matrix3<f64>,
    /// The axis in parent coordinates (prismatic joints).
    axis_in_parent: Vector3<f64>,
}

impl JointMotion {
    /// A joint rotating (`rotational`) about or sliding along the unit
    /// `axis`, whose frame is `origin` in the parent body.
    pub fn new(rotational: bool, axis: Vector3<f64>, origin: Transform) -> Self {
        // Rot(k, q)ᵀ = k kᵀ + cos q (1 − k kᵀ) − sin q [k]×.
        let along = axis * axis.transpose() * origin.rot;
        JointMotion {
            rotational,
            axis,
            origin,
            fixed: along,
            cosine: origin.rot - along,
            sine: -skew(&axis) * origin.rot,
            axis_in_parent: origin.rot.tr_mul(&axis),
        }
    }

    /// The motion subspace `S` (a unit twist) in the child frame.
    #[inline]
    pub fn subspace(&self) -> Motion {
        if self.rotational {
            Motion::new(self.axis, Vector3::zeros())
        } else {
            Motion::new(Vector3::zeros(), self.axis)
        }
    }

    /// `I S`: the momentum of a body of inertia `inertia` moving along the
    /// joint at unit speed (`inertia.apply(&self.subspace())` without the
    /// products by S's zero half).
    #[inline]
    pub fn momentum(&self, inertia: &RigidInertia) -> Force {
        let (k, h) = (&self.axis, &inertia.first_moment);
        if self.rotational {
            Force::new(inertia.rotational * k, k.cross(h))
        } else {
            Force::new(h.cross(k), k * inertia.mass)
        }
    }

    /// `S q̇`.
    #[inline]
    pub fn velocity(&self, qd: f64) -> Motion {
        self.subspace() * qd
    }

    /// `Sᵀ f`: the joint component of a force.
    #[inline]
    pub fn project(&self, f: &Force) -> f64 {
        if self.rotational {
            self.axis.dot(&f.ang)
        } else {
            self.axis.dot(&f.lin)
        }
    }

    /// `ᶜX_P(q)`: parent-to-child transform at joint position `q`
    /// (child pose = origin · motion(q): the rotation about, or the
    /// translation along, the axis after the joint frame).
    #[inline(always)]
    pub fn transform(&self, q: f64) -> Transform {
        if self.rotational {
            let (s, c) = sin_cos(q);
            Transform {
                rot: self.fixed + self.cosine * c + self.sine * s,
                trans: self.origin.trans,
            }
        } else {
            Transform {
                rot: self.origin.rot,
                trans: self.origin.trans + self.axis_in_parent * q,
            }
        }
    }
}
