//! The many-state loops (crosscheck's term comparison, the audit's items)
//! run in parallel; their results are the sequential ones, bit for bit.

mod common;

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, audit};
use armcheck::crosscheck::{TermOptions, compare_terms};
use armcheck::models;

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn crosscheck_terms_are_the_same_on_one_thread_and_on_four() {
    for name in [
        "spherical_arm.urdf",
        "ur5.urdf",
        "test_rotated_inertials.urdf",
    ] {
        let arm = common::load_urdf(name);
        // 700 states: several parts per thread on four threads, uneven sizes.
        let options = TermOptions {
            states: 700,
            ..TermOptions::default()
        };
        let one = pool(1).install(|| compare_terms(&arm, models::ALL, &options).unwrap());
        let four = pool(4).install(|| compare_terms(&arm, models::ALL, &options).unwrap());
        assert_eq!(one, four, "{name}");
        assert!(one.iter().any(|row| row.errors.is_some()));
    }
}

#[test]
fn audit_is_the_same_on_one_thread_and_on_four() {
    let arm = common::load_urdf("spherical_arm.urdf");
    let eq = Equations::from_file(std::path::Path::new("equations/paper.toml"), 3).unwrap();
    let options = AuditOptions {
        states: 200,
        families: 3,
        ..AuditOptions::default()
    };
    let one = pool(1).install(|| audit(&arm, &eq, &options).unwrap());
    let four = pool(4).install(|| audit(&arm, &eq, &options).unwrap());
    assert_eq!(one, four);
    assert_eq!(one.items.len(), 45);
}
