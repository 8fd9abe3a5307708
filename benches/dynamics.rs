//! Cost of one dynamics query per model and arm: M (CRBA), bias, gravity,
//! inverse dynamics (RNEA) and forward dynamics (ABA). Each call takes the
//! next state of a pre-generated table, so no single state stays cached.
//!
//! Run: `cargo bench --bench dynamics -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use armcheck::dynamics::Dynamics;
use armcheck::dynamics::lagrange_euler::LagrangeEuler;
use armcheck::dynamics::recursive::Recursive;
use armcheck::paper::ClosedForm;
use armcheck::rng::SplitMix64;
use armcheck::{ArmModel, LoadOptions};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector};

/// States in the table (a power of two, indexed with a mask).
const STATES: usize = 1024;

/// The arms benchmarked, by file under urdf/.
const ARMS: [&str; 2] = ["spherical_arm", "ur5"];

/// The models benchmarked on `arm`. Add a model here with one line.
fn models(arm: &ArmModel) -> Vec<Box<dyn Dynamics>> {
    let mut models: Vec<Box<dyn Dynamics>> = vec![
        Box::new(Recursive::new(arm)),
        Box::new(LagrangeEuler::new(arm)),
    ];
    if let Ok(closed) = ClosedForm::from_model(arm) {
        models.push(Box::new(closed));
    }
    models
}

/// One random (q, q̇, q̈ or τ) triple: q in ±π, q̇ in ±2, the rest in ±5.
struct State {
    q: DVector<f64>,
    qd: DVector<f64>,
    third: DVector<f64>,
}

fn state_table(n: usize) -> Vec<State> {
    let mut rng = SplitMix64::new(2024);
    let mut vector = |lo: f64, hi: f64| DVector::from_fn(n, |_, _| rng.uniform(lo, hi));
    (0..STATES)
        .map(|_| State {
            q: vector(-std::f64::consts::PI, std::f64::consts::PI),
            qd: vector(-2.0, 2.0),
            third: vector(-5.0, 5.0),
        })
        .collect()
}

/// Benchmarks `call` on state k, k + 1, … of the table.
fn bench_term(c: &mut Criterion, name: String, states: &[State], mut call: impl FnMut(&State)) {
    let mut k = 0;
    c.bench_function(&name, |b| {
        b.iter(|| {
            call(black_box(&states[k & (STATES - 1)]));
            k += 1;
        })
    });
}

fn dynamics(c: &mut Criterion) {
    for file in ARMS {
        let path = format!("{}/urdf/{file}.urdf", env!("CARGO_MANIFEST_DIR"));
        let arm = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
        let n = arm.dof();
        let states = state_table(n);
        for mut model in models(&arm) {
            let label = format!("{file}/{}", model.name());
            let model = model.as_mut();
            let mut m = DMatrix::zeros(n, n);
            let mut out = DVector::zeros(n);
            bench_term(c, format!("{label}/crba"), &states, |s| {
                model.mass_matrix(&s.q, &mut m).unwrap();
                black_box(&m);
            });
            bench_term(c, format!("{label}/bias"), &states, |s| {
                model.bias(&s.q, &s.qd, &mut out).unwrap();
                black_box(&out);
            });
            bench_term(c, format!("{label}/gravity"), &states, |s| {
                model.gravity(&s.q, &mut out).unwrap();
                black_box(&out);
            });
            bench_term(c, format!("{label}/rnea"), &states, |s| {
                model
                    .inverse_dynamics(&s.q, &s.qd, &s.third, &mut out)
                    .unwrap();
                black_box(&out);
            });
            bench_term(c, format!("{label}/aba"), &states, |s| {
                model
                    .forward_dynamics(&s.q, &s.qd, &s.third, &mut out)
                    .unwrap();
                black_box(&out);
            });
        }
    }
}

/// Distinct states for the closed-form kernels: as many as the anchors'
/// 100,000, so that the table does not sit in L1 and no state repeats within
/// a measurement of a few million calls' worth of cycles.
const CLOSED_FORM_STATES: usize = 1 << 17;

/// Floating-point operations per call of the paper's arm's closed form,
/// counted by hand from `closed_form.rs` (a multiply, add, subtract or
/// negation is one; constant products such as `m c²` count each time).
///
/// * the sines and cosines (`Trig`): 2 × `sin_cos` at 40 (9 reduction,
///   5 + 9 sine polynomial, 11 + 6 cosine polynomial), θ2 + θ3 and the
///   difference formulas for θ3 (7): 87;
/// * M: ρ 3, M11 18, M33 3, M23 4, M22 10: 38;
/// * b: D2 16, D3 7, E 4, sin 2θ 4, ρ 3, b1 5, b2 10, b3 6: 55;
/// * G: 11.
///
/// Against this core's peak: the build targets baseline x86-64 (SSE2, no
/// FMA), so scalar code retires at most 2 flops a cycle (one add and one
/// multiply port): 6-7 GFLOP/s at the 3.0-3.5 GHz the anchors' clock probe
/// reads; packed SSE2 doubles that.
const FLOPS_TERMS: u64 = 87 + 38 + 55 + 11;
/// `mass` alone: its own `Trig` (87) and M (38).
const FLOPS_MASS: u64 = 87 + 38;
/// `bias` alone: its own `Trig` (87) and b (55).
const FLOPS_BIAS: u64 = 87 + 55;
/// `gravity` alone: its own `Trig` (87) and G (11).
const FLOPS_GRAVITY: u64 = 87 + 11;

/// The paper's arm's closed form on fixed-size vectors (no `DVector` copies),
/// M, b and G separately and together; criterion's throughput line reads
/// in GFLOP/s ("Gelem/s").
fn closed_form_kernels(c: &mut Criterion) {
    use nalgebra::Vector3;
    let path = format!("{}/urdf/spherical_arm.urdf", env!("CARGO_MANIFEST_DIR"));
    let arm = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
    let closed = ClosedForm::from_model(&arm).unwrap();
    let mut rng = SplitMix64::new(16);
    let mut vector = |lo: f64, hi: f64| {
        Vector3::new(
            rng.uniform(lo, hi),
            rng.uniform(lo, hi),
            rng.uniform(lo, hi),
        )
    };
    let states: Vec<(Vector3<f64>, Vector3<f64>)> = (0..CLOSED_FORM_STATES)
        .map(|_| {
            (
                vector(-std::f64::consts::PI, std::f64::consts::PI),
                vector(-1.0, 1.0),
            )
        })
        .collect();
    let mut group = c.benchmark_group("spherical_arm/closed-form");
    let mut k = 0;
    let mut next = || {
        k = (k + 1) & (CLOSED_FORM_STATES - 1);
        black_box(&states[k])
    };
    group.throughput(Throughput::Elements(FLOPS_TERMS));
    group.bench_function("M+b+G", |b| {
        b.iter(|| {
            let (q, qd) = next();
            closed.terms(q, qd)
        })
    });
    group.throughput(Throughput::Elements(FLOPS_MASS));
    group.bench_function("M", |b| b.iter(|| closed.mass(&next().0)));
    group.throughput(Throughput::Elements(FLOPS_BIAS));
    group.bench_function("b", |b| {
        b.iter(|| {
            let (q, qd) = next();
            closed.bias(q, qd)
        })
    });
    group.throughput(Throughput::Elements(FLOPS_GRAVITY));
    group.bench_function("G", |b| b.iter(|| closed.gravity(&next().0)));
    group.finish();
}

criterion_group!(benches, dynamics, closed_form_kernels);
criterion_main!(benches);
