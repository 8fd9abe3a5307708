//! Cost of deriving M, the Christoffel C and G exactly (`armcheck derive
//! --terms M,C,G`) on the paper's arm, the PUMA 560 and the UR5, with numeric
//! geometry (`--symbols none`) and with symbolic masses (`--symbols mass`),
//! the two settings of benches/sympy_derive.py.

use armcheck::symbolic::chain::Parameterisation;
use armcheck::symbolic::derive::TermSet;
use armcheck::symbolic::params::{ParameterTable, SymbolChoice, SymbolKind};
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

criterion_group!(benches, derive);
criterion_main!(benches);
