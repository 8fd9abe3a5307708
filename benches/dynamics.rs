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
use criterion::{Criterion, criterion_group, criterion_main};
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

criterion_group!(benches, dynamics);
criterion_main!(benches);
