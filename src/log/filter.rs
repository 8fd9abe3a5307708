//! A Butterworth low-pass filter in second-order sections, run forward and
//! backward for zero phase (what `scipy.signal.butter(..., output="sos")` and
//! `sosfiltfilt` compute, to rounding).
//!
//! Designed here rather than taken from a crate: the design is twenty lines
//! (analog poles on the unit circle, pre-warped cutoff, bilinear transform),
//! and the zero-phase run must match scipy's edge handling (odd extension,
//! steady-state initial conditions) for the oracle test to be exact.
//!
//! Forward and backward, the magnitude response is |H|², 1/2 at the cutoff
//! (1/√2 per pass), and the phase is zero at every frequency.

use std::f64::consts::PI;

/// One biquad `b0 + b1 z⁻¹ + b2 z⁻²` over `1 + a1 z⁻¹ + a2 z⁻²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Numerator b0, b1, b2.
    pub b: [f64; 3],
    /// Denominator a1, a2 (a0 = 1).
    pub a: [f64; 2],
}

impl Section {
    /// The section's gain at zero frequency.
    fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }

    /// Whether the section is first order (b2 = a2 = 0).
    fn first_order(&self) -> bool {
        self.b[2] == 0.0 && self.a[1] == 0.0
    }
}

/// A digital Butterworth low-pass filter as a cascade of sections.
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    /// The sections, applied in order; each has unit gain at zero frequency.
    pub sections: Vec<Section>,
}

/// Highest filter order [`Butterworth::low_pass`] designs.
pub const MAX_ORDER: usize = 8;

impl Butterworth {
    /// The order-`order` low-pass with −3 dB per pass at `cutoff` (the
    /// same unit as `sample_rate`), by the bilinear transform with the
    /// cutoff pre-warped. `None` unless 1 ≤ order ≤ [`MAX_ORDER`] and
    /// 0 < cutoff < sample_rate / 2.
    pub fn low_pass(order: usize, cutoff: f64, sample_rate: f64) -> Option<Self> {
        let valid = (1..=MAX_ORDER).contains(&order)
            && cutoff.is_finite()
            && sample_rate.is_finite()
            && cutoff > 0.0
            && cutoff < sample_rate / 2.0;
        if !valid {
            return None;
        }
        let fs2 = 2.0 * sample_rate;
        // The analog cutoff that the bilinear transform maps onto `cutoff`.
        let wc = fs2 * (PI * cutoff / sample_rate).tan();
        let mut sections = Vec::with_capacity(order.div_ceil(2));
        // Poles s_k = wc·exp(iπ(2k + n − 1)/(2n)) in the left half plane; one per conjugate pair.
        for k in 1..=order / 2 {
            let angle = PI * (2 * k + order - 1) as f64 / (2 * order) as f64;
            let (re, im) = (wc * angle.cos(), wc * angle.sin());
            // z = (2fs + s)/(2fs − s), and its conjugate: a1 = −2 Re z, a2 = |z|².
            let den = (fs2 - re).powi(2) + im * im;
            let z_re = ((fs2 * fs2) - (re * re + im * im)) / den;
            let z_abs2 = ((fs2 + re).powi(2) + im * im) / den;
            let a = [-2.0 * z_re, z_abs2];
            // Both zeros at z = −1; the gain makes H(1) = 1.
            let g = (1.0 + a[0] + a[1]) / 4.0;
            sections.push(Section {
                b: [g, 2.0 * g, g],
                a,
            });
        }
        if order % 2 == 1 {
            // The real pole s = −wc.
            let z = (fs2 - wc) / (fs2 + wc);
            let g = (1.0 - z) / 2.0;
            sections.push(Section {
                b: [g, g, 0.0],
                a: [-z, 0.0],
            });
        }
        Some(Butterworth { sections })
    }

    /// Samples scipy's `sosfiltfilt` extends each end by (odd extension):
    /// three times the taps of the cascade, less one per first-order section.
    pub fn pad_len(&self) -> usize {
        let first = self.sections.iter().filter(|s| s.first_order()).count();
        3 * (2 * self.sections.len() + 1 - first)
    }

    /// |H(e^{iω})| of one pass at `frequency` (same unit as `sample_rate`).
    pub fn magnitude(&self, frequency: f64, sample_rate: f64) -> f64 {
        let w = 2.0 * PI * frequency / sample_rate;
        let (c1, s1, c2, s2) = (w.cos(), w.sin(), (2.0 * w).cos(), (2.0 * w).sin());
        self.sections
            .iter()
            .map(|s| {
                let num = (s.b[0] + s.b[1] * c1 + s.b[2] * c2).hypot(s.b[1] * s1 + s.b[2] * s2);
                let den = (1.0 + s.a[0] * c1 + s.a[1] * c2).hypot(s.a[0] * s1 + s.a[1] * s2);
                num / den
            })
            .product()
    }

    /// Runs the cascade over `x` in place (direct form II transposed), each
    /// section started in the steady state of a constant input `x0`.
    fn run(&self, x: &mut [f64], x0: f64) {
        let mut level = x0;
        for s in &self.sections {
            // Steady state of a constant input `level`: y = G·level.
            let y0 = s.dc_gain() * level;
            let mut z1 = s.b[2] * level - s.a[1] * y0;
            let mut z0 = s.b[1] * level - s.a[0] * y0 + z1;
            for v in x.iter_mut() {
                let input = *v;
                let y = s.b[0] * input + z0;
                z0 = s.b[1] * input - s.a[0] * y + z1;
                z1 = s.b[2] * input - s.a[1] * y;
                *v = y;
            }
            level = y0;
        }
    }

    /// The zero-phase filtered `x` exactly as scipy's `sosfiltfilt` runs it:
    /// [`filtfilt_padded`](Self::filtfilt_padded) by [`pad_len`](Self::pad_len)
    /// samples. `None` when `x` has no more than `pad_len` samples.
    pub fn filtfilt(&self, x: &[f64]) -> Option<Vec<f64>> {
        self.filtfilt_padded(x, self.pad_len())
    }

    /// The zero-phase filtered `x`: odd extension by `pad` samples at each
    /// end (2·x₀ − x_k mirrors value and slope), the cascade forward and then
    /// backward (each started in steady state at its first sample),
    /// extension removed. A longer `pad` moves the start-up transient of
    /// each pass further from the data. `None` when `x` has no more than
    /// `pad` samples.
    pub fn filtfilt_padded(&self, x: &[f64], pad: usize) -> Option<Vec<f64>> {
        let n = x.len();
        if n <= pad {
            return None;
        }
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        let first = ext[0];
        self.run(&mut ext, first);
        ext.reverse();
        let first = ext[0];
        self.run(&mut ext, first);
        ext.reverse();
        Some(ext[pad..pad + n].to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cutoff_gain_is_one_over_root_two_per_pass() {
        for order in 1..=MAX_ORDER {
            let f = Butterworth::low_pass(order, 10.0, 1000.0).unwrap();
            // Pre-warping puts −3 dB exactly at the cutoff; rounding only.
            assert!((f.magnitude(10.0, 1000.0) - 0.5_f64.sqrt()).abs() < 1e-12);
            assert!((f.magnitude(0.0, 1000.0) - 1.0).abs() < 1e-12);
            // Zeros at Nyquist.
            assert!(f.magnitude(500.0, 1000.0) < 1e-12);
        }
    }

    #[test]
    fn refuses_cutoff_at_or_above_nyquist() {
        assert!(Butterworth::low_pass(4, 500.0, 1000.0).is_none());
        assert!(Butterworth::low_pass(4, 0.0, 1000.0).is_none());
        assert!(Butterworth::low_pass(0, 10.0, 1000.0).is_none());
        assert!(Butterworth::low_pass(9, 10.0, 1000.0).is_none());
    }

    #[test]
    fn forward_backward_halves_a_sine_at_the_cutoff_and_keeps_its_phase() {
        let (fs, fc) = (1000.0, 10.0);
        let f = Butterworth::low_pass(4, fc, fs).unwrap();
        let sine = |freq: f64| -> Vec<f64> {
            (0..4000)
                .map(|k| (2.0 * PI * freq * k as f64 / fs).sin())
                .collect()
        };
        // Away from the ends the response is the steady state: gain |H|², phase 0.
        // Order 4 at fc: transients decay as exp(−ωc sin(π/8) t), below 1e-9 after 1 s.
        for (freq, gain) in [(fc, 0.5), (2.0, f.magnitude(2.0, fs).powi(2))] {
            let x = sine(freq);
            let y = f.filtfilt(&x).unwrap();
            for k in 1500..2500 {
                assert!((y[k] - gain * x[k]).abs() < 1e-9, "{freq} Hz at {k}");
            }
        }
    }
}
