//! The watchdog thread: stops the motors when the main loop stalls (a blocked system call, a
//! livelock, a thread starved by a higher priority), without the firmware's help.
//!
//! The main loop stores the monotonic time of each cycle's start in a [`Heartbeat`]. The
//! watchdog checks it every [`Watchdog::period`]; when the newest beat is older than the limit
//! (`fly --watchdog-ms`, default 50 ms, about 17 cycles at 340 Hz), it trips the
//! [`MotorGuard`] (which sends the stop frames and latches, so that the
//! loop, should it resume, sends only stop pulses) and keeps sending stop frames every 20 ms
//! until the flight ends. Beats of 0 mean "not armed": nothing is checked before arming.

use crate::guard::MotorGuard;
use crate::rt::clock::now_ns;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// The main loop's beat: ns (CLOCK_MONOTONIC) of its newest cycle, 0 before arming.
#[derive(Clone, Default)]
pub struct Heartbeat(Arc<AtomicU64>);

impl Heartbeat {
    pub fn beat(&self, now_ns: u64) {
        self.0.store(now_ns.max(1), Ordering::Release);
    }
    /// Back to "not armed": the loop has ended and stopped the motors.
    pub fn disarm(&self) {
        self.0.store(0, Ordering::Release);
    }
    fn last(&self) -> u64 {
        self.0.load(Ordering::Acquire)
    }
}

/// What [`Watchdog::spawn`] returns when joined.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct WatchdogReport {
    /// When it fired (ns, CLOCK_MONOTONIC), and the stall it saw then (ms).
    pub fired_ns: Option<u64>,
    pub stall_ms: f64,
}

/// The watchdog's settings.
#[derive(Clone, Copy, Debug)]
pub struct Watchdog {
    pub limit: Duration,
    pub period: Duration,
}

impl Watchdog {
    pub fn new(limit: Duration) -> Self {
        Watchdog {
            limit,
            period: (limit / 10).clamp(Duration::from_millis(1), Duration::from_millis(5)),
        }
    }

    /// Runs until `done` is set.
    pub fn spawn(
        self,
        heartbeat: Heartbeat,
        guard: MotorGuard,
        done: Arc<AtomicBool>,
    ) -> std::io::Result<JoinHandle<WatchdogReport>> {
        std::thread::Builder::new()
            .name("watchdog".into())
            .spawn(move || {
                let mut report = WatchdogReport::default();
                let limit = self.limit.as_nanos() as u64;
                let mut last_stop = 0u64;
                while !done.load(Ordering::Acquire) {
                    std::thread::sleep(self.period);
                    let beat = heartbeat.last();
                    let now = now_ns();
                    if beat == 0 {
                        continue;
                    }
                    let stall = now.saturating_sub(beat);
                    if report.fired_ns.is_none() && stall > limit {
                        report.fired_ns = Some(now);
                        report.stall_ms = stall as f64 * 1e-6;
                        guard.trip("watchdog: main loop stalled");
                        last_stop = now_ns();
                    } else if report.fired_ns.is_some()
                        && now.saturating_sub(last_stop) > 20_000_000
                    {
                        guard.stop_motors();
                        last_stop = now_ns();
                    }
                }
                report
            })
    }
}
