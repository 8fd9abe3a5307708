//! `symbolic::regressor`: Y π equals the recursive inverse dynamics.

mod common;

use armcheck::ArmModel;
use armcheck::dynamics::RECURSIVE;
use armcheck::symbolic::chain::{ChainPoly, Parameterisation};
use armcheck::symbolic::params::{ParameterTable, SymbolChoice};
use armcheck::symbolic::regressor::{regressor, standard_parameters};
use common::{MIXED_ARM_URDF, load_urdf, random_states};
use nalgebra::DVector;

fn arms() -> Vec<ArmModel> {
    let mut arms: Vec<ArmModel> = [
        "planar_2link.urdf",
        "spherical_arm.urdf",
        "puma560.urdf",
        "ur5.urdf",
        "test_rotated_inertials.urdf",
    ]
    .iter()
    .map(|n| load_urdf(n))
    .collect();
    arms.push(
        ArmModel::from_urdf_str(MIXED_ARM_URDF, "<mixed arm>", &Default::default())
            .expect("inline arm"),
    );
    arms
}

#[test]
fn y_times_pi_is_rnea() {
    for arm in arms() {
        for symbols in [SymbolChoice::all(), SymbolChoice(Vec::new())] {
            let rule = Parameterisation::Symbols(symbols.clone());
            let chain = ChainPoly::build(&arm, &rule, ParameterTable::default()).unwrap();
            let y = regressor(&chain).unwrap();
            let pi: Vec<f64> = standard_parameters(&arm).iter().map(|p| p.value).collect();
            let mut rnea = RECURSIVE.build(&arm).unwrap();
            let n = arm.dof();
            let mut tau = DVector::zeros(n);
            let mut worst: f64 = 0.0;
            for s in random_states(7, &arm, 50) {
                rnea.inverse_dynamics(&s.q, &s.qd, &s.qdd, &mut tau)
                    .unwrap();
                let eval = chain
                    .table
                    .evaluator(s.q.as_slice(), s.qd.as_slice(), s.qdd.as_slice());
                for i in 0..n {
                    let t: f64 = y[i].iter().zip(&pi).map(|(p, v)| p.eval(&eval) * v).sum();
                    worst = worst.max((t - tau[i]).abs() / tau.amax());
                }
            }
            println!("{} {:?}: {worst:e}", arm.source, symbols.0);
            assert!(worst < 1e-12, "{} {:?}: {worst:e}", arm.source, symbols.0);
        }
    }
}

#[test]
fn scratch_base() {
    use armcheck::symbolic::base::base_parameters;
    for arm in arms() {
        let rule = Parameterisation::Symbols(SymbolChoice(Vec::new()));
        let chain = ChainPoly::build(&arm, &rule, ParameterTable::default()).unwrap();
        let t = std::time::Instant::now();
        let y = regressor(&chain).unwrap();
        let ty = t.elapsed();
        let pi = standard_parameters(&arm);
        let t = std::time::Instant::now();
        let b = base_parameters(&arm, &y, &chain.table, &pi, 100, 15).unwrap();
        println!(
            "{}: Y {:?}, base {:?}: count {} exact {} gap {:?} note {:?}",
            arm.source,
            ty,
            t.elapsed(),
            b.count,
            b.exact,
            b.gap,
            b.note
        );
        for c in &b.combinations {
            println!("   {} = {}", c.name, c.expr);
        }
        println!("   no effect {:?}", b.no_effect);
    }
}
