//! What `crosscheck` spends on a long chain: Lagrange–Euler's five terms
//! (M, b, G, τ, q̈) at the term comparison's 200 states, on the first n
//! joints of `urdf/chain48.urdf` (the bound `LAGRANGE_EULER_MAX_DOF` is the
//! largest n where they take under 1 s on one core), and the design of the
//! convergence study's move (linearisation, ω_g, CARE) on all 48 joints.

use std::time::Duration;

use armcheck::crosscheck::convergence::ConvergenceMove;
use armcheck::dynamics::Dynamics;
use armcheck::dynamics::RandomState;
use armcheck::dynamics::lagrange_euler::LagrangeEuler;
use armcheck::rng::SplitMix64;
use armcheck::{ArmModel, LoadOptions};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector};

/// The first `n` joints of the 48-joint chain (its links are l1 … l48).
fn chain(n: usize) -> ArmModel {
    let options = LoadOptions {
        tip: Some(format!("l{n}")),
        ..LoadOptions::default()
    };
    ArmModel::from_urdf_file("urdf/chain48.urdf", &options).expect("the shipped chain")
}

fn crosscheck(c: &mut Criterion) {
    let mut group = c.benchmark_group("crosscheck");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for n in [24, 32, 36, 40, 48] {
        let arm = chain(n);
        let mut rng = SplitMix64::new(7);
        let states: Vec<RandomState> = (0..200)
            .map(|_| RandomState::draw(&arm, &mut rng))
            .collect();
        let mut le = LagrangeEuler::new(&arm);
        let (mut m, mut v) = (DMatrix::zeros(n, n), DVector::zeros(n));
        group.bench_function(
            format!("lagrange-euler 5 terms x 200 states, {n} joints"),
            |b| {
                b.iter(|| {
                    for s in &states {
                        le.mass_matrix(&s.q, &mut m).expect("M");
                        le.bias(&s.q, &s.qd, &mut v).expect("b");
                        le.gravity(&s.q, &mut v).expect("G");
                        le.inverse_dynamics(&s.q, &s.qd, &s.qdd, &mut v).expect("τ");
                        le.forward_dynamics(&s.q, &s.qd, &s.tau, &mut v).expect("q̈");
                    }
                })
            },
        );
    }
    let arm = chain(48);
    group.bench_function("convergence move design, 48 joints", |b| {
        b.iter(|| ConvergenceMove::new(&arm).expect("the move"))
    });
    group.finish();
}

criterion_group!(benches, crosscheck);
criterion_main!(benches);
