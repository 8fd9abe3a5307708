//! `identify` on the real Panda log (Gaz et al. 2019, `../shared/data/panda_gaz2019/`),
//! with the default options: the acceptance test.

use std::path::Path;

use armcheck::identify::{Options, identify};
use armcheck::log::{LogOptions, read_log};
use armcheck::{ArmModel, LoadOptions};

const LOG: &str = "../shared/data/panda_gaz2019/exciting_traj_1.csv";

#[test]
fn the_consistent_fit_explains_the_panda_log_three_times_better_than_the_urdf() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(LOG);
    if !path.exists() {
        eprintln!("skipped: {} is not here", path.display());
        return;
    }
    let options = LoadOptions {
        tip: Some("panda_hand_tcp".into()),
        ..LoadOptions::default()
    };
    let arm = ArmModel::from_urdf_file(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/panda.urdf"),
        &options,
    )
    .unwrap();
    let log = read_log(&path, &arm, &LogOptions::default()).unwrap();
    let found = identify(
        &arm,
        &log.q,
        &log.qd,
        &log.qdd,
        &log.tau,
        &Options::default(),
    )
    .unwrap();
    let r = &found.validation.residual_rms;
    eprintln!(
        "samples {} (fit {}), rank {}, gap {:?}, condition {:.3e}, {:.3} s, LM {:?}",
        found.samples,
        found.fit_samples,
        found.rank,
        found.rank_gap,
        found.condition_number,
        found.seconds,
        found.consistent_fit
    );
    for j in 0..7 {
        eprintln!(
            "joint {}: nominal {:.4}  least squares {:.4}  consistent {:.4}  (torque RMS {:.4}, noise {:.4})",
            j + 1,
            r.nominal[j],
            r.least_squares[j],
            r.consistent[j],
            found.validation.torque_rms[j],
            found.noise_std[j]
        );
    }
    for l in &found.links {
        eprintln!(
            "{}: mass {:.4}, consistent {}, least squares consistent {}",
            l.name, l.mass, l.consistent, l.least_squares_consistent
        );
    }
    // The criterion, as stated: a third of the URDF's residual on joints 1–4.
    for j in 0..4 {
        assert!(
            r.consistent[j] <= r.nominal[j] / 3.0,
            "joint {}: consistent {} vs nominal {}",
            j + 1,
            r.consistent[j],
            r.nominal[j]
        );
    }
    assert!(
        found.links.iter().all(|l| l.consistent),
        "{:?}",
        found.links
    );
}
