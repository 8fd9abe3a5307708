//! The closed loop: a [`Controller`] driving a [`Plant`], each sample handed
//! to a [`Recorder`] as it is made.

use nalgebra::DVector;

use super::{Controller, MAX_RECORDED, MAX_STEPS, Plant, Recorder, SimError, State, Trajectory};

/// The number of samples of a run of `duration` seconds in steps of `dt`:
/// `round(duration / dt) + 1`, so the run ends within half a step of
/// `duration`. Refused beyond `max` steps, before anything runs.
pub fn samples(dt: f64, duration: f64, max: usize, why: &'static str) -> Result<usize, SimError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SimError::BadStep { dt });
    }
    if !(duration >= 0.0 && duration.is_finite()) {
        return Err(SimError::BadDuration { duration });
    }
    let steps = (duration / dt).round();
    if steps > max as f64 {
        return Err(SimError::TooManySteps {
            duration,
            dt,
            steps,
            max,
            why,
        });
    }
    Ok(steps as usize + 1)
}

/// Runs `controller` on `plant` from `initial` for `duration` seconds in steps
/// of `dt`, holding each torque over its step (zero-order hold), and hands
/// every sample to `recorder`: t, q, q̇ and the torque applied from it to the
/// next (the last sample repeats the last torque). At most [`MAX_STEPS`]
/// steps; the memory used is the recorder's.
pub fn run_into<P: Plant + ?Sized, C: Controller + ?Sized>(
    plant: &mut P,
    controller: &mut C,
    initial: &State,
    dt: f64,
    duration: f64,
    recorder: &mut dyn Recorder,
) -> Result<(), SimError> {
    let samples = samples(dt, duration, MAX_STEPS, "the run's time")?;
    plant.set_state(initial)?;
    controller.reset();
    let mut tau = DVector::zeros(plant.dof());
    for k in 0..samples {
        let t = k as f64 * dt;
        let x = plant.state();
        controller.torque(t, x, &mut tau);
        recorder.record(k, t, x, &tau)?;
        if k + 1 < samples {
            plant.step(&tau, dt)?;
        }
    }
    Ok(())
}

/// [`run_into`] a [`Trajectory`] that keeps every sample, for runs of at
/// most [`MAX_RECORDED`] steps.
pub fn run<P: Plant + ?Sized, C: Controller + ?Sized>(
    plant: &mut P,
    controller: &mut C,
    initial: &State,
    dt: f64,
    duration: f64,
) -> Result<Trajectory, SimError> {
    let samples = samples(dt, duration, MAX_RECORDED, "every sample is kept")?;
    let mut trajectory = Trajectory::with_capacity(samples);
    run_into(plant, controller, initial, dt, duration, &mut trajectory)?;
    Ok(trajectory)
}

/// Fails with [`SimError::Diverged`] naming the first non-finite position or velocity.
pub(crate) fn ensure_finite(t: f64, state: &State) -> Result<(), SimError> {
    for (what, values) in [("q", &state.q), ("qd", &state.qd)] {
        if let Some((joint, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SimError::Diverged {
                t,
                joint: joint + 1,
                what,
                value,
            });
        }
    }
    Ok(())
}
