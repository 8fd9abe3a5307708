//! A recorded run: time, joint positions, velocities and applied torques.

use nalgebra::DVector;

/// Samples of one run, all vectors in chain order; `tau[k]` is the torque
/// applied from `t[k]` to `t[k + 1]`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Joint positions at each sample.
    pub q: Vec<DVector<f64>>,
    /// Joint velocities at each sample.
    pub qd: Vec<DVector<f64>>,
    /// Joint torques at each sample.
    pub tau: Vec<DVector<f64>>,
}

impl Trajectory {
    /// An empty trajectory with room for `samples` samples.
    pub fn with_capacity(samples: usize) -> Self {
        Trajectory {
            t: Vec::with_capacity(samples),
            q: Vec::with_capacity(samples),
            qd: Vec::with_capacity(samples),
            tau: Vec::with_capacity(samples),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Largest |q − q_other| over the samples both runs have (rad or m).
    pub fn max_position_gap(&self, other: &Trajectory) -> f64 {
        self.q
            .iter()
            .zip(&other.q)
            .map(|(a, b)| (a - b).amax())
            .fold(0.0, f64::max)
    }

    /// Every `stride`-th sample, the stride chosen so that at most `most`
    /// remain (and at least one per stride: all of a short run).
    #[must_use]
    pub fn decimated(&self, most: usize) -> Trajectory {
        let stride = self.len().div_ceil(most.max(1)).max(1);
        let pick = |v: &Vec<DVector<f64>>| v.iter().step_by(stride).cloned().collect();
        Trajectory {
            t: self.t.iter().step_by(stride).copied().collect(),
            q: pick(&self.q),
            qd: pick(&self.qd),
            tau: pick(&self.tau),
        }
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}
