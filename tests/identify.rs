//! `identify`: the numeric regressor against RNEA and the symbolic Y, and
//! identification of a synthetic log simulated on the analytic plant from
//! known parameters and known friction.

use armcheck::dynamics::Dynamics;
use armcheck::dynamics::RandomState;
use armcheck::dynamics::recursive::{Chain, Recursive, Workspace, rnea};
use armcheck::identify::regressor::{Regressor, smooth_sign, standard_vector};
use armcheck::identify::{Identification, IdentifyError, Options, identify};
use armcheck::rng::SplitMix64;
use armcheck::sim::{AnalyticPlant, Integrator, Plant, State};
use armcheck::symbolic::base::{DEFAULT_SEED, DEFAULT_STATES, base_parameters, stacked};
use armcheck::symbolic::chain::{ChainPoly, Parameterisation};
use armcheck::symbolic::params::{ParameterTable, SymbolChoice};
use armcheck::symbolic::regressor::{regressor as symbolic_regressor, standard_parameters};
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector};

const PANDA: &str = include_str!("../urdf/panda.urdf");

fn load(text: &str, tip: Option<&str>) -> ArmModel {
    let options = LoadOptions {
        tip: tip.map(str::to_string),
        ..LoadOptions::default()
    };
    ArmModel::from_urdf_str(text, "test.urdf", &options).expect("loads")
}

fn panda() -> ArmModel {
    load(PANDA, Some("panda_hand_tcp"))
}

fn arms() -> Vec<ArmModel> {
    vec![
        panda(),
        // A prismatic joint last (the left finger's slide).
        load(PANDA, Some("panda_leftfinger")),
        load(armcheck::paper::ARM_URDF, None),
        load(include_str!("fixtures/erd/ur3.urdf"), None),
    ]
}

/// Y π of the URDF equals RNEA at random states.
#[test]
fn regressor_times_parameters_is_rnea() {
    for arm in arms() {
        let n = arm.dof();
        let (chain, pi) = (Chain::new(&arm), standard_vector(&arm));
        let mut ws = Workspace::new(&chain);
        let mut reg = Regressor::new(&arm);
        // NaN: every entry must be written.
        let mut y = DMatrix::from_element(n, 10 * n, f64::NAN);
        let mut tau = DVector::zeros(n);
        for s in RandomState::many(&arm, 4, 50) {
            reg.evaluate(s.q.as_slice(), s.qd.as_slice(), s.qdd.as_slice(), &mut y);
            rnea(&chain, &mut ws, &s.q, &s.qd, &s.qdd, &mut tau);
            let from_y = &y * DVector::from_column_slice(&pi);
            // Both sum the same O(10n) products of O(1) motions and O(10) parameters
            // in different orders: rounding of a few ε of the largest torque.
            let scale = tau.amax().max(1.0);
            assert!(
                (from_y - &tau).amax() < 1e-12 * scale,
                "{}: {}",
                arm.name(),
                (&y * DVector::from_column_slice(&pi) - &tau).amax()
            );
        }
    }
}

/// The numeric Y is the symbolic Y of `derive --terms regressor`, entry by entry.
#[test]
fn regressor_is_the_symbolic_regressor() {
    for arm in arms() {
        let n = arm.dof();
        let chain = ChainPoly::build(
            &arm,
            &Parameterisation::Symbols(SymbolChoice(Vec::new())),
            ParameterTable::default(),
        )
        .unwrap();
        let ys = symbolic_regressor(&chain).unwrap();
        let states = RandomState::many(&arm, 9, 20);
        let exact = stacked(&ys, &chain.table, &states);
        let mut reg = Regressor::new(&arm);
        let mut y = DMatrix::zeros(n, 10 * n);
        for (k, s) in states.iter().enumerate() {
            reg.evaluate(s.q.as_slice(), s.qd.as_slice(), s.qdd.as_slice(), &mut y);
            let want = exact.rows(k * n, n);
            // Two evaluations of the same polynomials, one recursive, one expanded
            // (monomials of up to n sines and cosines): rounding only.
            let scale = want.amax().max(1.0);
            assert!(
                (&y - want).amax() < 1e-12 * scale,
                "{} state {k}: {}",
                arm.name(),
                (&y - want).amax()
            );
        }
    }
}

/// A Fourier reference for each joint, inside the joint's limits.
fn reference(arm: &ArmModel, t: f64, period: f64) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let n = arm.dof();
    let (mut q, mut qd, mut qdd) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
    for j in 0..n {
        let l = arm.joints()[j].limits;
        let (mid, half) = if l.lower.is_finite() && l.upper.is_finite() {
            (0.5 * (l.lower + l.upper), 0.5 * (l.upper - l.lower))
        } else {
            (0.0, 1.5)
        };
        let amplitude = 0.35 * half.min(1.5);
        q[j] = mid;
        for h in 1..=4 {
            let w = 2.0 * std::f64::consts::PI * h as f64 / period;
            let phase = 0.7 * (j * h) as f64 + 0.3 * j as f64;
            let a = amplitude / h as f64;
            q[j] += a * (w * t + phase).sin();
            qd[j] += a * w * (w * t + phase).cos();
            qdd[j] -= a * w * w * (w * t + phase).sin();
        }
    }
    (q, qd, qdd)
}

/// Friction of the simulated arm: Coulomb, viscous, offset per joint.
fn true_friction(n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|j| {
            [
                0.4 + 0.1 * j as f64,
                0.2 + 0.05 * j as f64,
                0.05 * (j as f64 - 3.0),
            ]
        })
        .collect()
}

fn friction_torque(f: &[f64; 3], qd: f64, width: f64) -> f64 {
    f[0] * smooth_sign(qd, width) + f[1] * qd + f[2]
}

/// A log of `truth` tracking the reference by computed torque on the analytic
/// plant (RK4, 2 ms), with joint friction acting against the motor: each
/// sample is the state at the start of a step, the motor torque held over it
/// (plus noise of `noise` N·m, Gaussian) and the acceleration it gives.
fn simulate(truth: &ArmModel, seconds: f64, noise: f64, seed: u64) -> [DMatrix<f64>; 4] {
    let (n, dt, period) = (truth.dof(), 0.002, 8.0);
    let width = armcheck::identify::DEFAULT_FRICTION_WIDTH;
    let friction = true_friction(n);
    let mut plant = AnalyticPlant::new(truth, Recursive::new(truth), Integrator::Rk4);
    let (q0, qd0, _) = reference(truth, 0.0, period);
    plant.set_state(&State { q: q0, qd: qd0 }).unwrap();
    let mut model = Recursive::new(truth);
    let steps = (seconds / dt) as usize;
    let mut out = [
        DMatrix::zeros(steps, n),
        DMatrix::zeros(steps, n),
        DMatrix::zeros(steps, n),
        DMatrix::zeros(steps, n),
    ];
    let mut rng = SplitMix64::new(seed);
    let (mut motor, mut applied, mut qdd) =
        (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
    for s in 0..steps {
        let t = s as f64 * dt;
        let State { q, qd } = plant.state().clone();
        let (qr, qdr, qddr) = reference(truth, t, period);
        let command = qddr + (&qr - &q) * 400.0 + (&qdr - &qd) * 40.0;
        model
            .inverse_dynamics(&q, &qd, &command, &mut applied)
            .unwrap();
        for j in 0..n {
            motor[j] = applied[j] + friction_torque(&friction[j], qd[j], width);
        }
        model.forward_dynamics(&q, &qd, &applied, &mut qdd).unwrap();
        for j in 0..n {
            out[0][(s, j)] = q[j];
            out[1][(s, j)] = qd[j];
            out[2][(s, j)] = qdd[j];
            // Box–Muller from two uniforms in (0, 1].
            let (u1, u2) = (1.0 - rng.unit(), rng.unit());
            let gauss = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
            out[3][(s, j)] = motor[j] + noise * gauss;
        }
        plant.step(&applied, dt).unwrap();
    }
    out
}

/// The base parameters' true values: derive's combinations evaluated on the truth.
fn true_base(truth: &ArmModel) -> Vec<(String, f64)> {
    let chain = ChainPoly::build(
        truth,
        &Parameterisation::Symbols(SymbolChoice(Vec::new())),
        ParameterTable::default(),
    )
    .unwrap();
    let y = symbolic_regressor(&chain).unwrap();
    let base = base_parameters(
        truth,
        &y,
        &chain.table,
        &standard_parameters(truth),
        DEFAULT_STATES,
        DEFAULT_SEED,
    )
    .unwrap();
    base.combinations
        .iter()
        .map(|c| (c.name.clone(), c.value))
        .collect()
}

/// The Panda with every mass, centre of mass and inertia entry scaled: the
/// prior and geometry `identify` starts from, away from the truth.
fn perturbed_panda(scale: f64) -> ArmModel {
    load(&perturbed_panda_urdf(scale), Some("panda_hand_tcp"))
}

/// The Panda's URDF with every mass and inertia entry times `scale`.
fn perturbed_panda_urdf(scale: f64) -> String {
    let mut text = String::new();
    for line in PANDA.lines() {
        let mut line = line.to_string();
        if line.contains("<mass value=") || line.contains("<inertia ") {
            for attr in ["value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                let key = format!("{attr}=\"");
                if let Some(at) = line.find(&key) {
                    let start = at + key.len();
                    let end = start + line[start..].find('"').unwrap();
                    let v: f64 = line[start..end].parse().unwrap();
                    line.replace_range(start..end, &format!("{}", v * scale));
                }
            }
        }
        text.push_str(&line);
        text.push('\n');
    }
    text
}

fn run(model: &ArmModel, log: &[DMatrix<f64>; 4], options: &Options) -> Identification {
    identify(model, &log[0], &log[1], &log[2], &log[3], options).expect("identifies")
}

#[test]
fn a_noise_free_log_gives_the_true_base_parameters_and_friction() {
    let truth = panda();
    let log = simulate(&truth, 8.0, 0.0, 1);
    let found = run(&perturbed_panda(1.3), &log, &Options::default());
    let want = true_base(&truth);
    assert_eq!(found.base_parameters.len(), want.len());
    assert_eq!(found.rank, want.len() + 21);
    let largest = want.iter().fold(0.0f64, |m, (_, v)| m.max(v.abs()));
    for (b, (name, v)) in found.base_parameters.iter().zip(&want) {
        assert_eq!(&b.name, name);
        // The bound: 1e-6 relative (of the parameter, or of the largest for
        // parameters near 0). The data are exact to rounding of the RK4 states.
        assert!(
            (b.value - v).abs() <= 1e-6 * v.abs().max(1e-3 * largest),
            "{name}: {} vs {v}",
            b.value
        );
    }
    for (f, t) in found.friction.iter().zip(true_friction(7)) {
        for (got, want) in [f.coulomb, f.viscous, f.offset].iter().zip(t) {
            assert!(
                (got - want).abs() <= 1e-6 * want.abs().max(0.1),
                "{}: {got} vs {want}",
                f.joint
            );
        }
    }
    // The fit reproduces the validation part to rounding; the URDF with scaled masses does not.
    for j in 0..7 {
        let v = &found.validation.residual_rms;
        assert!(
            v.least_squares[j] < 1e-6 * v.nominal[j],
            "joint {j}: {:?}",
            v
        );
    }
    assert!(found.links.iter().all(|l| l.consistent));
}

/// The truth is consistent and fits the exact log exactly, so the consistent
/// fit's optimum reproduces the log (the prior, toward other values, weighs
/// about 1e-10 of the data at the noise floor).
#[test]
fn the_consistent_fit_of_an_exact_log_reproduces_it() {
    let log = simulate(&panda(), 8.0, 0.0, 1);
    let found = run(&perturbed_panda(1.3), &log, &Options::default());
    assert!(found.consistent_fit.converged, "{:?}", found.consistent_fit);
    for j in 0..7 {
        let v = &found.validation.residual_rms;
        eprintln!(
            "joint {j}: consistent / nominal {:.2e}",
            v.consistent[j] / v.nominal[j]
        );
        assert!(
            v.consistent[j] < 1e-6 * v.nominal[j],
            "joint {j}: {v:?}, {:?}",
            found.consistent_fit
        );
    }
}

#[test]
fn with_noise_the_errors_match_the_reported_standard_deviations() {
    let truth = panda();
    let noise = 0.05;
    let log = simulate(&truth, 12.0, noise, 7);
    let found = run(&truth, &log, &Options::default());
    let want = true_base(&truth);
    let mut z2 = Vec::new();
    for (b, (name, v)) in found.base_parameters.iter().zip(&want) {
        let z = (b.value - v) / (b.std_rel * b.value.abs());
        // 4 σ: with 43 parameters, all inside 4 σ has probability 0.997 for a correct σ.
        assert!(z.abs() < 4.0, "{name}: {} vs {v}, z = {z}", b.value);
        z2.push(z * z);
    }
    for (f, t) in found.friction.iter().zip(true_friction(7)) {
        for ((got, want), s) in [f.coulomb, f.viscous, f.offset]
            .iter()
            .zip(t)
            .zip(f.std_rel)
        {
            let z = (got - want) / (s * got.abs());
            assert!(z.abs() < 4.0, "{}: {got} vs {want}, z = {z}", f.joint);
            z2.push(z * z);
        }
    }
    // The RMS of 64 z-scores of correct σ is 1 ± 0.09 (one σ of the χ² mean): 0.6..1.4 is ±4.4 of it.
    let rms = (z2.iter().sum::<f64>() / z2.len() as f64).sqrt();
    assert!((0.6..1.4).contains(&rms), "RMS z = {rms}");
    // The noise estimate: the simulated σ, to the precision of 3,500 residuals per joint (≈ 1.2 %, 4σ).
    for s in &found.noise_std {
        assert!((s / noise - 1.0).abs() < 0.05, "noise {s} vs {noise}");
    }
}

#[test]
fn the_consistent_fit_is_the_least_squares_fit_when_that_is_consistent() {
    // An exact log and the prior at the truth: the least-squares fit is the truth, physical.
    // (With the prior 5 % off the truth, link 3's least-squares fit is already unphysical:
    // its URDF body is close to the boundary of consistency.)
    let log = simulate(&panda(), 8.0, 0.0, 1);
    let found = run(&panda(), &log, &Options::default());
    let bad: Vec<&str> = found
        .links
        .iter()
        .filter(|l| !l.least_squares_consistent)
        .map(|l| l.name.as_str())
        .collect();
    assert!(bad.is_empty(), "least squares inconsistent: {bad:?}");
    assert!(found.consistent_fit.started_consistent);
    let (pi_c, _) = &found.consistent_parameters;
    let ls = &found.least_squares_parameters;
    let mut worst = 0.0f64;
    for (i, (a, b)) in pi_c.iter().zip(ls).enumerate() {
        // Both are the truth, relative to the body's scale (its largest
        // parameter: entries that are 0, such as link 1's MZ, are only known to
        // rounding of it). The truth is the exact minimiser of the consistent
        // fit's objective (no data residual, the prior at its centre), and the
        // solve starts at the least squares: it stops at once if Newton's
        // decrement there is within its tolerance (λ² ≤ 1e-12·(1 + F)), and
        // otherwise moves toward the same point. 1e-9 is the least-squares
        // solve's own precision on what only the prior sets (link 1's mass,
        // measured 3.3e-9 of the truth earlier); measured: 0, one step, λ² = 5.7e-14.
        let body = &ls[10 * (i / 10)..10 * (i / 10) + 10];
        let scale = body.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        worst = worst.max((a - b).abs() / scale);
        assert!((a - b).abs() <= 1e-9 * scale, "π[{i}]: {a} vs {b}");
    }
    eprintln!(
        "largest difference, relative to its body: {worst:.2e}; solve {:?}",
        found.consistent_fit
    );
}

#[test]
fn an_inconsistent_least_squares_fit_is_made_consistent() {
    // Heavy noise, a short log and almost no prior: the lightly excited
    // parameters of the wrist come out unphysical.
    let log = simulate(&panda(), 4.0, 2.0, 3);
    let options = Options {
        prior: 1e-6,
        ..Options::default()
    };
    let found = run(&panda(), &log, &options);
    assert!(
        found.links.iter().any(|l| !l.least_squares_consistent),
        "{:?}",
        found.links
    );
    assert!(
        found.links.iter().all(|l| l.consistent && l.mass > 0.0),
        "{:?}",
        found.links
    );
}

#[test]
fn the_consistent_fit_converges_with_almost_no_prior() {
    let log = simulate(&panda(), 4.0, 2.0, 3);
    let options = Options {
        prior: 1e-6,
        ..Options::default()
    };
    let found = run(&panda(), &log, &options);
    assert!(found.consistent_fit.converged, "{:?}", found.consistent_fit);
}

#[test]
fn a_joint_that_does_not_move_is_named() {
    let mut log = simulate(&panda(), 4.0, 0.0, 1);
    let hold = log[0][(0, 6)];
    for s in 0..log[0].nrows() {
        log[0][(s, 6)] = hold;
        log[1][(s, 6)] = 0.0;
        log[2][(s, 6)] = 0.0;
    }
    match identify(
        &panda(),
        &log[0],
        &log[1],
        &log[2],
        &log[3],
        &Options::default(),
    ) {
        Err(IdentifyError::RankDeficient {
            unidentified,
            joints,
            ..
        }) => {
            assert!(!unidentified.is_empty());
            assert!(joints.contains(&"panda_joint7".to_string()), "{joints:?}");
        }
        other => panic!("expected a rank error, got {other:?}"),
    }
}

#[test]
fn the_written_urdf_loads_back_with_the_identified_bodies_and_lints_clean() {
    let log = simulate(&panda(), 8.0, 0.0, 1);
    let model = perturbed_panda(1.3);
    let found = run(&model, &log, &Options::default());
    let (pi, friction) = &found.consistent_parameters;
    let options = LoadOptions {
        tip: Some("panda_hand_tcp".into()),
        ..LoadOptions::default()
    };
    let urdf = perturbed_panda_urdf(1.3);
    let doc = armcheck::model::UrdfDocument::parse(&urdf, "panda.urdf").unwrap();
    let (text, notes) = armcheck::identify::urdf::write_urdf(&doc, &model, pi, friction).unwrap();
    assert!(notes.iter().all(|n| n.contains("offset")), "{notes:?}");
    let back = ArmModel::from_urdf_str(&text, "out.urdf", &options).unwrap();
    assert_eq!(standard_vector(&back).len(), pi.len());
    for (a, b) in standard_vector(&back).iter().zip(pi) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-3));
    }
    for (j, joint) in back.joints().iter().enumerate() {
        // Shortest round-trip decimals: the same numbers.
        assert_eq!(joint.friction, friction[3 * j].max(0.0), "{}", joint.name);
        assert_eq!(
            joint.damping,
            friction[3 * j + 1].max(0.0),
            "{}",
            joint.name
        );
    }
    let lint = armcheck::lint::lint_str(
        &text,
        "out.urdf",
        &armcheck::lint::LintOptions {
            tip: Some("panda_hand_tcp".into()),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!lint.fails(false), "{:?}", lint.findings);
}

#[test]
fn bad_input_is_refused() {
    let arm = panda();
    let good = DMatrix::zeros(20, 7);
    let short = DMatrix::zeros(20, 6);
    assert!(matches!(
        identify(&arm, &good, &short, &good, &good, &Options::default()),
        Err(IdentifyError::Shape { what: "qd", .. })
    ));
    let mut nan = good.clone();
    nan[(17, 2)] = f64::NAN;
    match identify(&arm, &good, &good, &good, &nan, &Options::default()) {
        Err(IdentifyError::NotFinite {
            what: "tau",
            sample: 17,
            joint,
            ..
        }) => assert_eq!(joint, "panda_joint3"),
        other => panic!("{other:?}"),
    }
    let bad = Options {
        validate_from: 0.0,
        ..Options::default()
    };
    assert!(matches!(
        identify(&arm, &good, &good, &good, &good, &bad),
        Err(IdentifyError::BadOption { .. })
    ));
    assert!(matches!(
        identify(&arm, &good, &good, &good, &good, &Options::default()),
        Err(IdentifyError::TooFewSamples { .. })
    ));
}
