//! Code compiled for several x86-64 instruction sets and chosen at run time,
//! and `C = −A B` for square column-major matrices, without allocating: the
//! two n³ products −M⁻¹ ∂τ/∂(q, q̇) of the ABA derivatives.
//!
//! The crate is built for baseline x86-64 (SSE2, no FMA). A [`Kernel`] is
//! written once, generic over a [`Target`] (whether `acc + a b` rounds once
//! or twice), with `#[inline(always)]` loops the compiler vectorises;
//! [`dispatch`] runs it inside a `#[target_feature]` function for AVX-512
//! or AVX2 + FMA when the CPU has them (`is_x86_feature_detected!`, a
//! cached atomic load), else as baseline code. The `unsafe` is the call of
//! those functions, after the detection has said the CPU has the features,
//! and the product's unaligned vector loads and stores of slices whose
//! length has been checked.
//!
//! nalgebra's `gemm` hands matrices above 4 columns to `matrixmultiply`,
//! which allocates its packing buffers on every call; at the sizes here
//! (n ≤ the joint cap, A and B together in L1/L2) packing buys nothing
//! anyway. So the product is computed in register blocks: an MR × NR block
//! of C is held in accumulators over the whole of k (A's column k is
//! contiguous, B's entries are broadcast), and written once. MR × NR is
//! chosen per instruction set so that the accumulators, one column of A and
//! a broadcast fill the vector registers: 24 × 8 (24 zmm) under AVX-512, 8
//! × 6 (12 ymm) under AVX2 + FMA, 4 × 4 (8 xmm) on baseline x86-64. The
//! columns left over form one narrower block, the rows left over bands of
//! fewer vectors, then of the next narrower instruction set's vectors
//! (AVX-512 → AVX2 → SSE2 → scalars). The block is written with
//! each instruction set's intrinsics, one source instantiated three times by
//! a macro: left to the vectoriser, its accumulators were spilled to the
//! stack in one build and not in another.
//!
//! Every entry of C is `s −= aᵢₖ bₖⱼ` over k in order 0..n from s = 0, as a
//! plain triple loop does; with FMA each step rounds once instead of twice
//! (the rows left to SSE2 or scalars twice),
//! so the results differ from the plain loop by at most 2 γₙ Σₖ |aᵢₖ bₖⱼ|
//! (both are within γₙ of the exact sum) and are bit-identical to it
//! without FMA.

/// An instruction set a [`Kernel`] is compiled for: how one step `acc + a
/// b` is evaluated (fused, one rounding, or not).
pub(crate) trait Target {
    /// `acc + a b`.
    fn madd(acc: f64, a: f64, b: f64) -> f64;
}

/// A computation written once for every [`Target`].
pub(crate) trait Kernel {
    type Output;
    /// The computation compiled for `T` (to be `#[inline(always)]`, so that
    /// it is compiled inside the `#[target_feature]` entry).
    fn run<T: Target>(self) -> Self::Output;
}

/// Baseline code: `acc + a b` rounded twice (baseline x86-64 has no FMA
/// instruction; `mul_add` there is a library call).
pub(crate) struct Baseline;

impl Target for Baseline {
    #[inline(always)]
    fn madd(acc: f64, a: f64, b: f64) -> f64 {
        acc + a * b
    }
}

/// AVX2 + FMA, or AVX-512: `acc + a b` rounded once.
#[cfg(target_arch = "x86_64")]
pub(crate) struct Fused;

#[cfg(target_arch = "x86_64")]
impl Target for Fused {
    #[inline(always)]
    fn madd(acc: f64, a: f64, b: f64) -> f64 {
        a.mul_add(b, acc)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn run_avx512<K: Kernel>(kernel: K) -> K::Output {
    kernel.run::<Fused>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2<K: Kernel>(kernel: K) -> K::Output {
    kernel.run::<Fused>()
}

/// The register-blocked `c −= a b` (c zero on entry: every block starts
/// from zero accumulators) for one instruction set, as a module with a
/// `minus_product(n, a, b, c)`: vectors of `$lanes` doubles, row bands of
/// `$mv` vectors and `$nr` columns, the rows left over by bands of fewer
/// vectors, then one at a time in scalars. Written with the instruction
/// set's intrinsics (not left to the vectoriser, which does not always
/// keep a block's accumulators in registers).
#[cfg(target_arch = "x86_64")]
macro_rules! register_blocked {
    (
        $module:ident, $features:literal, $vector:ty, $lanes:literal, $mv:literal, $nr:literal,
        load $load:ident, store $store:ident, splat $splat:ident, zero $zero:ident,
        nmadd |$x:ident, $y:ident, $acc:ident| $nmadd:expr,
        rest $rest:path $(,)?
    ) => {
        mod $module {
            #[allow(unused_imports)]
            use std::arch::x86_64::*;

            /// The block of c at rows `i0..i0 + MV lanes`, columns `j0..j0
            /// + NR`, accumulated over all k and stored once.
            #[target_feature(enable = $features)]
            fn block<const MV: usize, const NR: usize>(
                n: usize,
                a: &[f64],
                b: &[f64],
                c: &mut [f64],
                i0: usize,
                j0: usize,
            ) {
                let mut acc = [[$zero(); MV]; NR];
                let b_columns: [&[f64]; NR] =
                    std::array::from_fn(|col| &b[(j0 + col) * n..(j0 + col + 1) * n]);
                for (k, a_column) in a.chunks_exact(n).enumerate() {
                    let rows = &a_column[i0..i0 + MV * $lanes];
                    let mut a_k = [$zero(); MV];
                    for (v, slot) in a_k.iter_mut().enumerate() {
                        // SAFETY: `rows` holds MV lanes-wide vectors; loadu has
                        // no alignment requirement.
                        *slot = unsafe { $load(rows[v * $lanes..].as_ptr()) };
                    }
                    for (acc_col, b_col) in acc.iter_mut().zip(&b_columns) {
                        let $y = $splat(b_col[k]);
                        for (slot, &$x) in acc_col.iter_mut().zip(&a_k) {
                            let $acc = *slot;
                            *slot = $nmadd;
                        }
                    }
                }
                for (col, acc_col) in acc.iter().enumerate() {
                    let out = &mut c[(j0 + col) * n + i0..(j0 + col) * n + i0 + MV * $lanes];
                    for (v, &value) in acc_col.iter().enumerate() {
                        // SAFETY: `out` holds MV lanes-wide vectors; storeu has
                        // no alignment requirement.
                        unsafe { $store(out[v * $lanes..].as_mut_ptr(), value) };
                    }
                }
            }

            /// Every column of the rows `i0..i0 + MV lanes`: NR at a time,
            /// then the rest as one block.
            #[target_feature(enable = $features)]
            fn row_band<const MV: usize>(n: usize, a: &[f64], b: &[f64], c: &mut [f64], i0: usize) {
                let mut j = 0;
                while j + $nr <= n {
                    block::<MV, $nr>(n, a, b, c, i0, j);
                    j += $nr;
                }
                match n - j {
                    0 => {}
                    1 => block::<MV, 1>(n, a, b, c, i0, j),
                    2 => block::<MV, 2>(n, a, b, c, i0, j),
                    3 => block::<MV, 3>(n, a, b, c, i0, j),
                    4 => block::<MV, 4>(n, a, b, c, i0, j),
                    5 => block::<MV, 5>(n, a, b, c, i0, j),
                    6 => block::<MV, 6>(n, a, b, c, i0, j),
                    _ => block::<MV, 7>(n, a, b, c, i0, j),
                }
            }

            /// Rows `from..n` of `c = −a b`, n × n column-major; the rows
            /// too few for one vector by `$rest` (narrower vectors, or
            /// scalars).
            #[target_feature(enable = $features)]
            pub(super) fn minus_product_rows(
                n: usize,
                a: &[f64],
                b: &[f64],
                c: &mut [f64],
                from: usize,
            ) {
                let mut i = from;
                while i + $mv * $lanes <= n {
                    row_band::<$mv>(n, a, b, c, i);
                    i += $mv * $lanes;
                }
                while i + $lanes <= n {
                    // Fewer vectors: at most $mv − 1 bands, the largest first.
                    let vectors = ((n - i) / $lanes).min($mv - 1);
                    match vectors {
                        1 => row_band::<1>(n, a, b, c, i),
                        _ => row_band::<2>(n, a, b, c, i),
                    }
                    i += vectors.min(2) * $lanes;
                }
                if i < n {
                    $rest(n, a, b, c, i);
                }
            }
        }
    };
}

#[cfg(target_arch = "x86_64")]
register_blocked!(
    avx512, "avx512f,avx2,fma", __m512d, 8, 3, 8,
    load _mm512_loadu_pd, store _mm512_storeu_pd, splat _mm512_set1_pd, zero _mm512_setzero_pd,
    nmadd |a, b, acc| _mm512_fnmadd_pd(a, b, acc),
    rest super::avx2::minus_product_rows,
);

#[cfg(target_arch = "x86_64")]
register_blocked!(
    avx2, "avx2,fma", __m256d, 4, 2, 6,
    load _mm256_loadu_pd, store _mm256_storeu_pd, splat _mm256_set1_pd, zero _mm256_setzero_pd,
    nmadd |a, b, acc| _mm256_fnmadd_pd(a, b, acc),
    rest super::sse2::minus_product_rows,
);

#[cfg(target_arch = "x86_64")]
register_blocked!(
    sse2, "sse2", __m128d, 2, 2, 4,
    load _mm_loadu_pd, store _mm_storeu_pd, splat _mm_set1_pd, zero _mm_setzero_pd,
    nmadd |a, b, acc| _mm_sub_pd(acc, _mm_mul_pd(a, b)),
    rest super::scalar_rows,
);

/// Rows `from..n` of `c = −a b` (n × n, column-major), column by column as
/// sums of A's columns, each step rounded twice: the rows left over by the
/// SSE2 product, and the whole product on other architectures.
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
fn scalar_rows(n: usize, a: &[f64], b: &[f64], c: &mut [f64], from: usize) {
    for (c_column, b_column) in c.chunks_exact_mut(n).zip(b.chunks_exact(n)) {
        let out = &mut c_column[from..];
        out.fill(0.0);
        for (a_column, &b_kj) in a.chunks_exact(n).zip(b_column) {
            for (slot, &a_ik) in out.iter_mut().zip(&a_column[from..]) {
                *slot -= a_ik * b_kj;
            }
        }
    }
}

/// The instruction sets a [`Kernel`] is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Isa {
    Avx512,
    Avx2Fma,
    Baseline,
}

impl Isa {
    /// The best one this CPU has.
    pub(crate) fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx512f")
                && is_x86_feature_detected!("avx2")
                && is_x86_feature_detected!("fma")
            {
                return Isa::Avx512;
            }
            if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
                return Isa::Avx2Fma;
            }
        }
        Isa::Baseline
    }

    /// Whether this CPU can run code compiled for it.
    #[cfg(test)]
    pub(crate) fn available(self) -> bool {
        match self {
            Isa::Baseline => true,
            Isa::Avx2Fma => matches!(Isa::detect(), Isa::Avx2Fma | Isa::Avx512),
            Isa::Avx512 => Isa::detect() == Isa::Avx512,
        }
    }
}

/// `kernel` compiled for the best instruction set of this CPU (in tests,
/// the one [`FORCED`] names, if it does).
pub(crate) fn dispatch<K: Kernel>(kernel: K) -> K::Output {
    #[cfg(test)]
    let isa = FORCED.get().unwrap_or_else(Isa::detect);
    #[cfg(not(test))]
    let isa = Isa::detect();
    dispatch_to(isa, kernel)
}

#[cfg(test)]
thread_local! {
    /// The instruction set [`dispatch`] compiles for on this thread, so that
    /// the tests reach the paths this CPU would not take.
    pub(crate) static FORCED: std::cell::Cell<Option<Isa>> = const { std::cell::Cell::new(None) };
}

/// `kernel` compiled for `isa`, or for the best one this CPU has below it.
pub(crate) fn dispatch_to<K: Kernel>(isa: Isa, kernel: K) -> K::Output {
    let best = Isa::detect();
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `detect` has seen avx512f, avx2 and fma on this CPU.
        Isa::Avx512 if best == Isa::Avx512 => unsafe { run_avx512(kernel) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `detect` has seen avx2 and fma on this CPU.
        Isa::Avx2Fma | Isa::Avx512 if best != Isa::Baseline => unsafe { run_avx2(kernel) },
        _ => kernel.run::<Baseline>(),
    }
}

/// `c = −a b` for n × n column-major slices (`a.len() == b.len() ==
/// c.len() == n²`), with the best instruction set of this CPU.
pub(crate) fn minus_product(n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    minus_product_with(Isa::detect(), n, a, b, c);
}

/// [`minus_product`] compiled for `isa`, or for the best one this CPU has
/// below it.
pub(crate) fn minus_product_with(isa: Isa, n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    assert!(a.len() == n * n && b.len() == n * n && c.len() == n * n);
    if n == 0 {
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        let best = Isa::detect();
        match isa {
            // SAFETY: `detect` has seen avx512f, avx2 and fma on this CPU.
            Isa::Avx512 if best == Isa::Avx512 => unsafe {
                avx512::minus_product_rows(n, a, b, c, 0)
            },
            // SAFETY: `detect` has seen avx2 and fma on this CPU.
            Isa::Avx2Fma | Isa::Avx512 if best != Isa::Baseline => unsafe {
                avx2::minus_product_rows(n, a, b, c, 0)
            },
            // SAFETY: SSE2 is part of baseline x86-64.
            _ => unsafe { sse2::minus_product_rows(n, a, b, c, 0) },
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = isa;
        scalar_rows(n, a, b, c, 0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// `−a b` by the plain triple loop, `s −= aᵢₖ bₖⱼ` for k in order from
    /// s = 0, each step rounded twice.
    fn plain(n: usize, a: &[f64], b: &[f64]) -> Vec<f64> {
        let mut c = vec![0.0; n * n];
        for j in 0..n {
            for i in 0..n {
                let mut s = 0.0;
                for k in 0..n {
                    s -= a[k * n + i] * b[j * n + k];
                }
                c[j * n + i] = s;
            }
        }
        c
    }

    #[test]
    fn the_blocked_product_equals_the_plain_triple_loop() {
        let mut rng = SplitMix64::new(28);
        for n in [1usize, 2, 3, 5, 7, 9, 12, 24, 25, 48, 49] {
            let a: Vec<f64> = (0..n * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let b: Vec<f64> = (0..n * n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let expected = plain(n, &a, &b);
            for isa in [Isa::Baseline, Isa::Avx2Fma, Isa::Avx512] {
                if !isa.available() {
                    continue;
                }
                let mut c = vec![f64::NAN; n * n];
                minus_product_with(isa, n, &a, &b, &mut c);
                for j in 0..n {
                    for i in 0..n {
                        let (got, want) = (c[j * n + i], expected[j * n + i]);
                        if isa == Isa::Baseline {
                            // Same order, same roundings: bit for bit.
                            assert_eq!(got.to_bits(), want.to_bits(), "n {n} ({i}, {j})");
                            continue;
                        }
                        // Both sums are within γₙ Σ|aᵢₖ bₖⱼ| of the exact one
                        // (γₙ = n u / (1 − n u), u = 2⁻⁵³), so they differ by
                        // at most 2 γₙ Σ|aᵢₖ bₖⱼ| ≤ n 2⁻⁵¹ Σ|aᵢₖ bₖⱼ|.
                        let magnitude: f64 =
                            (0..n).map(|k| (a[k * n + i] * b[j * n + k]).abs()).sum();
                        let bound = n as f64 * 2f64.powi(-51) * magnitude;
                        assert!(
                            (got - want).abs() <= bound,
                            "{isa:?} n {n} ({i}, {j}): {got} vs {want}, bound {bound:e}"
                        );
                    }
                }
            }
        }
    }
}
