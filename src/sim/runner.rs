//! The closed loop: a [`Controller`] driving a [`Plant`], recorded as a [`Trajectory`].

use nalgebra::DVector;

use super::{Controller, MAX_STEPS, Plant, SimError, State, Trajectory};

/// Runs `controller` on `plant` from `initial` for `duration` seconds in steps
/// of `dt`, holding each torque over its step (zero-order hold).
///
/// Records t, q, q̇ and the torque applied from each sample to the next; the
/// last sample repeats the last torque. The number of steps is
/// `round(duration / dt)`, so the run ends within half a step of `duration`.
pub fn run<P: Plant + ?Sized, C: Controller + ?Sized>(
    plant: &mut P,
    controller: &mut C,
    initial: &State,
    dt: f64,
    duration: f64,
) -> Result<Trajectory, SimError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SimError::BadStep { dt });
    }
    if !(duration >= 0.0 && duration.is_finite()) {
        return Err(SimError::BadDuration { duration });
    }
    let steps = (duration / dt).round();
    if steps > MAX_STEPS as f64 {
        return Err(SimError::TooManySteps {
            duration,
            dt,
            steps,
            max: MAX_STEPS,
        });
    }
    let steps = steps as usize;
    plant.set_state(initial)?;
    controller.reset();
    let n = plant.dof();
    let mut trajectory = Trajectory {
        t: Vec::with_capacity(steps + 1),
        q: Vec::with_capacity(steps + 1),
        qd: Vec::with_capacity(steps + 1),
        tau: Vec::with_capacity(steps + 1),
    };
    let mut tau = DVector::zeros(n);
    for k in 0..=steps {
        let t = k as f64 * dt;
        let x = plant.state();
        controller.torque(t, x, &mut tau);
        trajectory.t.push(t);
        trajectory.q.push(x.q.clone());
        trajectory.qd.push(x.qd.clone());
        trajectory.tau.push(tau.clone());
        if k < steps {
            plant.step(&tau, dt)?;
        }
    }
    Ok(trajectory)
}

/// Fails with [`SimError::Diverged`] naming the first non-finite position or velocity.
pub fn ensure_finite(t: f64, state: &State) -> Result<(), SimError> {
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
