//! The log reader on arbitrary text as a CSV torque log of the two-link
//! arm: it returns a log or an error, never panics, aborts or hangs, and
//! every number of a log it returns is finite (positions, velocities,
//! accelerations, torques, times and the step).
#![no_main]

use std::sync::OnceLock;

use armcheck::log::{LogOptions, read_log_text};
use armcheck::{ArmModel, LoadOptions};
use libfuzzer_sys::fuzz_target;

fn arm() -> &'static ArmModel {
    static ARM: OnceLock<ArmModel> = OnceLock::new();
    ARM.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../urdf/planar_2link.urdf");
        ArmModel::from_urdf_file(std::path::Path::new(path), &LoadOptions::default()).unwrap()
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(log) = read_log_text(text, "fuzz.csv", arm(), &LogOptions::default()) {
        assert!(log.dt.is_finite() && log.dt > 0.0, "dt {}", log.dt);
        assert!(log.t.iter().all(|v| v.is_finite()));
        for m in [&log.q, &log.qd, &log.qdd, &log.tau] {
            assert!(m.iter().all(|v| v.is_finite()));
        }
    }
});
