//! Cost of the Jacobian and of both inverse kinematics on the paper's arm.

use armcheck::kinematics::{IkOptions, IkTarget, body_poses, point_jacobian, solve_ik};
use armcheck::paper::{Branch, SphericalArm, spherical_ik};
use armcheck::{ArmModel, LoadOptions};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, Isometry3, Matrix6xX, Point3, Vector3};
use std::hint::black_box;

fn kinematics(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/spherical_arm.urdf");
    let model = ArmModel::from_urdf_file(path, &LoadOptions::default()).unwrap();
    let arm = SphericalArm::from_model(&model).unwrap();
    let q = DVector::from_row_slice(&[0.8, -1.6, 1.6]);
    let target = Vector3::new(0.15, 0.25, 0.20);

    let mut poses = [Isometry3::identity(); 4];
    let mut jac = Matrix6xX::zeros(3);
    let tool_point = Point3::from(model.tool().translation.vector);
    c.bench_function("body_poses + point_jacobian (3 dof, no allocation)", |b| {
        b.iter(|| {
            body_poses(&model, black_box(&q), &mut poses);
            point_jacobian(&model, &poses, 3, &tool_point, &mut jac);
            black_box(&jac);
        })
    });
    c.bench_function("spherical_ik (closed form)", |b| {
        b.iter(|| spherical_ik(&arm, black_box(&target), Branch::ElbowDown, 0.0))
    });
    let q0 = DVector::from_row_slice(&[0.9, -0.2, 0.5]);
    c.bench_function("solve_ik (damped least squares, position)", |b| {
        b.iter(|| {
            solve_ik(
                &model,
                &IkTarget::Position(black_box(target)),
                &q0,
                &IkOptions::default(),
            )
        })
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
