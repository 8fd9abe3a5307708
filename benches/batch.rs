//! The many-state loops on one thread and on two: crosscheck's term
//! comparison and the audit, 10,000 states each, on the paper's arm and the
//! UR5. The ratio of the two is the parallel speed-up (issue 16 asks ≥ 1.8×
//! on two cores); their results are identical (tests/parallel.rs).

use std::time::Duration;

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, audit};
use armcheck::crosscheck::{TermOptions, compare_terms};
use armcheck::{ArmModel, LoadOptions, models};
use criterion::{Criterion, criterion_group, criterion_main};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
}

fn batch(c: &mut Criterion) {
    let mut group = c.benchmark_group("batch");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    let options = TermOptions {
        states: 10_000,
        ..TermOptions::default()
    };
    for name in ["spherical_arm", "ur5"] {
        let arm = ArmModel::from_urdf_file(format!("urdf/{name}.urdf"), &LoadOptions::default())
            .expect("a shipped arm");
        for threads in [1, 2] {
            let pool = pool(threads);
            group.bench_function(
                format!("crosscheck terms 10k states {name} threads={threads}"),
                |b| b.iter(|| pool.install(|| compare_terms(&arm, models::ALL, &options))),
            );
        }
    }
    let arm = ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &LoadOptions::default())
        .expect("the paper's arm");
    let eq = Equations::from_file(std::path::Path::new("equations/paper.toml"), 3)
        .expect("the paper's equations");
    let options = AuditOptions {
        states: 10_000,
        ..AuditOptions::default()
    };
    for threads in [1, 2] {
        let pool = pool(threads);
        group.bench_function(format!("audit 10k states paper threads={threads}"), |b| {
            b.iter(|| pool.install(|| audit(&arm, &eq, &options)))
        });
    }
    group.finish();
}

criterion_group!(benches, batch);
criterion_main!(benches);
