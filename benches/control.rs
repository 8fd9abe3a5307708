//! Design and per-step costs of the controllers on the paper's arm.

use armcheck::control::{
    Lqr, LqrWeights, Pid, PidGains, PidTuning, linearize_analytic, linearize_numeric, solve_care,
};
use armcheck::paper::ClosedForm;
use armcheck::sim::{Controller, State};
use armcheck::{ArmModel, LoadOptions};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, dvector};
use std::hint::black_box;

fn control(c: &mut Criterion) {
    let model =
        ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &LoadOptions::default()).unwrap();
    let mut closed = ClosedForm::from_model(&model).unwrap();
    let goal = dvector![1.0304, -0.3373, 0.3349];
    let weights = LqrWeights::default_for(3);
    c.bench_function("linearize_analytic (paper arm)", |b| {
        b.iter(|| linearize_analytic(&model, &mut closed, black_box(&goal)).unwrap())
    });
    c.bench_function("linearize_numeric (paper arm)", |b| {
        b.iter(|| linearize_numeric(&model, &mut closed, black_box(&goal)).unwrap())
    });
    let lin = linearize_analytic(&model, &mut closed, &goal).unwrap();
    c.bench_function("solve_care n=6 m=3 (paper arm)", |b| {
        b.iter(|| solve_care(black_box(&lin.a), &lin.b, &weights.q, &weights.r).unwrap())
    });
    // The start of Table IV (0.7854 as printed is π/4 to four places).
    let x = State::at_rest(dvector![std::f64::consts::FRAC_PI_4, -1.6280, 1.6264]);
    let mut tau = DVector::zeros(3);
    let mut lqr = Lqr::design(&lin, &weights).unwrap();
    c.bench_function("Lqr::torque", |b| {
        b.iter(|| lqr.torque(0.0, black_box(&x), &mut tau))
    });
    let gains = PidGains::tuned(&mut closed, &goal, &PidTuning::default()).unwrap();
    let mut pid = Pid::new(goal.clone(), gains)
        .unwrap()
        .with_gravity_compensation(Box::new(closed.clone()))
        .unwrap();
    let mut t = 0.0;
    c.bench_function("Pid::torque (gravity compensated)", |b| {
        b.iter(|| {
            t += 1e-3;
            pid.torque(t, black_box(&x), &mut tau)
        })
    });
}

criterion_group!(benches, control);
criterion_main!(benches);
