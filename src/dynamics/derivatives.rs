//! Analytical derivatives of the recursive algorithms (Carpentier &
//! Mansard, "Analytical Derivatives of Rigid Body Dynamics Algorithms", RSS
//! 2018), for serial chains, in base coordinates: ∂τ/∂q and ∂τ/∂q̇ of RNEA,
//! M⁻¹ by an articulated-body pass over the unit torques (Carpentier's
//! `computeMinverse`; below 17 joints as the inverse of M), and ∂q̈/∂q,
//! ∂q̈/∂q̇ of ABA as −M⁻¹ ∂τ/∂(q, q̇) at the ABA acceleration.
//!
//! # RNEA
//!
//! With every quantity in base coordinates, Sᵢ is joint i's axis, and
//! `vᵢ = vᵢ₋₁ + Sᵢ q̇ᵢ`, `aᵢ = aᵢ₋₁ + (vᵢ × Sᵢ) q̇ᵢ + Sᵢ q̈ᵢ` (`a₋₁ = −g`),
//! `fᵢ = Iᵢ aᵢ + vᵢ ×* Iᵢ vᵢ`, `Fᵢ = Σ_{k≥i} f_k`, `τᵢ = Sᵢᵀ Fᵢ`.
//! Moving q_j turns (or slides) bodies j..n rigidly about S_j, so
//! `∂S_k/∂q_j = S_j × S_k` and `∂I_k/∂q_j = S_j ×* I_k − I_k S_j ×` for
//! k ≥ j, which gives, with `βⱼ = Sⱼ × vⱼ₋₁`,
//! `αⱼ = −Sⱼ × aⱼ₋₁ + βⱼ × vⱼ₋₁`, `γⱼ = −2 βⱼ`,
//! the composites `Iᶜᵢ = Σ_{k≥i} I_k`, `Bᶜᵢ = Σ_{k≥i} B_k` with
//! `B_k x = I_k (v_k × x) − v_k ×* I_k x − x ×* I_k v_k`,
//! and `Pᵢ = Iᶜᵢ Sᵢ`, `Qᵢ = Bᶜᵢᵀ Sᵢ`:
//!
//! ```text
//! i ≥ j:  ∂τᵢ/∂q_j = Pᵢ·αⱼ + Qᵢ·βⱼ          ∂τᵢ/∂q̇_j = Pᵢ·γⱼ − Qᵢ·Sⱼ
//! i < j:  ∂τᵢ/∂q_j = Sᵢ·(Sⱼ ×* Fⱼ + Iᶜⱼ αⱼ + Bᶜⱼ βⱼ)
//!         ∂τᵢ/∂q̇_j = Sᵢ·(Iᶜⱼ γⱼ − Bᶜⱼ Sⱼ)
//! ```
//!
//! (for i ≥ j the rigid part `Sⱼ ×* Fᵢ` cancels against ∂Sᵢ/∂q_j).
//!
//! B reads only the angular part of x: with `I = [Ī, [c]×; −[c]×, m]`,
//! `v = [ω; u]` and momentum `I v = [k; p]`, expanding the three products
//! (and `[a]×[b]× − [b]×[a]× = [a × b]×`, `p = m u − c × ω`) leaves
//! `B [ξ; η] = [A ξ; 2 p × ξ]` with
//! `A = Ī[ω]× − [ω]×Ī + [c]×[u]× + [u]×[c]× + [k]×`, whose first four terms
//! are the symmetric `X + Xᵀ + u cᵀ + c uᵀ − 2 (c·u) 1`, `X = Ī [ω]×`. So
//! Bᶜ is a symmetric 3 × 3 sum and the subtree's momentum, `Qᵢ` has no
//! linear part, and each entry of ∂τ is two or four dot products of 6- and
//! 3-vectors: about 27 n² flops for the pair terms, besides some 600 flops
//! per body.
//!
//! # M⁻¹
//!
//! ABA run on all n unit torques at once, without velocity or gravity, in
//! base coordinates (so that no force or acceleration is transformed):
//! from the tip, `Uᵢ = Iᴬᵢ Sᵢ`, `Dᵢ = Sᵢᵀ Uᵢ`, row i of M⁻¹ (columns c ≥ i)
//! `= (δᵢ_c − Sᵢᵀ pᵢ[c]) / Dᵢ`, `pᵢ₋₁[c] = pᵢ[c] + Uᵢ M⁻¹ᵢ_c`,
//! `Iᴬᵢ₋₁ = Iᵢ₋₁ + Iᴬᵢ − Uᵢ Uᵢᵀ / Dᵢ`; then from the base,
//! `M⁻¹ᵢ_c −= Uᵢᵀ aᵢ₋₁[c] / Dᵢ`, `aᵢ[c] = aᵢ₋₁[c] + Sᵢ M⁻¹ᵢ_c`. Only the
//! upper triangle is computed (about 24 n² flops), then mirrored. Below 17
//! joints M is built from the composite inertias and inverted instead: a
//! dense inverse's 2 n³ flops are contiguous column updates that vectorise
//! well, and the passes' per-body 6 × 6 algebra does not.
//!
//! # Instruction sets
//!
//! The crate is built for baseline x86-64; each of the three runs whole
//! (the poses to base coordinates included) as one
//! `product::Kernel` compiled for the best instruction set of
//! the CPU (`product::dispatch`): at 3 joints AVX-512 shortens the ABA
//! derivatives by about a sixth against AVX2 + FMA and baseline code
//! (`docs/guide/speed.md`).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector6};

use crate::dynamics::product::{self, Kernel, Target};
use crate::dynamics::recursive::{self, Chain, Workspace};
use crate::spatial::{Force, Motion, RigidInertia, skew};

/// Scratch space for the derivatives, one entry per body (besides the
/// [`Workspace`] the base-coordinate poses go to).
#[derive(Debug, Clone)]
pub struct DerivativesWorkspace {
    /// Body velocities vᵢ and accelerations aᵢ in base coordinates.
    v: Vec<Motion>,
    a: Vec<Motion>,
    /// Body momenta Iᵢ vᵢ.
    momentum: Vec<Force>,
    /// Composite forces Fᵢ.
    f: Vec<Force>,
    /// αⱼ, βⱼ, γⱼ of the module documentation.
    alpha: Vec<Motion>,
    beta: Vec<Motion>,
    gamma: Vec<Motion>,
    /// Sᵢ, Pᵢ = Iᶜᵢ Sᵢ and the angular part of Qᵢ = Bᶜᵢᵀ Sᵢ by components:
    /// 6, 6 and 3 rows of n (row k holds component k for every i, `[ang;
    /// lin]`), so that the pair terms of a column are contiguous streams
    /// over i.
    s_rows: Vec<f64>,
    p_rows: Vec<f64>,
    q_rows: Vec<f64>,
    /// The columns above the diagonal: Sⱼ ×* Fⱼ + Iᶜⱼ αⱼ + Bᶜⱼ βⱼ and
    /// Iᶜⱼ γⱼ − Bᶜⱼ Sⱼ.
    w: Vec<Force>,
    z: Vec<Force>,
    /// Uᵢ and Dᵢ of the M⁻¹ pass.
    u: Vec<Vector6<f64>>,
    d: Vec<f64>,
    /// One 6-vector per column c of M⁻¹, as six rows of n (row k holds
    /// component k of every column): the bias forces pᵢ[c] from the tip,
    /// then the accelerations aᵢ[c] from the base.
    columns: Vec<f64>,
    /// The ABA acceleration, τ − C q̇ − G, and ∂τ/∂(q, q̇) at it (ABA
    /// derivatives).
    qdd: DVector<f64>,
    rhs: DVector<f64>,
    dtau_dq: DMatrix<f64>,
    dtau_dqd: DMatrix<f64>,
}

impl DerivativesWorkspace {
    /// Scratch space sized for `chain`.
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        DerivativesWorkspace {
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            momentum: vec![Force::zero(); n],
            f: vec![Force::zero(); n],
            alpha: vec![Motion::zero(); n],
            beta: vec![Motion::zero(); n],
            gamma: vec![Motion::zero(); n],
            s_rows: vec![0.0; 6 * n],
            p_rows: vec![0.0; 6 * n],
            q_rows: vec![0.0; 3 * n],
            w: vec![Force::zero(); n],
            z: vec![Force::zero(); n],
            u: vec![Vector6::zeros(); n],
            d: vec![0.0; n],
            columns: vec![0.0; 6 * n],
            qdd: DVector::zeros(n),
            rhs: DVector::zeros(n),
            dtau_dq: DMatrix::zeros(n, n),
            dtau_dqd: DMatrix::zeros(n, n),
        }
    }
}

/// `[ang; lin]` of a force.
#[inline]
fn force6(f: &Force) -> Vector6<f64> {
    Vector6::new(f.ang.x, f.ang.y, f.ang.z, f.lin.x, f.lin.y, f.lin.z)
}

/// `[ang; lin]` of a motion.
#[inline]
fn motion6(m: &Motion) -> Vector6<f64> {
    Vector6::new(m.ang.x, m.ang.y, m.ang.z, m.lin.x, m.lin.y, m.lin.z)
}

/// The 6 × 6 matrix of a rigid inertia acting on `[ω; v]`:
/// `[Ī, [c]×; −[c]×, m 1]`.
fn inertia_matrix(inertia: &RigidInertia) -> Matrix6<f64> {
    let c = skew(&inertia.first_moment);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&inertia.rotational);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&c);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-c));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * inertia.mass));
    out
}

/// The symmetric part of the angular block A of `B x = I (v × x) − v ×* I x
/// − x ×* I v`: `X + Xᵀ + u cᵀ + c uᵀ − 2 (c·u) 1`, `X = Ī [ω]×`.
#[inline(always)]
fn coupling_symmetric(inertia: &RigidInertia, v: &Motion) -> Matrix3<f64> {
    let x = inertia.rotational * skew(&v.ang);
    let (c, u) = (&inertia.first_moment, &v.lin);
    let outer = u * c.transpose();
    x + x.transpose() + outer + outer.transpose() - Matrix3::identity() * (2.0 * c.dot(u))
}

/// ∂τ/∂q into `dtau_dq` and ∂τ/∂q̇ into `dtau_dqd` of RNEA at (q, q̇, q̈).
pub fn rnea_derivatives(
    chain: &Chain,
    ws: &mut Workspace,
    dws: &mut DerivativesWorkspace,
    state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
    dtau_dq: &mut DMatrix<f64>,
    dtau_dqd: &mut DMatrix<f64>,
) {
    let (q, qd, qdd) = state;
    let n = chain.dof();
    debug_assert!(q.len() == n && qd.len() == n && qdd.len() == n);
    debug_assert!(dtau_dq.shape() == (n, n) && dtau_dqd.shape() == (n, n));
    let kernel = Call {
        chain,
        ws,
        dws,
        state,
        outputs: (dtau_dq, dtau_dqd),
    };
    product::dispatch(kernel);
}

/// [`rnea_derivatives`] (with RNEA's two outputs) or [`aba_derivatives`]
/// (with ABA's three) as a [`Kernel`](product::Kernel): the chain, its
/// scratch, the state (q, q̇ and q̈ or τ) and the outputs.
struct Call<'a, Outputs> {
    chain: &'a Chain,
    ws: &'a mut Workspace,
    dws: &'a mut DerivativesWorkspace,
    state: (&'a DVector<f64>, &'a DVector<f64>, &'a DVector<f64>),
    outputs: Outputs,
}

/// ∂τ/∂q and ∂τ/∂q̇.
type RneaOutputs<'a> = (&'a mut DMatrix<f64>, &'a mut DMatrix<f64>);

/// ∂q̈/∂q, ∂q̈/∂q̇ and M⁻¹.
type AbaOutputs<'a> = (
    &'a mut DMatrix<f64>,
    &'a mut DMatrix<f64>,
    &'a mut DMatrix<f64>,
);

impl Kernel for Call<'_, RneaOutputs<'_>> {
    type Output = ();
    #[inline(always)]
    fn run<T: Target>(self) {
        let (q, qd, qdd) = self.state;
        all_to_base(self.chain, self.ws, q);
        rnea_derivatives_in_base::<T>(self.chain, self.ws, self.dws, (qd, qdd), self.outputs);
    }
}

/// Every body's pose, axis and inertia in base coordinates into `ws`.
#[inline(always)]
fn all_to_base(chain: &Chain, ws: &mut Workspace, q: &DVector<f64>) {
    for i in 0..chain.dof() {
        recursive::to_base(chain, ws, q, i);
    }
}

/// [`rnea_derivatives`] with the poses, axes and inertias in base
/// coordinates already in `ws` ([`recursive::to_base`]).
#[inline(always)]
fn rnea_derivatives_in_base<T: Target>(
    chain: &Chain,
    ws: &Workspace,
    dws: &mut DerivativesWorkspace,
    state: (&DVector<f64>, &DVector<f64>),
    outputs: (&mut DMatrix<f64>, &mut DMatrix<f64>),
) {
    let (qd, qdd) = state;
    let (dtau_dq, dtau_dqd) = outputs;
    let n = chain.dof();
    // Base to tip: v, a, f.
    let mut v_parent = Motion::zero();
    let mut a_parent = chain.gravity_acceleration();
    for i in 0..n {
        let s = ws.s_world[i];
        let inertia = &ws.inertia_world[i];
        let v = v_parent + s * qd[i];
        let a = a_parent + v.cross_motion(&s) * qd[i] + s * qdd[i];
        let beta = s.cross_motion(&v_parent);
        dws.beta[i] = beta;
        dws.alpha[i] = beta.cross_motion(&v_parent) - s.cross_motion(&a_parent);
        dws.gamma[i] = beta * -2.0;
        let momentum = inertia.apply(&v);
        dws.f[i] = inertia.apply(&a) + v.cross_force(&momentum);
        dws.momentum[i] = momentum;
        dws.v[i] = v;
        dws.a[i] = a;
        v_parent = v;
        a_parent = a;
    }
    // Tip to base: composites and the per-joint vectors. Bᶜ is kept as
    // its angular block's symmetric part and the subtree's momentum [k; p]:
    // Bᶜ [ξ; η] = [(sym + [k]×) ξ; 2 p × ξ].
    let Some(&tip) = ws.inertia_world.last() else {
        return;
    };
    let mut composite = tip;
    let mut sym = Matrix3::zeros();
    let mut momentum = Force::zero();
    for i in (0..n).rev() {
        if i + 1 < n {
            let child = dws.f[i + 1];
            dws.f[i] += child;
            composite += ws.inertia_world[i];
        }
        sym += coupling_symmetric(&ws.inertia_world[i], &dws.v[i]);
        momentum += dws.momentum[i];
        let (k, p2) = (momentum.ang, momentum.lin * 2.0);
        let coupling = |x: &Motion| Force::new(sym * x.ang + k.cross(&x.ang), p2.cross(&x.ang));
        let s = ws.s_world[i];
        let p = composite.apply(&s);
        let q = sym * s.ang - k.cross(&s.ang) - p2.cross(&s.lin);
        let (s6, p6) = (motion6(&s), force6(&p));
        for c in 0..6 {
            dws.s_rows[c * n + i] = s6[c];
            dws.p_rows[c * n + i] = p6[c];
        }
        for c in 0..3 {
            dws.q_rows[c * n + i] = q[c];
        }
        dws.w[i] =
            s.cross_force(&dws.f[i]) + composite.apply(&dws.alpha[i]) + coupling(&dws.beta[i]);
        dws.z[i] = composite.apply(&dws.gamma[i]) - coupling(&s);
    }
    pair_terms::<T>(dws, (dtau_dq, dtau_dqd));
}

/// The pair terms of [`rnea_derivatives_in_base`], column by column, from
/// the per-joint vectors in `dws`.
#[inline(always)]
fn pair_terms<T: Target>(
    dws: &DerivativesWorkspace,
    outputs: (&mut DMatrix<f64>, &mut DMatrix<f64>),
) {
    let (dtau_dq, dtau_dqd) = outputs;
    let n = dtau_dq.nrows();
    let s_rows: [&[f64]; 6] = component_rows(&dws.s_rows, n);
    let p_rows: [&[f64]; 6] = component_rows(&dws.p_rows, n);
    let q_rows: [&[f64]; 3] = component_rows(&dws.q_rows, n);
    for j in 0..n {
        let (alpha, beta, gamma) = (
            motion6(&dws.alpha[j]),
            dws.beta[j].ang,
            motion6(&dws.gamma[j]),
        );
        let s_j = [s_rows[0][j], s_rows[1][j], s_rows[2][j]];
        let (w_j, z_j) = (force6(&dws.w[j]), force6(&dws.z[j]));
        let dq = &mut dtau_dq.as_mut_slice()[j * n..(j + 1) * n];
        let dqd = &mut dtau_dqd.as_mut_slice()[j * n..(j + 1) * n];
        let (dq_above, dq_below) = dq.split_at_mut(j);
        let (dqd_above, dqd_below) = dqd.split_at_mut(j);
        // i < j: Sᵢ·wⱼ and Sᵢ·zⱼ.
        // (Arrays written out: `map` here was an out-of-line call per column.)
        let s = [
            &s_rows[0][..j],
            &s_rows[1][..j],
            &s_rows[2][..j],
            &s_rows[3][..j],
            &s_rows[4][..j],
            &s_rows[5][..j],
        ];
        for i in 0..j {
            let s_i = [s[0][i], s[1][i], s[2][i], s[3][i], s[4][i], s[5][i]];
            dq_above[i] = dot6::<T>(&w_j, s_i);
            dqd_above[i] = dot6::<T>(&z_j, s_i);
        }
        // i ≥ j: Pᵢ·αⱼ + Qᵢ·βⱼ and Pᵢ·γⱼ − Qᵢ·Sⱼ.
        let p = [
            &p_rows[0][j..],
            &p_rows[1][j..],
            &p_rows[2][j..],
            &p_rows[3][j..],
            &p_rows[4][j..],
            &p_rows[5][j..],
        ];
        let q = [&q_rows[0][j..], &q_rows[1][j..], &q_rows[2][j..]];
        for i in 0..n - j {
            let p_i = [p[0][i], p[1][i], p[2][i], p[3][i], p[4][i], p[5][i]];
            let mut out_q = dot6::<T>(&alpha, p_i);
            let mut out_qd = dot6::<T>(&gamma, p_i);
            for c in 0..3 {
                out_q = T::madd(out_q, beta[c], q[c][i]);
                out_qd = T::madd(out_qd, -s_j[c], q[c][i]);
            }
            dq_below[i] = out_q;
            dqd_below[i] = out_qd;
        }
    }
}

/// The R component rows of `data` (R × n, row-major).
#[inline(always)]
fn component_rows<const R: usize>(data: &[f64], n: usize) -> [&[f64]; R] {
    std::array::from_fn(|k| &data[k * n..(k + 1) * n])
}

/// M⁻¹(q) into `minv` (both triangles), in O(n²).
pub fn minverse(
    chain: &Chain,
    ws: &mut Workspace,
    dws: &mut DerivativesWorkspace,
    q: &DVector<f64>,
    minv: &mut DMatrix<f64>,
) {
    let n = chain.dof();
    debug_assert!(q.len() == n && minv.shape() == (n, n));
    let kernel = Minverse {
        chain,
        ws,
        dws,
        q,
        minv,
    };
    product::dispatch(kernel);
}

/// [`minverse`] as a [`Kernel`](product::Kernel).
struct Minverse<'a> {
    chain: &'a Chain,
    ws: &'a mut Workspace,
    dws: &'a mut DerivativesWorkspace,
    q: &'a DVector<f64>,
    minv: &'a mut DMatrix<f64>,
}

impl Kernel for Minverse<'_> {
    type Output = ();
    #[inline(always)]
    fn run<T: Target>(self) {
        all_to_base(self.chain, self.ws, self.q);
        minverse_in_base::<T>(self.ws, self.dws, self.minv);
    }
}

/// [`minverse`] with the axes and inertias in base coordinates already in
/// `ws` ([`recursive::to_base`]): below [`ARTICULATED_FROM`] joints by
/// inverting M, from there by the articulated-body passes.
#[inline(always)]
fn minverse_in_base<T: Target>(
    ws: &Workspace,
    dws: &mut DerivativesWorkspace,
    minv: &mut DMatrix<f64>,
) {
    if minv.nrows() < ARTICULATED_FROM {
        minverse_dense::<T>(ws, minv);
    } else {
        minverse_articulated::<T>(ws, dws, minv);
    }
}

/// From this many joints M⁻¹ is computed by the articulated-body passes
/// (about 24 n² + 380 n flops, the poses to base coordinates included);
/// below, M is built from the composite inertias and inverted by sweeps
/// (about 2 n³ + 6.5 n² + 240 n). The sweeps' time against the passes'
/// (`testspeed`, random chains, AVX-512): 0.72× at 12 joints, 0.77× at 16,
/// 1.04× at 18, 0.98× at 20, 1.07× at 24, 1.9× at 48
/// (`docs/guide/speed.md`).
const ARTICULATED_FROM: usize = 17;

/// M⁻¹ as the inverse of M, with M from the composite inertias in base
/// coordinates (`recursive::mass_matrix_in_base`), inverted in place by
/// Gauss–Jordan sweeps (no pivoting: M is positive definite, so every
/// pivot, a Schur complement, is).
#[inline(always)]
fn minverse_dense<T: Target>(ws: &Workspace, minv: &mut DMatrix<f64>) {
    let n = minv.nrows();
    recursive::mass_matrix_in_base(ws, minv);
    // Sweeping every pivot of M leaves −M⁻¹. Sweeping pivot k: column j ≠
    // k becomes aⱼ − (aₖⱼ / aₖₖ) aₖ (then entry k of it aₖⱼ / aₖₖ), column
    // k becomes aₖ / aₖₖ (then entry k −1 / aₖₖ): n² steps of contiguous
    // column updates per pivot, which the compiler vectorises.
    let a = minv.as_mut_slice();
    for k in 0..n {
        let (before, rest) = a.split_at_mut(k * n);
        let (pivot_column, after) = rest.split_at_mut(n);
        let inverse = 1.0 / pivot_column[k];
        for column in before.chunks_exact_mut(n).chain(after.chunks_exact_mut(n)) {
            let factor = column[k] * inverse;
            for (x, &p) in column.iter_mut().zip(pivot_column.iter()) {
                *x = T::madd(*x, -factor, p);
            }
            column[k] = factor;
        }
        for x in pivot_column.iter_mut() {
            *x *= inverse;
        }
        pivot_column[k] = -inverse;
    }
    for x in a.iter_mut() {
        *x = -*x;
    }
    // Each sweep keeps the matrix symmetric but for rounding.
    minv.fill_upper_triangle_with_lower_triangle();
}

/// [`minverse_in_base`] by the articulated-body passes.
///
/// Row i of the upper triangle is written as column i of the lower one
/// (contiguous), and the six components of the per-column vectors pᵢ[c],
/// aᵢ[c] are kept as six rows of n (`dws.columns`), so that each pass over
/// c is six contiguous streams the compiler vectorises across c.
#[inline(always)]
fn minverse_articulated<T: Target>(
    ws: &Workspace,
    dws: &mut DerivativesWorkspace,
    minv: &mut DMatrix<f64>,
) {
    let n = minv.nrows();
    if n == 0 {
        return;
    }
    let out = minv.as_mut_slice();
    // Tip to base.
    let mut articulated = Matrix6::zeros();
    dws.columns.fill(0.0);
    let mut p = six_rows(&mut dws.columns, n);
    for i in (0..n).rev() {
        articulated += inertia_matrix(&ws.inertia_world[i]);
        let s = motion6(&ws.s_world[i]);
        let u = articulated * s;
        let d = s.dot(&u);
        let row_scale = 1.0 / d;
        let row = &mut out[i * n + i..(i + 1) * n];
        row[0] = row_scale;
        let [p0, p1, p2, p3, p4, p5] = &mut p;
        let (p0, p1, p2, p3, p4, p5) = (
            &mut p0[i..],
            &mut p1[i..],
            &mut p2[i..],
            &mut p3[i..],
            &mut p4[i..],
            &mut p5[i..],
        );
        // Column i: p[i] is zero here (rows below i touch columns ≥ their own).
        p0[0] += u[0] * row_scale;
        p1[0] += u[1] * row_scale;
        p2[0] += u[2] * row_scale;
        p3[0] += u[3] * row_scale;
        p4[0] += u[4] * row_scale;
        p5[0] += u[5] * row_scale;
        let len = n - i;
        for c in 1..len {
            let dot = dot6::<T>(&s, [p0[c], p1[c], p2[c], p3[c], p4[c], p5[c]]);
            let m = -dot * row_scale;
            row[c] = m;
            p0[c] = T::madd(p0[c], u[0], m);
            p1[c] = T::madd(p1[c], u[1], m);
            p2[c] = T::madd(p2[c], u[2], m);
            p3[c] = T::madd(p3[c], u[3], m);
            p4[c] = T::madd(p4[c], u[4], m);
            p5[c] = T::madd(p5[c], u[5], m);
        }
        articulated.ger(-row_scale, &u, &u, 1.0);
        dws.u[i] = u;
        dws.d[i] = d;
    }
    // Base to tip.
    dws.columns.fill(0.0);
    let mut a = six_rows(&mut dws.columns, n);
    for i in 0..n {
        let s = motion6(&ws.s_world[i]);
        let (u, row_scale) = (dws.u[i], 1.0 / dws.d[i]);
        let len = n - i;
        let row = &mut out[i * n + i..(i + 1) * n];
        let [a0, a1, a2, a3, a4, a5] = &mut a;
        let (a0, a1, a2, a3, a4, a5) = (
            &mut a0[i..],
            &mut a1[i..],
            &mut a2[i..],
            &mut a3[i..],
            &mut a4[i..],
            &mut a5[i..],
        );
        for c in 0..len {
            let dot = dot6::<T>(&u, [a0[c], a1[c], a2[c], a3[c], a4[c], a5[c]]);
            let m = row[c] - dot * row_scale;
            row[c] = m;
            a0[c] = T::madd(a0[c], s[0], m);
            a1[c] = T::madd(a1[c], s[1], m);
            a2[c] = T::madd(a2[c], s[2], m);
            a3[c] = T::madd(a3[c], s[3], m);
            a4[c] = T::madd(a4[c], s[4], m);
            a5[c] = T::madd(a5[c], s[5], m);
        }
    }
    minv.fill_upper_triangle_with_lower_triangle();
}

/// `x · y` of 6-vectors, in order.
#[inline(always)]
fn dot6<T: Target>(x: &Vector6<f64>, y: [f64; 6]) -> f64 {
    let mut sum = x[0] * y[0];
    for k in 1..6 {
        sum = T::madd(sum, x[k], y[k]);
    }
    sum
}

/// The six component rows of `columns` (6 × n, row-major).
#[inline(always)]
fn six_rows(columns: &mut [f64], n: usize) -> [&mut [f64]; 6] {
    let (r0, rest) = columns.split_at_mut(n);
    let (r1, rest) = rest.split_at_mut(n);
    let (r2, rest) = rest.split_at_mut(n);
    let (r3, rest) = rest.split_at_mut(n);
    let (r4, r5) = rest.split_at_mut(n);
    [r0, r1, r2, r3, r4, &mut r5[..n]]
}

/// ∂q̈/∂q into `dqdd_dq`, ∂q̈/∂q̇ into `dqdd_dqd` and ∂q̈/∂τ = M⁻¹ into
/// `minv` of ABA at (q, q̇, τ): `−M⁻¹ ∂τ/∂(q, q̇)` at q̈ = ABA(q, q̇, τ).
/// One pass to base coordinates serves all: M⁻¹ first, then q̈ = M⁻¹ (τ −
/// C q̇ − G) from the nonlinear effects in base coordinates (ABA's value
/// to rounding), then ∂τ at q̈.
pub fn aba_derivatives(
    chain: &Chain,
    ws: &mut Workspace,
    dws: &mut DerivativesWorkspace,
    state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
    outputs: (&mut DMatrix<f64>, &mut DMatrix<f64>, &mut DMatrix<f64>),
) {
    let (q, qd, tau) = state;
    let (dqdd_dq, dqdd_dqd, minv) = outputs;
    let n = chain.dof();
    debug_assert!(q.len() == n && qd.len() == n && tau.len() == n);
    let kernel = Call {
        chain,
        ws,
        dws,
        state,
        outputs: (dqdd_dq, dqdd_dqd, minv),
    };
    product::dispatch(kernel);
}

impl Kernel for Call<'_, AbaOutputs<'_>> {
    type Output = ();
    #[inline(always)]
    fn run<T: Target>(self) {
        let Call {
            chain,
            ws,
            dws,
            state,
            outputs,
        } = self;
        let (q, qd, tau) = state;
        let (dqdd_dq, dqdd_dqd, minv) = outputs;
        let n = chain.dof();
        all_to_base(chain, ws, q);
        minverse_in_base::<T>(ws, dws, minv);
        let mut qdd = std::mem::take(&mut dws.qdd);
        let mut dtau_dq = std::mem::take(&mut dws.dtau_dq);
        let mut dtau_dqd = std::mem::take(&mut dws.dtau_dqd);
        // τ − C q̇ − G into qdd, then q̈ = M⁻¹ of it, column by column.
        nonlinear_effects_in_base(chain, ws, dws, qd, &mut qdd);
        for (x, t) in qdd.iter_mut().zip(tau.iter()) {
            *x = t - *x;
        }
        let rhs = &mut dws.rhs;
        rhs.copy_from(&qdd);
        qdd.fill(0.0);
        for (column, r) in minv.as_slice().chunks_exact(n.max(1)).zip(rhs.iter()) {
            for (x, m) in qdd.iter_mut().zip(column) {
                *x += m * r;
            }
        }
        rnea_derivatives_in_base::<T>(chain, ws, dws, (qd, &qdd), (&mut dtau_dq, &mut dtau_dqd));
        minus_products(minv, (&dtau_dq, &dtau_dqd), (dqdd_dq, dqdd_dqd));
        dws.qdd = qdd;
        dws.dtau_dq = dtau_dq;
        dws.dtau_dqd = dtau_dqd;
    }
}

/// C(q, q̇) q̇ + G(q) into `out` by RNEA in base coordinates (poses, axes
/// and inertias already in `ws`), q̈ = 0; `dws.v`, `dws.a`, `dws.f` are
/// scratch.
#[inline(always)]
fn nonlinear_effects_in_base(
    chain: &Chain,
    ws: &Workspace,
    dws: &mut DerivativesWorkspace,
    qd: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let n = chain.dof();
    let mut v = Motion::zero();
    let mut a = chain.gravity_acceleration();
    for i in 0..n {
        let s = ws.s_world[i];
        let inertia = &ws.inertia_world[i];
        v += s * qd[i];
        a += v.cross_motion(&s) * qd[i];
        dws.f[i] = inertia.apply(&a) + v.cross_force(&inertia.apply(&v));
    }
    let mut total = Force::zero();
    for i in (0..n).rev() {
        total += dws.f[i];
        out[i] = ws.s_world[i].dot(&total);
    }
}

/// Below this many joints [`minus_products`] is one sweep over A for both
/// products (the arm's ABA derivatives: ~770 ns with it, ~830 ns through the
/// kernel's calls down the instruction sets; testspeed, same sitting).
const SMALL_PRODUCTS_BELOW: usize = 8;

/// `out.0 = −A B.0` and `out.1 = −A B.1` for n × n matrices, by the
/// register-blocked product of [`product`](super::product) (which does not
/// allocate, unlike nalgebra's `gemm` through `matrixmultiply`).
#[inline(always)]
fn minus_products(
    a: &DMatrix<f64>,
    b: (&DMatrix<f64>, &DMatrix<f64>),
    out: (&mut DMatrix<f64>, &mut DMatrix<f64>),
) {
    let n = a.nrows();
    if n >= SMALL_PRODUCTS_BELOW {
        product::minus_product(n, a.as_slice(), b.0.as_slice(), out.0.as_mut_slice());
        product::minus_product(n, a.as_slice(), b.1.as_slice(), out.1.as_mut_slice());
        return;
    }
    // Small: both products in one sweep over A, column by column as sums of
    // A's columns (each entry summed over k in order, as the kernel does).
    let (a, b0, b1) = (a.as_slice(), b.0.as_slice(), b.1.as_slice());
    let (out0, out1) = (out.0.as_mut_slice(), out.1.as_mut_slice());
    for ((o0, o1), (c0, c1)) in out0
        .chunks_exact_mut(n)
        .zip(out1.chunks_exact_mut(n))
        .zip(b0.chunks_exact(n).zip(b1.chunks_exact(n)))
    {
        o0.fill(0.0);
        o1.fill(0.0);
        for ((column, &x0), &x1) in a.chunks_exact(n).zip(c0).zip(c1) {
            for ((y0, y1), m) in o0.iter_mut().zip(o1.iter_mut()).zip(column) {
                *y0 -= x0 * m;
                *y1 -= x1 * m;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::kernel_tests::{max_abs, random_chain, random_vector};
    use crate::dynamics::product::{FORCED, Isa};
    use crate::rng::SplitMix64;

    /// The RNEA derivatives, M⁻¹ and the ABA derivatives of `chain` at one
    /// state, with [`product::dispatch`] compiled for `isa`.
    fn all_with(isa: Isa, chain: &Chain, state: &[DVector<f64>; 3]) -> [DMatrix<f64>; 6] {
        FORCED.set(Some(isa));
        let n = chain.dof();
        let (mut ws, mut dws) = (Workspace::new(chain), DerivativesWorkspace::new(chain));
        let mut out: [DMatrix<f64>; 6] = std::array::from_fn(|_| DMatrix::zeros(n, n));
        let [q, qd, x] = state;
        let [a, b, c, d, e, f] = &mut out;
        rnea_derivatives(chain, &mut ws, &mut dws, (q, qd, x), a, b);
        minverse(chain, &mut ws, &mut dws, q, c);
        aba_derivatives(chain, &mut ws, &mut dws, (q, qd, x), (d, e, f));
        FORCED.set(None);
        out
    }

    /// max over entries of (|a| |b|)ᵢⱼ: the size of the terms summed in a b.
    fn product_scale(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
        max_abs(&(a.abs() * b.abs()))
    }

    #[test]
    fn every_instruction_set_computes_the_same_derivatives() {
        // The derivatives run as AVX-512, AVX2 + FMA or baseline code; this
        // CPU takes one of them, the test all it can run. Fused and unfused
        // steps round differently. ∂τ/∂q and ∂τ/∂q̇ are sums of O(n) terms
        // of their own scale: measured ≤ 2.5e-15 of their largest entry,
        // asserted 1e-13. M⁻¹ is an inverse, each within about κ(M) n ε of
        // the exact one: 1e-13 + κ(M) n ε asserted (measured ≤ 1.2e-14, at
        // 12 joints, κ 4.6e3). ∂q̈/∂(q, q̇) = −M⁻¹ ∂τ sum
        // terms up to (|M⁻¹| |∂τ|)ᵢⱼ, which on these chains exceed the
        // result's largest entry by about 1e3: each differs by at most 2γₙ
        // of that scale (the product's bound) plus what its inputs differ
        // by, so 16 n ε of it is asserted (∂q̈/∂q̇: measured ≤ 6.4e-16).
        // ∂τ/∂q also depends on q̈, which is solved, M⁻¹ (τ − b): the two
        // q̈ differ by up to the forward error of a solve, κ(M) n ε
        // relative, and so may ∂q̈/∂q, for which 16 n ε + κ(M) n ε is
        // asserted (measured 0.003–0.015 κ(M) ε from 12 joints, κ 3e3–9e4).
        // A wrong lane, block edge or left-over row is off by O(1).
        let mut rng = SplitMix64::new(2800);
        for (k, n) in [3, 6, 12, 13, 24, 31, 48].into_iter().enumerate() {
            let arm = random_chain(n, 2810 + k as u64);
            let chain = Chain::new(&arm);
            let state = [
                random_vector(&mut rng, n, -2.0, 2.0),
                random_vector(&mut rng, n, -1.0, 1.0),
                random_vector(&mut rng, n, -1.0, 1.0),
            ];
            let baseline = all_with(Isa::Baseline, &chain, &state);
            // ∂τ at ABA's q̈, for the scale of the products' terms.
            FORCED.set(Some(Isa::Baseline));
            let (mut ws, mut dws) = (Workspace::new(&chain), DerivativesWorkspace::new(&chain));
            let mut qdd = DVector::zeros(n);
            recursive::aba(&chain, &mut ws, &state[0], &state[1], &state[2], &mut qdd);
            let (mut dq, mut dqd) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            let at = (&state[0], &state[1], &qdd);
            rnea_derivatives(&chain, &mut ws, &mut dws, at, &mut dq, &mut dqd);
            FORCED.set(None);
            let minv = &baseline[2];
            let mut m = DMatrix::zeros(n, n);
            recursive::crba(&chain, &mut ws, &state[0], &mut m);
            let eigenvalues = m.symmetric_eigenvalues();
            let condition = eigenvalues.max() / eigenvalues.min();
            let scales = [product_scale(minv, &dq), product_scale(minv, &dqd)];
            for isa in [Isa::Avx2Fma, Isa::Avx512] {
                if !isa.available() {
                    continue;
                }
                let other = all_with(isa, &chain, &state);
                for (j, (x, y)) in baseline.iter().zip(&other).enumerate() {
                    let gap = max_abs(&(x - y));
                    let n_eps = n as f64 * f64::EPSILON;
                    let (scale, bound) = match j {
                        3 => (scales[0], (16.0 + condition) * n_eps),
                        4 => (scales[1], 16.0 * n_eps),
                        2 | 5 => (max_abs(x), 1e-13 + condition * n_eps),
                        _ => (max_abs(x), 1e-13),
                    };
                    let rel = gap / scale.max(f64::MIN_POSITIVE);
                    eprintln!(
                        "{n} joints (κ {condition:.1e}), {isa:?}, output {j}: {rel:.2e} of its scale"
                    );
                    assert!(rel <= bound, "{n} joints, {isa:?}, output {j}: {rel:e}");
                }
            }
        }
    }
}
