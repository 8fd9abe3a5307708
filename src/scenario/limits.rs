//! Joint limits passed during a run: position, velocity and effort, watched
//! sample by sample.

use nalgebra::DVector;
use serde::Serialize;

use crate::model::ArmModel;
use crate::sim::{Recorder, SimError, State};

/// A run that leaves a joint's limits: the first time it does, and the worst
/// value over the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitViolation {
    /// The plant.
    pub plant: &'static str,
    /// The controller.
    pub controller: String,
    /// The joint, by name.
    pub joint: String,
    /// `position`, `velocity` or `effort`.
    pub what: &'static str,
    /// The first time the limit is exceeded (s).
    pub t: f64,
    /// The worst value over the run (rad, m, rad/s, m/s, N·m or N).
    pub value: f64,
    /// The limit it passes (for `position`, the bound it passes).
    pub limit: f64,
}

impl LimitViolation {
    /// One line: `LIMIT: PLANT CONTROLLER joint 'J' WHAT reaches V past its limit L, first at t = T s`.
    pub fn text(&self) -> String {
        format!(
            "LIMIT: {} {} joint '{}' {} reaches {:.4} past its limit {:.4}, first at t = {:.4} s",
            self.plant, self.controller, self.joint, self.what, self.value, self.limit, self.t
        )
    }
}

/// The kinds of limit, in report order, and where each reads its value.
const KINDS: [&str; 3] = ["position", "velocity", "effort"];

/// One limit of one joint and how far a run has passed it.
#[derive(Debug, Clone)]
struct Watch {
    joint: usize,
    kind: usize,
    lo: f64,
    hi: f64,
    first: Option<f64>,
    /// How far past, the value, the bound it passes.
    worst: Option<(f64, f64, f64)>,
}

/// Watches every limit (position, velocity, effort) of an arm's joints over
/// a run. Unlimited joints (±∞) pass nothing.
#[derive(Debug, Clone)]
pub struct LimitMonitor {
    plant: &'static str,
    controller: String,
    names: Vec<String>,
    watches: Vec<Watch>,
}

impl LimitMonitor {
    /// A monitor of `model`'s limits for the run of `controller` on `plant`.
    pub fn new(model: &ArmModel, plant: &'static str, controller: &str) -> Self {
        let mut watches = Vec::new();
        for (joint, j) in model.joints().iter().enumerate() {
            let l = &j.limits;
            let bounds = [
                (l.lower, l.upper),
                (-l.velocity, l.velocity),
                (-l.effort, l.effort),
            ];
            for (kind, (lo, hi)) in bounds.into_iter().enumerate() {
                watches.push(Watch {
                    joint,
                    kind,
                    lo,
                    hi,
                    first: None,
                    worst: None,
                });
            }
        }
        LimitMonitor {
            plant,
            controller: controller.to_string(),
            names: model.joints().iter().map(|j| j.name.clone()).collect(),
            watches,
        }
    }

    /// The limits passed so far, by joint, then position, velocity, effort.
    pub fn violations(&self) -> Vec<LimitViolation> {
        self.watches
            .iter()
            .filter_map(|w| {
                let (t, (_, value, limit)) = (w.first?, w.worst?);
                Some(LimitViolation {
                    plant: self.plant,
                    controller: self.controller.clone(),
                    joint: self.names[w.joint].clone(),
                    what: KINDS[w.kind],
                    t,
                    value,
                    limit,
                })
            })
            .collect()
    }
}

impl Recorder for LimitMonitor {
    fn record(&mut self, _k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        for w in &mut self.watches {
            let Some(&v) = [&x.q, &x.qd, tau][w.kind].get(w.joint) else {
                continue;
            };
            let (excess, bound) = if v > w.hi {
                (v - w.hi, w.hi)
            } else if v < w.lo {
                (w.lo - v, w.lo)
            } else {
                continue;
            };
            w.first.get_or_insert(t);
            if w.worst.is_none_or(|(e, _, _)| excess > e) {
                w.worst = Some((excess, v, bound));
            }
        }
        Ok(())
    }
}
