//! The loop-lateness benchmark behind `aerovdc bench --loop`: a [`RateTimer`] run for N empty
//! cycles, reporting how late each cycle started (§10.3.3: 340 Hz, "minimal latency").

use super::histogram::LatencyHistogram;
use super::timer::{RateTimer, TimerError};
use std::fmt;

/// Lateness of a measured loop (µs) and its deadline misses.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopReport {
    pub rate_hz: f64,
    pub spin_us: f64,
    /// Cycles run.
    pub cycles: u64,
    /// Cycles started more than one period late, and the deadlines skipped after them.
    pub misses: u64,
    pub skipped: u64,
    pub mean_us: f64,
    pub p50_us: f64,
    pub p90_us: f64,
    pub p99_us: f64,
    pub p999_us: f64,
    pub max_us: f64,
    /// The full lateness histogram (ns), e.g. for [`LatencyHistogram::write_csv`].
    pub histogram: LatencyHistogram,
}

impl LoopReport {
    fn from_timer(rate_hz: f64, spin_us: f64, timer: &RateTimer) -> Self {
        let h = timer.lateness();
        let s = h.summary();
        let us = |ns: u64| ns as f64 / 1e3;
        LoopReport {
            rate_hz,
            spin_us,
            cycles: timer.cycles(),
            misses: timer.misses(),
            skipped: timer.skipped(),
            mean_us: s.mean_ns / 1e3,
            p50_us: us(s.p50_ns),
            p90_us: us(s.p90_ns),
            p99_us: us(s.p99_ns),
            p999_us: us(s.p999_ns),
            max_us: us(s.max_ns),
            histogram: h.clone(),
        }
    }
}

impl fmt::Display for LoopReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} Hz, spin {} µs, {} cycles: lateness p50 {:.1} µs, p90 {:.1} µs, p99 {:.1} µs, \
             p99.9 {:.1} µs, max {:.1} µs (mean {:.1} µs); {} misses, {} skipped",
            self.rate_hz,
            self.spin_us,
            self.cycles,
            self.p50_us,
            self.p90_us,
            self.p99_us,
            self.p999_us,
            self.max_us,
            self.mean_us,
            self.misses,
            self.skipped
        )
    }
}

/// Runs a timer at `rate_hz` with a busy-wait of `spin_us` before each deadline for `cycles`
/// empty cycles and reports the wake-up lateness. Takes `cycles / rate_hz` seconds.
pub fn measure_loop(rate_hz: f64, cycles: usize, spin_us: f64) -> Result<LoopReport, TimerError> {
    let mut timer = RateTimer::new(rate_hz)?.with_spin_margin_us(spin_us)?;
    for _ in 0..cycles {
        timer.wait();
    }
    Ok(LoopReport::from_timer(rate_hz, spin_us, &timer))
}
