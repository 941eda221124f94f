//! A fixed-rate loop timer: the main thread of §10.3.3 runs at "a fundamental loop rate of
//! 340 Hz, which is the update rate of IMU measurements".
//!
//! Deadlines are absolute: deadline k is `origin + k·period` on CLOCK_MONOTONIC, so time spent
//! in the loop body never shifts later cycles (no drift). [`RateTimer::wait`] sleeps with
//! `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)` until `deadline − spin_margin` and then
//! busy-waits to the deadline: the sleep's wake-up latency (tens of µs to ms on a loaded,
//! non-real-time kernel) is absorbed by the spin, which costs at most `spin_margin` of CPU per
//! cycle.
//!
//! **Misses.** A cycle that starts more than one period after its deadline is a miss: the timer
//! then skips to the next deadline still in the future, counting the deadlines it jumped over,
//! instead of running a burst of back-to-back cycles to catch up. A cycle that starts late by
//! less than a period just runs at once.
//!
//! The wake-up lateness (start − deadline) of every cycle goes into a [`LatencyHistogram`].

use super::clock::{now_ns, sleep_until_ns, spin_until_ns};
use super::histogram::LatencyHistogram;
use thiserror::Error;

/// Default busy-wait before each deadline (µs). It should cover the sleep's wake-up latency:
/// on the development VM (stock kernel, SCHED_FIFO, 1 ns timer slack) that was 41 µs p50 and
/// 148 µs p99; `aerovdc bench --loop` measures it on the target.
pub const DEFAULT_SPIN_MARGIN_US: f64 = 100.0;

/// Slowest and fastest supported rates (Hz).
const MIN_RATE_HZ: f64 = 1e-3;
const MAX_RATE_HZ: f64 = 100e3;

/// Why a timer could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum TimerError {
    #[error("loop rate {0} Hz must be finite and within [0.001, 100000] Hz")]
    BadRate(f64),
    #[error(
        "spin margin {margin_us} µs must be finite, ≥ 0 and at most one period ({period_us} µs)"
    )]
    BadSpinMargin { margin_us: f64, period_us: f64 },
}

/// One cycle's timing, returned by [`RateTimer::wait`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tick {
    /// Index k of this cycle's deadline (skipped deadlines count).
    pub cycle: u64,
    /// The deadline (ns, CLOCK_MONOTONIC).
    pub deadline_ns: u64,
    /// When `wait` returned (ns).
    pub start_ns: u64,
    /// `start − deadline` (ns).
    pub lateness_ns: u64,
    /// Deadlines skipped just before this one after a miss (0 normally).
    pub skipped: u64,
}

/// The fixed-rate timer (see the module doc).
#[derive(Clone, Debug)]
pub struct RateTimer {
    period_ns: u64,
    spin_margin_ns: u64,
    /// Deadline of the next cycle; `None` until the first `wait`.
    next_deadline_ns: Option<u64>,
    next_cycle: u64,
    cycles_run: u64,
    misses: u64,
    skipped: u64,
    lateness: LatencyHistogram,
}

impl RateTimer {
    /// A timer at `rate_hz` (period rounded to whole ns) with the default spin margin. The
    /// schedule starts at the first [`RateTimer::wait`]: its deadline is one period later.
    pub fn new(rate_hz: f64) -> Result<Self, TimerError> {
        if !(rate_hz.is_finite() && (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate_hz)) {
            return Err(TimerError::BadRate(rate_hz));
        }
        let period_ns = (1e9 / rate_hz).round() as u64;
        let timer = RateTimer {
            period_ns,
            spin_margin_ns: 0,
            next_deadline_ns: None,
            next_cycle: 0,
            cycles_run: 0,
            misses: 0,
            skipped: 0,
            lateness: LatencyHistogram::new(),
        };
        timer.with_spin_margin_us(DEFAULT_SPIN_MARGIN_US.min(period_ns as f64 / 1e3))
    }

    /// The same timer busy-waiting the last `margin_us` before each deadline (0: sleep only).
    pub fn with_spin_margin_us(mut self, margin_us: f64) -> Result<Self, TimerError> {
        let period_us = self.period_ns as f64 / 1e3;
        if !(margin_us.is_finite() && margin_us >= 0.0 && margin_us <= period_us) {
            return Err(TimerError::BadSpinMargin {
                margin_us,
                period_us,
            });
        }
        self.spin_margin_ns = (margin_us * 1e3).round() as u64;
        Ok(self)
    }

    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    pub fn spin_margin_ns(&self) -> u64 {
        self.spin_margin_ns
    }

    /// Restarts the schedule (the next `wait` is one period away) and clears the statistics.
    pub fn reset(&mut self) {
        self.next_deadline_ns = None;
        self.next_cycle = 0;
        self.cycles_run = 0;
        self.misses = 0;
        self.skipped = 0;
        self.lateness.clear();
    }

    /// Waits for the next deadline and returns the cycle's timing (see the module doc for
    /// misses). Allocation-free.
    pub fn wait(&mut self) -> Tick {
        let now = now_ns();
        let period = self.period_ns;
        let mut deadline = self
            .next_deadline_ns
            .unwrap_or_else(|| now.saturating_add(period));
        let mut skipped = 0;
        if now.saturating_sub(deadline) > period {
            // Jump to the first deadline after now: k deadlines are lost.
            skipped = (now - deadline) / period + 1;
            deadline = deadline.saturating_add(skipped.saturating_mul(period));
            self.misses += 1;
            self.skipped += skipped;
        }
        let cycle = self.next_cycle + skipped;

        let wake = deadline.saturating_sub(self.spin_margin_ns);
        if wake > now {
            sleep_until_ns(wake);
        }
        let start = spin_until_ns(deadline);
        let lateness_ns = start - deadline;
        self.lateness.record(lateness_ns);

        self.next_deadline_ns = Some(deadline.saturating_add(period));
        self.next_cycle = cycle + 1;
        self.cycles_run += 1;
        Tick {
            cycle,
            deadline_ns: deadline,
            start_ns: start,
            lateness_ns,
            skipped,
        }
    }

    /// Cycles run (returned by `wait`) since the start or the last reset.
    pub fn cycles(&self) -> u64 {
        self.cycles_run
    }

    /// Cycles that started more than one period after their deadline.
    pub fn misses(&self) -> u64 {
        self.misses
    }

    /// Deadlines jumped over after misses.
    pub fn skipped(&self) -> u64 {
        self.skipped
    }

    /// Wake-up lateness of every cycle run.
    pub fn lateness(&self) -> &LatencyHistogram {
        &self.lateness
    }
}
