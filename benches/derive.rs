//! Cost of deriving M, the Christoffel C and G exactly (`armcheck derive
//! --terms M,C,G`) on the paper's arm, the PUMA 560 and the UR5, with numeric
//! geometry (`--symbols none`) and with symbolic masses (`--symbols mass`),
//! the two settings of benches/sympy_derive.py; and the regressor Y
//! (`derive --terms regressor`) and its base parameters on the same arms and
//! the Panda;
//! and the audit of the UR3's derived equations (`derive --format toml`, then
//! `audit --equations`: 69 items) at 100 states (wall time: the items run
//! on all cores with the feature `parallel`); and `derive_arm` whole, printing
//! included, as `stats.seconds` times it: the UR5's M, C, G and the Panda's
//! regressor and base parameters.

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
/// the base parameters from the numeric Y (100 states, pivoted QR, exact K);
/// the paper's arm, the PUMA 560, the UR5 and the Panda (tip `panda_hand`).
fn regressors(c: &mut Criterion) {
    for (arm, tip) in [
        ("spherical_arm", None),
        ("puma560", None),
        ("ur5", None),
        ("panda", Some("panda_hand")),
    ] {
        let path = format!("{}/urdf/{arm}.urdf", env!("CARGO_MANIFEST_DIR"));
        let options = LoadOptions {
            tip: tip.map(str::to_string),
            ..LoadOptions::default()
        };
        let model = ArmModel::from_urdf_file(&path, &options).unwrap();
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

/// What `armcheck derive` times as `stats.seconds`, printing included: the
/// UR5's M, C, G with every parameter a symbol (the default), and the
/// Panda's regressor and base parameters (`--terms regressor`, tip
/// `panda_hand`); its two parts are in [`regressors`].
fn whole_derivations(c: &mut Criterion) {
    use armcheck::symbolic::report::{DeriveOptions, derive_arm};
    let load = |arm: &str, tip: Option<&str>| {
        let path = format!("{}/urdf/{arm}.urdf", env!("CARGO_MANIFEST_DIR"));
        let options = LoadOptions {
            tip: tip.map(str::to_string),
            ..LoadOptions::default()
        };
        ArmModel::from_urdf_file(&path, &options).unwrap()
    };
    let mut group = c.benchmark_group("derive_arm");
    group.sample_size(10);
    let ur5 = load("ur5", None);
    let mcg = DeriveOptions {
        terms: TermSet {
            mass: true,
            coriolis: true,
            gravity: true,
            ..TermSet::default()
        },
        ..DeriveOptions::default()
    };
    group.bench_function("UR5 M, C, G, printed", |b| {
        b.iter(|| derive_arm(black_box(&ur5), &mcg).unwrap())
    });
    let panda = load("panda", Some("panda_hand"));
    let regressor_only = DeriveOptions {
        terms: TermSet::default(),
        regressor: true,
        ..DeriveOptions::default()
    };
    group.bench_function("Panda regressor and base parameters, printed", |b| {
        b.iter(|| derive_arm(black_box(&panda), &regressor_only).unwrap())
    });
    group.finish();
}

/// The UR3's 69 derived items audited at 100 states per item (and 12 random
/// arms of 100 states each): the per-state cost of the audit.
fn audit_derived(c: &mut Criterion) {
    use armcheck::audit::{AuditOptions, audit, equations::Equations};
    use armcheck::symbolic::report::{DeriveOptions, derive_arm};
    let path = format!("{}/tests/fixtures/erd/ur3.urdf", env!("CARGO_MANIFEST_DIR"));
    let model = ArmModel::from_urdf_file(&path, &LoadOptions::default()).unwrap();
    let text = derive_arm(&model, &DeriveOptions::default())
        .unwrap()
        .toml();
    let eq = Equations::from_str(&text, "ur3.toml", model.dof()).unwrap();
    let options = AuditOptions {
        states: 100,
        ..AuditOptions::default()
    };
    let mut group = c.benchmark_group("audit");
    group.sample_size(10);
    group.bench_function("audit UR3's derived M, C, b, G at 100 states", |b| {
        b.iter(|| audit(black_box(&model), &eq, &options).unwrap())
    });
    group.finish();
}

criterion_group!(
    benches,
    derive,
    regressors,
    whole_derivations,
    audit_derived
);
criterion_main!(benches);
