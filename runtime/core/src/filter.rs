//! Numerical differentiation and low-pass filtering of sampled positions (§10.3.1–10.3.2:
//! "numerically differentiates and low-pass filters the data to compute the ... velocity").
//!
//! The thesis does not give its filters; two are offered, both discretised at the sensor's
//! nominal rate f_s with unit DC gain:
//! - first order: `y ← y + α·(x − y)`, `α = 1 − exp(−2π·f_c/f_s)` (the exact discretisation of
//!   `τ·ẏ + y = x`, τ = 1/(2π f_c));
//! - second-order Butterworth by the bilinear transform with pre-warping:
//!   `K = tan(π f_c/f_s)`, `b = [K², 2K², K²]/n`, `a = [2(K² − 1), 1 − √2·K + K²]/n`,
//!   `n = 1 + √2·K + K²`.
//!
//! The cut-off trades noise against lag (§11.2.2); it must lie below the Nyquist rate f_s/2.

use crate::error::SimError;
use crate::prelude::*;

/// Which low-pass filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterKind {
    FirstOrder,
    Butterworth2,
}

/// A discrete low-pass filter at a fixed sample rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LowPass {
    b: [f64; 3],
    a: [f64; 2],
    x: [f64; 2],
    y: [f64; 2],
}

impl LowPass {
    /// A filter of cut-off `cutoff_hz` for samples at `sample_rate_hz`, at rest at 0.
    pub fn new(kind: FilterKind, cutoff_hz: f64, sample_rate_hz: f64) -> Result<Self, SimError> {
        if !(sample_rate_hz.is_finite()
            && sample_rate_hz > 0.0
            && cutoff_hz.is_finite()
            && cutoff_hz > 0.0
            && cutoff_hz < 0.5 * sample_rate_hz)
        {
            return Err(SimError::BadConfig(format!(
                "low-pass cut-off {cutoff_hz} Hz must be in (0, {}) for samples at {sample_rate_hz} Hz",
                0.5 * sample_rate_hz
            )));
        }
        let (b, a) = match kind {
            FilterKind::FirstOrder => {
                let alpha = 1.0 - (-2.0 * core::f64::consts::PI * cutoff_hz / sample_rate_hz).exp();
                ([alpha, 0.0, 0.0], [alpha - 1.0, 0.0])
            }
            FilterKind::Butterworth2 => {
                let k = (core::f64::consts::PI * cutoff_hz / sample_rate_hz).tan();
                let r2 = core::f64::consts::SQRT_2;
                let n = 1.0 + r2 * k + k * k;
                let b0 = k * k / n;
                (
                    [b0, 2.0 * b0, b0],
                    [2.0 * (k * k - 1.0) / n, (1.0 - r2 * k + k * k) / n],
                )
            }
        };
        Ok(LowPass {
            b,
            a,
            x: [0.0; 2],
            y: [0.0; 2],
        })
    }

    /// Puts the filter in steady state at `value`.
    pub fn reset(&mut self, value: f64) {
        self.x = [value; 2];
        self.y = [value; 2];
    }

    /// Filters one sample.
    pub fn update(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.b[1] * self.x[0] + self.b[2] * self.x[1]
            - self.a[0] * self.y[0]
            - self.a[1] * self.y[1];
        self.x = [x, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }

    /// The last output.
    pub fn value(&self) -> f64 {
        self.y[0]
    }
}

/// Backward difference of timestamped samples, low-pass filtered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Differentiator {
    last: Option<(f64, f64)>,
    filter: LowPass,
}

impl Differentiator {
    pub fn new(filter: LowPass) -> Self {
        Differentiator { last: None, filter }
    }

    /// Starts from sample `(t, x)` with the rate `rate`.
    pub fn reset(&mut self, t: f64, x: f64, rate: f64) {
        self.last = Some((t, x));
        self.filter.reset(rate);
    }

    /// Takes sample `(t, x)`: `(x − x_prev)/(t − t_prev)` through the filter. A sample that is
    /// not newer than the previous one (or not finite) is ignored. Returns the filtered rate.
    pub fn update(&mut self, t: f64, x: f64) -> f64 {
        if !(t.is_finite() && x.is_finite()) {
            return self.filter.value();
        }
        match self.last {
            Some((t0, x0)) if t > t0 => {
                self.last = Some((t, x));
                self.filter.update((x - x0) / (t - t0))
            }
            Some(_) => self.filter.value(),
            None => {
                self.last = Some((t, x));
                self.filter.value()
            }
        }
    }

    /// The last filtered rate.
    pub fn rate(&self) -> f64 {
        self.filter.value()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_dc_gain_and_nyquist_check() {
        for kind in [FilterKind::FirstOrder, FilterKind::Butterworth2] {
            let mut f = LowPass::new(kind, 10.0, 200.0).unwrap();
            let mut y = 0.0;
            for _ in 0..2000 {
                y = f.update(3.0);
            }
            assert!((y - 3.0).abs() < 1e-12);
            assert!(LowPass::new(kind, 100.0, 200.0).is_err());
        }
    }

    #[test]
    fn butterworth_is_minus_3db_at_cutoff() {
        let (fc, fs) = (10.0, 340.0);
        let mut f = LowPass::new(FilterKind::Butterworth2, fc, fs).unwrap();
        let w = 2.0 * core::f64::consts::PI * fc / fs;
        let mut peak: f64 = 0.0;
        for k in 0..20000 {
            let y = f.update((w * k as f64).sin());
            if k > 10000 {
                peak = peak.max(y.abs());
            }
        }
        assert!(
            (peak - core::f64::consts::FRAC_1_SQRT_2).abs() < 1e-3,
            "{peak}"
        );
    }
}
