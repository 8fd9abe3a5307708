//! Free motion (no gravity, no torque, no damping) conserves the kinetic
//! energy ½ q̇ᵀ M q̇: every model, integrated by the adaptive Dormand–Prince
//! reference integrator, keeps it to 1e-9 relative over 10 s.

mod common;

use armcheck::dynamics::Dynamics;
use armcheck::sim::{AnalyticPlant, Integrator, Plant, State};
use nalgebra::{DMatrix, DVector, Vector3};

use common::{arms, models};

fn kinetic_energy(d: &mut dyn Dynamics, s: &State) -> f64 {
    let n = s.q.len();
    let mut m = DMatrix::zeros(n, n);
    d.mass_matrix(&s.q, &mut m).unwrap();
    0.5 * s.qd.dot(&(&m * &s.qd))
}

#[test]
fn free_motion_conserves_energy() {
    for arm in arms() {
        let free = arm.edit().gravity(Vector3::zeros()).build().unwrap();
        for model in models(&free) {
            let name = model.name();
            // Local error 1e-12 per step, a few thousand accepted steps: the
            // global energy error stays near 1e-10, ten times inside the bound.
            let integrator = Integrator::DormandPrince {
                rtol: 1e-12,
                atol: 1e-12,
            };
            let mut plant = AnalyticPlant::new(&free, model, integrator);
            let n = free.dof();
            let start = State {
                q: DVector::from_fn(n, |i, _| 0.3 + 0.2 * i as f64),
                qd: DVector::from_fn(n, |i, _| if i % 2 == 0 { 1.5 } else { -1.0 }),
            };
            plant.set_state(&start).unwrap();
            let e0 = kinetic_energy(plant.dynamics(), &start);
            let zero = DVector::zeros(n);
            let mut worst: f64 = 0.0;
            for _ in 0..100 {
                plant.step(&zero, 0.1).unwrap();
                let now = plant.state().clone();
                worst = worst.max((kinetic_energy(plant.dynamics(), &now) - e0).abs() / e0);
            }
            eprintln!(
                "{} / {name}: largest relative energy change over 10 s {worst:.2e}",
                free.name()
            );
            assert!(
                worst <= 1e-9,
                "{} / {name}: energy drifted by {worst:e}",
                free.name()
            );
        }
    }
}
