//! Runs that stream: metrics computed online equal those of the whole run,
//! the figure decimation keeps every extreme in bounded memory, CSVs are
//! written as the run goes (thinned by `every`), and a run past what a kept
//! trajectory may hold runs when it is not kept.

mod common;

use armcheck::control::LqrWeights;
use armcheck::metrics::{MetricsRecorder, evaluate};
use armcheck::output::csv::CsvFolder;
use armcheck::scenario::{ControllerKind, MoveSetup, PlantKind, Recording, Run, run_moves};
use armcheck::sim::{
    Controller, FIGURE_STRETCHES, FigureSamples, MAX_RECORDED, Plant, Recorder, SimError, State,
    Trajectory, run, run_into,
};
use nalgebra::{DVector, dvector};

fn paper_runs(recording: Recording) -> Vec<Run> {
    let arm = common::load_urdf("spherical_arm.urdf");
    let mut setup = MoveSetup::new(dvector![0.0, 0.3, -0.4], dvector![0.8, -0.2, 0.5]);
    setup.duration = 0.5;
    setup.dt = 1e-4;
    setup.recording = recording;
    run_moves(
        &arm,
        &setup,
        &[PlantKind::Analytic, PlantKind::Rapier],
        &[ControllerKind::Lqr, ControllerKind::Pid],
    )
    .unwrap()
}

/// Per joint, the smallest and largest value of `signal` over the samples.
fn extremes(samples: &[DVector<f64>]) -> Vec<(f64, f64)> {
    (0..samples[0].len())
        .map(|j| {
            samples
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x[j]), hi.max(x[j]))
                })
        })
        .collect()
}

#[test]
fn decimated_runs_have_the_whole_runs_metrics_limits_and_extremes() {
    let whole = paper_runs(Recording::default());
    let decimated = paper_runs(Recording {
        decimate: true,
        ..Recording::default()
    });
    for (w, d) in whole.iter().zip(&decimated) {
        assert_eq!(w.samples, 5001);
        assert_eq!(w.trajectory.len(), 5001);
        // The same samples in the same order: bit-identical metrics.
        assert_eq!(w.metrics, d.metrics);
        assert_eq!(w.violations, d.violations);
        // 5001 samples in 2000 stretches of 3: fewer kept, extremes exact.
        assert!(
            d.trajectory.len() < w.trajectory.len(),
            "{}",
            d.trajectory.len()
        );
        assert_eq!(extremes(&w.trajectory.q), extremes(&d.trajectory.q));
        assert_eq!(extremes(&w.trajectory.tau), extremes(&d.trajectory.tau));
        assert_eq!(w.trajectory.t.last(), d.trajectory.t.last());
        assert_eq!(w.trajectory.q.last(), d.trajectory.q.last());
        assert_eq!(w.trajectory.t[0], d.trajectory.t[0]);
        // Kept samples are samples of the run, in time order.
        for (k, t) in d.trajectory.t.iter().enumerate() {
            let i = w.trajectory.t.iter().position(|s| s == t).unwrap();
            assert_eq!(w.trajectory.q[i], d.trajectory.q[k]);
            if k > 0 {
                assert!(*t > d.trajectory.t[k - 1]);
            }
        }
    }
    // The online metrics are the whole-trajectory metrics.
    let setup = MoveSetup::new(dvector![0.0, 0.3, -0.4], dvector![0.8, -0.2, 0.5]);
    let lqr = &whole[0];
    let u_eq = DVector::from_vec(vec![0.0, 0.0, 0.0]);
    let offline = evaluate(
        &lqr.trajectory,
        &setup.start,
        &setup.goal,
        &setup.weights,
        &u_eq,
    )
    .unwrap();
    assert_eq!(offline.joints, lqr.metrics.joints);
}

/// x' = v, v' = u: a double integrator, cheap enough for millions of steps.
struct DoubleIntegrator(State);

impl Plant for DoubleIntegrator {
    fn name(&self) -> &str {
        "double-integrator"
    }
    fn dof(&self) -> usize {
        1
    }
    fn state(&self) -> &State {
        &self.0
    }
    fn set_state(&mut self, state: &State) -> Result<(), SimError> {
        self.0 = state.clone();
        Ok(())
    }
    fn step(&mut self, tau: &DVector<f64>, dt: f64) -> Result<(), SimError> {
        self.0.qd[0] += tau[0] * dt;
        self.0.q[0] += self.0.qd[0] * dt;
        Ok(())
    }
}

/// u = −k (q − 1) − d q̇.
struct Pd;

impl Controller for Pd {
    fn name(&self) -> &str {
        "pd"
    }
    fn torque(&mut self, _t: f64, x: &State, tau: &mut DVector<f64>) {
        tau[0] = -4.0 * (x.q[0] - 1.0) - 2.0 * x.qd[0];
    }
}

/// Both a metrics recorder and a decimation, fed the same samples.
struct Both(MetricsRecorder, FigureSamples);

impl Recorder for Both {
    fn record(&mut self, k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        self.0.record(k, t, x, tau)?;
        self.1.record(k, t, x, tau)
    }
}

#[test]
fn a_run_longer_than_a_kept_trajectory_runs_in_bounded_memory() {
    let mut plant = DoubleIntegrator(State::at_rest(dvector![0.0]));
    let start = State::at_rest(dvector![0.0]);
    let (dt, duration) = (1e-3, 2_000.0);
    let samples = 2_000_001;
    assert!(samples > MAX_RECORDED);
    // Keeping every sample is refused before the run, naming the cap.
    let refused = run(&mut plant, &mut Pd, &start, dt, duration).unwrap_err();
    assert!(
        matches!(
            refused,
            SimError::TooManySteps {
                max: MAX_RECORDED,
                why: "every sample is kept",
                ..
            }
        ),
        "{refused:?}"
    );
    let weights = LqrWeights::diagonal(&[1.0, 1.0], &[1.0]);
    let mut both = Both(
        MetricsRecorder::new(&dvector![0.0], &dvector![1.0], &weights, &dvector![0.0]).unwrap(),
        FigureSamples::new(samples, 1),
    );
    run_into(&mut plant, &mut Pd, &start, dt, duration, &mut both).unwrap();
    let metrics = both.0.finish().unwrap();
    let kept = both.1.finish();
    // ≤ 2 samples per extreme of q and τ per stretch, and the run's ends.
    assert!(kept.len() <= FIGURE_STRETCHES * 4 + 2, "{}", kept.len());
    assert_eq!(kept.t[0], 0.0);
    assert_eq!(*kept.t.last().unwrap(), 2_000.0);
    // ω = 2, ζ = 0.5: the peak overshoot of the continuous loop is
    // e^{−πζ/√(1−ζ²)} = 16.303 %; symplectic Euler at dt·ω = 2e-3 moves it
    // by O(dt·ω) of itself (to 16.284 %, 0.02 points), so 0.1 point covers it.
    let overshoot = metrics.joints[0].overshoot_pct.unwrap();
    let exact = 100.0 * (-std::f64::consts::PI * 0.5 / 0.75f64.sqrt()).exp();
    assert!((overshoot - exact).abs() < 0.1, "{overshoot} vs {exact}");
    // The kept peak is the run's: the decimation keeps the maximum sample.
    let peak = kept.q.iter().map(|q| q[0]).fold(f64::MIN, f64::max);
    assert_eq!(100.0 * (peak - 1.0), overshoot);
}

#[test]
fn csv_streams_every_nth_sample_and_the_last() {
    let dir = tempfile::tempdir().unwrap();
    let every = 7;
    let runs = paper_runs(Recording {
        decimate: false,
        csv: Some(
            CsvFolder {
                dir: dir.path().to_path_buf(),
                every,
            }
            .into(),
        ),
        progress: None,
    });
    let whole: &Trajectory = &runs[0].trajectory;
    let path = runs[0].csv.clone().unwrap();
    assert_eq!(path, dir.path().join("run_analytic_lqr.csv"));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,q1,q2,q3,qd1,qd2,qd3,tau1,tau2,tau3"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // Samples 0, 7, …, 4998 and the last, 5000.
    let expected: Vec<usize> = (0..5001).filter(|k| k % every == 0 || *k == 5000).collect();
    assert_eq!(rows.len(), expected.len());
    for (row, &k) in rows.iter().zip(&expected) {
        // Written with full precision: read back exactly.
        assert_eq!(row[0], whole.t[k]);
        assert_eq!(&row[1..4], whole.q[k].as_slice());
        assert_eq!(&row[4..7], whole.qd[k].as_slice());
        assert_eq!(&row[7..10], whole.tau[k].as_slice());
    }
    for r in &runs {
        assert!(r.csv.as_ref().unwrap().exists());
    }
}

#[test]
fn a_large_arms_figure_samples_stay_within_the_budget_and_keep_every_extreme() {
    use armcheck::sim::FIGURE_BUDGET;
    let (dof, samples) = (48, 100_000);
    let mut figure = FigureSamples::new(samples, dof);
    let (mut lo, mut hi) = (vec![f64::INFINITY; dof], vec![f64::NEG_INFINITY; dof]);
    let mut x = State::at_rest(DVector::zeros(dof));
    let mut tau = DVector::zeros(dof);
    for k in 0..samples {
        let t = k as f64 * 1e-3;
        for j in 0..dof {
            // Incommensurate frequencies: extremes fall anywhere in a stretch.
            x.q[j] = (t * (1.0 + j as f64 * 0.37)).sin() * (1.0 + 1e-3 * t);
            tau[j] = (t * (0.5 + j as f64 * 0.11)).cos();
            lo[j] = lo[j].min(x.q[j]);
            hi[j] = hi[j].max(x.q[j]);
        }
        figure.record(k, t, &x, &tau).unwrap();
    }
    let kept = figure.finish();
    let width = 1 + 3 * dof;
    // The budget, plus the run's first and last samples beyond it.
    assert!(
        kept.len() * width <= FIGURE_BUDGET + 2 * width,
        "{}",
        kept.len()
    );
    assert!(kept.len() < samples);
    for j in 0..dof {
        let (klo, khi) = kept
            .q
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                (a.min(q[j]), b.max(q[j]))
            });
        assert_eq!((klo, khi), (lo[j], hi[j]), "joint {j}");
    }
    assert_eq!(kept.t[0], 0.0);
    assert_eq!(*kept.t.last().unwrap(), (samples - 1) as f64 * 1e-3);
}
