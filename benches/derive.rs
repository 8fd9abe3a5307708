//! Cost of deriving M, the Christoffel C and G exactly (`armcheck derive
//! --terms M,C,G`) on the paper's arm, the PUMA 560 and the UR5, with numeric
//! geometry (`--symbols none`) and with symbolic masses (`--symbols mass`),
//! the two settings of benches/sympy_derive.py; and the regressor Y
//! (`derive --terms regressor`) and its base parameters on the same arms.

use armcheck::symbolic::base::{DEFAULT_SEED, DEFAULT_STATES, base_parameters};
use armcheck::symbolic::chain::{ChainPoly, Parameterisation};
use armcheck::symbolic::derive::TermSet;
use armcheck::symbolic::params::{ParameterTable, SymbolChoice, SymbolKind};
use armcheck::symbolic::regressor::{regressor, standard_parameters};
use armcheck::symbolic::report::derive_terms;
use armcheck::{ArmModel, LoadOptions};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn derive(c: &mut Criterion) {
    let set = TermSet {
        mass: true,
        coriolis: true,
        gravity: true,
        ..TermSet::default()
    };
    for arm in ["spherical_arm", "puma560", "ur5"] {
        let path = format!("{}/urdf/{arm}.urdf", env!("CARGO_MANIFEST_DIR"));
        let model = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
        for (label, symbols) in [
            ("numeric", SymbolChoice(Vec::new())),
            ("symbolic masses", SymbolChoice(vec![SymbolKind::Mass])),
        ] {
            let rule = Parameterisation::Symbols(symbols);
            c.bench_function(&format!("derive M, C, G: {arm}, {label}"), |b| {
                b.iter(|| {
                    derive_terms(black_box(&model), &rule, ParameterTable::default(), set).unwrap()
                })
            });
        }
    }
}

/// Y with numeric geometry and with symbolic lengths and gravity (`--symbols all`), and
/// the base parameters from the numeric Y (100 states, pivoted QR, exact K).
fn regressors(c: &mut Criterion) {
    for arm in ["spherical_arm", "puma560", "ur5"] {
        let path = format!("{}/urdf/{arm}.urdf", env!("CARGO_MANIFEST_DIR"));
        let model = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
        for (label, symbols) in [
            ("numeric", SymbolChoice(Vec::new())),
            ("symbolic geometry", SymbolChoice::all()),
        ] {
            let rule = Parameterisation::Symbols(symbols);
            c.bench_function(&format!("derive regressor: {arm}, {label}"), |b| {
                b.iter(|| {
                    let chain =
                        ChainPoly::build(black_box(&model), &rule, ParameterTable::default())
                            .unwrap();
                    regressor(&chain).unwrap()
                })
            });
        }
        let rule = Parameterisation::Symbols(SymbolChoice(Vec::new()));
        let chain = ChainPoly::build(&model, &rule, ParameterTable::default()).unwrap();
        let y = regressor(&chain).unwrap();
        let pi = standard_parameters(&model);
        c.bench_function(&format!("base parameters: {arm}"), |b| {
            b.iter(|| {
                base_parameters(
                    black_box(&model),
                    &y,
                    &chain.table,
                    &pi,
                    DEFAULT_STATES,
                    DEFAULT_SEED,
                )
                .unwrap()
            })
        });
    }
}

criterion_group!(benches, derive, regressors);
criterion_main!(benches);
