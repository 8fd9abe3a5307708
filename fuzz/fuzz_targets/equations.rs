//! The equations file (TOML) and the expression parser on arbitrary text:
//! parse it for the paper's 3-DoF arm and, when it parses, audit a few
//! states. Also every line is parsed and evaluated as an expression on its
//! own. Nothing may panic, overflow its stack or hang.
#![no_main]

use std::sync::OnceLock;

use armcheck::audit::equations::Equations;
use armcheck::audit::expr::Expr;
use armcheck::audit::{AuditOptions, audit};
use armcheck::{ArmModel, LoadOptions};
use libfuzzer_sys::fuzz_target;

fn arm() -> &'static ArmModel {
    static ARM: OnceLock<ArmModel> = OnceLock::new();
    ARM.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../urdf/spherical_arm.urdf");
        ArmModel::from_urdf_file(path, &LoadOptions::default()).expect("the shipped arm loads")
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let names = ["a", "b", "q1", "q2"];
    let table = [0.5, -2.0, 1.0, 3.0];
    for line in text.lines() {
        if let Ok(e) = Expr::parse(line, &|n| names.iter().position(|m| *m == n)) {
            let _ = e.eval(&table);
        }
    }
    let model = arm();
    let Ok(eq) = Equations::from_str(text, "fuzz.toml", model.dof()) else {
        return;
    };
    let options = AuditOptions {
        states: 2,
        families: 1,
        family_states: 1,
        ..AuditOptions::default()
    };
    let _ = audit(model, &eq, &options);
});
