//! `identify` on the whole real Panda log (Gaz et al. 2019,
//! `tests/fixtures/panda_gaz2019/`, 21 s at 1 kHz), `urdf/panda.urdf` to
//! `panda_hand`, default options: the issue asks for under 2 s. Timed twice:
//! the identification alone (the log already read), and reading the log
//! (resampling, filtering, differentiating) with it, as the command does.

use std::path::Path;

use armcheck::identify::{Options, identify};
use armcheck::log::{LogOptions, read_log};
use armcheck::{ArmModel, LoadOptions};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let log_path = root.join("tests/fixtures/panda_gaz2019/exciting_traj_1.csv");
    let options = LoadOptions {
        tip: Some("panda_hand".into()),
        ..LoadOptions::default()
    };
    let arm = ArmModel::from_urdf_file(root.join("urdf/panda.urdf"), &options).unwrap();
    let log_options = LogOptions::default();
    let log = read_log(&log_path, &arm, &log_options).unwrap();
    let fit = Options::default();
    let run = |log: &armcheck::log::JointLog| {
        identify(&arm, &log.q, &log.qd, &log.qdd, &log.tau, &fit).unwrap()
    };
    let found = run(&log);
    assert_eq!(found.samples, log.q.nrows());
    assert!(found.links.iter().all(|l| l.consistent));
    let mut group = c.benchmark_group("identify");
    group.sample_size(10);
    group.bench_function("Panda log, identification", |b| b.iter(|| run(&log)));
    group.bench_function("Panda log, read and identification", |b| {
        b.iter(|| run(&read_log(&log_path, &arm, &log_options).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
