//! The URDF loader on arbitrary text: it must return a model or an error,
//! never panic, overflow its stack or hang.
#![no_main]

use armcheck::{ArmModel, LoadOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(model) = ArmModel::from_urdf_str(text, "fuzz.urdf", &LoadOptions::default()) {
        // Every number that entered is finite.
        for joint in &model.joints {
            assert!(joint.origin.translation.vector.iter().all(|v| v.is_finite()));
            assert!(joint.axis.iter().all(|v| v.is_finite()));
        }
        for body in &model.bodies {
            assert!(body.inertial.mass.is_finite());
            assert!(body.inertial.com.iter().all(|v| v.is_finite()));
            assert!(body.inertial.inertia.iter().all(|v| v.is_finite()));
        }
    }
});
