//! The closed-form terms of a serial chain over the polynomial ring:
//! M(q) by the composite-rigid-body recursion, the Christoffel C(q, q̇) from
//! ∂M/∂q, b = C q̇, G(q) from the subtrees' first moments against gravity
//! carried into each body frame, and the tool's forward kinematics.
//!
//! Everything is a recursion over bodies in their own frames (as CRBA and
//! RNEA are), so each product involves only the few joints between two
//! frames; expanding the Lagrangian in world coordinates instead multiplies
//! the polynomials of every joint and is what makes naive symbolic
//! derivations slow.

// 3×3 and n×n index loops read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::SymbolicError;
use super::chain::{
    ChainPoly, JointPoly, M3, V3, add3, cross, dot, mat_mul, mat_t_vec, mat_vec, zero3, zero33,
};
use super::poly::{Poly, PolyError, VarKind, var};
use super::rational::Rational;

/// Most monomials the polynomials of one derivation may hold together, the
/// terms derived and those kept on the way (composite inertias, ∂M/∂q).
pub const MAX_HELD_MONOMIALS: usize = 1_000_000;

/// Most bytes they may hold together (see [`Poly::bytes`]): 256 MiB.
pub const MAX_HELD_BYTES: usize = 1 << 28;

/// What the polynomials of one derivation hold so far, against
/// [`MAX_HELD_MONOMIALS`] and [`MAX_HELD_BYTES`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Budget {
    /// Monomials held.
    pub monomials: usize,
    /// Bytes held.
    pub bytes: usize,
}

impl Budget {
    /// Counts `p` as held; an error naming `term` once the bounds are passed.
    pub fn hold(&mut self, p: &Poly, term: impl FnOnce() -> String) -> Result<(), SymbolicError> {
        self.monomials += p.len();
        self.bytes += p.bytes();
        if self.monomials > MAX_HELD_MONOMIALS || self.bytes > MAX_HELD_BYTES {
            return Err(SymbolicError::TooLarge {
                term: term(),
                size: format!(
                    "the polynomials derived so far hold {} monomials (about {} bytes), past the bound of {MAX_HELD_MONOMIALS} monomials or {MAX_HELD_BYTES} bytes for one derivation",
                    self.monomials, self.bytes
                ),
            });
        }
        Ok(())
    }

    /// [`Budget::hold`] for each polynomial of `ps`.
    pub fn hold_all<'a>(
        &mut self,
        ps: impl IntoIterator<Item = &'a Poly>,
        term: impl Fn() -> String,
    ) -> Result<(), SymbolicError> {
        for p in ps {
            self.hold(p, &term)?;
        }
        Ok(())
    }
}

/// Which terms to derive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TermSet {
    /// M(q).
    pub mass: bool,
    /// The Christoffel matrix C(q, q̇).
    pub coriolis: bool,
    /// G(q).
    pub gravity: bool,
    /// b = C(q, q̇) q̇.
    pub bias: bool,
    /// Position and rotation of the tool frame.
    pub fk: bool,
}

/// The derived terms (empty where not asked for).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DerivedTerms {
    /// M, n × n.
    pub mass: Vec<Vec<Poly>>,
    /// C, n × n.
    pub coriolis: Vec<Vec<Poly>>,
    /// G, n.
    pub gravity: Vec<Poly>,
    /// b, n.
    pub bias: Vec<Poly>,
    /// Tool position in the root frame.
    pub position: Vec<Poly>,
    /// Tool rotation in the root frame (rows).
    pub rotation: Vec<Vec<Poly>>,
}

/// Subtree inertia in a body frame: mass, first moment, inertia about the origin.
#[derive(Debug, Clone)]
struct Composite {
    mass: Poly,
    moment: V3,
    inertia: M3,
}

/// The joint's rotation E = R₀ · Rot(u, q) (child axes in the parent frame) and offset p.
pub(super) fn joint_transform(joint: &JointPoly, j: usize) -> Result<(M3, V3), SymbolicError> {
    if joint.prismatic {
        let q = Poly::var(var(VarKind::Q, j));
        let slide = [
            joint.axis[0].mul(&q)?,
            joint.axis[1].mul(&q)?,
            joint.axis[2].mul(&q)?,
        ];
        let p = add3(&joint.offset, &mat_vec(&joint.rotation, &slide)?)?;
        return Ok((joint.rotation.clone(), p));
    }
    // Rot(u, q) = c 1 + s [u]× + (1 − c) u uᵀ.
    let c = Poly::var(var(VarKind::Cos, j));
    let s = Poly::var(var(VarKind::Sin, j));
    let one_minus_c = Poly::one().sub(&c)?;
    let u = &joint.axis;
    let mut rot = zero33();
    for r in 0..3 {
        for k in 0..3 {
            let mut e = u[r].mul(&u[k])?.mul(&one_minus_c)?;
            if r == k {
                e.add_assign(&c)?;
            }
            // [u]× entry (r, k) = −ε_rkl u_l
            if r != k {
                let l = 3 - r - k;
                let sign = if (r + 1) % 3 == k { -1 } else { 1 };
                e.add_assign(&u[l].mul(&s)?.scale(Rational::integer(sign))?)?;
            }
            rot[r][k] = e;
        }
    }
    Ok((mat_mul(&joint.rotation, &rot)?, joint.offset.clone()))
}

/// A subtree's inertia carried from the child frame into the parent frame by (E, p).
fn carry(c: &Composite, e: &M3, p: &V3) -> Result<Composite, SymbolicError> {
    let h = mat_vec(e, &c.moment)?;
    let mp = [c.mass.mul(&p[0])?, c.mass.mul(&p[1])?, c.mass.mul(&p[2])?];
    let moment = add3(&h, &mp)?;
    // E I Eᵀ + 2 (p·h) 1 − h pᵀ − p hᵀ + m (|p|² 1 − p pᵀ), with h = E h_child.
    let mut ei = zero33();
    for r in 0..3 {
        for k in 0..3 {
            for l in 0..3 {
                ei[r][k].add_product(&e[r][l], &c.inertia[l][k])?;
            }
        }
    }
    let ph = dot(p, &h)?;
    let mpp = dot(&mp, p)?;
    let mut inertia = zero33();
    for r in 0..3 {
        for k in r..3 {
            let mut x = Poly::zero();
            for l in 0..3 {
                x.add_product(&ei[r][l], &e[k][l])?;
            }
            if r == k {
                x.add_scaled(&ph, Rational::integer(2))?;
                x.add_assign(&mpp)?;
            }
            x.add_scaled(&h[r].mul(&p[k])?, Rational::integer(-1))?;
            x.add_scaled(&p[r].mul(&h[k])?, Rational::integer(-1))?;
            x.add_scaled(&mp[r].mul(&p[k])?, Rational::integer(-1))?;
            inertia[k][r] = x.clone();
            inertia[r][k] = x;
        }
    }
    Ok(Composite {
        mass: c.mass.clone(),
        moment,
        inertia,
    })
}

fn plus(a: &Composite, b: &Composite) -> Result<Composite, SymbolicError> {
    let mut inertia = a.inertia.clone();
    for r in 0..3 {
        for k in 0..3 {
            inertia[r][k].add_assign(&b.inertia[r][k])?;
        }
    }
    Ok(Composite {
        mass: a.mass.add(&b.mass)?,
        moment: add3(&a.moment, &b.moment)?,
        inertia,
    })
}

/// The transform of every joint, held in `budget`.
pub(super) fn transforms(
    chain: &ChainPoly,
    budget: &mut Budget,
) -> Result<Vec<(M3, V3)>, SymbolicError> {
    let mut out = Vec::with_capacity(chain.joints.len());
    for (j, joint) in chain.joints.iter().enumerate() {
        let what = || format!("the transform of joint {}", j + 1);
        let (e, p) = joint_transform(joint, j).map_err(|e| e.in_term(what))?;
        budget.hold_all(e.iter().flatten().chain(&p), what)?;
        out.push((e, p));
    }
    Ok(out)
}

/// Derives the asked terms of the chain, within the size bounds
/// ([`MAX_HELD_MONOMIALS`], [`MAX_HELD_BYTES`] and those of [`super::poly`]):
/// past them, an error names the term and the size reached.
pub fn derive(chain: &ChainPoly, set: TermSet) -> Result<DerivedTerms, SymbolicError> {
    let n = chain.joints.len();
    let mut budget = Budget::default();
    let transforms = transforms(chain, &mut budget)?;
    let mut terms = DerivedTerms::default();
    let need_mass = set.mass || set.coriolis || set.bias;
    let need_composite = need_mass || set.gravity;
    // Composite inertias, tip to root: composite[j] is the subtree of body j in its frame.
    let mut composite: Vec<Composite> = Vec::with_capacity(n);
    if need_composite {
        for j in (0..n).rev() {
            let b = &chain.bodies[j];
            let own = Composite {
                mass: b.mass.clone(),
                moment: b.moment.clone(),
                inertia: b.inertia.clone(),
            };
            let what = || format!("the composite inertia of body {}", j + 1);
            let total = match composite.last() {
                Some(child) => carry(child, &transforms[j + 1].0, &transforms[j + 1].1)
                    .and_then(|c| plus(&own, &c))
                    .map_err(|e| e.in_term(what))?,
                None => own,
            };
            budget.hold_all(
                std::iter::once(&total.mass)
                    .chain(&total.moment)
                    .chain(total.inertia.iter().flatten()),
                what,
            )?;
            composite.push(total);
        }
        composite.reverse();
    }
    if need_mass {
        terms.mass = mass_matrix(chain, &transforms, &composite, &mut budget)?;
    }
    if set.gravity {
        let mut g = chain.gravity.clone();
        for (j, (e, _)) in transforms.iter().enumerate() {
            g = mat_t_vec(e, &g)?;
            let joint = &chain.joints[j];
            let c = &composite[j];
            // G_j = −Sᵀ (gravity wrench on the subtree about the frame origin).
            let what = || format!("G[{}]", j + 1);
            let gj = if joint.prismatic {
                dot(&joint.axis, &g).and_then(|d| Ok(d.mul(&c.mass)?))
            } else {
                cross(&c.moment, &g).and_then(|m| dot(&joint.axis, &m))
            }
            .and_then(|gj| Ok(gj.neg()?))
            .map_err(|e| e.in_term(what))?;
            budget.hold(&gj, what)?;
            terms.gravity.push(gj);
        }
    }
    if set.coriolis || set.bias {
        terms.coriolis = christoffel(chain, &terms.mass, &mut budget)?;
        if set.bias {
            for (i, row) in terms.coriolis.iter().enumerate() {
                let what = || format!("b[{}]", i + 1);
                let mut b = Poly::zero();
                for (j, cij) in row.iter().enumerate() {
                    cij.mul_var(var(VarKind::Qd, j))
                        .and_then(|t| b.add_assign(&t))
                        .map_err(|e| SymbolicError::from(e).in_term(what))?;
                }
                budget.hold(&b, what)?;
                terms.bias.push(b);
            }
        }
        if !set.coriolis {
            terms.coriolis.clear();
        }
    }
    if !set.mass {
        terms.mass.clear();
    }
    if set.fk {
        let mut rot = identity();
        let mut pos = zero3();
        for (j, (e, p)) in transforms.iter().enumerate() {
            let what = || format!("the forward kinematics through joint {}", j + 1);
            pos = mat_vec(&rot, p)
                .and_then(|x| add3(&pos, &x))
                .map_err(|e| e.in_term(what))?;
            rot = mat_mul(&rot, e).map_err(|e| e.in_term(what))?;
            budget.hold_all(rot.iter().flatten().chain(&pos), what)?;
        }
        let what = || "the forward kinematics of the tool".to_string();
        pos = mat_vec(&rot, &chain.tool_offset)
            .and_then(|x| add3(&pos, &x))
            .map_err(|e| e.in_term(what))?;
        rot = mat_mul(&rot, &chain.tool_rotation).map_err(|e| e.in_term(what))?;
        terms.position = pos.to_vec();
        terms.rotation = rot.iter().map(|r| r.to_vec()).collect();
    }
    Ok(terms)
}

fn identity() -> M3 {
    let mut m = zero33();
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = Poly::one();
    }
    m
}

/// CRBA: M_jj = Sⱼᵀ Iᶜⱼ Sⱼ, then the force Iᶜⱼ Sⱼ carried to each ancestor frame.
fn mass_matrix(
    chain: &ChainPoly,
    transforms: &[(M3, V3)],
    composite: &[Composite],
    budget: &mut Budget,
) -> Result<Vec<Vec<Poly>>, SymbolicError> {
    let n = chain.joints.len();
    let mut m = vec![vec![Poly::zero(); n]; n];
    let project = |joint: &JointPoly, torque: &V3, force: &V3| -> Result<Poly, SymbolicError> {
        if joint.prismatic {
            dot(&joint.axis, force)
        } else {
            dot(&joint.axis, torque)
        }
    };
    for j in 0..n {
        let joint = &chain.joints[j];
        let c = &composite[j];
        let u = &joint.axis;
        // F = Iᶜ S: revolute S = (u, 0) → (Ī u, u × h); prismatic S = (0, u) → (h × u, m u).
        let name = |l: usize| move || format!("M[{},{}]", l + 1, j + 1);
        let start = || -> Result<(V3, V3), SymbolicError> {
            Ok(if joint.prismatic {
                (
                    cross(&c.moment, u)?,
                    [u[0].mul(&c.mass)?, u[1].mul(&c.mass)?, u[2].mul(&c.mass)?],
                )
            } else {
                (mat_vec(&c.inertia, u)?, cross(u, &c.moment)?)
            })
        };
        let (mut torque, mut force) = start().map_err(|e| e.in_term(name(j)))?;
        m[j][j] = project(joint, &torque, &force).map_err(|e| e.in_term(name(j)))?;
        budget.hold(&m[j][j], name(j))?;
        for l in (0..j).rev() {
            let (e, p) = &transforms[l + 1];
            let carried = || -> Result<(V3, V3, Poly), SymbolicError> {
                let f = mat_vec(e, &force)?;
                let t = add3(&mat_vec(e, &torque)?, &cross(p, &f)?)?;
                let v = project(&chain.joints[l], &t, &f)?;
                Ok((t, f, v))
            };
            let (t, f, v) = carried().map_err(|e| e.in_term(name(l)))?;
            (torque, force) = (t, f);
            budget.hold_all(torque.iter().chain(&force).chain([&v]), name(l))?;
            m[l][j] = v.clone();
            m[j][l] = v;
        }
    }
    Ok(m)
}

/// C_ij = Σ_k ½ (∂_k M_ij + ∂_j M_ik − ∂_i M_jk) q̇_k.
fn christoffel(
    chain: &ChainPoly,
    m: &[Vec<Poly>],
    budget: &mut Budget,
) -> Result<Vec<Vec<Poly>>, SymbolicError> {
    let n = m.len();
    // d[k][i][j] = ∂M_ij/∂q_k (symmetric in i, j).
    let mut d = vec![vec![vec![Poly::zero(); n]; n]; n];
    for (k, dk) in d.iter_mut().enumerate() {
        let prismatic = chain.joints[k].prismatic;
        for i in 0..n {
            for j in i..n {
                let what = || format!("∂M[{},{}]/∂q{}", i + 1, j + 1, k + 1);
                let v = m[i][j]
                    .derivative(k, prismatic)
                    .map_err(|e| SymbolicError::from(e).in_term(what))?;
                budget.hold(&v, what)?;
                dk[j][i] = v.clone();
                dk[i][j] = v;
            }
        }
    }
    let half = Rational::new(1, 2)?;
    let mut c = vec![vec![Poly::zero(); n]; n];
    for i in 0..n {
        for j in 0..n {
            let what = || format!("C[{},{}]", i + 1, j + 1);
            let mut cij = Poly::zero();
            for k in 0..n {
                let add = |cij: &mut Poly| -> Result<(), PolyError> {
                    // d_kij + d_jik − d_ijk in one copy (the same sums, in the same order, as add then sub).
                    let mut gamma = d[k][i][j].add(&d[j][i][k])?;
                    gamma.add_scaled(&d[i][j][k], Rational::integer(-1))?;
                    if !gamma.is_zero() {
                        cij.add_scaled(&gamma.mul_var(var(VarKind::Qd, k))?, half)?;
                    }
                    Ok(())
                };
                add(&mut cij).map_err(|e| SymbolicError::from(e).in_term(what))?;
            }
            budget.hold(&cij, what)?;
            c[i][j] = cij;
        }
    }
    Ok(c)
}
