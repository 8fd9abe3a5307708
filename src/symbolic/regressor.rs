//! The regressor Y(q, q̇, q̈) of a serial chain, exactly: τ = Y π, with π
//! the ten standard inertial parameters of every moving body.
//!
//! For body k (1-based, root first) π holds, in this order,
//! `mk, MXk, MYk, MZk, XXk, XYk, XZk, YYk, YZk, ZZk`:
//! the mass, the first moment m·c (c the centre of mass in the body frame)
//! and the entries of the inertia tensor about the body-frame origin, in
//! body axes, as URDF writes tensor entries (`ixy` = −∫ x y dm). Column
//! 10(k − 1) + j + 1 of Y belongs to the j-th of these (j from 0). A body is
//! the moving link together with every link fixed to it, so its π is the
//! merged body's (see [`crate::model::Body::merged`]).
//!
//! Y is derived by Newton–Euler over the polynomial ring: the angular
//! velocity ω, angular acceleration ω̇ and the acceleration α of each body
//! frame's origin (gravity entering as the base accelerating at −g) go out
//! from the root in body coordinates; the wrench of body k about its origin,
//!
//! f = m α + ω̇ × h + ω × (ω × h),  n = I ω̇ + ω × I ω + h × α,
//!
//! is linear in (m, h, I), so each of the ten parameters has its own wrench
//! column, which is carried back to every joint below it and projected on
//! the joint's axis. Each entry is then a sum of products of the few
//! transforms between two frames, and no term is ever differentiated; taking
//! ∂τ/∂π of a symbolic τ instead would need M, the Christoffel symbols (n³
//! derivatives) and b with 10n symbols in every coefficient, for the same
//! polynomials.

// 3×3 index loops read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use serde::Serialize;

use crate::model::ArmModel;

use super::SymbolicError;
use super::chain::{ChainPoly, M3, V3, add3, cross, dot, mat_t_vec, mat_vec, zero3};
use super::derive::{Budget, transforms};
use super::poly::{Poly, VarKind, var};
use super::rational::Rational;

/// The most moving joints for which Y is derived: Y has 10n² entries, and
/// the base parameters stack it over 100 states, 8000·n² bytes of floats
/// (33 MB at 64 joints).
pub const MAX_DOF: usize = 64;

/// The names of the ten standard parameters of a body, in π's order (body index appended).
pub const STANDARD: [&str; 10] = ["m", "MX", "MY", "MZ", "XX", "XY", "XZ", "YY", "YZ", "ZZ"];

/// One standard parameter of π.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StandardParameter {
    /// Its name: `m2`, `MX2`, …, `ZZ2`.
    pub name: String,
    /// Its name in LaTeX.
    pub latex: String,
    /// The moving body (1-based, root first).
    pub body: usize,
    /// The URDF link that defines the body frame.
    pub link: String,
    /// Links fixed to it, whose mass properties are part of it.
    pub merged: Vec<String>,
    /// Its value for the URDF (SI).
    pub value: f64,
    /// What it is.
    pub meaning: String,
}

/// π for the URDF: ten parameters per moving body, in Y's column order.
pub fn standard_parameters(model: &ArmModel) -> Vec<StandardParameter> {
    let mut out = Vec::with_capacity(10 * model.dof());
    for k in 1..=model.dof() {
        let body = &model.bodies()[k];
        let i = &body.inertial;
        let h = i.com * i.mass;
        let io = i.inertia_about_origin();
        let values = [
            i.mass,
            h.x,
            h.y,
            h.z,
            io[(0, 0)],
            io[(0, 1)],
            io[(0, 2)],
            io[(1, 1)],
            io[(1, 2)],
            io[(2, 2)],
        ];
        for (j, (kind, value)) in STANDARD.iter().zip(values).enumerate() {
            let what = match j {
                0 => "mass".to_string(),
                1..=3 => format!(
                    "first moment m·c{} (mass times centre-of-mass coordinate)",
                    ["x", "y", "z"][j - 1]
                ),
                _ => format!(
                    "inertia entry {} about the body-frame origin, body axes",
                    kind.to_lowercase()
                ),
            };
            let (head, tail) = kind.split_at(1);
            let latex = if j == 0 {
                format!("m_{{{k}}}")
            } else {
                format!("{head}{tail}_{{{k}}}")
            };
            out.push(StandardParameter {
                name: format!("{kind}{k}"),
                latex,
                body: k,
                link: body.name.clone(),
                merged: body.merged.clone(),
                value,
                meaning: format!("{what} of {}", body.name),
            });
        }
    }
    out
}

/// v · p.
fn times(v: &V3, p: &Poly) -> Result<V3, SymbolicError> {
    Ok([v[0].mul(p)?, v[1].mul(p)?, v[2].mul(p)?])
}

/// The unit vector along axis a.
fn unit(a: usize) -> V3 {
    let mut e = zero3();
    e[a] = Poly::one();
    e
}

/// Body k's motion in its own frame: ω, ω̇ and the acceleration α of the frame origin, gravity included.
struct Motion {
    w: V3,
    wd: V3,
    al: V3,
}

/// (ω × e_a) scaled by ω_b, from the products P[i][j] = ω_i ω_j: entry i is Σ_j ε_ija P[j][b].
fn cross_unit_scaled(p: &[[Poly; 3]; 3], a: usize, b: usize) -> Result<V3, SymbolicError> {
    let mut out = zero3();
    for i in 0..3 {
        if i == a {
            continue;
        }
        let j = 3 - i - a;
        // ε_ija = +1 when (i, j, a) is an even permutation of (0, 1, 2).
        out[i] = if (i + 1) % 3 == j {
            p[j][b].clone()
        } else {
            p[j][b].neg()?
        };
    }
    Ok(out)
}

/// The ten wrench columns (moment about the origin, force) of a body with
/// this motion. The velocity terms need only the six products ωᵢωⱼ:
/// ω × (ω × eₐ) = ω ωₐ − eₐ |ω|², and ω × (E_rc ω) = ω_c (ω × e_r) + ω_r (ω × e_c).
fn wrench_columns(m: &Motion) -> Result<Vec<(V3, V3)>, SymbolicError> {
    let mut p: [[Poly; 3]; 3] = Default::default();
    for i in 0..3 {
        for j in i..3 {
            p[i][j] = m.w[i].mul(&m.w[j])?;
            p[j][i] = p[i][j].clone();
        }
    }
    let square = p[0][0].add(&p[1][1])?.add(&p[2][2])?;
    let mut out = Vec::with_capacity(10);
    out.push((zero3(), m.al.clone()));
    for a in 0..3 {
        let e = unit(a);
        let mut force = cross(&m.wd, &e)?;
        for i in 0..3 {
            force[i].add_assign(&p[i][a])?;
        }
        force[a] = force[a].sub(&square)?;
        out.push((cross(&e, &m.al)?, force));
    }
    for (r, c) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)] {
        // E_rc v for the symmetric unit tensor of entry (r, c).
        let mut moment = zero3();
        moment[r] = m.wd[c].clone();
        moment[c] = m.wd[r].clone();
        let mut velocity = cross_unit_scaled(&p, r, c)?;
        if r != c {
            velocity = add3(&velocity, &cross_unit_scaled(&p, c, r)?)?;
        }
        out.push((add3(&moment, &velocity)?, zero3()));
    }
    Ok(out)
}

/// Y(q, q̇, q̈) of the chain: `y[i][c]`, n rows and 10n columns in π's order
/// (see the module documentation). Entries below the diagonal blocks
/// (a joint and the bodies before it) are 0.
pub fn regressor(chain: &ChainPoly) -> Result<Vec<Vec<Poly>>, SymbolicError> {
    let n = chain.joints.len();
    if n > MAX_DOF {
        return Err(SymbolicError::Usage(format!(
            "the regressor is derived for at most {MAX_DOF} moving joints, not {n}: it has 10n² entries"
        )));
    }
    let mut budget = Budget::default();
    let transforms = transforms(chain, &mut budget)?;
    let minus_g = [
        chain.gravity[0].neg()?,
        chain.gravity[1].neg()?,
        chain.gravity[2].neg()?,
    ];
    let mut parent = Motion {
        w: zero3(),
        wd: zero3(),
        al: minus_g,
    };
    let mut y = vec![vec![Poly::zero(); 10 * n]; n];
    for k in 0..n {
        let what = || format!("the motion of body {}", k + 1);
        let motion = body_motion(chain, &transforms, &parent, k).map_err(|e| e.in_term(what))?;
        budget.hold_all(motion.w.iter().chain(&motion.wd).chain(&motion.al), what)?;
        let columns = wrench_columns(&motion).map_err(|e| e.in_term(what))?;
        for (j, (mut moment, mut force)) in columns.into_iter().enumerate() {
            let column = 10 * k + j;
            for l in (0..=k).rev() {
                let what = || format!("Y[{},{}]", l + 1, column + 1);
                let joint = &chain.joints[l];
                let entry = if joint.prismatic {
                    dot(&joint.axis, &force)
                } else {
                    dot(&joint.axis, &moment)
                };
                y[l][column] = entry.map_err(|e| e.in_term(what))?;
                budget.hold(&y[l][column], what)?;
                if l > 0 {
                    let (e, p) = &transforms[l];
                    let carry = || -> Result<(V3, V3), SymbolicError> {
                        let f = mat_vec(e, &force)?;
                        Ok((add3(&mat_vec(e, &moment)?, &cross(p, &f)?)?, f))
                    };
                    (moment, force) = carry().map_err(|e| e.in_term(what))?;
                }
            }
        }
        parent = motion;
    }
    Ok(y)
}

/// Body k's motion from its parent's (`parent`), through joint k.
fn body_motion(
    chain: &ChainPoly,
    transforms: &[(M3, V3)],
    parent: &Motion,
    k: usize,
) -> Result<Motion, SymbolicError> {
    let two = Rational::integer(2);
    let (e, p) = &transforms[k];
    let joint = &chain.joints[k];
    // The acceleration of this frame's origin as a point of the parent body.
    let at = add3(
        &parent.al,
        &add3(
            &cross(&parent.wd, p)?,
            &cross(&parent.w, &cross(&parent.w, p)?)?,
        )?,
    )?;
    let mut w = mat_t_vec(e, &parent.w)?;
    let mut wd = mat_t_vec(e, &parent.wd)?;
    let mut al = mat_t_vec(e, &at)?;
    let u_qd = times(&joint.axis, &Poly::var(var(VarKind::Qd, k)))?;
    let u_qdd = times(&joint.axis, &Poly::var(var(VarKind::Qdd, k)))?;
    if joint.prismatic {
        let coriolis = cross(&w, &u_qd)?;
        for a in 0..3 {
            al[a].add_scaled(&coriolis[a], two)?;
            al[a].add_assign(&u_qdd[a])?;
        }
    } else {
        wd = add3(&add3(&wd, &cross(&w, &u_qd)?)?, &u_qdd)?;
        w = add3(&w, &u_qd)?;
    }
    Ok(Motion { w, wd, al })
}
