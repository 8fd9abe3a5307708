//! `lint` of a 50-link arm whose every link carries a binary STL mesh (a box,
//! each face cut into 16 × 16 squares: 3,072 triangles) and an exact inertial.
//! The issue asks for under 1 s.

use std::fmt::Write as _;

use armcheck::lint::{LintOptions, lint_file};
use criterion::{Criterion, criterion_group, criterion_main};

#[path = "../tests/fixtures/stl.rs"]
mod stl;

const LINKS: usize = 50;

fn arm(dir: &std::path::Path) -> std::path::PathBuf {
    let mut s = String::from("<robot name=\"long\"><link name=\"l0\"/>\n");
    let (a, b, c) = (0.06, 0.06, 0.3);
    let m = 2700.0 * a * b * c;
    let (ixx, izz) = (m * (b * b + c * c) / 12.0, m * (a * a + b * b) / 12.0);
    for k in 1..=LINKS {
        let mesh = format!("link{k}.stl");
        stl::write_binary_stl(
            &dir.join(&mesh),
            &stl::box_triangles([0.0, 0.0, c / 2.0], [a / 2.0, b / 2.0, c / 2.0], 16),
        );
        writeln!(
            s,
            "<link name=\"l{k}\"><inertial><origin xyz=\"0 0 {}\"/><mass value=\"{m}\"/>\
             <inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{ixx}\" iyz=\"0\" izz=\"{izz}\"/></inertial>\
             <collision><geometry><mesh filename=\"{mesh}\"/></geometry></collision></link>\
             <joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{k}\"/>\
             <origin xyz=\"0 0 {c}\"/><axis xyz=\"0 1 0\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/><dynamics damping=\"0.1\"/></joint>",
            c / 2.0,
            k - 1
        )
        .unwrap();
    }
    s.push_str("</robot>\n");
    let path = dir.join("arm.urdf");
    std::fs::write(&path, s).unwrap();
    path
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = arm(dir.path());
    let options = LintOptions::default();
    let (report, _) = lint_file(&path, &options).unwrap();
    assert!(report.findings.is_empty(), "{:#?}", report.findings);
    assert_eq!(report.links.len(), LINKS + 1);
    let mut group = c.benchmark_group("lint");
    group.sample_size(10);
    group.bench_function("50 links, 50 STL meshes of 3072 triangles", |b| {
        b.iter(|| lint_file(&path, &options).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
